// Tests of the camera-pose gradient of Step 5 (preprocessing BP, math doc §8): finite
// differences of render(Exp(tau) T_cw) in double, WP parity switch, per-Gaussian contributions.
#include <catch2/catch.hpp>

#include "raster_test_util.hpp"

using namespace rtgs::golden;
using namespace rtgs::golden::test;

namespace {

FdReport fd_pose(const Scene<double>& sc, const RasterSettings& s, const LossWeights& w, Vec6<double>* an_out = nullptr) {
  const FullGrads an = analytic(sc.map, sc.cam, s, w);
  if (an_out) *an_out = an.g3.pose;
  Signature base;
  eval_loss(sc.map, sc.cam, s, w, &base);
  const Mat4<double> T0 = sc.cam.T_cw();
  FdReport rep;
  for (int k = 0; k < 6; ++k) {
    auto eval = [&](double x, Signature* sg) {
      Vec6<double> tau = Vec6<double>::Zero();
      tau[k] = x;
      Camera<double> c = sc.cam;
      c.set_T_cw(se3_exp(tau) * T0);
      return eval_loss(sc.map, c, s, w, sg);
    };
    double fd;
    if (!central_diff(eval, 0.0, 1e-7, base, fd)) { ++rep.skipped; continue; }
    fd_record(rep, (k < 3 ? "rho[" : "theta[") + std::to_string(k % 3) + "]", fd, an.g3.pose[k]);
  }
  return rep;
}

void report(const FdReport& rep, const std::string& what) {
  INFO(what << ": checked " << rep.checked << ", skipped " << rep.skipped << ", worst rel " << rep.worst_rel
            << " (" << rep.worst << ")");
  for (const auto& f : rep.failures) UNSCOPED_INFO(f);
  CHECK(rep.failed == 0);
  CHECK(rep.skipped == 0);
}

}  // namespace

TEST_CASE("pose gradient: finite differences, SH degree 0 and 3, with FoV-clamped Gaussians",
          "[golden][pose][fd]") {
  int scenes = 0;
  for (int deg : {0, 3}) {
    for (uint64_t seed : {1u, 2u, 3u}) {
      SceneOptions so;
      so.n = 14;
      so.sh_degree = deg;
      so.n_clamped_fov = 2;
      so.n_clamped_rgb = 1;
      const Scene<double> sc = make_scene(500 + 10 * uint64_t(deg) + seed, so);
      const LossWeights w = make_weights(seed, so.width, so.height, seed == 3);
      report(fd_pose(sc, exact_settings(), w), "pose, degree " + std::to_string(deg) + ", seed " + std::to_string(seed));
      ++scenes;
    }
  }
  CHECK(scenes == 6);
}

TEST_CASE("pose gradient: isotropic map, exact FoV clamp vs GD clamp", "[golden][pose][fd]") {
  SceneOptions so;
  so.n = 10;
  so.isotropic = true;
  so.n_clamped_fov = 4;
  const Scene<double> sc = make_scene(600, so);
  const LossWeights w = make_weights(600, so.width, so.height);
  Vec6<double> exact;
  report(fd_pose(sc, exact_settings(), w, &exact), "pose, isotropic, clamped");
  // GD's partial clamp derivative changes the answer when Gaussians are clamped.
  RasterSettings gd = exact_settings();
  gd.parity_gd_fov_clamp_grad = true;
  const FullGrads g = analytic(sc.map, sc.cam, gd, w);
  CHECK((g.g3.pose - exact).norm() > 1e-9 * exact.norm());
}

