// Tests of the torch-compatible Adam optimisers: Gaussian map (mapping, §9.11) and pose/exposure
// vector (tracking, §8).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "rtgs/golden/adam.hpp"

using namespace rtgs::golden;

namespace {

// Hand-written reference of one torch Adam element update.
struct RefAdam {
  double m = 0, v = 0;
  long t = 0;
  void step(double& p, double g, double lr, double b1, double b2, double eps) {
    ++t;
    m = b1 * m + (1 - b1) * g;
    v = b2 * v + (1 - b2) * g * g;
    const double mhat_scale = lr / (1 - std::pow(b1, double(t)));
    const double denom = std::sqrt(v) / std::sqrt(1 - std::pow(b2, double(t))) + eps;
    p -= mhat_scale * m / denom;
  }
};

GaussianMap<double> random_map(size_t n, int degree, bool iso, std::mt19937& r) {
  std::uniform_real_distribution<double> u(-1, 1);
  GaussianMap<double> m;
  m.sh_degree = degree;
  m.isotropic = iso;
  m.resize(n);
  for (ParamGroup g : kAllGroups)
    for (double& v : m.group(g)) v = u(r);
  return m;
}

}  // namespace

TEST_CASE("adam: GaussianAdam matches a hand-written torch Adam reference", "[adam]") {
  std::mt19937 r(1);
  GaussianMap<double> p = random_map(5, 1, false, r);
  GaussianMap<double> p0 = p;
  AdamConfig cfg;
  GaussianAdam<double> opt(cfg);
  CHECK_FALSE(opt.initialized());
  CHECK(opt.lr(ParamGroup::xyz) == 9.6e-4);
  CHECK(opt.lr(ParamGroup::f_dc) == 0.0025);
  CHECK(opt.lr(ParamGroup::f_rest) == 1.25e-4);
  CHECK(opt.lr(ParamGroup::opacity) == 0.05);
  CHECK(opt.lr(ParamGroup::scaling) == 0.006);
  CHECK(opt.lr(ParamGroup::rotation) == 0.001);
  CHECK(cfg.eps == 1e-15);

  std::vector<std::vector<RefAdam>> ref(6);
  for (ParamGroup g : kAllGroups) ref[size_t(g)].resize(p.group(g).size());
  std::normal_distribution<double> nd(0, 0.3);
  for (int it = 0; it < 6; ++it) {
    GaussianMap<double> g = p.zeros_like();
    for (ParamGroup pg : kAllGroups)
      for (double& v : g.group(pg)) v = nd(r);
    g.opacity[2] = 0.0;  // zero gradient: torch still counts the step
    opt.step(p, g);
    for (ParamGroup pg : kAllGroups)
      for (size_t i = 0; i < p0.group(pg).size(); ++i)
        ref[size_t(pg)][i].step(p0.group(pg)[i], g.group(pg)[i], cfg.lr(pg), 0.9, 0.999, 1e-15);
  }
  for (ParamGroup pg : kAllGroups) {
    CHECK(opt.step_count(pg) == 6);
    for (size_t i = 0; i < p.group(pg).size(); ++i) {
      INFO(group_name(pg) << "[" << i << "]");
      CHECK(p.group(pg)[i] == Approx(p0.group(pg)[i]).epsilon(1e-13));
      CHECK(opt.exp_avg().group(pg)[i] == Approx(ref[size_t(pg)][i].m).epsilon(1e-13));
      CHECK(opt.exp_avg_sq().group(pg)[i] == Approx(ref[size_t(pg)][i].v).epsilon(1e-13));
    }
  }
}

TEST_CASE("adam: first step moves every parameter by lr * sign(grad)", "[adam]") {
  std::mt19937 r(2);
  GaussianMap<float> p = random_map(4, 0, true, r).cast<float>();
  const GaussianMap<float> before = p;
  GaussianMap<float> g = p.zeros_like();
  for (ParamGroup pg : kAllGroups)
    for (size_t i = 0; i < g.group(pg).size(); ++i) g.group(pg)[i] = (i % 2 ? 0.7f : -0.002f);
  GaussianAdam<float> opt(p, AdamConfig{});
  opt.step(p, g);
  for (ParamGroup pg : kAllGroups)
    for (size_t i = 0; i < p.group(pg).size(); ++i) {
      const double d = double(p.group(pg)[i]) - double(before.group(pg)[i]);
      CHECK(d == Approx(-opt.lr(pg) * (i % 2 ? 1.0 : -1.0)).epsilon(1e-3));
    }
}

