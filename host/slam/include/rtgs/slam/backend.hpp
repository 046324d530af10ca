// The SLAM application's view of the hardware: a Backend tracks a frame and runs mapping
// iterations. FunctionalBackend does it with the golden library alone (`--engine functional`);
// the platform backend (soc) does it on the modelled RTGS units over the driver and
// the SM firmware (`--engine platform`). The SLAM logic (slam.hpp) is the same for both.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "rtgs/golden/adam.hpp"
#include "rtgs/golden/tracking.hpp"
#include "rtgs/golden/types.hpp"

namespace rtgs::slam {

/// RTGS adaptive pruning during non-keyframe tracking (paper Sec. "Adaptive Gaussian Pruning").
/// Pure policy, shared by both backends: after each tracking iteration it is given the
/// iteration's pruning scores and tile-intersection count and decides what to mask.
struct PruningParams {
  bool enabled = false;
  double lambda = 0.8;          ///< score = |dL/dmu| + lambda |dL/dSigma|
  int k0 = 5;                   ///< initial mask-prune interval
  double change_threshold = 0.05;
  double fraction = 0.1;        ///< fraction of the active Gaussians masked per interval
  double cap = 0.5;             ///< total pruned fraction cap
  /// The cap counts the frame's in-view Gaussians of the whole map, those pruned on earlier
  /// frames included (algo.prune_cap_base = inview); false: the frame's working set.
  bool cap_in_view = true;
  /// Next K = K/2 or 2K of the current K (algo.prune_k_rule = compound, default); false: K0/2
  /// or 2 K0 (from_k0). The paper's first step (after K0 iterations) is the same in both.
  bool compound_k = true;
  /// Extra absolute limit on the Gaussians masked during this frame (the SLAM's budget when
  /// the cap counts from the newest keyframe, algo.prune_cap_base = keyframe); no limit by default.
  uint64_t max_masked = UINT64_MAX;
};

struct TrackRequest {
  const golden::GaussianMap<float>* map = nullptr;
  golden::Camera<float> cam;                    ///< intrinsics/size at this frame's resolution
  const golden::Observation<float>* obs = nullptr;
  golden::Mat4<float> T_init = golden::Mat4<float>::Identity();
  float exp_a = 0, exp_b = 0;                   ///< starting exposure (MonoGS: 0 every frame)
  int max_iterations = 100;
  double convergence = 1e-4;
  double lr_trans = 0.001, lr_rot = 0.003, lr_exposure = 0.01;
  golden::TrackingLossConfig loss;
  PruningParams pruning;                        ///< only used on non-keyframes
  std::vector<uint8_t>* active = nullptr;       ///< in/out: Gaussians still active (pruning); may be null
  int frame_id = 0;
  /// Factor on the rasterizer's EWA low-pass dilation (0.3 px² added to the 2D covariance) for
  /// this frame. Reduced-resolution tracking (dynamic downsampling) of a map fitted at full
  /// resolution sets it to (w/W)·(h/H), which keeps the filter at 0.3 full-resolution px², so the
  /// reduced render samples the same continuous image as the full-resolution one (with 1, the
  /// filter would grow to 0.3 reduced px², blurring/fattening sub-pixel Gaussians and biasing
  /// the pose; see slam.cpp). 1 at full resolution.
  double dilation_scale = 1.0;
};

/// Depth complexity of one render (one tracking iteration) at its rendered resolution.
struct RenderWork {
  uint64_t visited = 0;     ///< fragments examined (alpha computed), summed over pixels
  uint64_t blended = 0;     ///< fragments blended into a pixel
  uint64_t pixels = 0;
  uint64_t terminated = 0;  ///< pixels that stopped before their tile list's end (T below 1e-4)
};

struct TrackResult {
  golden::Mat4<float> T_cw = golden::Mat4<float>::Identity();
  float exp_a = 0, exp_b = 0;
  int iterations = 0;
  bool converged = false;
  double first_loss = 0, final_loss = 0;
  std::vector<uint32_t> n_touched;     ///< from the last render (MonoGS visibility: > 0)
  golden::Image<float> depth, opacity; ///< last render (median depth for keyframe rules)
  uint64_t pruned = 0;                 ///< Gaussians newly masked during this frame
  std::vector<uint64_t> intersections; ///< tile-Gaussian intersections per iteration
  std::vector<RenderWork> work;        ///< per iteration (both backends)
  std::vector<uint64_t> fragments_bp;  ///< per iteration: entries the BP walked (functional)
  // Modelled hardware figures (platform backend; 0 for the functional one). SM time and
  // energy are the backend's running totals (Backend::sm_busy_ns / sm_energy_j).
  uint64_t accel_cycles = 0;
  double energy_j = 0;
  /// Per-unit cycles and memory traffic of this call (platform: "re_cycles", "pe_cycles",
  /// "gmu_cycles", "pose_cycles", "dram_bytes", "sm_bytes", "rtgs_bytes", ...).
  std::map<std::string, uint64_t> counters;
};

/// One view of a mapping iteration.
struct MapView {
  golden::Camera<float> cam;  ///< with the view's pose
  const golden::Observation<float>* obs = nullptr;
  float exp_a = 0, exp_b = 0;
  /// Also return this view's pose gradient dL/dtau (MapResult::pose_grad) for the keyframe pose
  /// refinement of mapping (MonoGS keyframe optimiser). A backend that cannot leaves it zero.
  bool want_pose_grad = false;
};

struct MapRequest {
  golden::GaussianMap<float>* map = nullptr;      ///< updated in place
  golden::GaussianAdam<float>* adam = nullptr;
  std::vector<MapView> views;
  golden::MappingLossConfig loss;
  bool isotropic_reg = true;                      ///< MonoGS mapping adds L_iso (not at init)
  long iteration = 0;                             ///< global mapping iteration (lr schedule)
  /// After the Adam step set the position lr to position_lr(iteration) (MonoGS mapping); false
  /// during the initialisation iterations (MonoGS keeps the initial lr there).
  bool update_lr = true;
};

struct MapResult {
  double loss = 0;
  std::vector<uint32_t> n_touched;   ///< summed over views (visibility)
  std::vector<int32_t> max_radius;   ///< per Gaussian, max over views
  std::vector<float> grad_norm_ndc;  ///< per Gaussian, sum over views of |dL/dmean2D| (NDC)
  std::vector<uint16_t> seen;        ///< per Gaussian, views it was visible in
  // Per view (same order as MapRequest::views); empty if the backend does not provide them.
  std::vector<std::vector<uint8_t>> visibility;  ///< per view, per Gaussian: n_touched > 0
  std::vector<golden::Vec6<float>> pose_grad;    ///< per view dL/dtau (zero unless want_pose_grad)
  std::vector<float> exp_grad_a, exp_grad_b;     ///< per view dL/d(exposure a, b)
  /// Per view: intersections, forward fragments visited, BP entries walked (functional).
  std::vector<uint64_t> intersections, fragments_visited, fragments_bp;
  uint64_t accel_cycles = 0;
  double energy_j = 0;
  std::map<std::string, uint64_t> counters;  ///< as TrackResult::counters
  /// Zeroed per-Gaussian statistics for n Gaussians and per-view arrays for `views` views.
  void reset(size_t n, size_t views) {
    n_touched.assign(n, 0);
    max_radius.assign(n, 0);
    grad_norm_ndc.assign(n, 0.0f);
    seen.assign(n, 0);
    visibility.resize(views);
    pose_grad.assign(views, golden::Vec6<float>::Zero());
    exp_grad_a.assign(views, 0.0f);
    exp_grad_b.assign(views, 0.0f);
  }
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string name() const = 0;
  virtual TrackResult track(const TrackRequest& r) = 0;
  /// One mapping iteration over all views: losses summed, one Adam step.
  virtual MapResult map_iteration(MapRequest& r) = 0;
  /// A map-maintenance kernel the paper gives to the GPU SMs (densify / prune over `items`
  /// Gaussians). The functional backend runs it; the platform runs it as SM firmware (cost model).
  virtual void sm_kernel(const std::string& name, const std::function<void()>& kernel, size_t items) {
    (void)name;
    (void)items;
    kernel();
  }
  /// Gaussian insertion from a keyframe's RGB-D (MonoGS §9.9): `kernel` computes the new
  /// What an insertion is for (a firmware plug-in's insert gets it): the keyframe's camera
  /// with its pose, exposure, and the insertion's parameters.
  struct InsertionInfo {
    golden::Camera<float> cam;
    float exp_a = 0, exp_b = 0;
    int downsample = 1;
    double point_size = 0;
    int sh_degree = 0;
    bool isotropic = false;
  };
  /// Gaussians from an observation of `pixels` pixels. The functional backend just calls it;
  /// the platform runs it as SM firmware (its memory traffic and cost model).
  virtual golden::GaussianMap<float> insert_gaussians(const std::function<golden::GaussianMap<float>()>& kernel,
                                                     size_t pixels, const InsertionInfo& info) {
    (void)pixels;
    (void)info;
    return kernel();
  }
  /// Modelled busy time (ns) and energy (J) of the GPU SMs so far, every kernel (0: not modelled).
  virtual uint64_t sm_busy_ns() const { return 0; }
  virtual double sm_energy_j() const { return 0; }
};

}  // namespace rtgs::slam
