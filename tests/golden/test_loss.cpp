// Tests of the MonoGS losses (edge mask, tracking, mapping, isotropic) used by SLAM tracking
// (§9.4) and mapping (§9.8): values against direct formulas, gradients by finite differences.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "rtgs/golden/loss.hpp"

using namespace rtgs::golden;

namespace {

using Rng = std::mt19937;

double urand(Rng& r, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(r); }

Image<double> random_image(Rng& r, int w, int h, int c, double lo, double hi) {
  Image<double> im(w, h, c);
  for (double& v : im.data) v = urand(r, lo, hi);
  return im;
}

// |a - f| <= 1e-5 * max(|a|, |f|) + tiny absolute floor (masked entries are exactly 0 analytically).
bool grad_close(double a, double f) { return std::abs(a - f) <= 1e-5 * std::max(std::abs(a), std::abs(f)) + 1e-10; }

// Scene for the photometric losses: GT with invalid pixels, rendered values kept >= 1e-3 away
// from every |.| kink so central differences with h = 1e-6 do not cross one.
struct Scene {
  int w = 9, h = 7;
  Image<double> color, depth, opacity, gt_color, gt_depth, edge;
  double a = 0.13, b = -0.04;
};

Scene make_scene(unsigned seed) {
  Rng r(seed);
  Scene s;
  s.gt_color = random_image(r, s.w, s.h, 3, 0.05, 1.0);
  s.gt_depth = random_image(r, s.w, s.h, 1, 0.5, 3.0);
  s.opacity = random_image(r, s.w, s.h, 1, 0.6, 1.0);
  s.edge = Image<double>(s.w, s.h, 1);
  for (double& v : s.edge.data) {
    const double u = urand(r, 0, 1);
    v = u < 0.3 ? 0.0 : (u < 0.7 ? 1.0 : urand(r, 0.05, 0.6));  // Replica border strips give raw weights
  }
  // Invalid GT pixels: black (RGB sum <= 0.01) and missing depth.
  for (int k = 0; k < 6; ++k) {
    const int x = int(r() % unsigned(s.w)), y = int(r() % unsigned(s.h));
    for (int c = 0; c < 3; ++c) s.gt_color.at(c, y, x) = 0.002;
  }
  for (int k = 0; k < 6; ++k) s.gt_depth.at(0, int(r() % unsigned(s.h)), int(r() % unsigned(s.w))) = 0.0;
  s.opacity.at(0, 0, 0) = 0.95;  // exactly at the threshold: excluded (strict >)
  const double ea = std::exp(s.a);
  s.color = Image<double>(s.w, s.h, 3);
  for (size_t i = 0; i < s.color.data.size(); ++i) {
    double v;
    do v = (s.gt_color.data[i] - s.b) / ea + urand(r, -0.2, 0.2);
    while (std::abs(ea * v + s.b - s.gt_color.data[i]) < 1e-3);
    s.color.data[i] = v;
  }
  s.depth = Image<double>(s.w, s.h, 1);
  for (size_t i = 0; i < s.depth.data.size(); ++i) {
    double v;
    do v = s.gt_depth.data[i] + urand(r, -0.3, 0.3);
    while (std::abs(v - s.gt_depth.data[i]) < 1e-3 || std::abs(v) < 1e-3);
    s.depth.data[i] = v;
  }
  return s;
}

// Central-difference check of dL/dx for every element of `x` (modified in place, restored).
void check_fd_image(Image<double>& x, const Image<double>& analytic, const std::function<double()>& loss) {
  REQUIRE(analytic.data.size() == x.data.size());
  const double h = 1e-6;
  int nonzero = 0;
  for (size_t i = 0; i < x.data.size(); ++i) {
    const double x0 = x.data[i];
    x.data[i] = x0 + h;
    const double lp = loss();
    x.data[i] = x0 - h;
    const double lm = loss();
    x.data[i] = x0;
    const double fd = (lp - lm) / (2 * h);
    INFO("element " << i << " analytic " << analytic.data[i] << " fd " << fd);
    CHECK(grad_close(analytic.data[i], fd));
    nonzero += analytic.data[i] != 0.0;
  }
  CHECK(nonzero > 0);
}

double fd_scalar(double& x, const std::function<double()>& loss) {
  const double h = 1e-6, x0 = x;
  x = x0 + h;
  const double lp = loss();
  x = x0 - h;
  const double lm = loss();
  x = x0;
  return (lp - lm) / (2 * h);
}

// Direct restatement of the MonoGS tracking loss (§9.4) for the value test.
double tracking_reference(const Scene& s, double alpha) {
  const double ea = std::exp(s.a);
  double lr = 0, ld = 0;
  for (int y = 0; y < s.h; ++y)
    for (int x = 0; x < s.w; ++x) {
      const double sum = s.gt_color.at(0, y, x) + s.gt_color.at(1, y, x) + s.gt_color.at(2, y, x);
      const double m = (sum > 0.01 ? 1.0 : 0.0) * s.edge.at(0, y, x);
      const double o = s.opacity.at(0, y, x);
      for (int c = 0; c < 3; ++c) lr += o * std::abs(m * (ea * s.color.at(c, y, x) + s.b) - m * s.gt_color.at(c, y, x));
      const double md = (s.gt_depth.at(0, y, x) > 0.01 && o > 0.95) ? 1.0 : 0.0;
      ld += std::abs(md * s.depth.at(0, y, x) - md * s.gt_depth.at(0, y, x));
    }
  const double n = double(s.w) * s.h;
  return alpha * lr / (3 * n) + (1 - alpha) * ld / n;
}

}  // namespace

