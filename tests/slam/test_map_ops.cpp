// Gaussian insertion, exact 3-NN, densification and the FunctionalBackend mapping iteration.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "rtgs/golden/rasterizer.hpp"
#include "rtgs/slam/functional_backend.hpp"
#include "rtgs/slam/map_ops.hpp"

using namespace rtgs;
using Vec3f = golden::Vec3<float>;

TEST_CASE("knn_mean_sq_dist is exact (k-d tree vs brute force)", "[map_ops]") {
  slam::Rng rng(7);
  std::vector<Vec3f> pts(700);
  for (auto& p : pts) p = Vec3f(float(rng.uniform()), float(rng.uniform()), float(rng.uniform() * 0.01));
  pts[5] = pts[6];  // a duplicate
  const auto d = slam::knn_mean_sq_dist(pts, 3);
  for (size_t i = 0; i < pts.size(); ++i) {
    std::vector<float> all;
    for (size_t j = 0; j < pts.size(); ++j)
      if (j != i) all.push_back((pts[j] - pts[i]).squaredNorm());
    std::sort(all.begin(), all.end());
    const float ref = float((double(all[0]) + double(all[1]) + double(all[2])) / 3.0);
    REQUIRE(d[i] == Approx(ref).margin(1e-12));
  }
  CHECK(slam::knn_mean_sq_dist({Vec3f(0, 0, 0), Vec3f(1, 0, 0)}, 3)[0] == Approx(1.0f));
}

TEST_CASE("gaussians_from_rgbd: back-projection, subsample, colour, scale", "[map_ops]") {
  golden::Image<float> rgb(8, 6, 3, 0.5f), depth(8, 6, 1, 2.0f);
  depth.at(0, 0, 0) = 0.0f;  // invalid
  golden::Camera<float> cam;
  cam.width = 8;
  cam.height = 6;
  cam.fx = cam.fy = 10;
  cam.cx = 3.5f;
  cam.cy = 2.5f;
  cam.t = Vec3f(0, 0, 1);  // world -> camera: p_C = p_W + (0, 0, 1)
  slam::InsertionParams ip;
  ip.downsample = 1;
  slam::Rng rng(1);
  const auto g = slam::gaussians_from_rgbd(rgb, depth, cam, 0.0f, 0.0f, ip, rng);
  REQUIRE(g.size() == 47);
  // First kept pixel is (1, 0): p_C = ((1 - 3.5) * 2 / 10, (0 - 2.5) * 2 / 10, 2), p_W = p_C - t.
  CHECK(g.xyz[0] == Approx(-0.5f));
  CHECK(g.xyz[1] == Approx(-0.5f));
  CHECK(g.xyz[2] == Approx(1.0f));
  CHECK(g.f_dc[0] == Approx((127.0f / 255.0f - 0.5f) / float(golden::kSH_C0)));  // 0.5 * 255 -> 127
  CHECK(g.rotation[0] == 1.0f);
  CHECK(g.opacity[0] == 0.0f);
  // Neighbour spacing 0.2 m: d2 = 0.04, point size min(0.05, 0.01 * median depth 2) = 0.02.
  const size_t mid = 20;
  CHECK(g.scaling[3 * mid] == Approx(std::log(std::sqrt(0.04f * 0.02f))).epsilon(1e-4));
  ip.downsample = 4;
  const auto h = slam::gaussians_from_rgbd(rgb, depth, cam, 0.0f, 0.0f, ip, rng);
  CHECK(h.size() == 47 / 4);
}

TEST_CASE("densify_and_prune: clone, split, opacity prune, Adam and origin consistent", "[map_ops]") {
  golden::GaussianMap<float> m;
  m.resize(4);
  for (size_t i = 0; i < 4; ++i) {
    m.xyz[3 * i] = float(i);
    m.rotation[4 * i] = 1;
    m.opacity[i] = 2.0f;  // o = 0.88
    for (int a = 0; a < 3; ++a) m.scaling[3 * i + size_t(a)] = std::log(0.01f);
  }
  m.scaling[3 * 2] = std::log(0.5f);  // big: splits
  m.opacity[3] = -6.0f;               // transparent: pruned
  golden::GaussianAdam<float> adam(m, golden::AdamConfig{});
  slam::DensifyStats st;
  st.reset(4);
  st.grad_accum = {0.001f, 0.0f, 0.001f, 0.0f};
  st.denom = {1, 1, 1, 1};
  slam::DensifyParams dp;
  dp.min_opacity = 0.005;
  dp.extent = 6.0;  // dense threshold 0.06
  slam::Rng rng(3);
  const auto r = slam::densify_and_prune(m, adam, st, dp, rng);
  CHECK(r.cloned == 1);
  CHECK(r.split == 1);
  CHECK(r.pruned == 1);
  // Result: originals 0, 1, clone of 0, two children of 2 (3 pruned, 2 removed as parent).
  REQUIRE(m.size() == 5);
  CHECK(r.origin == std::vector<int64_t>{0, 1, -1, -1, -1});
  CHECK(adam.size() == 5);
  CHECK(st.size() == 5);
  CHECK(m.xyz[3 * 2] == 0.0f);  // the clone
  CHECK(m.scale(3)[0] == Approx(0.5f / 1.6f));
  CHECK(std::fabs(m.xyz[3 * 3] - 2.0f) < 3.0f);
}

TEST_CASE("FunctionalBackend::map_iteration: one Adam step, statistics, per-view outputs", "[map_ops]") {
  golden::Image<float> rgb(32, 24, 3, 0.6f), depth(32, 24, 1, 2.0f);
  golden::Camera<float> cam;
  cam.width = 32;
  cam.height = 24;
  cam.fx = cam.fy = 30;
  cam.cx = 15.5f;
  cam.cy = 11.5f;
  slam::InsertionParams ip;
  ip.downsample = 4;
  slam::Rng rng(2);
  auto map = slam::gaussians_from_rgbd(rgb, depth, cam, 0.0f, 0.0f, ip, rng);
  golden::GaussianAdam<float> adam(golden::AdamConfig{});
  golden::Observation<float> obs;
  obs.color = golden::Image<float>(32, 24, 3, 0.3f);
  obs.depth = depth;
  slam::FunctionalBackend be(2);
  slam::MapRequest req;
  req.map = &map;
  req.adam = &adam;
  slam::MapView v;
  v.cam = cam;
  v.obs = &obs;
  v.want_pose_grad = true;
  req.views = {v, v};
  req.iteration = 10;
  const auto before = map;
  const auto r = be.map_iteration(req);
  CHECK(r.loss > 0);
  REQUIRE(r.visibility.size() == 2);
  CHECK(r.visibility[0] == r.visibility[1]);
  CHECK(adam.step_count(golden::ParamGroup::xyz) == 1);
  CHECK(adam.lr(golden::ParamGroup::xyz) == Approx(golden::position_lr(adam.config(), 10)));
  size_t seen = 0;
  for (auto s : r.seen) seen += s;
  CHECK(seen > 0);
  CHECK(map.f_dc != before.f_dc);  // colour moved towards the darker target
  CHECK(r.exp_grad_a[0] != 0.0f);
}
