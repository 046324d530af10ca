// MonoGS keyframe rules and window management on hand-made cases.
#include <catch2/catch.hpp>

#include <vector>

#include "rtgs/slam/keyframes.hpp"

using namespace rtgs::slam;
using Mat4d = rtgs::golden::Mat4<double>;

namespace {
Mat4d at(double x, double y = 0, double z = 0) {  // camera centre (x, y, z), identity rotation
  Mat4d T = Mat4d::Identity();
  T(0, 3) = -x;
  T(1, 3) = -y;
  T(2, 3) = -z;
  return T;
}
std::vector<uint8_t> vis(size_t n, size_t from, size_t to) {
  std::vector<uint8_t> v(n, 0);
  for (size_t i = from; i < to; ++i) v[i] = 1;
  return v;
}
}  // namespace

TEST_CASE("Keyframes: IoU and overlap coefficient", "[keyframes]") {
  const auto a = vis(10, 0, 6), b = vis(10, 3, 9);
  CHECK(covisibility_iou(a, b) == Approx(3.0 / 9.0));
  CHECK(overlap_coefficient(a, b) == Approx(3.0 / 6.0));
  CHECK(covisibility_iou(a, std::vector<uint8_t>(4, 1)) == Approx(4.0 / 6.0));  // shorter = zero padded
  CHECK(covisibility_iou({}, {}) == 0.0);
  CHECK(overlap_coefficient(a, std::vector<uint8_t>(10, 0)) == 0.0);
}

TEST_CASE("Keyframes: median depth over opaque pixels", "[keyframes]") {
  rtgs::golden::Image<float> d(4, 1, 1), o(4, 1, 1);
  d.data = {1.0f, 2.0f, 3.0f, 0.0f};
  o.data = {1.0f, 1.0f, 0.5f, 1.0f};
  CHECK(median_depth(d, o) == Approx(1.0));  // {1, 2}: lower median
  CHECK(median_depth(d, {}) == Approx(2.0));  // {1, 2, 3}
}

TEST_CASE("Keyframes: MonoGS single-thread decision", "[keyframes]") {
  KeyframeParams p;  // interval 5, window 8, translation 0.08 / 0.05, overlap 0.9
  const auto v = vis(100, 0, 100);
  const auto v95 = vis(100, 5, 100);  // IoU 0.95
  const auto v50 = vis(100, 50, 100); // IoU 0.5
  const Mat4d T0 = at(0);
  SECTION("small window: check_time and IoU < overlap") {
    CHECK_FALSE(keyframe_decision(p, 4, 0, 3, at(1.0), T0, 1.0, v50, v).create);  // too early
    CHECK(keyframe_decision(p, 5, 0, 3, at(0.0), T0, 1.0, v50, v).create);        // no motion needed
    CHECK_FALSE(keyframe_decision(p, 5, 0, 3, at(1.0), T0, 1.0, v95, v).create);  // IoU too high
    const auto c = keyframe_decision(p, 5, 0, 3, at(0.3, 0.4), T0, 2.0, v50, v);
    CHECK(c.iou == Approx(0.5));
    CHECK(c.dist == Approx(0.5));
    CHECK(c.check_time);
  }
  SECTION("full window: translation rules, still gated by check_time") {
    const size_t full = 8;
    // dist 0.09 > 0.08 * md (md = 1): keyframe even with high IoU.
    CHECK(keyframe_decision(p, 5, 0, full, at(0.09), T0, 1.0, v95, v).create);
    // dist 0.06: > min translation but IoU 0.95 >= 0.9: no.
    CHECK_FALSE(keyframe_decision(p, 5, 0, full, at(0.06), T0, 1.0, v95, v).create);
    // dist 0.06 with IoU 0.5: yes.
    CHECK(keyframe_decision(p, 5, 0, full, at(0.06), T0, 1.0, v50, v).create);
    // dist 0.04 < min translation: no, whatever the IoU.
    CHECK_FALSE(keyframe_decision(p, 5, 0, full, at(0.04), T0, 1.0, v50, v).create);
    // Median depth scales the thresholds.
    CHECK_FALSE(keyframe_decision(p, 5, 0, full, at(0.09), T0, 2.0, v95, v).create);
    // Single-thread: never before kf_interval frames.
    CHECK_FALSE(keyframe_decision(p, 3, 0, full, at(1.0), T0, 1.0, v50, v).create);
  }
}

TEST_CASE("Keyframes: window update drops the oldest low-overlap keyframe", "[keyframes]") {
  KeyframeParams p;
  p.window_size = 8;
  p.kf_cutoff = 0.3;
  const auto vnew = vis(100, 0, 50);
  const auto good = vis(100, 0, 40);   // overlap 1.0
  const auto bad = vis(100, 60, 100);  // overlap 0
  std::vector<WindowEntry> w = {{20, at(0.2), &bad}, {15, at(0.15), &good}, {10, at(0.1), &bad},
                                {5, at(0.05), &bad}, {0, at(0), &good}};
  const WindowUpdate u = add_to_window(p, {25, at(0.25), &vnew}, w);
  // Positions 0 (new) and 1 (frame 20) untouched; 10 and 5 marked; only the oldest (5) goes.
  CHECK(u.window == std::vector<int>{25, 20, 15, 10, 0});
  CHECK(u.removed == std::vector<int>{5});
}

TEST_CASE("Keyframes: full window drops the keyframe closest to the others", "[keyframes]") {
  KeyframeParams p;
  p.window_size = 4;
  p.kf_cutoff = 0.0;  // no overlap drop
  const auto v = vis(10, 0, 10);
  // Candidates at positions >= 2: frames 10 (x = 1.0), 5 (x = 0.95), 0 (x = 0).
  std::vector<WindowEntry> w = {{15, at(1.5), &v}, {10, at(1.0), &v}, {5, at(0.95), &v}, {0, at(0.0), &v}};
  const WindowUpdate u = add_to_window(p, {20, at(2.0), &v}, w);
  // score_i = sqrt(|c_i - c_new|) * sum_j 1/|c_i - c_j|: frame 5 has the nearest neighbour (10)
  // and is farther from the new frame than 10 is, so it scores highest.
  CHECK(u.window == std::vector<int>{20, 15, 10, 0});
  CHECK(u.removed == std::vector<int>{5});
}
