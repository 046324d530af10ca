// MonoGS RGB-D losses and analytic gradients (edge mask, tracking, mapping, isotropic
// regulariser) for SLAM tracking (§9.4) and mapping (§9.8).
#include "rtgs/golden/loss.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace rtgs::golden {
namespace {

template <class S>
S sgn(S x) {
  return S((x > S(0)) - (x < S(0)));
}

// torch "reflect" padding index (no edge repetition); n >= 2.
inline int reflect(int i, int n) {
  if (i < 0) return -i;
  if (i >= n) return 2 * n - 2 - i;
  return i;
}

template <class S>
void require(const Image<S>& im, int w, int h, int c, const char* what) {
  if (im.w != w || im.h != h || im.c != c || im.data.size() != size_t(w) * h * c)
    throw std::invalid_argument(std::string("loss: image '") + what + "' must be " + std::to_string(w) + "x" +
                                std::to_string(h) + "x" + std::to_string(c) + ", got " + std::to_string(im.w) +
                                "x" + std::to_string(im.h) + "x" + std::to_string(im.c));
}

// Shared implementation of the tracking and mapping losses.
//   opacity: weight of the RGB term and (O > opacity_min) mask of the depth term, or nullptr.
//   edge: extra RGB mask factor, or nullptr.
template <class S>
LossResult<S> photometric_loss(const Image<S>& color, const Image<S>& depth, const Image<S>* opacity,
                               const Image<S>& gt_color, const Image<S>& gt_depth, const Image<S>* edge,
                               bool use_exposure, S exp_a, S exp_b, double alpha, double rgb_thr, double depth_min,
                               double opacity_min) {
  const int w = gt_color.w, h = gt_color.h;
  require(gt_color, w, h, 3, "gt_color");
  require(color, w, h, 3, "color");
  if (opacity) require(*opacity, w, h, 1, "opacity");
  if (edge) require(*edge, w, h, 1, "edge");
  const bool with_depth = !gt_depth.empty();
  if (with_depth) {
    require(gt_depth, w, h, 1, "gt_depth");
    require(depth, w, h, 1, "depth");
  }
  const size_t np = size_t(w) * h;
  const double wr = with_depth ? alpha : 1.0;  // weight of the RGB term
  const double wd = with_depth ? 1.0 - alpha : 0.0;

  LossResult<S> r;
  r.d_color = Image<S>(w, h, 3);
  if (with_depth) r.d_depth = Image<S>(w, h, 1);
  if (np == 0) return r;

  const S ea = use_exposure ? S(std::exp(exp_a)) : S(1);
  const S eb = use_exposure ? exp_b : S(0);
  const S k_rgb = S(wr / (3.0 * double(np)));
  const S k_d = S(wd / double(np));
  const S thr = S(rgb_thr), dmin = S(depth_min), omin = S(opacity_min);

  const S* gc[3] = {gt_color.plane(0), gt_color.plane(1), gt_color.plane(2)};
  const S* rc[3] = {color.plane(0), color.plane(1), color.plane(2)};
  S* dc[3] = {r.d_color.plane(0), r.d_color.plane(1), r.d_color.plane(2)};
  const S* op = opacity ? opacity->plane(0) : nullptr;
  const S* ed = edge ? edge->plane(0) : nullptr;

  double l_rgb = 0, l_d = 0, ga = 0, gb = 0;
  for (size_t p = 0; p < np; ++p) {
    S m = (gc[0][p] + gc[1][p] + gc[2][p]) > thr ? S(1) : S(0);
    if (ed) m = m * ed[p];
    const S o = op ? op[p] : S(1);
    for (int c = 0; c < 3; ++c) {
      const S ip = use_exposure ? ea * rc[c][p] + eb : rc[c][p];
      const S u = m * ip - m * gc[c][p];
      l_rgb += double(o * std::abs(u));
      const S g = k_rgb * o * m * sgn(u);  // dL/dI'
      dc[c][p] = ea * g;
      gb += double(g);
      ga += double(ea * rc[c][p] * g);
    }
  }
  if (with_depth) {
    const S* gd = gt_depth.plane(0);
    const S* rd = depth.plane(0);
    S* dd = r.d_depth.plane(0);
    for (size_t p = 0; p < np; ++p) {
      const bool ok = gd[p] > dmin && (!op || op[p] > omin);
      const S md = ok ? S(1) : S(0);
      const S u = md * rd[p] - md * gd[p];
      l_d += double(std::abs(u));
      dd[p] = k_d * md * sgn(u);
    }
  }
  r.loss_rgb = S(l_rgb / (3.0 * double(np)));
  r.loss_depth = S(l_d / double(np));
  r.loss = S(wr * (l_rgb / (3.0 * double(np))) + wd * (l_d / double(np)));
  if (use_exposure) {
    r.d_a = S(ga);
    r.d_b = S(gb);
  }
  return r;
}

}  // namespace

