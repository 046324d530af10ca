// Adam optimisers matching torch.optim.Adam: the Gaussian-map optimiser of mapping (§9.11) and a
// small per-element-lr Adam for the camera pose τ and exposure (a, b) in tracking/mapping (§8).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "rtgs/golden/types.hpp"

namespace rtgs::golden {

/// Learning rates and Adam constants of the Gaussian optimiser (MonoGS training_setup; the
/// names match the platform config section `gs`).
struct AdamConfig {
  double lr_xyz_init = 9.6e-4;   ///< 1.6e-4 × spatial_lr_scale 6
  double lr_xyz_final = 9.6e-6;  ///< 1.6e-6 × 6
  long lr_xyz_steps = 30000;     ///< position_lr_max_steps
  long lr_xyz_delay_steps = 0;   ///< MonoGS: 0 (so delay_mult has no effect)
  double lr_xyz_delay_mult = 0.01;
  double lr_f_dc = 0.0025;
  double lr_f_rest = 1.25e-4;  ///< 0.0025 / 20
  double lr_opacity = 0.05;
  double lr_scaling = 0.006;  ///< 0.001 × 6 (MonoGS scales it by spatial_lr_scale)
  double lr_rotation = 0.001;
  double beta1 = 0.9, beta2 = 0.999;
  double eps = 1e-15;
  /// Initial learning rate of a group (xyz: lr_xyz_init).
  double lr(ParamGroup g) const;
};

/// 3DGS exponential lr schedule (general_utils get_expon_lr_func):
///   t = clip(step / max_steps, 0, 1), lr = delay(step) · exp((1−t)·ln(lr_init) + t·ln(lr_final)),
///   delay(step) = delay_mult + (1 − delay_mult)·sin(π/2·clip(step/delay_steps, 0, 1)) if
///   delay_steps > 0, else 1. Returns 0 for step < 0 or lr_init = lr_final = 0.
double expon_lr(long step, double lr_init, double lr_final, long max_steps, long delay_steps = 0,
                double delay_mult = 1.0);
/// The position (xyz) lr of §9.11 at backend iteration `step`.
double position_lr(const AdamConfig& cfg, long step);

/// One torch Adam step on n elements (step counter t already incremented, t >= 1):
///   m = β1·m + (1−β1)·g; v = β2·v + (1−β2)·g²; step_size = lr/(1−β1^t);
///   denom = sqrt(v)/sqrt(1−β2^t) + eps; p −= step_size · m/denom.
/// Scalars (bias corrections, step size) in double as torch's Python-side scalars, element
/// arithmetic in S.
template <class S>
void adam_update(S* p, const S* g, S* m, S* v, size_t n, double lr, double beta1, double beta2, double eps, long t);

/// Adam over the raw parameters of a GaussianMap, one torch parameter group per ParamGroup
/// (each with its own lr and step counter). State (exp_avg, exp_avg_sq) is kept as two
/// GaussianMaps with the layout of the parameters. As torch, the state is created lazily (zero
/// moments) on the first step; before that compact/append/reset_moments are no-ops.
/// Densification keeps the optimiser consistent: call compact()/append() with the same
/// arguments as on the map. Step counters are never reset (MonoGS keeps the torch state dict,
/// including "step", when it replaces tensors on prune/append/opacity reset).
template <class S>
class GaussianAdam {
 public:
  explicit GaussianAdam(const AdamConfig& cfg = {});
  /// Optimiser with zero state already sized to `params` (equivalent to lazy creation).
  GaussianAdam(const GaussianMap<S>& params, const AdamConfig& cfg);

  /// Drop all state (moments and step counters) and size zero state to `params`.
  void reset(const GaussianMap<S>& params);

  /// One Adam step on every group. params and grads must have the state's layout (throws
  /// std::invalid_argument otherwise).
  void step(GaussianMap<S>& params, const GaussianMap<S>& grads);
  /// One Adam step on group g only (models a torch group whose grad is None for the others).
  void step_group(ParamGroup g, GaussianMap<S>& params, const GaussianMap<S>& grads);

  double lr(ParamGroup g) const { return lr_[idx(g)]; }
  void set_lr(ParamGroup g, double lr) { lr_[idx(g)] = lr; }
  /// MonoGS update_learning_rate: xyz lr ← position_lr(cfg, iteration); returns it.
  double update_position_lr(long iteration);

