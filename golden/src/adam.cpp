// torch-compatible Adam for the Gaussian map (§9.11) and for pose/exposure vectors (§8).
#include "rtgs/golden/adam.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace rtgs::golden {

double AdamConfig::lr(ParamGroup g) const {
  switch (g) {
    case ParamGroup::xyz: return lr_xyz_init;
    case ParamGroup::f_dc: return lr_f_dc;
    case ParamGroup::f_rest: return lr_f_rest;
    case ParamGroup::opacity: return lr_opacity;
    case ParamGroup::scaling: return lr_scaling;
    case ParamGroup::rotation: return lr_rotation;
  }
  return 0.0;
}

double expon_lr(long step, double lr_init, double lr_final, long max_steps, long delay_steps, double delay_mult) {
  if (step < 0 || (lr_init == 0.0 && lr_final == 0.0)) return 0.0;
  double delay = 1.0;
  if (delay_steps > 0) {
    const double u = std::clamp(double(step) / double(delay_steps), 0.0, 1.0);
    delay = delay_mult + (1.0 - delay_mult) * std::sin(0.5 * 3.14159265358979323846 * u);
  }
  const double t = max_steps > 0 ? std::clamp(double(step) / double(max_steps), 0.0, 1.0) : 1.0;
  return delay * std::exp(std::log(lr_init) * (1.0 - t) + std::log(lr_final) * t);
}

double position_lr(const AdamConfig& cfg, long step) {
  return expon_lr(step, cfg.lr_xyz_init, cfg.lr_xyz_final, cfg.lr_xyz_steps, cfg.lr_xyz_delay_steps,
                  cfg.lr_xyz_delay_mult);
}

template <class S>
void adam_update(S* p, const S* g, S* m, S* v, size_t n, double lr, double beta1, double beta2, double eps, long t) {
  const double bc1 = 1.0 - std::pow(beta1, double(t));
  const double bc2 = 1.0 - std::pow(beta2, double(t));
  const S step_size = S(lr / bc1);
  const S bc2_sqrt = S(std::sqrt(bc2));
  const S b1 = S(beta1), b2 = S(beta2), omb1 = S(1.0 - beta1), omb2 = S(1.0 - beta2), e = S(eps);
  for (size_t i = 0; i < n; ++i) {
    m[i] = b1 * m[i] + omb1 * g[i];
    v[i] = b2 * v[i] + omb2 * g[i] * g[i];
    const S denom = std::sqrt(v[i]) / bc2_sqrt + e;
    p[i] -= step_size * (m[i] / denom);
  }
}

// --- GaussianAdam ---------------------------------------------------------------------------

template <class S>
GaussianAdam<S>::GaussianAdam(const AdamConfig& cfg) : cfg_(cfg) {
  for (ParamGroup g : kAllGroups) lr_[idx(g)] = cfg_.lr(g);
}

template <class S>
GaussianAdam<S>::GaussianAdam(const GaussianMap<S>& params, const AdamConfig& cfg) : GaussianAdam(cfg) {
  reset(params);
}

template <class S>
void GaussianAdam<S>::reset(const GaussianMap<S>& params) {
  params.check();
  m_ = params.zeros_like();
  v_ = params.zeros_like();
  steps_.fill(0);
  initialized_ = true;
}

template <class S>
void GaussianAdam<S>::restore(const std::array<double, 6>& lr, const std::array<long, 6>& steps, bool initialized,
                              double beta1, double beta2, double eps) {
  lr_ = lr;
  steps_ = steps;
  initialized_ = initialized;
  cfg_.beta1 = beta1;
  cfg_.beta2 = beta2;
  cfg_.eps = eps;
  if (!initialized) {
    m_ = GaussianMap<S>();
    v_ = GaussianMap<S>();
  }
}

template <class S>
void GaussianAdam<S>::ensure_state(const GaussianMap<S>& params) {
  if (!initialized_) reset(params);
}