TEST_CASE("loss: edge magnitude uses Scharr/32 on a reflect-padded gray image", "[loss][edge]") {
  SECTION("vertical step edge: response 16/32 * step on the two columns next to it") {
    Image<double> im(8, 6, 3);
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < 6; ++y)
        for (int x = 0; x < 8; ++x) im.at(c, y, x) = x < 4 ? 0.2 : 0.8;
    const Image<double> mag = edge_magnitude(im);
    REQUIRE(mag.c == 1);
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 8; ++x) {
        INFO("x " << x << " y " << y);
        CHECK(mag.at(0, y, x) == Approx((x == 3 || x == 4) ? 0.3 : 0.0).margin(1e-15));
      }
  }
  SECTION("gray is the channel mean") {
    Image<double> im(8, 6, 3, 0.5);
    for (int y = 0; y < 6; ++y)
      for (int x = 4; x < 8; ++x) im.at(1, y, x) = 0.5 + 0.6;  // only one channel steps: gray step 0.2
    const Image<double> mag = edge_magnitude(im);
    CHECK(mag.at(0, 2, 3) == Approx(0.5 * 0.2));
  }
  SECTION("ramp in y: reflect padding makes the border rows zero (replicate would not)") {
    Image<double> im(5, 6, 3);
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < 6; ++y)
        for (int x = 0; x < 5; ++x) im.at(c, y, x) = 0.1 + 0.1 * y;
    const Image<double> mag = edge_magnitude(im);
    for (int x = 0; x < 5; ++x) {
      CHECK(mag.at(0, 0, x) == Approx(0.0).margin(1e-15));
      CHECK(mag.at(0, 5, x) == Approx(0.0).margin(1e-15));
      for (int y = 1; y < 5; ++y) CHECK(mag.at(0, y, x) == Approx(0.5 * 0.2));
    }
  }
  SECTION("validity: a dark pixel zeroes its whole (reflect-padded) 3x3 neighbourhood") {
    Rng r(3);
    Image<double> im = random_image(r, 7, 6, 3, 0.2, 0.9);
    for (int c = 0; c < 3; ++c) im.at(c, 1, 4) = 0.005;  // |gray| <= 0.01
    const Image<double> mag = edge_magnitude(im);
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 7; ++x) {
        const bool near = std::abs(y - 1) <= 1 && std::abs(x - 4) <= 1;
        // With reflect padding both gradients vanish at the 4 corners (symmetric neighbourhood).
        const bool corner = (x == 0 || x == 6) && (y == 0 || y == 5);
        INFO("x " << x << " y " << y);
        if (near || corner) CHECK(mag.at(0, y, x) == Approx(0.0).margin(1e-15));
        else CHECK(mag.at(0, y, x) > 0.0);
      }
  }
  SECTION("too small images are rejected") {
    CHECK_THROWS_AS(edge_magnitude(Image<double>(1, 5, 3, 0.5)), std::invalid_argument);
    CHECK_THROWS_AS(edge_magnitude(Image<double>(5, 5, 1, 0.5)), std::invalid_argument);
  }
}