template <class S>
S lower_median(std::vector<S> v) {
  if (v.empty()) throw std::invalid_argument("lower_median: empty input");
  const size_t k = (v.size() - 1) / 2;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

template <class S>
Image<S> edge_magnitude(const Image<S>& rgb, double valid_eps) {
  const int w = rgb.w, h = rgb.h;
  if (rgb.c != 3) throw std::invalid_argument("edge_magnitude: need a 3-channel image");
  if (w < 2 || h < 2) throw std::invalid_argument("edge_magnitude: reflect padding needs w, h >= 2");
  std::vector<S> gray(size_t(w) * h);
  for (size_t p = 0; p < gray.size(); ++p)
    gray[p] = (rgb.plane(0)[p] + rgb.plane(1)[p] + rgb.plane(2)[p]) / S(3);
  // Scharr / 32 as cross-correlation: k_v = [[3,10,3],[0,0,0],[-3,-10,-3]]/32, k_h = k_v^T.
  const S kw[3] = {S(3) / S(32), S(10) / S(32), S(3) / S(32)};
  const S eps = S(valid_eps);
  Image<S> mag(w, h, 1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      S nb[3][3];
      bool valid = true;
      for (int dy = 0; dy < 3; ++dy)
        for (int dx = 0; dx < 3; ++dx) {
          const S v = gray[size_t(reflect(y + dy - 1, h)) * w + reflect(x + dx - 1, w)];
          nb[dy][dx] = v;
          valid = valid && std::abs(v) > eps;
        }
      if (!valid) continue;  // both gradients masked -> magnitude 0
      S gv = S(0), gh = S(0);
      for (int k = 0; k < 3; ++k) {
        gv += kw[k] * nb[0][k] - kw[k] * nb[2][k];
        gh += kw[k] * nb[k][0] - kw[k] * nb[k][2];
      }
      mag.at(0, y, x) = std::sqrt(gv * gv + gh * gh);
    }
  }
  return mag;
}

template <class S>
Image<S> edge_mask(const Image<S>& gt_rgb, const EdgeMaskConfig& cfg) {
  Image<S> mag = edge_magnitude(gt_rgb, cfg.valid_eps);
  const int w = mag.w, h = mag.h;
  if (cfg.mode == EdgeMaskConfig::Mode::global_median) {
    const S th = lower_median(mag.data) * S(cfg.threshold);
    for (S& v : mag.data) v = v > th ? S(1) : S(0);
    return mag;
  }
  if (cfg.block_rows <= 0 || cfg.block_cols <= 0) throw std::invalid_argument("edge_mask: block counts must be > 0");
  const int bh = h / cfg.block_rows, bw = w / cfg.block_cols;
  if (bh == 0 || bw == 0) return mag;  // no block: raw magnitudes everywhere (documented)
  std::vector<S> blk;
  for (int r = 0; r < cfg.block_rows; ++r) {
    const int y0 = r * bh, y1 = (cfg.binarize_border && r == cfg.block_rows - 1) ? h : y0 + bh;
    for (int c = 0; c < cfg.block_cols; ++c) {
      const int x0 = c * bw, x1 = (cfg.binarize_border && c == cfg.block_cols - 1) ? w : x0 + bw;
      blk.clear();
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) blk.push_back(mag.at(0, y, x));
      const S th = lower_median(blk) * S(cfg.threshold);
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
          S& v = mag.at(0, y, x);
          if (v > th) v = S(1);   // MonoGS: first assignment ...
          if (v <= th) v = S(0);  // ... then the second one on the updated block
        }
    }
  }
  return mag;
}

