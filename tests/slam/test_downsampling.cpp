// Dynamic downsampling schedule and the resampling helpers.
#include <catch2/catch.hpp>

#include <vector>

#include "rtgs/slam/downsampling.hpp"

using rtgs::golden::Image;
using rtgs::slam::DownsampleSchedule;

TEST_CASE("Downsampling schedule: R0, R0/16, R0/8, R0/4, R0/4 ...", "[downsampling]") {
  DownsampleSchedule s;  // m = 2, start 16, max 4
  CHECK(s.divisor(0) == 16.0);
  CHECK(s.divisor(1) == 8.0);
  CHECK(s.divisor(2) == 4.0);
  CHECK(s.divisor(3) == 4.0);
  CHECK(s.divisor(10) == 4.0);
  int w = 0, h = 0;
  DownsampleSchedule::size_for(16.0, 640, 480, w, h);
  CHECK((w == 160 && h == 120));
  DownsampleSchedule::size_for(8.0, 640, 480, w, h);
  CHECK((w == 226 && h == 170));  // sides / sqrt(8)
  DownsampleSchedule::size_for(4.0, 640, 480, w, h);
  CHECK((w == 320 && h == 240));
  DownsampleSchedule::size_for(1.0, 640, 480, w, h);
  CHECK((w == 640 && h == 480));
  DownsampleSchedule::size_for(1e6, 80, 60, w, h);
  CHECK((w == 2 && h == 2));

  DownsampleSchedule m3;
  m3.m = 3;
  CHECK(m3.divisor(1) == Approx(16.0 / 3.0));
  CHECK(m3.divisor(2) == 4.0);
  DownsampleSchedule off;
  off.enabled = false;
  CHECK(off.divisor(0) == 1.0);
  DownsampleSchedule same;  // start == max: constant reduced resolution
  same.start = 4;
  CHECK(same.divisor(0) == 4.0);
}

TEST_CASE("resize_area averages boxes, resize_nearest keeps zeros", "[downsampling]") {
  Image<float> img(4, 2, 1);
  for (int x = 0; x < 4; ++x) {
    img.at(0, 0, x) = float(x);
    img.at(0, 1, x) = float(x + 4);
  }
  const auto a = rtgs::slam::resize_area(img, 2, 1);
  CHECK(a.at(0, 0, 0) == Approx((0 + 1 + 4 + 5) / 4.0));
  CHECK(a.at(0, 0, 1) == Approx((2 + 3 + 6 + 7) / 4.0));
  // Fractional overlap: 3 -> 2 columns, weights (1, 0.5) / 1.5.
  Image<float> row(3, 1, 1);
  row.data = {0.0f, 3.0f, 6.0f};
  const auto b = rtgs::slam::resize_area(row, 2, 1);
  CHECK(b.at(0, 0, 0) == Approx((0.0 + 0.5 * 3.0) / 1.5));
  CHECK(b.at(0, 0, 1) == Approx((0.5 * 3.0 + 6.0) / 1.5));
  // Constant image stays constant.
  Image<float> c(7, 5, 3, 0.25f);
  for (float v : rtgs::slam::resize_area(c, 3, 2).data) CHECK(v == Approx(0.25f));

  Image<float> d(4, 4, 1, 1.0f);
  d.at(0, 0, 0) = 0.0f;
  d.at(0, 0, 1) = 0.0f;
  d.at(0, 1, 0) = 0.0f;
  d.at(0, 1, 1) = 0.0f;
  const auto n = rtgs::slam::resize_nearest(d, 2, 2);
  CHECK(n.at(0, 0, 0) == 0.0f);  // source (1, 1)
  CHECK(n.at(0, 0, 1) == 1.0f);
  CHECK(n.at(0, 1, 1) == 1.0f);
}

TEST_CASE("make_observation: sizes and edge mask", "[downsampling]") {
  Image<float> rgb(32, 24, 3, 0.5f);
  for (int y = 0; y < 24; ++y)
    for (int x = 16; x < 32; ++x)
      for (int c = 0; c < 3; ++c) rgb.at(c, y, x) = 0.9f;
  Image<float> depth(32, 24, 1, 2.0f);
  const auto o = rtgs::slam::make_observation(rgb, depth, 8, 6, 1.1);
  CHECK((o.color.w == 8 && o.color.h == 6 && o.color.c == 3));
  CHECK((o.depth.w == 8 && o.depth.h == 6));
  CHECK((o.edge.w == 8 && o.edge.h == 6));
  float edges = 0;
  for (float v : o.edge.data) edges += v;
  CHECK(edges > 0);
}