TEST_CASE("adam: compact keeps survivors' moments, append adds zero moments", "[adam]") {
  std::mt19937 r(3);
  GaussianMap<double> p = random_map(6, 3, false, r);
  GaussianAdam<double> opt(p, AdamConfig{});
  std::normal_distribution<double> nd(0, 1);
  GaussianMap<double> g = p.zeros_like();
  for (int it = 0; it < 3; ++it) {
    for (ParamGroup pg : kAllGroups)
      for (double& v : g.group(pg)) v = nd(r);
    opt.step(p, g);
  }
  const GaussianMap<double> m_before = opt.exp_avg(), v_before = opt.exp_avg_sq();
  const std::vector<uint8_t> keep = {1, 0, 1, 1, 0, 1};
  const std::vector<size_t> survivors = {0, 2, 3, 5};
  opt.compact(keep);
  p.compact(keep);
  REQUIRE(opt.size() == 4);
  for (ParamGroup pg : kAllGroups) {
    const size_t st = size_t(p.stride(pg));
    for (size_t o = 0; o < survivors.size(); ++o)
      for (size_t k = 0; k < st; ++k) {
        CHECK(opt.exp_avg().group(pg)[o * st + k] == m_before.group(pg)[survivors[o] * st + k]);
        CHECK(opt.exp_avg_sq().group(pg)[o * st + k] == v_before.group(pg)[survivors[o] * st + k]);
      }
    CHECK(opt.step_count(pg) == 3);  // torch keeps "step" when tensors are replaced
  }
  GaussianMap<double> extra = random_map(2, 3, false, r);
  p.append(extra);
  opt.append(2);
  REQUIRE(opt.size() == 6);
  for (ParamGroup pg : kAllGroups)
    for (size_t i = 4 * size_t(p.stride(pg)); i < opt.exp_avg().group(pg).size(); ++i) {
      CHECK(opt.exp_avg().group(pg)[i] == 0.0);
      CHECK(opt.exp_avg_sq().group(pg)[i] == 0.0);
    }
  // The next step of an appended Gaussian uses zero moments but the group's step counter 4.
  GaussianMap<double> g2 = p.zeros_like();
  for (ParamGroup pg : kAllGroups)
    for (double& v : g2.group(pg)) v = nd(r);
  const double x_new = p.xyz[5 * 3 + 1];
  opt.step(p, g2);
  RefAdam ra;
  ra.t = 3;
  double x_ref = x_new;
  ra.step(x_ref, g2.xyz[5 * 3 + 1], 9.6e-4, 0.9, 0.999, 1e-15);
  CHECK(p.xyz[5 * 3 + 1] == Approx(x_ref).epsilon(1e-14));

  SECTION("a map whose size differs from the state is rejected") {
    GaussianMap<double> p3 = p;
    p3.compact({1, 1, 1, 1, 1, 0});
    CHECK_THROWS_AS(opt.step(p3, p3.zeros_like()), std::invalid_argument);
    GaussianMap<double> iso = random_map(6, 3, true, r);
    CHECK_THROWS_AS(opt.step(iso, iso.zeros_like()), std::invalid_argument);
  }
}

TEST_CASE("adam: reset_moments zeroes one group and keeps the step counter", "[adam]") {
  std::mt19937 r(4);
  GaussianMap<double> p = random_map(3, 0, false, r);
  GaussianAdam<double> opt;
  GaussianMap<double> g = p.zeros_like();
  for (ParamGroup pg : kAllGroups)
    for (double& v : g.group(pg)) v = 0.5;
  opt.step(p, g);  // lazy state creation
  opt.step(p, g);
  opt.reset_moments(ParamGroup::opacity);
  for (double v : opt.exp_avg().opacity) CHECK(v == 0.0);
  for (double v : opt.exp_avg_sq().opacity) CHECK(v == 0.0);
  CHECK(opt.exp_avg().xyz[0] != 0.0);
  CHECK(opt.step_count(ParamGroup::opacity) == 2);
  // Next opacity step: zero moments, bias correction of step 3.
  double ref = p.opacity[1];
  RefAdam ra;
  ra.t = 2;
  ra.step(ref, 0.5, 0.05, 0.9, 0.999, 1e-15);
  opt.step(p, g);
  CHECK(p.opacity[1] == Approx(ref).epsilon(1e-14));

  SECTION("step_group steps one group only") {
    opt.step_group(ParamGroup::rotation, p, g);
    CHECK(opt.step_count(ParamGroup::rotation) == 4);
    CHECK(opt.step_count(ParamGroup::xyz) == 3);
  }
}

TEST_CASE("adam: before the first step compact/append are no-ops (lazy torch state)", "[adam]") {
  std::mt19937 r(5);
  GaussianMap<double> p = random_map(3, 0, false, r);
  GaussianAdam<double> opt;
  opt.append(4);
  opt.compact({1, 0, 1});
  CHECK_FALSE(opt.initialized());
  p.append(random_map(2, 0, false, r));
  GaussianMap<double> g = p.zeros_like();
  opt.step(p, g);
  CHECK(opt.initialized());
  CHECK(opt.size() == 5);
}