template <class S>
LossResult<S> tracking_loss(const Image<S>& color, const Image<S>& depth, const Image<S>& opacity,
                            const Image<S>& gt_color, const Image<S>& gt_depth, const Image<S>& edge, S exp_a,
                            S exp_b, const TrackingLossConfig& cfg) {
  return photometric_loss<S>(color, depth, &opacity, gt_color, gt_depth, edge.empty() ? nullptr : &edge, true,
                             exp_a, exp_b, cfg.alpha, cfg.rgb_boundary_threshold, cfg.depth_min, cfg.opacity_min);
}

template <class S>
LossResult<S> mapping_loss(const Image<S>& color, const Image<S>& depth, const Image<S>& gt_color,
                           const Image<S>& gt_depth, S exp_a, S exp_b, const MappingLossConfig& cfg) {
  return photometric_loss<S>(color, depth, nullptr, gt_color, gt_depth, nullptr, cfg.use_exposure, exp_a, exp_b,
                             cfg.alpha, cfg.rgb_boundary_threshold, cfg.depth_min, 0.0);
}

template <class S>
LossResult<S> mapping_loss_init(const Image<S>& color, const Image<S>& depth, const Image<S>& gt_color,
                                const Image<S>& gt_depth, const MappingLossConfig& cfg) {
  return photometric_loss<S>(color, depth, nullptr, gt_color, gt_depth, nullptr, false, S(0), S(0), cfg.alpha,
                             cfg.rgb_boundary_threshold, cfg.depth_min, 0.0);
}

template <class S>
S isotropic_loss(const GaussianMap<S>& map, GaussianMap<S>& grad, S weight) {
  map.check();
  grad.check();
  if (grad.isotropic != map.isotropic || grad.size() != map.size())
    throw std::invalid_argument("isotropic_loss: gradient buffer layout differs from the map");
  const size_t n = map.size();
  if (map.isotropic || n == 0) return S(0);
  const S k = S(double(weight) / (3.0 * double(n)));
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const S s[3] = {std::exp(map.scaling[3 * i]), std::exp(map.scaling[3 * i + 1]), std::exp(map.scaling[3 * i + 2])};
    const S mean = (s[0] + s[1] + s[2]) / S(3);
    S sg[3];
    for (int j = 0; j < 3; ++j) {
      const S d = s[j] - mean;
      sum += double(std::abs(d));
      sg[j] = sgn(d);
    }
    const S sg_mean = (sg[0] + sg[1] + sg[2]) / S(3);
    for (int j = 0; j < 3; ++j) grad.scaling[3 * i + j] += k * (sg[j] - sg_mean) * s[j];
  }
  return S(double(weight) * sum / (3.0 * double(n)));
}

#define RTGS_INSTANTIATE_LOSS(S)                                                                                    \
  template S lower_median<S>(std::vector<S>);                                                                      \
  template Image<S> edge_magnitude<S>(const Image<S>&, double);                                                    \
  template Image<S> edge_mask<S>(const Image<S>&, const EdgeMaskConfig&);                                          \
  template LossResult<S> tracking_loss<S>(const Image<S>&, const Image<S>&, const Image<S>&, const Image<S>&,      \
                                          const Image<S>&, const Image<S>&, S, S, const TrackingLossConfig&);      \
  template LossResult<S> mapping_loss<S>(const Image<S>&, const Image<S>&, const Image<S>&, const Image<S>&, S, S, \
                                         const MappingLossConfig&);                                                \
  template LossResult<S> mapping_loss_init<S>(const Image<S>&, const Image<S>&, const Image<S>&, const Image<S>&,  \
                                              const MappingLossConfig&);                                           \
  template S isotropic_loss<S>(const GaussianMap<S>&, GaussianMap<S>&, S);

RTGS_INSTANTIATE_LOSS(float)
RTGS_INSTANTIATE_LOSS(double)
#undef RTGS_INSTANTIATE_LOSS

}  // namespace rtgs::golden
