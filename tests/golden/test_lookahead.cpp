// Tests of golden::Lookahead: results handed out only for bit-equal inputs, equal to computing
// them in place; the camera predicted from the views' period.
#include <catch2/catch.hpp>

#include <cstring>

#include "raster_test_util.hpp"
#include "rtgs/golden/lookahead.hpp"

using namespace rtgs::golden;
using namespace rtgs::golden::test;

namespace {

struct Case {
  GaussianMap<float> map;
  Camera<float> cam;
  RasterSettings rs;
};

Case make_case(uint64_t seed) {
  SceneOptions o;
  o.n = 60;
  o.sh_degree = 1;
  const auto sc = make_scene(seed, o);
  Case c{sc.map.cast<float>(), sc.cam.cast<float>(), exact_settings()};
  c.rs.tile = 16;
  c.rs.subtile = 4;
  return c;
}

/// Steps 1-3 in place, as the SMs and the REs compute them.
struct InPlace {
  Projected<float> p;
  TileBins bins;
  SubtileBins sub;
  ForwardResult<float> fwd;
  InPlace(const Case& c, const RasterSettings& fwd_rs) {
    p = preprocess(c.map, c.cam, c.rs);
    bins = bin(p, c.cam, c.rs);
    sub = bin_subtiles(p, bins, c.rs);
    forward_into(p, bins, c.cam, fwd_rs, fwd);
  }
};

template <class T> bool same(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

}  // namespace

TEST_CASE("lookahead: a hit hands out what computing in place gives, bit for bit", "[golden][lookahead]") {
  Case c = make_case(3);
  RasterSettings fwd_rs = c.rs;
  fwd_rs.count_subtile_lists = true;
  Lookahead la;
  Projected<float> p;
  TileBins bins;
  SubtileBins sub;
  // Nothing seen yet, or a camera seen once: nothing to predict.
  CHECK_FALSE(la.start(c.map, fwd_rs));
  CHECK_FALSE(la.take_projection(c.map, c.cam, c.rs, true, p, bins, sub));
  CHECK_FALSE(la.start(c.map, fwd_rs));
  CHECK_FALSE(la.take_projection(c.map, c.cam, c.rs, true, p, bins, sub));
  // The next call renders the same view of the map after a step.
  for (auto& v : c.map.xyz) v += 1e-3f;
  REQUIRE(la.start(c.map, fwd_rs));
  REQUIRE(la.take_projection(c.map, c.cam, c.rs, true, p, bins, sub));
  const InPlace ref(c, fwd_rs);
  CHECK(same_bits(p, ref.p));
  CHECK(same_bits(bins, ref.bins));
  CHECK(same(sub.gaussian, ref.sub.gaussian));
  CHECK(same(sub.range, ref.sub.range));
  CHECK(sub.tests == ref.sub.tests);
  ForwardResult<float> fwd;
  REQUIRE(la.take_forward(p, bins, sub, c.cam, fwd_rs, fwd));
  CHECK(same(fwd.color.data, ref.fwd.color.data));
  CHECK(same(fwd.depth.data, ref.fwd.depth.data));
  CHECK(same(fwd.visited, ref.fwd.visited));
  CHECK(same(fwd.sub_visited, ref.fwd.sub_visited));
  CHECK(same(fwd.n_touched, ref.fwd.n_touched));
  // Taken once: a second take finds nothing.
  CHECK_FALSE(la.take_forward(p, bins, sub, c.cam, fwd_rs, fwd));
  const auto st = la.stats();
  CHECK(st.started == 1);
  CHECK(st.projection_hits == 1);
  CHECK(st.forward_hits == 1);
}

TEST_CASE("lookahead: any input that differs by one bit is a miss", "[golden][lookahead]") {
  const Case c = make_case(5);
  Lookahead la;
  Projected<float> p;
  TileBins bins;
  SubtileBins sub;
  ForwardResult<float> fwd;
  for (int k = 0; k < 2; ++k) la.take_projection(c.map, c.cam, c.rs, true, p, bins, sub);  // (the view to predict)
  auto expect_miss = [&](const GaussianMap<float>& m, const Camera<float>& cam, const RasterSettings& rs,
                         bool subtiles) {
    REQUIRE(la.start(c.map, c.rs));
    CHECK_FALSE(la.take_projection(m, cam, rs, subtiles, p, bins, sub));
    CHECK_FALSE(la.take_forward(p, bins, sub, cam, c.rs, fwd));  // (a missed projection leaves nothing)
  };
  SECTION("a map value") {
    GaussianMap<float> m = c.map;
    m.opacity[7] = std::nextafter(m.opacity[7], 10.f);
    expect_miss(m, c.cam, c.rs, true);
  }
  SECTION("+0 against -0") {
    GaussianMap<float> m0 = c.map, m1 = c.map;
    m0.f_dc[0] = 0.f;
    m1.f_dc[0] = -0.f;
    Lookahead la2;
    for (int k = 0; k < 2; ++k) la2.take_projection(m0, c.cam, c.rs, true, p, bins, sub);
    REQUIRE(la2.start(m0, c.rs));
    CHECK_FALSE(la2.take_projection(m1, c.cam, c.rs, true, p, bins, sub));
  }
  SECTION("the camera") {
    Camera<float> cam = c.cam;
    cam.t[1] = std::nextafter(cam.t[1], 10.f);
    expect_miss(c.map, cam, c.rs, true);
  }
  SECTION("a setting") {
    RasterSettings rs = c.rs;
    rs.dilation = 0.31;
    expect_miss(c.map, c.cam, rs, true);
  }
  SECTION("the subtile lists") { expect_miss(c.map, c.cam, c.rs, false); }
  SECTION("threads never matter") {
    RasterSettings rs = c.rs;
    rs.threads = 7;
    REQUIRE(la.start(c.map, c.rs));
    CHECK(la.take_projection(c.map, c.cam, rs, true, p, bins, sub));
  }
  SECTION("the forward's inputs") {
    REQUIRE(la.start(c.map, c.rs));
    REQUIRE(la.take_projection(c.map, c.cam, c.rs, true, p, bins, sub));
    Projected<float> q = p;
    q.rgb[4] += 1.f;
    CHECK_FALSE(la.take_forward(q, bins, sub, c.cam, c.rs, fwd));
  }
  SECTION("the subtile lists read back") {
    REQUIRE(la.start(c.map, c.rs));
    REQUIRE(la.take_projection(c.map, c.cam, c.rs, true, p, bins, sub));
    REQUIRE(!sub.gaussian.empty());
    SubtileBins s2 = sub;
    s2.gaussian.back() ^= 1u;
    CHECK_FALSE(la.take_forward(p, bins, s2, c.cam, c.rs, fwd));
  }
  CHECK(la.stats().forward_hits == 0);
}

TEST_CASE("lookahead: the views' period predicts the next camera", "[golden][lookahead]") {
  const Case c = make_case(9);
  Camera<float> a = c.cam, b = c.cam, a1 = c.cam, a2 = c.cam;
  b.t[0] += 0.05f;
  a1.t[2] += 0.01f;  // view a with a refined pose each time round
  a2.t[2] += 0.02f;
  Lookahead la;
  Projected<float> p;
  TileBins bins;
  SubtileBins sub;
  // Views a, b, a1, b, a2: b comes next (the period 2 found from b, which recurs).
  for (const auto* v : {&a, &b, &a1, &b, &a2}) la.take_projection(c.map, *v, c.rs, false, p, bins, sub);
  REQUIRE(la.start(c.map, c.rs));
  CHECK(la.take_projection(c.map, b, c.rs, false, p, bins, sub));
  // After b the period points at a2, seen once (a refined pose): not started.
  CHECK_FALSE(la.start(c.map, c.rs));
  // One view again and again: the same camera.
  Lookahead one;
  for (int k = 0; k < 2; ++k) one.take_projection(c.map, a, c.rs, false, p, bins, sub);
  REQUIRE(one.start(c.map, c.rs));
  CHECK(one.take_projection(c.map, a, c.rs, false, p, bins, sub));
  // A miss hands nothing out, also for the forward pass, and the next start works.
  REQUIRE(one.start(c.map, c.rs));
  CHECK_FALSE(one.take_projection(c.map, b, c.rs, false, p, bins, sub));
  ForwardResult<float> fwd;
  CHECK_FALSE(one.take_forward(p, bins, sub, b, c.rs, fwd));
  for (const auto* v : {&a, &b, &a}) one.take_projection(c.map, *v, c.rs, false, p, bins, sub);  // (period 2: b)
  REQUIRE(one.start(c.map, c.rs));
  CHECK(one.take_projection(c.map, b, c.rs, false, p, bins, sub));
  CHECK(one.stats().misses == 1);
}