TEST_CASE("loss: edge mask TUM style is mag > lower median * threshold", "[loss][edge]") {
  CHECK(lower_median(std::vector<double>{4, 1, 3, 2}) == 2.0);  // torch: lower of the two middles
  CHECK(lower_median(std::vector<double>{5, 1, 3}) == 3.0);
  CHECK_THROWS(lower_median(std::vector<double>{}));

  Rng r(11);
  Image<double> im = random_image(r, 20, 14, 3, 0.0, 1.0);
  const Image<double> mag = edge_magnitude(im);
  std::vector<double> sorted = mag.data;
  std::sort(sorted.begin(), sorted.end());
  const double med = sorted[(sorted.size() - 1) / 2];
  const Image<double> mask = edge_mask(im, EdgeMaskConfig::tum(1.1));
  int ones = 0;
  for (size_t i = 0; i < mask.data.size(); ++i) {
    CHECK(mask.data[i] == (mag.data[i] > med * 1.1 ? 1.0 : 0.0));
    ones += mask.data[i] == 1.0;
  }
  CHECK(ones > 0);
  CHECK(ones < int(mask.data.size()) / 2);

  // Step image: median 0, so every non-zero magnitude is an edge.
  Image<double> st(8, 6, 3);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 8; ++x) st.at(c, y, x) = x < 4 ? 0.2 : 0.8;
  const Image<double> sm = edge_mask(st, EdgeMaskConfig::tum());
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x) CHECK(sm.at(0, y, x) == ((x == 3 || x == 4) ? 1.0 : 0.0));
}

TEST_CASE("loss: edge mask Replica style blocks and unbinarized border strip", "[loss][edge]") {
  Rng r(5);
  const int w = 70, h = 40;  // 32x32 blocks of 1 row x 2 columns; strips: rows 32..39, cols 64..69
  Image<double> im = random_image(r, w, h, 3, 0.0, 1.0);
  const Image<double> mag = edge_magnitude(im);
  const Image<double> mask = edge_mask(im, EdgeMaskConfig::replica(1.0));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      INFO("x " << x << " y " << y);
      if (y >= 32 || x >= 64) {
        CHECK(mask.at(0, y, x) == mag.at(0, y, x));  // [quirk] raw magnitude kept
      } else {
        const int bx = x / 2 * 2;
        const double a = mag.at(0, y, bx), b = mag.at(0, y, bx + 1);
        const double med = std::min(a, b);  // lower median of 2 values
        CHECK(mask.at(0, y, x) == (mag.at(0, y, x) > med ? 1.0 : 0.0));
      }
    }
  SECTION("binarize_border extends the last block row/column to the image border") {
    EdgeMaskConfig cfg = EdgeMaskConfig::replica(1.0);
    cfg.binarize_border = true;
    const Image<double> m2 = edge_mask(im, cfg);
    for (double v : m2.data) CHECK((v == 0.0 || v == 1.0));
    // Last block: rows 31..39, cols 62..69.
    std::vector<double> blk;
    for (int y = 31; y < h; ++y)
      for (int x = 62; x < w; ++x) blk.push_back(mag.at(0, y, x));
    std::sort(blk.begin(), blk.end());
    const double med = blk[(blk.size() - 1) / 2];
    for (int y = 31; y < h; ++y)
      for (int x = 62; x < w; ++x) CHECK(m2.at(0, y, x) == (mag.at(0, y, x) > med ? 1.0 : 0.0));
  }
  SECTION("image smaller than the block grid keeps raw magnitudes") {
    Image<double> small = random_image(r, 20, 10, 3, 0.1, 1.0);
    const Image<double> m3 = edge_mask(small, EdgeMaskConfig::replica());
    CHECK(m3.data == edge_magnitude(small).data);
  }
}