  /// Keep the state of Gaussians with keep[i] != 0 (GaussianMap::compact semantics).
  void compact(const std::vector<uint8_t>& keep);
  /// Append zero moments for n new Gaussians.
  void append(size_t n);
  /// Zero the first and second moments of group g for all Gaussians (opacity resets); the
  /// step counter is kept.
  void reset_moments(ParamGroup g);

  long step_count(ParamGroup g) const { return steps_[idx(g)]; }
  bool initialized() const { return initialized_; }
  size_t size() const { return m_.size(); }
  const GaussianMap<S>& exp_avg() const { return m_; }
  const GaussianMap<S>& exp_avg_sq() const { return v_; }
  const AdamConfig& config() const { return cfg_; }

  /// The whole state as numbers (an optimiser block in shared memory): per-group lrs and step
  /// counters, and the moments (exp_avg_mut / exp_avg_sq_mut to fill them).
  const std::array<double, 6>& lrs() const { return lr_; }
  const std::array<long, 6>& steps() const { return steps_; }
  /// Replace lrs, step counters, Adam constants and whether the moments exist (false: none, as
  /// before the first step; the moments are cleared). The caller fills the moments after it.
  void restore(const std::array<double, 6>& lr, const std::array<long, 6>& steps, bool initialized, double beta1,
               double beta2, double eps);
  GaussianMap<S>& exp_avg_mut() { return m_; }
  GaussianMap<S>& exp_avg_sq_mut() { return v_; }

 private:
  static size_t idx(ParamGroup g) { return size_t(g); }
  void ensure_state(const GaussianMap<S>& params);
  void check_layout(const GaussianMap<S>& m, const char* what) const;

  AdamConfig cfg_;
  std::array<double, 6> lr_{};
  std::array<long, 6> steps_{};
  bool initialized_ = false;
  GaussianMap<S> m_, v_;
};

/// Layout of the tracking parameter vector: τ = (ρ, θ) then exposure a, b.
inline constexpr size_t kTauRho = 0, kTauTheta = 3, kExposureA = 6, kExposureB = 7, kPoseExposureSize = 8;
/// Per-element lrs in that layout. Tracking defaults: ρ 0.001, θ 0.003, a = b 0.01.
inline std::vector<double> pose_exposure_lrs(double lr_rho = 0.001, double lr_theta = 0.003,
                                             double lr_exposure = 0.01) {
  return {lr_rho, lr_rho, lr_rho, lr_theta, lr_theta, lr_theta, lr_exposure, lr_exposure};
}
/// Backend keyframe-optimiser lrs (§8): ρ 0.0005, θ 0.0015, a = b 0.01.
inline std::vector<double> mapping_pose_exposure_lrs() { return pose_exposure_lrs(0.0005, 0.0015, 0.01); }

/// Adam over a small vector with one lr per element and persistent moments (torch semantics;
/// one step counter per element, which equals torch's per-tensor counter whenever all elements
/// of a tensor are stepped together). The caller may zero the parameters after each step
/// (MonoGS update_pose) — the moments are kept.
template <class S>
class VectorAdam {
 public:
  VectorAdam() = default;
  explicit VectorAdam(std::vector<double> lrs, double beta1 = 0.9, double beta2 = 0.999, double eps = 1e-8);

  size_t size() const { return lr_.size(); }
  /// Step every element. params/grads must have size() elements (throws otherwise).
  void step(std::vector<S>& params, const std::vector<S>& grads);
  /// Step only the elements with active[i] != 0 (a torch parameter whose grad is None is
  /// skipped: its moments and counter do not change).
  void step(std::vector<S>& params, const std::vector<S>& grads, const std::vector<uint8_t>& active);
  /// Raw-pointer variant, size() elements.
  void step(S* params, const S* grads);

  double lr(size_t i) const { return lr_.at(i); }
  void set_lr(size_t i, double lr) { lr_.at(i) = lr; }
  /// Zero moments and step counters (a fresh optimiser with the same lrs).
  void reset();

  long step_count(size_t i) const { return steps_.at(i); }
  const std::vector<S>& exp_avg() const { return m_; }
  const std::vector<S>& exp_avg_sq() const { return v_; }

 private:
  std::vector<double> lr_;
  double beta1_ = 0.9, beta2_ = 0.999, eps_ = 1e-8;
  std::vector<S> m_, v_;
  std::vector<long> steps_;
};

}  // namespace rtgs::golden
