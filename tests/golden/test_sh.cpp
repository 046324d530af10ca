// Tests of the SH colour (Step 1) and its backward (Step 5): degree 0 formula, clamp flag,
// finite differences w.r.t. coefficients and the (unnormalised) view direction.
#include <catch2/catch.hpp>

#include <random>

#include "rtgs/golden/sh.hpp"

using namespace rtgs::golden;

TEST_CASE("sh: degree 0 and the clamp flag", "[golden][sh]") {
  const double fdc[3] = {0.3, -2.5, 0.0};
  double rgb[3];
  uint8_t cl[3];
  sh_to_rgb<double>(0, fdc, nullptr, Vec3<double>(1, 2, 3), rgb, cl);
  CHECK(rgb[0] == Approx(kSH_C0 * 0.3 + 0.5));
  CHECK(rgb[1] == 0.0);
  CHECK(rgb[2] == 0.5);
  CHECK(cl[0] == 0);
  CHECK(cl[1] == 1);
  CHECK(cl[2] == 0);
  const double g[3] = {1.0, 1.0, 1.0};
  double gdc[3];
  const Vec3<double> gm = sh_to_rgb_backward<double>(0, fdc, nullptr, Vec3<double>(1, 2, 3), g, cl, gdc, nullptr);
  CHECK(gdc[0] == Approx(kSH_C0));
  CHECK(gdc[1] == 0.0);
  CHECK(gm == Vec3<double>::Zero());
}

TEST_CASE("sh: basis is orthonormal on the sphere (Monte Carlo) and FD of the backward", "[golden][sh]") {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> N(0.0, 1.0);
  // Orthonormality: E[Y_j Y_k] * 4 pi = delta_jk (sampled, loose tolerance).
  {
    const int samples = 200000;
    double M[16][16] = {};
    for (int s = 0; s < samples; ++s) {
      Vec3<double> d(N(rng), N(rng), N(rng));
      d.normalize();
      double Y[16];
      sh_basis(3, d, Y);
      for (int j = 0; j < 16; ++j)
        for (int k = 0; k < 16; ++k) M[j][k] += Y[j] * Y[k];
    }
    double worst = 0;
    for (int j = 0; j < 16; ++j)
      for (int k = 0; k < 16; ++k)
        worst = std::max(worst, std::abs(M[j][k] * 4 * 3.14159265358979323846 / samples - (j == k ? 1.0 : 0.0)));
    CHECK(worst < 0.03);
  }
  for (int deg = 1; deg <= 3; ++deg) {
    const int K = sh_rest_count(deg);
    double fdc[3], frest[45], g[3];
    for (double& v : fdc) v = N(rng) * 0.5;
    for (int k = 0; k < 3 * K; ++k) frest[k] = N(rng) * 0.3;
    for (double& v : g) v = N(rng);
    Vec3<double> dir(N(rng), N(rng), N(rng));
    dir *= 2.5;
    auto L = [&](const double* a, const double* b, const Vec3<double>& d) {
      double rgb[3];
      uint8_t cl[3];
      sh_to_rgb<double>(deg, a, b, d, rgb, cl);
      return g[0] * rgb[0] + g[1] * rgb[1] + g[2] * rgb[2];
    };
    double rgb[3];
    uint8_t cl[3];
    sh_to_rgb<double>(deg, fdc, frest, dir, rgb, cl);
    double gdc[3], grest[45];
    const Vec3<double> gdir = sh_to_rgb_backward<double>(deg, fdc, frest, dir, g, cl, gdc, grest);
    const double h = 1e-6;
    for (int ch = 0; ch < 3; ++ch) {
      if (cl[ch]) continue;
      double a[3] = {fdc[0], fdc[1], fdc[2]};
      a[ch] += h;
      const double p = L(a, frest, dir);
      a[ch] -= 2 * h;
      const double m = L(a, frest, dir);
      CHECK((p - m) / (2 * h) == Approx(gdc[ch]).epsilon(1e-7));
    }
    for (int k = 0; k < 3 * K; ++k) {
      if (cl[k % 3]) continue;
      double b[45];
      std::copy(frest, frest + 45, b);
      b[k] += h;
      const double p = L(fdc, b, dir);
      b[k] -= 2 * h;
      const double m = L(fdc, b, dir);
      CHECK((p - m) / (2 * h) == Approx(grest[k]).epsilon(1e-6).margin(1e-9));
    }
    for (int k = 0; k < 3; ++k) {
      Vec3<double> d = dir;
      d[k] += h;
      const double p = L(fdc, frest, d);
      d[k] -= 2 * h;
      const double m = L(fdc, frest, d);
      CHECK((p - m) / (2 * h) == Approx(gdir[k]).epsilon(1e-6).margin(1e-9));
    }
  }
}