TEST_CASE("pose gradient: WP parity switch reproduces the documented approximations", "[golden][pose]") {
  SceneOptions so;
  so.n = 12;
  so.sh_degree = 1;
  so.n_clamped_fov = 2;
  const Scene<double> sc = make_scene(700, so);
  const LossWeights w = make_weights(700, so.width, so.height);
  RasterSettings ex = exact_settings();
  ex.sh_degree = 0;  // SH path inactive: WP differences come from paths 1 and 2 only
  RasterSettings wp = ex;
  wp.parity_wp_pose = true;
  const FullGrads a = analytic(sc.map, sc.cam, ex, w, true);
  const FullGrads b = analytic(sc.map, sc.cam, wp, w, true);
  // Parameter gradients are unaffected by the pose switch.
  for (ParamGroup grp : kAllGroups) CHECK(a.g3.grads.group(grp) == b.g3.grads.group(grp));
  // Reconstruct WP's per-Gaussian result from the exact one and the documented formulas.
  const Camera<double>& cam = sc.cam;
  const double limx = 1.3 * cam.width / (2 * cam.fx), limy = 1.3 * cam.height / (2 * cam.fy);
  double maxdiff = 0, scale = 0;
  for (size_t i = 0; i < sc.map.size(); ++i) {
    if (!a.r.proj.visible(i)) continue;
    const Vec3<double> p = cam.R * sc.map.mean(i) + cam.t;
    const double du = a.g2.mean2d[2 * i], dv = a.g2.mean2d[2 * i + 1];
    Vec3<double> extra(0, 0, -(du * (cam.cx - 0.5 * cam.width) + dv * (cam.cy - 0.5 * cam.height)) / p.z());
    Vec6<double> expect = a.g3.pose_per_gaussian[i];
    for (int k = 0; k < 3; ++k) expect[k] += extra[k];
    const Vec3<double> th = p.cross(extra);
    for (int k = 0; k < 3; ++k) expect[3 + k] += th[k];
    // Path 2: the J-path camera-space gradient g_J crossed with (p' - p) instead of p.
    const double xc = std::min(limx, std::max(-limx, p.x() / p.z())) * p.z();
    const double yc = std::min(limy, std::max(-limy, p.y() / p.z())) * p.z();
    const bool clamped = std::abs(xc - p.x()) > 1e-12 || std::abs(yc - p.y()) > 1e-12;
    if (!clamped) {
      maxdiff = std::max(maxdiff, (b.g3.pose_per_gaussian[i] - expect).norm());
      scale = std::max(scale, expect.norm());
    } else {
      CHECK((b.g3.pose_per_gaussian[i] - expect).norm() > 0);
    }
  }
  CHECK(maxdiff <= 1e-12 * std::max(1.0, scale));
  CHECK((a.g3.pose - b.g3.pose).norm() > 0);

  // Path 5 (SH direction): WP adds -dL/dmu(SH) to rho only; the exact term R dL/dmu(SH).
  RasterSettings ex1 = exact_settings(), wp1 = exact_settings();
  wp1.parity_wp_pose = true;
  const LossWeights w1 = make_weights(701, so.width, so.height);
  report(fd_pose(sc, ex1, w1), "pose, degree 1 exact");
  const FullGrads c = analytic(sc.map, sc.cam, wp1, w1);
  const FullGrads d = analytic(sc.map, sc.cam, ex1, w1);
  CHECK((c.g3.pose - d.g3.pose).norm() > 0);
}

TEST_CASE("pose gradient: MonoGS preset differs from exact only by small amounts", "[golden][pose]") {
  SceneOptions so;
  so.n = 20;
  const Scene<double> sc = make_scene(800, so);
  const LossWeights w = make_weights(800, so.width, so.height);
  const FullGrads a = analytic(sc.map, sc.cam, exact_settings(), w);
  RasterSettings mg = RasterSettings::monogs();
  mg.bg[0] = 0.2; mg.bg[1] = 0.5; mg.bg[2] = 0.7;
  const FullGrads b = analytic(sc.map, sc.cam, mg, w);
  const double rel = (a.g3.pose - b.g3.pose).norm() / a.g3.pose.norm();
  CHECK(rel > 0);
  CHECK(rel < 0.05);  // principal point offset of ~2 px over 64 px: a few percent at most
}
