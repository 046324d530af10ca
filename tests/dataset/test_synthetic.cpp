// Tests of the built-in synthetic scene: determinism, exact depth, trajectory, textures, Sequence view.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "dataset_test_util.hpp"
#include "rtgs/dataset/synthetic.hpp"
#include "rtgs/golden/se3.hpp"

using namespace rtgs::dataset;
using rtgs::dataset::test::error_of;
using rtgs::golden::Image;
using Catch::Contains;

namespace {
Vec3d centre_of(const Mat4d& T) { return -T.block<3, 3>(0, 0).transpose() * T.block<3, 1>(0, 3); }
}  // namespace

TEST_CASE("dataset synthetic: intrinsics scale with the image width", "[dataset][synthetic]") {
  const Intrinsics a = synthetic_intrinsics(320, 240);
  CHECK(a.fx == 256.0);
  CHECK(a.fy == 256.0);
  CHECK(a.cx == 159.5);
  CHECK(a.cy == 119.5);
  CHECK(a.width == 320);
  CHECK(a.height == 240);
  const Intrinsics b = synthetic_intrinsics(37, 23);
  CHECK(b.fx == Approx(29.6));
  CHECK(b.cx == 18.0);
  CHECK(b.cy == 11.0);
}

TEST_CASE("dataset synthetic: rendering is deterministic and depends on the seed", "[dataset][synthetic]") {
  SceneParams p;
  p.width = 48;
  p.height = 36;
  SyntheticScene s1(p), s2(p);
  Image<float> c1, d1, c2, d2;
  s1.render_frame(3, &c1, &d1);
  s2.render_frame(3, &c2, &d2);
  CHECK(c1.data == c2.data);
  CHECK(d1.data == d2.data);
  CHECK(s1.pose(3) == s2.pose(3));
  p.seed = 2;
  SyntheticScene s3(p);
  Image<float> c3;
  s3.render_frame(3, &c3, nullptr);
  CHECK(c3.data != c1.data);
  CHECK(s3.pose(3) != s1.pose(3));
  // Any size works; values are in range.
  p.width = 7;
  p.height = 5;
  SyntheticScene s4(p);
  Image<float> c4, d4;
  s4.render_frame(0, &c4, &d4);
  CHECK(c4.w == 7);
  CHECK(c4.h == 5);
  CHECK(c4.c == 3);
  CHECK(d4.c == 1);
  for (float v : c4.data) CHECK((v >= 0.0f && v <= 1.0f));
  for (float v : d4.data) CHECK(v > 0.1f);
}

TEST_CASE("dataset synthetic: depth is the exact camera-frame z", "[dataset][synthetic]") {
  SyntheticScene scene;
  // A camera 1.5 m above the floor far from the objects, looking straight down: every pixel sees
  // the floor at depth 1.5 exactly.
  rtgs::golden::Camera<double> cam;
  cam.width = 40;
  cam.height = 30;
  cam.fx = cam.fy = 60;
  cam.cx = 19.5;
  cam.cy = 14.5;
  rtgs::golden::Mat3<double> R_wc;  // columns: camera x = world x, y = world −y, z = world −z
  R_wc << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Vec3d c(-2.0, 2.0, 1.5);
  cam.R = R_wc.transpose();
  cam.t = -cam.R * c;
  Image<float> depth;
  scene.render(cam, nullptr, &depth);
  for (float z : depth.data) REQUIRE(z == Approx(1.5).margin(1e-6));

  // Along the trajectory, every back-projected depth pixel lies inside the room and a good share
  // lies exactly on the floor plane z = 0 or a wall.
  SceneParams p;
  p.width = 64;
  p.height = 48;
  SyntheticScene s(p);
  const Intrinsics in = s.intrinsics();
  for (int f : {0, 25}) {
    s.render_frame(f, nullptr, &depth);
    const Mat4d T = s.pose(f);
    const rtgs::golden::Mat3<double> Rwc = T.block<3, 3>(0, 0).transpose();
    const Vec3d cc = centre_of(T);
    size_t on_boundary = 0;
    for (int y = 0; y < in.height; ++y)
      for (int x = 0; x < in.width; ++x) {
        const double z = depth.at(0, y, x);
        REQUIRE(z > 0.2);
        const Vec3d pw = cc + Rwc * Vec3d((x - in.cx) / in.fx * z, (y - in.cy) / in.fy * z, z);
        REQUIRE(pw.x() > -3.0 - 1e-4);
        REQUIRE(pw.x() < 3.0 + 1e-4);
        REQUIRE(pw.y() > -3.0 - 1e-4);
        REQUIRE(pw.y() < 3.0 + 1e-4);
        REQUIRE(pw.z() > -1e-4);
        REQUIRE(pw.z() < 2.6 + 1e-4);
        if (std::abs(pw.z()) < 1e-4 || std::abs(std::abs(pw.x()) - 3) < 1e-4 || std::abs(std::abs(pw.y()) - 3) < 1e-4)
          ++on_boundary;
      }
    CHECK(on_boundary > size_t(in.width * in.height) / 4);
  }
}