TEST_CASE("loss: tracking loss value matches the MonoGS formula", "[loss][tracking]") {
  const Scene s = make_scene(1);
  TrackingLossConfig cfg;
  cfg.alpha = 0.9;
  const auto r = tracking_loss(s.color, s.depth, s.opacity, s.gt_color, s.gt_depth, s.edge, s.a, s.b, cfg);
  CHECK(r.loss == Approx(tracking_reference(s, 0.9)).epsilon(1e-12));
  CHECK(r.loss == Approx(0.9 * r.loss_rgb + 0.1 * r.loss_depth).epsilon(1e-12));
  CHECK(r.d_color.c == 3);
  CHECK(r.d_depth.c == 1);
  // Masked pixels get no gradient: pixel (0,0) has O == 0.95 -> no depth gradient.
  CHECK(r.d_depth.at(0, 0, 0) == 0.0);

  SECTION("empty edge image means all-ones edge weight") {
    Scene s1 = s;
    std::fill(s1.edge.data.begin(), s1.edge.data.end(), 1.0);
    const auto r1 = tracking_loss(s.color, s.depth, s.opacity, s.gt_color, s.gt_depth, s1.edge, s.a, s.b, cfg);
    const auto r2 = tracking_loss(s.color, s.depth, s.opacity, s.gt_color, s.gt_depth, Image<double>(), s.a, s.b, cfg);
    CHECK(r1.loss == r2.loss);
    CHECK(r1.d_color.data == r2.d_color.data);
  }
  SECTION("monocular variant: no GT depth -> L = L_rgb") {
    const Image<double> none;
    const auto rm = tracking_loss(s.color, none, s.opacity, s.gt_color, none, s.edge, s.a, s.b, cfg);
    CHECK(rm.loss == Approx(r.loss_rgb).epsilon(1e-12));
    CHECK(rm.d_depth.empty());
  }
  SECTION("|x| has zero derivative at 0 (torch)") {
    Scene z = s;  // a = b = 0 and rendered == GT give exactly zero residuals
    z.a = 0;
    z.b = 0;
    z.color = z.gt_color;
    z.depth = z.gt_depth;
    const auto rz = tracking_loss(z.color, z.depth, z.opacity, z.gt_color, z.gt_depth, z.edge, z.a, z.b, cfg);
    CHECK(rz.loss == 0.0);
    for (double v : rz.d_color.data) CHECK(v == 0.0);
    for (double v : rz.d_depth.data) CHECK(v == 0.0);
    CHECK(rz.d_a == 0.0);
    CHECK(rz.d_b == 0.0);
  }
  SECTION("size mismatches throw") {
    CHECK_THROWS_AS(tracking_loss(s.color, s.depth, Image<double>(3, 3, 1), s.gt_color, s.gt_depth, s.edge, 0.0, 0.0),
                    std::invalid_argument);
    CHECK_THROWS_AS(tracking_loss(s.depth, s.depth, s.opacity, s.gt_color, s.gt_depth, s.edge, 0.0, 0.0),
                    std::invalid_argument);
  }
}

