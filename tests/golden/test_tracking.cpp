// The golden tracking iteration really tracks: from a perturbed pose, Adam on (rho, theta)
// brings the camera back to the pose the observation was rendered from.
#include <catch2/catch.hpp>

#include <random>

#include "rtgs/golden/se3.hpp"
#include "rtgs/golden/tracking.hpp"

using namespace rtgs::golden;

namespace {
GaussianMap<float> textured_wall(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  GaussianMap<float> m;
  m.resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    m.xyz[3 * i] = -1.2f + 2.4f * u(rng);
    m.xyz[3 * i + 1] = -0.9f + 1.8f * u(rng);
    m.xyz[3 * i + 2] = 2.5f + 0.5f * u(rng);
    for (int c = 0; c < 3; ++c) m.f_dc[3 * i + c] = float((u(rng) - 0.5) / kSH_C0);
    m.opacity[i] = 1.5f;
    for (int c = 0; c < 3; ++c) m.scaling[3 * i + c] = std::log(0.04f + 0.03f * u(rng));
    m.rotation[4 * i] = 1.f;
  }
  return m;
}
}  // namespace

TEST_CASE("tracking iterations recover a perturbed pose", "[tracking]") {
  auto map = textured_wall(1500, 3);
  Camera<float> cam;
  cam.width = 96;
  cam.height = 72;
  cam.fx = cam.fy = 90.f;
  cam.cx = 47.5f;
  cam.cy = 35.5f;
  RasterSettings rs;
  const Mat4<float> T_gt = Mat4<float>::Identity();
  cam.set_T_cw(T_gt);
  auto ref = render(map, cam, rs);
  Observation<float> obs{ref.fwd.color, ref.fwd.depth, {}};
  Vec6<float> delta;
  delta << 0.02f, -0.015f, 0.01f, 0.01f, -0.008f, 0.005f;
  auto st = TrackingState<float>::start(se3_exp(delta) * T_gt);
  TrackingLossConfig lc;
  lc.alpha = 0.9;
  auto err = [&](const Mat4<float>& T) { return se3_log<float>(T * se3_inverse(T_gt)).norm(); };
  const float e0 = err(st.T_cw);
  float first_loss = 0, last_loss = 0;
  for (int it = 0; it < 100 && !st.converged; ++it) {
    auto r = tracking_iteration(map, cam, obs, st, rs, lc);
    if (it == 0) first_loss = float(r.loss.loss);
    last_loss = float(r.loss.loss);
  }
  INFO("initial error " << e0 << ", final " << err(st.T_cw) << ", iterations " << st.iterations);
  CHECK(err(st.T_cw) < 0.35f * e0);  // 100 iterations at MonoGS learning rates: ~74 % measured
  CHECK(last_loss < 0.5f * first_loss);
}

TEST_CASE("pose/exposure step equals a hand-applied Adam step and Exp update", "[tracking]") {
  auto st = TrackingState<double>::start(Mat4<double>::Identity());
  Vec6<double> g;
  g << 1, -2, 3, -4, 5, -6;
  auto tau = pose_exposure_step(st, g, 0.5, -0.25, 1e-4);
  // First Adam step: -lr * sign(g) (bias-corrected m/sqrt(v) = g/|g| up to eps).
  CHECK(tau[0] == Approx(-0.001).epsilon(1e-6));
  CHECK(tau[1] == Approx(0.001).epsilon(1e-6));
  CHECK(tau[3] == Approx(0.003).epsilon(1e-6));
  CHECK(tau[5] == Approx(0.003).epsilon(1e-6));
  CHECK(st.exp_a == Approx(-0.01).epsilon(1e-6));
  CHECK(st.exp_b == Approx(0.01).epsilon(1e-6));
  CHECK((st.T_cw - se3_exp(tau)).norm() < 1e-12);
  CHECK_FALSE(st.converged);
  CHECK(st.iterations == 1);
}
