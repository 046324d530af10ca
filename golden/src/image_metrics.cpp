// PSNR and SSIM as MonoGS's rendering evaluation (§10.2).
#include "rtgs/golden/image_metrics.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace rtgs::golden {
namespace {

constexpr int kWin = 11, kHalf = 5;

struct Window {
  double g[kWin];
  Window() {
    double s = 0;
    for (int i = 0; i < kWin; ++i) {
      const double d = double(i - kHalf);
      g[i] = std::exp(-d * d / (2.0 * 1.5 * 1.5));
      s += g[i];
    }
    for (double& v : g) v /= s;
  }
};
const Window& window() {
  static const Window w;
  return w;
}

template <class S>
void same_shape(const Image<S>& a, const Image<S>& b, const char* who) {
  if (a.w != b.w || a.h != b.h || a.c != b.c || a.data.size() != b.data.size() ||
      a.data.size() != size_t(a.w) * a.h * a.c)
    throw std::invalid_argument(std::string(who) + ": image sizes differ");
}

// Same-size 11x11 Gaussian filter with zero padding of one w x h plane (separable).
void blur(const std::vector<double>& src, int w, int h, std::vector<double>& tmp, std::vector<double>& dst) {
  const double* g = window().g;
  tmp.assign(src.size(), 0.0);
  dst.assign(src.size(), 0.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int k = 0; k < kWin; ++k) {
        const int xx = x + k - kHalf;
        if (xx >= 0 && xx < w) s += g[k] * src[size_t(y) * w + xx];
      }
      tmp[size_t(y) * w + x] = s;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0;
      for (int k = 0; k < kWin; ++k) {
        const int yy = y + k - kHalf;
        if (yy >= 0 && yy < h) s += g[k] * tmp[size_t(yy) * w + x];
      }
      dst[size_t(y) * w + x] = s;
    }
}

}  // namespace

const double* ssim_window_1d() { return window().g; }

template <class S>
double psnr(const Image<S>& img, const Image<S>& gt) {
  same_shape(img, gt, "psnr");
  double se = 0;
  size_t n = 0;
  for (size_t i = 0; i < gt.data.size(); ++i) {
    if (!(gt.data[i] > S(0))) continue;
    const double d = double(img.data[i]) - double(gt.data[i]);
    se += d * d;
    ++n;
  }
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  const double mse = se / double(n);
  if (mse == 0.0) return std::numeric_limits<double>::infinity();
  return 20.0 * std::log10(1.0 / std::sqrt(mse));
}

template <class S>
Image<double> ssim_map(const Image<S>& a, const Image<S>& b) {
  same_shape(a, b, "ssim");
  const int w = a.w, h = a.h;
  const size_t np = size_t(w) * h;
  constexpr double C1 = 0.01 * 0.01, C2 = 0.03 * 0.03;
  Image<double> out(w, h, a.c);
  std::vector<double> x(np), y(np), tmp, mu1, mu2, sxx, syy, sxy;
  for (int c = 0; c < a.c; ++c) {
    const S* pa = a.plane(c);
    const S* pb = b.plane(c);
    for (size_t p = 0; p < np; ++p) { x[p] = double(pa[p]); y[p] = double(pb[p]); }
    blur(x, w, h, tmp, mu1);
    blur(y, w, h, tmp, mu2);
    std::vector<double> prod(np);
    for (size_t p = 0; p < np; ++p) prod[p] = x[p] * x[p];
    blur(prod, w, h, tmp, sxx);
    for (size_t p = 0; p < np; ++p) prod[p] = y[p] * y[p];
    blur(prod, w, h, tmp, syy);
    for (size_t p = 0; p < np; ++p) prod[p] = x[p] * y[p];
    blur(prod, w, h, tmp, sxy);
    double* o = out.plane(c);
    for (size_t p = 0; p < np; ++p) {
      const double m1 = mu1[p], m2 = mu2[p];
      const double s1 = sxx[p] - m1 * m1, s2 = syy[p] - m2 * m2, s12 = sxy[p] - m1 * m2;
      o[p] = ((2 * m1 * m2 + C1) * (2 * s12 + C2)) / ((m1 * m1 + m2 * m2 + C1) * (s1 + s2 + C2));
    }
  }
  return out;
}

template <class S>
double ssim(const Image<S>& a, const Image<S>& b) {
  const Image<double> m = ssim_map(a, b);
  if (m.data.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (double v : m.data) s += v;
  return s / double(m.data.size());
}

template double psnr<float>(const Image<float>&, const Image<float>&);
template double psnr<double>(const Image<double>&, const Image<double>&);
template double ssim<float>(const Image<float>&, const Image<float>&);
template double ssim<double>(const Image<double>&, const Image<double>&);
template Image<double> ssim_map<float>(const Image<float>&, const Image<float>&);
template Image<double> ssim_map<double>(const Image<double>&, const Image<double>&);

}  // namespace rtgs::golden
