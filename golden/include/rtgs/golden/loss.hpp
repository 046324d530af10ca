// MonoGS RGB-D losses and their analytic gradients (edge mask, tracking loss, mapping loss,
// isotropic regulariser) for the SLAM tracking step (§9.4) and mapping iteration (§9.8).
#pragma once

#include <cstddef>

#include "rtgs/golden/types.hpp"

namespace rtgs::golden {

// --- edge mask (§9.4.1, MonoGS compute_grad_mask) ----------------------------------------

/// Gradient magnitude of the gray image (mean of the channels of `rgb`): Scharr/32 applied as a
/// cross-correlation on the 1-px reflect-padded gray image (torch "reflect": index -1 -> 1,
/// w -> w-2), zeroed where any of the 9 padded neighbours has |gray| <= valid_eps.
/// Requires w, h >= 2 (reflect padding). Returns a 1-plane image.
template <class S>
Image<S> edge_magnitude(const Image<S>& rgb, double valid_eps = 0.01);

/// Lower median as torch.median(): element (n-1)/2 of the sorted values. n must be > 0.
template <class S>
S lower_median(std::vector<S> values);

struct EdgeMaskConfig {
  enum class Mode {
    global_median,  ///< TUM: mask = mag > median(mag) * threshold (values 0/1)
    blocks          ///< Replica: per block, mag > block_median * threshold -> 1, else 0
  };
  Mode mode = Mode::global_median;
  double threshold = 1.1;  ///< TUM 1.1, Replica 4
  int block_rows = 32;     ///< blocks mode: number of block rows (block height floor(h/rows))
  int block_cols = 32;     ///< blocks mode: number of block columns (block width floor(w/cols))
  /// blocks mode only. false = MonoGS [quirk]: the leftover bottom strip (h mod rows rows) and
  /// right strip (w mod cols columns) are never binarized and keep their raw magnitudes.
  /// true = "clean" variant: the last block row/column is extended to the image border.
  bool binarize_border = false;
  double valid_eps = 0.01;  ///< validity threshold on |gray|

  static EdgeMaskConfig tum(double th = 1.1) {
    EdgeMaskConfig c;
    c.mode = Mode::global_median;
    c.threshold = th;
    return c;
  }
  static EdgeMaskConfig replica(double th = 4.0) {
    EdgeMaskConfig c;
    c.mode = Mode::blocks;
    c.threshold = th;
    return c;
  }
};

/// Per-pixel edge weight (1 plane) of a GT colour image, used as a factor of the tracking RGB
/// mask. global_median: values in {0,1}. blocks: values in {0,1} inside blocks and raw
/// magnitudes in the border strip (unless binarize_border). Blocks are binarized in two
/// sequential assignments exactly like MonoGS (v > th -> 1, then v <= th -> 0); the difference
/// to a plain comparison only shows if th >= 1, which cannot happen for images in [0,1]
/// (magnitude <= 0.5*sqrt(2)). If the block size is 0 (h < rows or w < cols) no block exists
/// and the whole image keeps raw magnitudes (MonoGS would fail on an empty median).
template <class S>
Image<S> edge_mask(const Image<S>& gt_rgb, const EdgeMaskConfig& cfg = {});

// --- photometric / geometric losses ------------------------------------------------------

/// Loss value and gradients w.r.t. the rasterizer outputs and the exposure parameters.
/// d_color: dL/d(rendered colour I_render, before exposure), 3 planes; d_depth: 1 plane (empty
/// if no depth term); d_a, d_b: dL/d(exposure a, b) (0 when exposure is not used).
template <class S>
struct LossResult {
  S loss = S(0);        ///< total
  S loss_rgb = S(0);    ///< unweighted RGB term (before alpha)
  S loss_depth = S(0);  ///< unweighted depth term (before 1 - alpha)
  Image<S> d_color;
  Image<S> d_depth;
  S d_a = S(0), d_b = S(0);
};

struct TrackingLossConfig {
  double alpha = 0.95;                   ///< RGB weight (TUM 0.9, Replica default 0.95)
  double rgb_boundary_threshold = 0.01;  ///< valid pixel iff sum_c GT_c > this
  double depth_min = 0.01;               ///< valid depth iff GT depth > this
  double opacity_min = 0.95;             ///< depth term only where rendered opacity > this
};

/// MonoGS RGB-D tracking loss (§9.4):
///   I' = exp(a)·I + b,  m = [Σ_c Ī_c > thr]·edge,
///   L_rgb = mean_{c,p} O·|m·I' − m·Ī|,  L_depth = mean_p |m_d·D − m_d·D̄|, m_d = [D̄>0.01][O>0.95],
///   L = α·L_rgb + (1−α)·L_depth.
/// O (rendered opacity, 1 plane) is a constant weight/mask: no gradient is returned for it.
/// `edge` is the 1-plane edge weight of edge_mask() (an empty image means all ones).
/// Monocular variant: if gt_depth is empty the depth term is dropped and L = L_rgb (no α),
/// as MonoGS's RGB-only tracking loss. |x|' is taken as sign(x) with sign(0) = 0 (torch).
template <class S>
LossResult<S> tracking_loss(const Image<S>& color, const Image<S>& depth, const Image<S>& opacity,
                            const Image<S>& gt_color, const Image<S>& gt_depth, const Image<S>& edge,
                            S exp_a, S exp_b, const TrackingLossConfig& cfg = {});

struct MappingLossConfig {
  double alpha = 0.95;
  double rgb_boundary_threshold = 0.01;
  double depth_min = 0.01;
  bool use_exposure = true;  ///< false: I' = I (the initialization variant); d_a = d_b = 0
};

/// MonoGS RGB-D mapping loss of one view (§9.8 step 2):
///   L = α·mean_{c,p} |m·I' − m·Ī| + (1−α)·mean_p |m_d·D − m_d·D̄|,
///   m = [Σ_c Ī_c > thr], m_d = [D̄ > 0.01].
/// No edge mask, no opacity weight. If gt_depth is empty only the RGB term is used (L = L_rgb).
template <class S>
LossResult<S> mapping_loss(const Image<S>& color, const Image<S>& depth, const Image<S>& gt_color,
                           const Image<S>& gt_depth, S exp_a, S exp_b, const MappingLossConfig& cfg = {});

/// Initialization variant (§9.3 step 4): mapping loss without exposure (cfg.use_exposure ignored).
template <class S>
LossResult<S> mapping_loss_init(const Image<S>& color, const Image<S>& depth, const Image<S>& gt_color,
                                const Image<S>& gt_depth, const MappingLossConfig& cfg = {});

/// Isotropic regulariser (§9.8 step 3) on activated scales s = exp(ŝ):
///   L_iso = weight · mean_{i,j} |s_ij − mean_j s_ij|   (weight = 10 in MonoGS)
/// Adds dL_iso/dŝ (w.r.t. the RAW log-scales) into grad.scaling; returns L_iso. grad must have
/// the layout of `map` (throws std::invalid_argument otherwise). Isotropic maps: L_iso = 0 and
/// zero gradient (MonoGS's N×1 scale tensor equals its own row mean). Empty map: 0.
template <class S>
S isotropic_loss(const GaussianMap<S>& map, GaussianMap<S>& grad, S weight = S(10));

}  // namespace rtgs::golden
