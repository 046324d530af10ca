// Built-in synthetic RGB-D scene: a ray-cast textured box room with objects, exact depth, hand-held GT trajectory.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>

#include "rtgs/dataset/sequence.hpp"

namespace rtgs::dataset {

struct SceneParams {
  int frames = 60;       ///< sequence length (> 0)
  int width = 320;       ///< image size (any size >= 1)
  int height = 240;
  uint64_t seed = 1;     ///< object sizes/colours, texture noise, trajectory phases
  double fps = 30.0;     ///< frame i has time stamp i / fps and the trajectory pose at that time
  /// Colour anti-aliasing: 0 = one ray through the pixel centre; k >= 1 = box filter over the
  /// pixel by the trapezoid rule on a (k+1)×(k+1) lattice of rays from corner to corner (rays on
  /// pixel borders are shared with the neighbours, so k = 1 costs ~1 ray per pixel: the 2×2
  /// corner samples). Depth always comes from the pixel-centre ray.
  int antialias = 1;
  bool shading = true;   ///< Lambertian shading from a fixed point light (view-independent)
};

/// fx = fy = 0.8·W, cx = W/2 − 0.5, cy = H/2 − 0.5.
Intrinsics synthetic_intrinsics(int width, int height);

/// The procedural scene: room x, y ∈ [−3, 3] m, z ∈ [0, 2.6] m (world z up; floor z = 0), with
/// two boxes, a cabinet against a wall, two spheres and a cylinder, all textured with value
/// noise + stripes/checkers/planks; a point light below the ceiling. Deterministic for a seed.
class SyntheticScene {
 public:
  /// Throws DatasetError for a size outside 1..16384, antialias outside 0..8 or fps <= 0
  /// (params.frames is not checked here: poses and renders exist for any frame number).
  explicit SyntheticScene(const SceneParams& params = {});

  const SceneParams& params() const { return params_; }
  Intrinsics intrinsics() const { return synthetic_intrinsics(params_.width, params_.height); }

  /// Ground-truth world->camera pose at time t (seconds): a slow orbit (radius ≈ 1.6 m, height
  /// ≈ 1.45 m, ≈ 0.2 rad/s) looking at the objects near the room centre, with small
  /// sinusoidal position and orientation wobble. Valid for any t (the orbit never leaves the room).
  Mat4d pose_at(double t) const;
  /// pose_at(frame / fps).
  Mat4d pose(int frame) const { return pose_at(double(frame) / params_.fps); }

  /// Ray-casts the scene seen by cam (any intrinsics, pose R,t world->camera): rgb 3×H×W in
  /// [0, 1] (anti-aliased), depth 1×H×W = camera-frame z of the pixel-centre ray, metres.
  /// Either output may be null. Single-threaded.
  void render(const golden::Camera<double>& cam, golden::Image<float>* rgb, golden::Image<float>* depth) const;
  /// Frame `frame` of the sequence (intrinsics() and pose(frame)).
  void render_frame(int frame, golden::Image<float>* rgb, golden::Image<float>* depth) const;

 private:
  struct Impl;
  SceneParams params_;
  std::shared_ptr<const Impl> impl_;
};

/// The scene as an in-memory Sequence (format synthetic, name "synthetic-seed<seed>"), frames
/// rendered on demand, GT poses for every frame, depth_scale 1. Throws DatasetError for
/// frames <= 0, a size outside 1..16384 or antialias outside 0..8.
Sequence make_synthetic_sequence(const SceneParams& params = {});

/// Writes the scene in a standard layout under dir (created if needed):
///  * Format::tum: rgb/<t>.png (8-bit), depth/<t>.png (16-bit, metres × 5000), rgb.txt,
///    depth.txt, groundtruth.txt (t = i / fps, "%.6f"), intrinsics.txt (fx fy cx cy W H; a
///    custom sequence needs the intrinsics passed explicitly when loading).
///  * Format::replica: results/frame%06d.jpg (quality 95), results/depth%06d.png (× 6553.5),
///    traj.txt (row-major camera-to-world), intrinsics.txt.
/// Depth beyond the 16-bit range is written as 0 (invalid). The TUM loader's 32 fps subsampling
/// keeps every written frame only for fps < 32. Throws DatasetError.
void write_scene(const std::filesystem::path& dir, Format format, const SceneParams& params = {});
/// Same with frames and size given directly.
void write_scene(const std::filesystem::path& dir, Format format, int frames, int width, int height,
                 uint64_t seed = 1);

}  // namespace rtgs::dataset
