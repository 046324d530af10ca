// MonoGS keyframe selection and window management (see keyframes.hpp).
#include "rtgs/slam/keyframes.hpp"

#include <algorithm>
#include <cmath>

#include "rtgs/golden/se3.hpp"

namespace rtgs::slam {

namespace {
void and_or(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, size_t& n_and, size_t& n_or) {
  n_and = n_or = 0;
  const size_t n = std::max(a.size(), b.size());
  for (size_t i = 0; i < n; ++i) {
    const bool x = i < a.size() && a[i], y = i < b.size() && b[i];
    n_and += (x && y) ? 1 : 0;
    n_or += (x || y) ? 1 : 0;
  }
}

double translation_between(const golden::Mat4<double>& Ti, const golden::Mat4<double>& Tj) {
  const golden::Mat4<double> T = Ti * golden::se3_inverse(Tj);
  return T.block<3, 1>(0, 3).norm();
}
}  // namespace

size_t count_visible(const std::vector<uint8_t>& v) {
  size_t c = 0;
  for (uint8_t x : v) c += x ? 1 : 0;
  return c;
}

double covisibility_iou(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  size_t i = 0, u = 0;
  and_or(a, b, i, u);
  return u == 0 ? 0.0 : double(i) / double(u);
}

double overlap_coefficient(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  size_t i = 0, u = 0;
  and_or(a, b, i, u);
  const size_t m = std::min(count_visible(a), count_visible(b));
  return m == 0 ? 0.0 : double(i) / double(m);
}

double median_depth(const golden::Image<float>& depth, const golden::Image<float>& opacity) {
  std::vector<float> v;
  v.reserve(depth.pixels());
  const bool use_o = !opacity.empty() && opacity.pixels() == depth.pixels();
  for (size_t p = 0; p < depth.pixels(); ++p)
    if (depth.data[p] > 0.0f && (!use_o || opacity.data[p] > 0.95f)) v.push_back(depth.data[p]);
  if (v.empty()) return 0.0;
  const size_t k = (v.size() - 1) / 2;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return double(v[k]);
}

KeyframeCheck keyframe_decision(const KeyframeParams& p, int frame, int last_kf, size_t window_len,
                                const golden::Mat4<double>& T_cw, const golden::Mat4<double>& T_cw_last_kf,
                                double md, const std::vector<uint8_t>& vis, const std::vector<uint8_t>& vis_last_kf) {
  KeyframeCheck c;
  c.check_time = (frame - last_kf) >= p.kf_interval;
  c.iou = covisibility_iou(vis, vis_last_kf);
  c.dist = translation_between(T_cw, T_cw_last_kf);
  c.median_depth = md;
  const bool dist_check = c.dist > p.kf_translation * md;
  const bool dist_check2 = c.dist > p.kf_min_translation * md;
  bool create = (c.iou < p.kf_overlap && dist_check2) || dist_check;
  if (window_len < size_t(std::max(0, p.window_size))) create = c.check_time && c.iou < p.kf_overlap;
  c.create = create && c.check_time;
  return c;
}

WindowUpdate add_to_window(const KeyframeParams& p, const WindowEntry& new_kf, const std::vector<WindowEntry>& window) {
  constexpr size_t kDontTouch = 2;
  std::vector<WindowEntry> w;
  w.reserve(window.size() + 1);
  w.push_back(new_kf);
  w.insert(w.end(), window.begin(), window.end());
  WindowUpdate out;
  static const std::vector<uint8_t> kEmpty;
  const std::vector<uint8_t>& vis_new = new_kf.visibility ? *new_kf.visibility : kEmpty;

  // 1. Drop the oldest keyframe with little overlap.
  int marked = -1;
  for (size_t i = kDontTouch; i < w.size(); ++i) {
    const std::vector<uint8_t>& vi = w[i].visibility ? *w[i].visibility : kEmpty;
    if (overlap_coefficient(vis_new, vi) <= p.kf_cutoff) marked = int(i);
  }
  if (marked >= 0) {
    out.removed.push_back(w[size_t(marked)].frame);
    w.erase(w.begin() + marked);
  }
  // 2. Window still too long: drop the keyframe closest to the others and far from the new one.
  if (w.size() > size_t(std::max(0, p.window_size)) && w.size() > kDontTouch) {
    double best = -1;
    size_t best_i = kDontTouch;
    for (size_t i = kDontTouch; i < w.size(); ++i) {
      double inv = 0;
      for (size_t j = kDontTouch; j < w.size(); ++j) {
        if (i == j) continue;
        inv += 1.0 / (translation_between(w[i].T_cw, w[j].T_cw) + 1e-6);
      }
      const double k = std::sqrt(translation_between(w[i].T_cw, new_kf.T_cw));
      const double score = k * inv;
      if (score > best) {  // first maximum, as np.argmax
        best = score;
        best_i = i;
      }
    }
    out.removed.push_back(w[best_i].frame);
    w.erase(w.begin() + std::ptrdiff_t(best_i));
  }
  for (const auto& e : w) out.window.push_back(e.frame);
  return out;
}

}  // namespace rtgs::slam