TEST_CASE("dataset synthetic: trajectory is smooth, hand-held-like and looks into the room", "[dataset][synthetic]") {
  for (uint64_t seed : {1u, 5u}) {
    SceneParams p;
    p.seed = seed;
    SyntheticScene s(p);
    double sum_t = 0, sum_r = 0, max_t = 0, max_r = 0;
    const int n = 600;
    for (int i = 0; i < n; ++i) {
      const Mat4d T = s.pose(i);
      const Vec3d c = centre_of(T);
      REQUIRE(std::abs(c.x()) < 2.2);
      REQUIRE(std::abs(c.y()) < 2.2);
      REQUIRE(c.z() > 1.2);
      REQUIRE(c.z() < 1.7);
      // Optical axis (third row of R) points towards the room centre and downwards.
      const Vec3d axis = T.block<1, 3>(2, 0).transpose();
      REQUIRE(axis.dot((Vec3d(0, 0, 0.8) - c).normalized()) > 0.95);
      const Mat4d Tr = rtgs::golden::se3_inverse<double>(T);
      CHECK((T * Tr - Mat4d::Identity()).norm() < 1e-12);
      if (i == 0) continue;
      const Mat4d P = s.pose(i - 1);
      const double dt = (c - centre_of(P)).norm();
      const rtgs::golden::Mat3<double> dR = T.block<3, 3>(0, 0) * P.block<3, 3>(0, 0).transpose();
      const double dr = rtgs::golden::so3_log<double>(dR).norm() * 180.0 / M_PI;
      sum_t += dt;
      sum_r += dr;
      max_t = std::max(max_t, dt);
      max_r = std::max(max_r, dr);
    }
    CAPTURE(seed, sum_t / (n - 1), max_t, sum_r / (n - 1), max_r);
    CHECK(sum_t / (n - 1) > 0.005);
    CHECK(sum_t / (n - 1) < 0.015);
    CHECK(max_t < 0.02);
    CHECK(sum_r / (n - 1) > 0.3);
    CHECK(sum_r / (n - 1) < 0.8);
    CHECK(max_r < 1.2);
  }
}

TEST_CASE("dataset synthetic: textures have gradients almost everywhere", "[dataset][synthetic]") {
  SceneParams p;
  p.width = 160;
  p.height = 120;
  SyntheticScene s(p);
  Image<float> rgb;
  s.render_frame(10, &rgb, nullptr);
  // Gray-level Scharr magnitude (as the MonoGS edge mask, §9.4.1) on the interior.
  auto gray = [&](int x, int y) { return (rgb.at(0, y, x) + rgb.at(1, y, x) + rgb.at(2, y, x)) / 3.0; };
  std::vector<double> mag;
  double mean = 0, var = 0;
  for (int y = 1; y + 1 < rgb.h; ++y)
    for (int x = 1; x + 1 < rgb.w; ++x) {
      const double gv = (3 * gray(x - 1, y - 1) + 10 * gray(x, y - 1) + 3 * gray(x + 1, y - 1) -
                         3 * gray(x - 1, y + 1) - 10 * gray(x, y + 1) - 3 * gray(x + 1, y + 1)) / 32.0;
      const double gh = (3 * gray(x - 1, y - 1) + 10 * gray(x - 1, y) + 3 * gray(x - 1, y + 1) -
                         3 * gray(x + 1, y - 1) - 10 * gray(x + 1, y) - 3 * gray(x + 1, y + 1)) / 32.0;
      mag.push_back(std::sqrt(gv * gv + gh * gh));
      mean += gray(x, y);
    }
  mean /= double(mag.size());
  for (int y = 1; y + 1 < rgb.h; ++y)
    for (int x = 1; x + 1 < rgb.w; ++x) var += (gray(x, y) - mean) * (gray(x, y) - mean);
  var /= double(mag.size());
  const size_t textured = size_t(std::count_if(mag.begin(), mag.end(), [](double g) { return g > 1e-3; }));
  CAPTURE(textured, mag.size(), std::sqrt(var));
  CHECK(double(textured) > 0.97 * double(mag.size()));
  CHECK(std::sqrt(var) > 0.08);
  // Colour, not gray: the channels differ.
  double chroma = 0;
  for (size_t i = 0; i < rgb.pixels(); ++i) chroma += std::abs(rgb.data[i] - rgb.data[i + 2 * rgb.pixels()]);
  CHECK(chroma / double(rgb.pixels()) > 0.05);
  // Anti-aliasing actually filters: the 1-ray image differs from the default one but not much.
  p.antialias = 0;
  SyntheticScene s0(p);
  Image<float> raw;
  s0.render_frame(10, &raw, nullptr);
  double diff = 0;
  for (size_t i = 0; i < raw.data.size(); ++i) diff += std::abs(raw.data[i] - rgb.data[i]);
  diff /= double(raw.data.size());
  CHECK(diff > 1e-3);
  CHECK(diff < 0.05);
}

