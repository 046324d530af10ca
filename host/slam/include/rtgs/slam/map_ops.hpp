// Host-side Gaussian-map operations of the MonoGS backend: Gaussian insertion from an RGB-D
// keyframe (math doc §9.9), exact 3-NN scale initialisation, densification statistics and
// densify_and_prune (§9.10), opacity resets. Every operation that changes the number or order
// of Gaussians keeps the GaussianAdam state consistent and reports an index map so the caller
// can carry its own per-Gaussian arrays along.
#pragma once

#include <cstdint>
#include <vector>

#include "rtgs/golden/adam.hpp"
#include "rtgs/golden/types.hpp"
#include "rtgs/slam/rng.hpp"

namespace rtgs::slam {

/// Mean squared distance of every point to its k nearest other points (exact; k-d tree,
/// O(n log n) build, ~O(log n) per query). Fewer than k other points: mean over those; none: 0.
std::vector<float> knn_mean_sq_dist(const std::vector<golden::Vec3<float>>& pts, int k = 3);

struct InsertionParams {
  int downsample = 32;      ///< keep floor(N_valid / downsample) random valid pixels
  double point_size = 0.01; ///< Dataset.point_size
  bool adaptive_point_size = true;  ///< point_size = min(0.05, point_size * median(depth incl. zeros))
  double depth_max = 100.0; ///< valid depth 0 < d <= depth_max
  int sh_degree = 0;
  bool isotropic = false;
};

/// New Gaussians from one keyframe (§9.9): colour exp(a)·I + b clamped to [0,1] and quantised
/// to 8 bits, back-projection of the valid pixels at integer pixel centres with cam's
/// intrinsics and world->camera pose, uniform random subsample without replacement (kept in
/// pixel order), scale log(sqrt(max(d²_3NN, 1e-7) · point_size)) from the new points only,
/// identity rotation, opacity 0.5, f_dc = (rgb − 0.5)/C0, f_rest = 0. `depth` is the keyframe
/// depth (invalid-RGB pixels already zeroed by the caller).
golden::GaussianMap<float> gaussians_from_rgbd(const golden::Image<float>& rgb, const golden::Image<float>& depth,
                                               const golden::Camera<float>& cam, float exp_a, float exp_b,
                                               const InsertionParams& p, Rng& rng);

/// Keyframe depth of MonoGS: depth with pixels whose RGB sum <= threshold set to 0.
golden::Image<float> keyframe_depth(const golden::Image<float>& rgb, const golden::Image<float>& depth,
                                    double rgb_boundary_threshold);

/// Densification statistics (MonoGS xyz_gradient_accum, denom, max_radii2D).
struct DensifyStats {
  std::vector<float> grad_accum;
  std::vector<float> denom;
  std::vector<int32_t> max_radii;
  void reset(size_t n);  ///< zero, sized n
  size_t size() const { return denom.size(); }
  /// Adds one mapping iteration's MapResult statistics (grad_norm_ndc summed over views, seen =
  /// views with radius > 0, max radius).
  void add(const std::vector<float>& grad_norm_ndc, const std::vector<uint16_t>& seen,
           const std::vector<int32_t>& max_radius);
};

struct DensifyParams {
  double grad_threshold = 0.0002;
  double min_opacity = 0.005;
  double extent = 6.0;        ///< scene extent E
  double percent_dense = 0.01;
  bool screen_size_prune = false;  ///< also prune max radius > max_screen_size or max scale > 0.1 E
  double max_screen_size = 20;
};

struct DensifyResult {
  size_t cloned = 0, split = 0, pruned = 0;
  /// For every Gaussian of the resulting map: its index before the operation, or -1 if new.
  std::vector<int64_t> origin;
};

/// 3DGS/MonoGS densify_and_prune (§9.10): clone (grad >= thr, max scale <= percent_dense·E),
/// split (on the zero-padded old grads, max scale > percent_dense·E: 2 children at
/// μ + R(q)·ε, ε ~ N(0, diag(s²)), log-scale log(s/1.6), parents removed), prune (opacity <
/// min_opacity; with screen_size_prune also max radius > max_screen_size or max scale > 0.1 E —
/// the radius test sees the stats zeroed by the appends, as upstream). Adam is extended /
/// compacted alongside; the stats end up zero, sized to the new map.
DensifyResult densify_and_prune(golden::GaussianMap<float>& map, golden::GaussianAdam<float>& adam,
                                DensifyStats& stats, const DensifyParams& p, Rng& rng);

/// Removes the Gaussians with keep[i] == 0 from map and Adam; returns the origin map.
std::vector<int64_t> compact_map(golden::GaussianMap<float>& map, golden::GaussianAdam<float>& adam,
                                 const std::vector<uint8_t>& keep);

/// 3DGS reset_opacity: opacity <- min(opacity, value) for every Gaussian; opacity moments zeroed.
void reset_opacity(golden::GaussianMap<float>& map, golden::GaussianAdam<float>& adam, double value = 0.01);
/// MonoGS reset_opacity_nonvisible: opacity <- value for Gaussians with visible[i] == 0, the
/// others unchanged; opacity moments zeroed for all.
void reset_opacity_nonvisible(golden::GaussianMap<float>& map, golden::GaussianAdam<float>& adam,
                              const std::vector<uint8_t>& visible, double value = 0.4);

/// Applies an origin map to a per-Gaussian array: out[i] = in[origin[i]] or fill for new ones.
template <class T>
std::vector<T> remap(const std::vector<T>& in, const std::vector<int64_t>& origin, T fill) {
  std::vector<T> out(origin.size(), fill);
  for (size_t i = 0; i < origin.size(); ++i)
    if (origin[i] >= 0 && size_t(origin[i]) < in.size()) out[i] = in[size_t(origin[i])];
  return out;
}

}  // namespace rtgs::slam