TEST_CASE("loss: tracking loss gradients match finite differences", "[loss][tracking][fd]") {
  Scene s = make_scene(2);
  TrackingLossConfig cfg;
  cfg.alpha = 0.9;
  const auto eval = [&]() {
    return tracking_loss(s.color, s.depth, s.opacity, s.gt_color, s.gt_depth, s.edge, s.a, s.b, cfg).loss;
  };
  const auto r = tracking_loss(s.color, s.depth, s.opacity, s.gt_color, s.gt_depth, s.edge, s.a, s.b, cfg);
  SECTION("colour") { check_fd_image(s.color, r.d_color, eval); }
  SECTION("depth") { check_fd_image(s.depth, r.d_depth, eval); }
  SECTION("exposure a, b") {
    const double fa = fd_scalar(s.a, eval), fb = fd_scalar(s.b, eval);
    INFO("d_a " << r.d_a << " fd " << fa << "; d_b " << r.d_b << " fd " << fb);
    CHECK(grad_close(r.d_a, fa));
    CHECK(grad_close(r.d_b, fb));
    CHECK(r.d_a != 0.0);
    CHECK(r.d_b != 0.0);
  }
}

TEST_CASE("loss: mapping loss value and gradients match finite differences", "[loss][mapping][fd]") {
  Scene s = make_scene(3);
  MappingLossConfig cfg;
  cfg.alpha = 0.95;
  const auto eval = [&]() { return mapping_loss(s.color, s.depth, s.gt_color, s.gt_depth, s.a, s.b, cfg).loss; };
  const auto r = mapping_loss(s.color, s.depth, s.gt_color, s.gt_depth, s.a, s.b, cfg);

  // Value: no edge mask, no opacity weight or mask.
  const double ea = std::exp(s.a);
  double lr = 0, ld = 0;
  for (int y = 0; y < s.h; ++y)
    for (int x = 0; x < s.w; ++x) {
      const double m = s.gt_color.at(0, y, x) + s.gt_color.at(1, y, x) + s.gt_color.at(2, y, x) > 0.01 ? 1.0 : 0.0;
      for (int c = 0; c < 3; ++c) lr += std::abs(m * (ea * s.color.at(c, y, x) + s.b - s.gt_color.at(c, y, x)));
      const double md = s.gt_depth.at(0, y, x) > 0.01 ? 1.0 : 0.0;
      ld += std::abs(md * (s.depth.at(0, y, x) - s.gt_depth.at(0, y, x)));
    }
  const double n = double(s.w) * s.h;
  CHECK(r.loss == Approx(0.95 * lr / (3 * n) + 0.05 * ld / n).epsilon(1e-12));

  SECTION("colour") { check_fd_image(s.color, r.d_color, eval); }
  SECTION("depth") { check_fd_image(s.depth, r.d_depth, eval); }
  SECTION("exposure a, b") {
    const double fa = fd_scalar(s.a, eval), fb = fd_scalar(s.b, eval);
    CHECK(grad_close(r.d_a, fa));
    CHECK(grad_close(r.d_b, fb));
  }
  SECTION("init variant: no exposure, equals the exposure loss at a = b = 0") {
    const auto ri = mapping_loss_init(s.color, s.depth, s.gt_color, s.gt_depth, cfg);
    const auto r0 = mapping_loss(s.color, s.depth, s.gt_color, s.gt_depth, 0.0, 0.0, cfg);
    CHECK(ri.loss == Approx(r0.loss).epsilon(1e-14));
    CHECK(ri.d_a == 0.0);
    CHECK(ri.d_b == 0.0);
    for (size_t i = 0; i < ri.d_color.data.size(); ++i) CHECK(ri.d_color.data[i] == Approx(r0.d_color.data[i]));
    const auto eval0 = [&]() { return mapping_loss_init(s.color, s.depth, s.gt_color, s.gt_depth, cfg).loss; };
    // The scene keeps margins for (a, b) = (0.13, -0.04); rebuild residuals for a = b = 0.
    Rng rr(9);
    for (size_t i = 0; i < s.color.data.size(); ++i) {
      double v;
      do v = s.gt_color.data[i] + urand(rr, -0.2, 0.2);
      while (std::abs(v - s.gt_color.data[i]) < 1e-3);
      s.color.data[i] = v;
    }
    const auto ri2 = mapping_loss_init(s.color, s.depth, s.gt_color, s.gt_depth, cfg);
    check_fd_image(s.color, ri2.d_color, eval0);
    check_fd_image(s.depth, ri2.d_depth, eval0);
  }
}

