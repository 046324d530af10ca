// Tests of the MonoGS rendering metrics PSNR and SSIM (§10.2 evaluation).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "rtgs/golden/image_metrics.hpp"

using namespace rtgs::golden;

namespace {

Image<double> noisy(const Image<double>& im, double sigma, unsigned seed) {
  std::mt19937 r(seed);
  std::normal_distribution<double> n(0.0, sigma);
  Image<double> o = im;
  for (double& v : o.data) v += n(r);
  return o;
}

Image<double> texture(int w, int h, unsigned seed) {
  std::mt19937 r(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Image<double> im(w, h, 3);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        im.at(c, y, x) = 0.5 + 0.3 * std::sin(0.3 * x + c) * std::cos(0.2 * y) + 0.1 * u(r);
  return im;
}

// Independent SSIM: explicit 11x11 window from the formula, direct 2-D sums, zero padding.
double ssim_direct(const Image<double>& a, const Image<double>& b) {
  double g[11], s = 0;
  for (int i = 0; i < 11; ++i) {
    g[i] = std::exp(-double((i - 5) * (i - 5)) / (2 * 1.5 * 1.5));
    s += g[i];
  }
  double win[11][11];
  for (int i = 0; i < 11; ++i)
    for (int j = 0; j < 11; ++j) win[i][j] = g[i] * g[j] / (s * s);
  const double C1 = 1e-4, C2 = 9e-4;
  double total = 0;
  for (int c = 0; c < a.c; ++c)
    for (int y = 0; y < a.h; ++y)
      for (int x = 0; x < a.w; ++x) {
        double m1 = 0, m2 = 0, e11 = 0, e22 = 0, e12 = 0;
        for (int i = 0; i < 11; ++i)
          for (int j = 0; j < 11; ++j) {
            const int yy = y + i - 5, xx = x + j - 5;
            if (yy < 0 || yy >= a.h || xx < 0 || xx >= a.w) continue;
            const double p = a.at(c, yy, xx), q = b.at(c, yy, xx), wgt = win[i][j];
            m1 += wgt * p;
            m2 += wgt * q;
            e11 += wgt * p * p;
            e22 += wgt * q * q;
            e12 += wgt * p * q;
          }
        const double v1 = e11 - m1 * m1, v2 = e22 - m2 * m2, v12 = e12 - m1 * m2;
        total += ((2 * m1 * m2 + C1) * (2 * v12 + C2)) / ((m1 * m1 + m2 * m2 + C1) * (v1 + v2 + C2));
      }
  return total / double(a.data.size());
}

}  // namespace

TEST_CASE("metric: PSNR as MonoGS (mask GT > 0, peak 1)", "[metric]") {
  Image<double> gt(16, 12, 3, 0.5);
  SECTION("identical images give +inf") { CHECK(std::isinf(psnr(gt, gt))); CHECK(psnr(gt, gt) > 0); }
  SECTION("+-0.1 error everywhere gives exactly 20 dB") {
    Image<double> im = gt;
    for (size_t i = 0; i < im.data.size(); ++i) im.data[i] += (i % 2 ? 0.1 : -0.1);
    CHECK(psnr(im, gt) == Approx(20.0).epsilon(1e-12));
  }
  SECTION("elements with GT <= 0 are excluded per channel") {
    Image<double> im = gt;
    for (size_t i = 0; i < im.data.size(); ++i) im.data[i] += 0.01;  // MSE 1e-4 on the mask -> 40 dB
    for (int x = 0; x < 16; ++x) {
      gt.at(1, 3, x) = 0.0;  // only channel 1 of row 3 is masked out
      im.at(1, 3, x) = 0.9;  // huge error there, ignored
    }
    CHECK(psnr(im, gt) == Approx(40.0).epsilon(1e-9));
  }
  SECTION("Gaussian noise: PSNR from the MSE computed here") {
    const Image<double> im = noisy(gt, 0.05, 7);
    double se = 0;
    for (size_t i = 0; i < im.data.size(); ++i) se += (im.data[i] - gt.data[i]) * (im.data[i] - gt.data[i]);
    const double mse = se / double(im.data.size());
    CHECK(psnr(im, gt) == Approx(-10.0 * std::log10(mse)).epsilon(1e-12));
    CHECK(psnr(im, gt) == Approx(26.0).margin(0.5));  // sigma 0.05 -> about 26 dB
  }
  SECTION("empty mask gives NaN; size mismatch throws") {
    Image<double> z(4, 4, 3, 0.0);
    CHECK(std::isnan(psnr(z, z)));
    CHECK_THROWS_AS(psnr(Image<double>(4, 4, 3), Image<double>(4, 5, 3)), std::invalid_argument);
  }
  SECTION("float images") {
    Image<float> a(8, 8, 3, 0.5f), b(8, 8, 3, 0.6f);
    CHECK(psnr(a, b) == Approx(20.0).epsilon(1e-5));
  }
}

TEST_CASE("metric: SSIM window is the normalised 11-tap Gaussian with sigma 1.5", "[metric]") {
  const double* g = ssim_window_1d();
  double s = 0;
  for (int i = 0; i < 11; ++i) s += g[i];
  CHECK(s == Approx(1.0).epsilon(1e-15));
  for (int i = 0; i < 5; ++i) CHECK(g[i] == Approx(g[10 - i]));
  CHECK(g[4] / g[5] == Approx(std::exp(-1.0 / 4.5)));
}

TEST_CASE("metric: SSIM identical images give 1", "[metric]") {
  const Image<double> a = texture(24, 18, 1);
  CHECK(ssim(a, a) == Approx(1.0).epsilon(1e-12));
  Image<double> zero(10, 10, 3, 0.0);
  CHECK(ssim(zero, zero) == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("metric: SSIM of a noisy image matches a direct 2-D computation", "[metric]") {
  const Image<double> a = texture(30, 20, 2);
  const Image<double> b = noisy(a, 0.08, 3);
  const double v = ssim(a, b);
  CHECK(v == Approx(ssim_direct(a, b)).epsilon(1e-10));
  CHECK(v < 0.95);
  CHECK(v > 0.1);
  CHECK(ssim(b, a) == Approx(v).epsilon(1e-12));  // symmetric
  SECTION("constant images: zero padding makes the border differ from the interior closed form") {
    Image<double> c1(16, 16, 1, 0.4), c2(16, 16, 1, 0.6);
    const Image<double> m = ssim_map(c1, c2);
    const double interior = (2 * 0.4 * 0.6 + 1e-4) / (0.16 + 0.36 + 1e-4);
    CHECK(m.at(0, 8, 8) == Approx(interior).epsilon(1e-12));
    CHECK(ssim(c1, c2) == Approx(ssim_direct(c1, c2)).epsilon(1e-10));
  }
  SECTION("float instantiation") {
    Image<float> af(a.w, a.h, 3), bf(a.w, a.h, 3);
    for (size_t i = 0; i < a.data.size(); ++i) { af.data[i] = float(a.data[i]); bf.data[i] = float(b.data[i]); }
    CHECK(ssim(af, bf) == Approx(v).epsilon(1e-5));
  }
  SECTION("size mismatch throws") {
    CHECK_THROWS_AS(ssim(Image<double>(4, 4, 3), Image<double>(4, 4, 1)), std::invalid_argument);
  }
}
