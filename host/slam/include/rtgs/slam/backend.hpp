// The SLAM application's view of the hardware: a Backend tracks a frame and runs mapping
// iterations. FunctionalBackend does it with the golden library alone (`--engine functional`);
// the platform backend (platform/soc) does it on the modelled RTGS units over the driver and
// the SM firmware (`--engine platform`). The SLAM logic (slam.hpp) is the same for both.
#pragma once

#include <cstdint>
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
  // Modelled hardware figures (platform backend; 0 for the functional one).
  uint64_t accel_cycles = 0, sm_ns = 0;
  double energy_j = 0;
};

/// One view of a mapping iteration.
struct MapView {
  golden::Camera<float> cam;  ///< with the view's pose
  const golden::Observation<float>* obs = nullptr;
  float exp_a = 0, exp_b = 0;
};

struct MapRequest {
  golden::GaussianMap<float>* map = nullptr;      ///< updated in place
  golden::GaussianAdam<float>* adam = nullptr;
  std::vector<MapView> views;
  golden::MappingLossConfig loss;
  bool isotropic_reg = true;                      ///< MonoGS mapping adds L_iso (not at init)
  long iteration = 0;                             ///< global mapping iteration (lr schedule)
};

struct MapResult {
  double loss = 0;
  std::vector<uint32_t> n_touched;   ///< summed over views (visibility)
  std::vector<int32_t> max_radius;   ///< per Gaussian, max over views
  std::vector<float> grad_norm_ndc;  ///< per Gaussian, sum over views of |dL/dmean2D| (NDC)
  std::vector<uint16_t> seen;        ///< per Gaussian, views it was visible in
  uint64_t accel_cycles = 0;
  double energy_j = 0;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string name() const = 0;
  virtual TrackResult track(const TrackRequest& r) = 0;
  /// One mapping iteration over all views: losses summed, one Adam step.
  virtual MapResult map_iteration(MapRequest& r) = 0;
};

}  // namespace rtgs::slam