TEST_CASE("loss: isotropic regulariser value and raw log-scale gradient", "[loss][iso][fd]") {
  Rng r(4);
  GaussianMap<double> m;
  m.resize(7);
  for (double& v : m.scaling) v = urand(r, -4.0, 0.0);
  GaussianMap<double> g = m.zeros_like();
  g.scaling[5] = 0.25;  // gradients are added, not overwritten
  const double L = isotropic_loss(m, g);

  double ref = 0;
  for (size_t i = 0; i < 7; ++i) {
    const double s0 = std::exp(m.scaling[3 * i]), s1 = std::exp(m.scaling[3 * i + 1]),
                 s2 = std::exp(m.scaling[3 * i + 2]);
    const double mu = (s0 + s1 + s2) / 3;
    ref += std::abs(s0 - mu) + std::abs(s1 - mu) + std::abs(s2 - mu);
  }
  CHECK(L == Approx(10.0 * ref / 21.0).epsilon(1e-13));

  for (size_t k = 0; k < m.scaling.size(); ++k) {
    const auto eval = [&]() {
      GaussianMap<double> tmp = m.zeros_like();
      return isotropic_loss(m, tmp);
    };
    const double fd = fd_scalar(m.scaling[k], eval);
    const double an = g.scaling[k] - (k == 5 ? 0.25 : 0.0);
    INFO("k " << k << " analytic " << an << " fd " << fd);
    CHECK(grad_close(an, fd));
  }
  for (ParamGroup pg : kAllGroups)
    if (pg != ParamGroup::scaling)
      for (double v : g.group(pg)) CHECK(v == 0.0);

  SECTION("weight parameter scales linearly") {
    GaussianMap<double> g2 = m.zeros_like();
    CHECK(isotropic_loss(m, g2, 2.5) == Approx(L / 4.0));
  }
  SECTION("isotropic map and empty map give 0") {
    GaussianMap<double> iso;
    iso.isotropic = true;
    iso.resize(4);
    for (double& v : iso.scaling) v = urand(r, -3, 0);
    GaussianMap<double> gi = iso.zeros_like();
    CHECK(isotropic_loss(iso, gi) == 0.0);
    for (double v : gi.scaling) CHECK(v == 0.0);
    GaussianMap<double> e, ge;
    CHECK(isotropic_loss(e, ge) == 0.0);
  }
  SECTION("layout mismatch throws") {
    GaussianMap<double> bad = m.zeros_like(3);
    CHECK_THROWS_AS(isotropic_loss(m, bad), std::invalid_argument);
  }
}

TEST_CASE("loss: float instantiation agrees with double", "[loss]") {
  const Scene s = make_scene(6);
  const auto f = [](const Image<double>& im) {
    Image<float> o(im.w, im.h, im.c);
    for (size_t i = 0; i < im.data.size(); ++i) o.data[i] = float(im.data[i]);
    return o;
  };
  TrackingLossConfig cfg;
  const auto rd = tracking_loss(s.color, s.depth, s.opacity, s.gt_color, s.gt_depth, s.edge, s.a, s.b, cfg);
  const auto rf = tracking_loss(f(s.color), f(s.depth), f(s.opacity), f(s.gt_color), f(s.gt_depth), f(s.edge),
                                float(s.a), float(s.b), cfg);
  CHECK(double(rf.loss) == Approx(rd.loss).epsilon(1e-5));
  CHECK(double(rf.d_a) == Approx(rd.d_a).epsilon(1e-4));
  CHECK(double(rf.d_b) == Approx(rd.d_b).epsilon(1e-4));
  for (size_t i = 0; i < rd.d_color.data.size(); ++i)
    CHECK(double(rf.d_color.data[i]) == Approx(rd.d_color.data[i]).epsilon(1e-5));
  const Image<float> ef = edge_mask(f(s.gt_color), EdgeMaskConfig::tum());
  CHECK(ef.c == 1);
}