template <class S>
void GaussianAdam<S>::check_layout(const GaussianMap<S>& mp, const char* what) const {
  mp.check();
  if (mp.sh_degree != m_.sh_degree || mp.isotropic != m_.isotropic || mp.size() != m_.size())
    throw std::invalid_argument(std::string("GaussianAdam: ") + what + " has " + std::to_string(mp.size()) +
                                " Gaussians (degree " + std::to_string(mp.sh_degree) +
                                (mp.isotropic ? ", isotropic" : "") + "), optimiser state has " +
                                std::to_string(m_.size()) + " (degree " + std::to_string(m_.sh_degree) +
                                (m_.isotropic ? ", isotropic" : "") +
                                "); compact()/append() the optimiser together with the map");
}

template <class S>
void GaussianAdam<S>::step_group(ParamGroup g, GaussianMap<S>& params, const GaussianMap<S>& grads) {
  ensure_state(params);
  check_layout(params, "params");
  check_layout(grads, "grads");
  const size_t k = idx(g);
  const long t = ++steps_[k];
  auto& p = params.group(g);
  adam_update(p.data(), grads.group(g).data(), m_.group(g).data(), v_.group(g).data(), p.size(), lr_[k], cfg_.beta1,
              cfg_.beta2, cfg_.eps, t);
}

template <class S>
void GaussianAdam<S>::step(GaussianMap<S>& params, const GaussianMap<S>& grads) {
  ensure_state(params);
  check_layout(params, "params");
  check_layout(grads, "grads");
  for (ParamGroup g : kAllGroups) step_group(g, params, grads);
}

template <class S>
double GaussianAdam<S>::update_position_lr(long iteration) {
  const double lr = position_lr(cfg_, iteration);
  lr_[idx(ParamGroup::xyz)] = lr;
  return lr;
}

template <class S>
void GaussianAdam<S>::compact(const std::vector<uint8_t>& keep) {
  if (!initialized_) return;
  m_.compact(keep);
  v_.compact(keep);
}

template <class S>
void GaussianAdam<S>::append(size_t n) {
  if (!initialized_) return;
  m_.append(m_.zeros_like(n));
  v_.append(v_.zeros_like(n));
}

template <class S>
void GaussianAdam<S>::reset_moments(ParamGroup g) {
  if (!initialized_) return;
  std::fill(m_.group(g).begin(), m_.group(g).end(), S(0));
  std::fill(v_.group(g).begin(), v_.group(g).end(), S(0));
}

// --- VectorAdam -----------------------------------------------------------------------------

template <class S>
VectorAdam<S>::VectorAdam(std::vector<double> lrs, double beta1, double beta2, double eps)
    : lr_(std::move(lrs)), beta1_(beta1), beta2_(beta2), eps_(eps) {
  reset();
}

template <class S>
void VectorAdam<S>::reset() {
  m_.assign(lr_.size(), S(0));
  v_.assign(lr_.size(), S(0));
  steps_.assign(lr_.size(), 0);
}

template <class S>
void VectorAdam<S>::step(S* params, const S* grads) {
  for (size_t i = 0; i < lr_.size(); ++i)
    adam_update(params + i, grads + i, &m_[i], &v_[i], 1, lr_[i], beta1_, beta2_, eps_, ++steps_[i]);
}

template <class S>
void VectorAdam<S>::step(std::vector<S>& params, const std::vector<S>& grads) {
  if (params.size() != size() || grads.size() != size())
    throw std::invalid_argument("VectorAdam::step: expected " + std::to_string(size()) + " parameters/gradients");
  step(params.data(), grads.data());
}

template <class S>
void VectorAdam<S>::step(std::vector<S>& params, const std::vector<S>& grads, const std::vector<uint8_t>& active) {
  if (params.size() != size() || grads.size() != size() || active.size() != size())
    throw std::invalid_argument("VectorAdam::step: expected " + std::to_string(size()) +
                                " parameters/gradients/active flags");
  for (size_t i = 0; i < size(); ++i)
    if (active[i])
      adam_update(&params[i], &grads[i], &m_[i], &v_[i], 1, lr_[i], beta1_, beta2_, eps_, ++steps_[i]);
}

template void adam_update<float>(float*, const float*, float*, float*, size_t, double, double, double, double, long);
template void adam_update<double>(double*, const double*, double*, double*, size_t, double, double, double, double,
                                  long);
template class GaussianAdam<float>;
template class GaussianAdam<double>;
template class VectorAdam<float>;
template class VectorAdam<double>;

}  // namespace rtgs::golden