TEST_CASE("dataset synthetic: rendering a 320x240 frame is fast", "[dataset][synthetic]") {
  SyntheticScene s;
  Image<float> rgb, depth;
  double best = 1e9;
  for (int i = 0; i < 3; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    s.render_frame(i, &rgb, &depth);
    best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  CAPTURE(best);
  // The target is well under 50 ms (≈ 16 ms measured, Release); the bound is loose because the
  // test machine may be shared, and Debug builds are slower.
#ifdef NDEBUG
  CHECK(best < 150.0);
#else
  CHECK(best < 1500.0);
#endif
}

TEST_CASE("dataset synthetic: in-memory sequence renders frames on demand", "[dataset][synthetic]") {
  SceneParams p;
  p.frames = 12;
  p.width = 32;
  p.height = 24;
  p.seed = 3;
  const Sequence seq = make_synthetic_sequence(p);
  CHECK(seq.size() == 12);
  CHECK(seq.format() == Format::synthetic);
  CHECK(seq.name() == "synthetic-seed3");
  CHECK(seq.has_ground_truth());
  CHECK(seq.intrinsics().fx == Approx(25.6));
  const SyntheticScene scene(p);
  const Frame f = seq.load(7);
  CHECK(f.index == 7);
  CHECK(f.timestamp == Approx(7.0 / 30.0));
  REQUIRE(f.T_cw.has_value());
  CHECK((*f.T_cw - scene.pose(7)).norm() < 1e-15);
  Image<float> rgb, depth;
  scene.render_frame(7, &rgb, &depth);
  CHECK(f.rgb.data == rgb.data);
  CHECK(f.depth.data == depth.data);
  const auto cam = seq.camera(7);
  CHECK((cam.T_cw() - scene.pose(7)).norm() < 1e-15);
  CHECK(seq.ground_truth().size() == 12);
  CHECK(seq.subset(3, 4).size() == 3);
  CHECK(seq.subset(0, 5).size() == 3);
  CHECK((*seq.subset(0, 5).frame_info(2).T_cw - scene.pose(10)).norm() < 1e-15);

  CHECK_THAT(error_of([&] { (void)seq.load(12); }), Contains("frame index 12 out of range") && Contains("12 frames"));
  CHECK_THAT(error_of([&] { (void)seq.frame_info(99); }), Contains("out of range"));
  CHECK_THAT(error_of([&] { (void)seq.subset(0, 0); }), Contains("stride"));
  SceneParams bad = p;
  bad.frames = 0;
  CHECK_THAT(error_of([&] { (void)make_synthetic_sequence(bad); }), Contains("empty sequence"));
  bad = p;
  bad.width = 0;
  CHECK_THAT(error_of([&] { (void)make_synthetic_sequence(bad); }), Contains("size 0x24"));
  bad = p;
  bad.antialias = -1;
  CHECK_THAT(error_of([&] { (void)SyntheticScene(bad); }), Contains("antialias"));
}
