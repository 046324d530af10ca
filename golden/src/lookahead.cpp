// Steps 1-3 ahead of their caller (see lookahead.hpp).
#include "rtgs/golden/lookahead.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <utility>

namespace rtgs::golden {

namespace {
constexpr size_t kViews = 16;  // cameras remembered for the prediction
template <class T> bool same_vec(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
bool same_f(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_d(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
}  // namespace

bool same_bits(const GaussianMap<float>& a, const GaussianMap<float>& b) {
  if (a.sh_degree != b.sh_degree || a.isotropic != b.isotropic) return false;
  for (auto g : kAllGroups)
    if (!same_vec(a.group(g), b.group(g))) return false;
  return true;
}

bool same_bits(const Camera<float>& a, const Camera<float>& b) {
  if (a.width != b.width || a.height != b.height || !same_f(a.fx, b.fx) || !same_f(a.fy, b.fy) ||
      !same_f(a.cx, b.cx) || !same_f(a.cy, b.cy))
    return false;
  return std::memcmp(a.R.data(), b.R.data(), 9 * sizeof(float)) == 0 &&
         std::memcmp(a.t.data(), b.t.data(), 3 * sizeof(float)) == 0;
}

bool same_bits(const Projected<float>& a, const Projected<float>& b) {
  // The fields Step 3 reads (what the SMs' projected block carries).
  return a.width == b.width && a.height == b.height && a.tile == b.tile && a.grid_x == b.grid_x &&
         a.grid_y == b.grid_y && same_vec(a.radius, b.radius) && same_vec(a.mean2d, b.mean2d) &&
         same_vec(a.conic, b.conic) && same_vec(a.opacity, b.opacity) && same_vec(a.depth, b.depth) &&
         same_vec(a.rgb, b.rgb);
}

bool same_bits(const TileBins& a, const TileBins& b) {
  return a.tile == b.tile && a.grid_x == b.grid_x && a.grid_y == b.grid_y && same_vec(a.gaussian, b.gaussian) &&
         same_vec(a.range, b.range);
}

bool same_bits(const SubtileBins& a, const SubtileBins& b) {
  return a.per_tile == b.per_tile && same_vec(a.gaussian, b.gaussian) && same_vec(a.range, b.range);
}

bool same_results(const RasterSettings& a, const RasterSettings& b) {
  for (int k = 0; k < 3; ++k)
    if (!same_d(a.bg[k], b.bg[k])) return false;
  return same_d(a.near_plane, b.near_plane) && same_d(a.fov_clamp, b.fov_clamp) && same_d(a.dilation, b.dilation) &&
         same_d(a.alpha_cap, b.alpha_cap) && same_d(a.alpha_min, b.alpha_min) && same_d(a.T_min, b.T_min) &&
         same_d(a.touched_T, b.touched_T) && a.tile == b.tile && a.subtile == b.subtile &&
         a.count_subtile_lists == b.count_subtile_lists && a.sh_degree == b.sh_degree &&
         a.parity_alpha_cap_grad == b.parity_alpha_cap_grad && a.parity_wp_pose == b.parity_wp_pose &&
         a.parity_gd_fov_clamp_grad == b.parity_gd_fov_clamp_grad && a.parity_gd_conic_eps == b.parity_gd_conic_eps;
}

Lookahead::Lookahead() : thread_([this] { loop(); }) {}

Lookahead::~Lookahead() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void Lookahead::wait_done(std::unique_lock<std::mutex>& lk) {
  if (state_ != State::kRunning) return;
  const auto t0 = std::chrono::steady_clock::now();
  cv_.wait(lk, [this] { return state_ != State::kRunning; });
  stats_.wait_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool Lookahead::start(const GaussianMap<float>& map, const RasterSettings& fwd) {
  std::unique_lock<std::mutex> lk(mu_);
  wait_done(lk);
  state_ = State::kIdle;
  Camera<float> next;
  if (!predict(next)) return false;
  map_ = map;  // (the caller's map may change before the results are taken)
  cam_ = next;
  proj_rs_ = seen_rs_;
  proj_rs_.threads = 1;  // one host thread: the other runs the units
  fwd_rs_ = fwd;
  fwd_rs_.threads = 1;
  subtiles_ = seen_subtiles_;
  state_ = State::kRunning;
  go_ = true;
  ++stats_.started;
  lk.unlock();
  cv_.notify_all();
  return true;
}

void Lookahead::loop() {
  std::unique_lock<std::mutex> lk(mu_);
  for (;;) {
    cv_.wait(lk, [this] { return stop_ || go_; });
    if (stop_) return;
    go_ = false;
    lk.unlock();  // the members are this thread's while the state is kRunning
    bool ok = true;
    try {
      p_ = preprocess(map_, cam_, proj_rs_);
      bins_ = bin(p_, cam_, proj_rs_);
      sub_ = subtiles_ ? bin_subtiles(p_, bins_, proj_rs_) : SubtileBins{};
      forward_into(p_, bins_, cam_, fwd_rs_, fwd_);
    } catch (...) {
      ok = false;  // nothing to hand out; a caller computes it and meets the error itself
    }
    lk.lock();
    state_ = ok && !dropped_ ? State::kReady : State::kIdle;
    dropped_ = false;
    cv_.notify_all();
  }
}

bool Lookahead::predict(Camera<float>& next) const {
  // The latest camera that was also seen p calls before it gives the period p: the next call
  // is expected to repeat the one p calls before it. Only a camera seen twice is predicted (a
  // refined keyframe pose, different each time round, would be computed for nothing).
  const size_t n = history_.size();
  for (size_t k = 1; k <= n; ++k)
    for (size_t p = 1; p <= n - k; ++p)
      if (same_bits(history_[n - k - p], history_[n - k])) {
        next = history_[n - p];
        size_t seen = 0;
        for (const auto& c : history_) seen += same_bits(c, next);
        return seen >= 2;
      }
  return false;
}

bool Lookahead::take_projection(const GaussianMap<float>& map, const Camera<float>& cam, const RasterSettings& proj,
                                bool subtiles, Projected<float>& p, TileBins& bins, SubtileBins& sub) {
  std::unique_lock<std::mutex> lk(mu_);
  history_.push_back(cam);
  if (history_.size() > kViews) history_.erase(history_.begin());
  seen_rs_ = proj;
  seen_subtiles_ = subtiles;
  if (state_ == State::kIdle) return false;
  // The inputs first (set before the start ran): a miss does not wait for the results.
  const bool same = subtiles == subtiles_ && same_results(proj, proj_rs_) && same_bits(cam, cam_) && same_bits(map, map_);
  if (!same) {
    ++stats_.misses;
    if (state_ == State::kRunning) dropped_ = true;  // finishes on its thread, handed to nobody
    else state_ = State::kIdle;
    return false;
  }
  wait_done(lk);
  if (state_ == State::kReady) {
    p = p_;
    bins = bins_;
    sub = sub_;
    state_ = State::kProjectionTaken;
    ++stats_.projection_hits;
    return true;
  }
  if (state_ != State::kIdle) ++stats_.misses;
  state_ = State::kIdle;
  return false;
}

bool Lookahead::take_forward(const Projected<float>& p, const TileBins& bins, const SubtileBins& sub,
                             const Camera<float>& cam, const RasterSettings& fwd, ForwardResult<float>& out) {
  std::lock_guard<std::mutex> lk(mu_);
  if (state_ != State::kProjectionTaken) return false;
  state_ = State::kIdle;
  if (!same_results(fwd, fwd_rs_) || !same_bits(cam, cam_) || !same_bits(p, p_) || !same_bits(bins, bins_) ||
      (subtiles_ && !same_bits(sub, sub_))) {
    ++stats_.misses;
    return false;
  }
  std::swap(out, fwd_);
  ++stats_.forward_hits;
  return true;
}

Lookahead::Stats Lookahead::stats() const {
  std::lock_guard<std::mutex> lk(mu_);
  return stats_;
}

}  // namespace rtgs::golden