TEST_CASE("adam: position lr schedule is the 3DGS exp-log interpolation", "[adam]") {
  AdamConfig cfg;
  CHECK(position_lr(cfg, 0) == Approx(9.6e-4).epsilon(1e-14));
  CHECK(position_lr(cfg, 30000) == Approx(9.6e-6).epsilon(1e-14));
  CHECK(position_lr(cfg, 15000) == Approx(9.6e-5).epsilon(1e-12));  // geometric mean
  CHECK(position_lr(cfg, 7500) == Approx(std::exp(0.75 * std::log(9.6e-4) + 0.25 * std::log(9.6e-6))).epsilon(1e-14));
  CHECK(position_lr(cfg, 100000) == Approx(9.6e-6).epsilon(1e-14));
  CHECK(position_lr(cfg, -1) == 0.0);
  CHECK(expon_lr(5, 0.0, 0.0, 100) == 0.0);
  // With a delay: delay_mult at step 0, full lr after delay_steps.
  CHECK(expon_lr(0, 1e-3, 1e-5, 1000, 100, 0.01) == Approx(1e-5).epsilon(1e-12));
  CHECK(expon_lr(100, 1e-3, 1e-5, 1000, 100, 0.01) == Approx(std::exp(0.9 * std::log(1e-3) + 0.1 * std::log(1e-5))));
  GaussianAdam<float> opt;
  CHECK(opt.update_position_lr(15000) == Approx(9.6e-5));
  CHECK(opt.lr(ParamGroup::xyz) == Approx(9.6e-5));
  CHECK(opt.lr(ParamGroup::f_dc) == 0.0025);
}

TEST_CASE("adam: VectorAdam matches torch for tracking with per-iteration parameter reset", "[adam]") {
  const std::vector<double> lrs = pose_exposure_lrs();
  REQUIRE(lrs.size() == kPoseExposureSize);
  CHECK(lrs[kTauRho] == 0.001);
  CHECK(lrs[kTauTheta + 2] == 0.003);
  CHECK(lrs[kExposureA] == 0.01);
  CHECK(lrs[kExposureB] == 0.01);
  CHECK(mapping_pose_exposure_lrs()[kTauRho] == 0.0005);
  CHECK(mapping_pose_exposure_lrs()[kTauTheta] == 0.0015);

  VectorAdam<double> opt(lrs);
  std::vector<RefAdam> ref(8);
  std::vector<double> p(8, 0.0), pref(8, 0.0);
  std::mt19937 r(6);
  std::normal_distribution<double> nd(0, 1e-2);
  for (int it = 0; it < 5; ++it) {
    std::vector<double> g(8);
    for (double& v : g) v = nd(r);
    opt.step(p, g);
    for (size_t i = 0; i < 8; ++i) {
      ref[i].step(pref[i], g[i], lrs[i], 0.9, 0.999, 1e-8);
      CHECK(p[i] == Approx(pref[i]).epsilon(1e-13));
    }
    // update_pose: tau (first 6) is consumed and zeroed; moments persist. a, b are kept.
    for (size_t i = 0; i < 6; ++i) p[i] = pref[i] = 0.0;
  }
  for (size_t i = 0; i < 8; ++i) {
    CHECK(opt.exp_avg()[i] == Approx(ref[i].m).epsilon(1e-13));
    CHECK(opt.exp_avg_sq()[i] == Approx(ref[i].v).epsilon(1e-13));
    CHECK(opt.step_count(i) == 5);
  }
  SECTION("inactive elements are skipped like torch params without grad") {
    std::vector<double> g(8, 0.1);
    std::vector<uint8_t> act(8, 1);
    act[7] = 0;
    const double b_before = p[7];
    opt.step(p, g, act);
    CHECK(p[7] == b_before);
    CHECK(opt.step_count(7) == 5);
    CHECK(opt.step_count(6) == 6);
  }
  SECTION("reset gives a fresh optimiser; sizes are checked") {
    opt.reset();
    CHECK(opt.step_count(0) == 0);
    CHECK(opt.exp_avg()[3] == 0.0);
    std::vector<double> small(3);
    CHECK_THROWS_AS(opt.step(small, small), std::invalid_argument);
  }
  SECTION("float instantiation") {
    VectorAdam<float> of(lrs);
    std::vector<float> pf(8, 0.0f), gf(8, 0.25f);
    of.step(pf, gf);
    CHECK(double(pf[kTauTheta]) == Approx(-0.003).epsilon(1e-5));
  }
}
