// Tests of Step 2 (sorting): GD key emission + stable sort equivalence, tie order, ranges.
#include <catch2/catch.hpp>

#include <algorithm>

#include "raster_test_util.hpp"

using namespace rtgs::golden;
using namespace rtgs::golden::test;

TEST_CASE("raster bin: equals a stable sort of GD's (tile, depth) keys, including ties", "[golden][raster]") {
  SceneOptions so;
  so.width = 130;
  so.height = 100;
  so.fx = 120;
  so.fy = 120;
  so.n = 800;
  so.sigma_px_max = 30;
  Scene<double> sd = make_scene(3, so);
  GaussianMap<float> map = sd.map.cast<float>();
  const Camera<float> cam = sd.cam.cast<float>();
  // Force exact depth ties: copy Gaussian 10's position into several others (same depth).
  for (size_t i : {size_t(20), size_t(30), size_t(400), size_t(5)})
    for (int k = 0; k < 3; ++k) map.xyz[3 * i + size_t(k)] = map.xyz[30 + size_t(k)];
  const RasterSettings s;
  const Projected<float> p = preprocess(map, cam, s);
  const TileBins b = bin(p, cam, s);

  TileKeys keys = emit_tile_keys(p);
  REQUIRE(keys.key.size() == p.num_intersections());
  // GD's radix sort == stable sort by the 64-bit key.
  std::vector<size_t> idx(keys.key.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::stable_sort(idx.begin(), idx.end(), [&](size_t a, size_t c) { return keys.key[a] < keys.key[c]; });
  TileKeys sorted;
  for (size_t i : idx) {
    sorted.key.push_back(keys.key[i]);
    sorted.value.push_back(keys.value[i]);
  }
  const TileBins ref = bins_from_sorted_keys(sorted, p.grid_x, p.grid_y, p.tile);
  CHECK(b.gaussian == ref.gaussian);
  CHECK(b.range == ref.range);
  CHECK(b.num_intersections() == p.num_intersections());

  // The forced ties appear in ascending Gaussian id.
  bool tie_seen = false;
  for (int t = 0; t < b.num_tiles(); ++t)
    for (uint32_t j = b.begin(t) + 1; j < b.end(t); ++j)
      if (p.depth[b.gaussian[j]] == p.depth[b.gaussian[j - 1]]) {
        tie_seen = true;
        CHECK(b.gaussian[j - 1] < b.gaussian[j]);
      }
  CHECK(tie_seen);
  // Empty tiles have range (0, 0).
  for (int t = 0; t < b.num_tiles(); ++t)
    if (b.count(t) == 0) CHECK(b.begin(t) == 0);
}

TEST_CASE("raster bin: double precision order and tile ranges", "[golden][raster]") {
  SceneOptions so;
  so.n = 60;
  const Scene<double> sd = make_scene(4, so);
  const RasterSettings s;
  const Projected<double> p = preprocess(sd.map, sd.cam, s);
  const TileBins b = bin(p, sd.cam, s);
  size_t total = 0;
  for (int t = 0; t < b.num_tiles(); ++t) {
    total += b.count(t);
    const int tx = t % b.grid_x, ty = t / b.grid_x;
    for (uint32_t j = b.begin(t); j < b.end(t); ++j) {
      const uint32_t g = b.gaussian[j];
      const int* r = &p.rect[4 * g];
      CHECK((tx >= r[0] && tx < r[2] && ty >= r[1] && ty < r[3]));
      if (j > b.begin(t)) CHECK(p.depth[b.gaussian[j - 1]] <= p.depth[g]);
    }
  }
  CHECK(total == b.num_intersections());
  CHECK(b.max_tile_count() > 0);
}
