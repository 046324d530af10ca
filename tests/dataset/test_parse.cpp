// Tests of the dataset string parsers (intrinsics, format, depth scale).
#include <catch2/catch.hpp>

#include "dataset_test_util.hpp"
#include "rtgs/dataset/parse.hpp"

using namespace rtgs::dataset;
using rtgs::dataset::test::error_of;
using Catch::Contains;

TEST_CASE("dataset parse: intrinsics", "[dataset][parse]") {
  const Pinhole p = parse_intrinsics("517.3,516.5,318.6,255.3");
  CHECK(p.fx == 517.3);
  CHECK(p.fy == 516.5);
  CHECK(p.cx == 318.6);
  CHECK(p.cy == 255.3);
  const Pinhole q = parse_intrinsics(" 600 , 600,599.5 ,-1e1");
  CHECK(q.cx == 599.5);
  CHECK(q.cy == -10.0);
  CHECK_THAT(error_of([] { parse_intrinsics("1,2,3"); }), Contains("intrinsics '1,2,3': 3 comma-separated values instead of 4"));
  CHECK_THAT(error_of([] { parse_intrinsics("1,2,3,4,5"); }), Contains("5 comma-separated values"));
  CHECK_THAT(error_of([] { parse_intrinsics(""); }), Contains("1 comma-separated values"));
  CHECK_THAT(error_of([] { parse_intrinsics("1,2,,4"); }), Contains("cx = '' is not a finite number"));
  CHECK_THAT(error_of([] { parse_intrinsics("1,2,3,4x"); }), Contains("cy = '4x' is not a finite number"));
  CHECK_THAT(error_of([] { parse_intrinsics("nan,2,3,4"); }), Contains("fx = 'nan' is not a finite number"));
  CHECK_THAT(error_of([] { parse_intrinsics("1,inf,3,4"); }), Contains("fy = 'inf'"));
  CHECK_THAT(error_of([] { parse_intrinsics("0,1,3,4"); }), Contains("fx must be > 0"));
  CHECK_THAT(error_of([] { parse_intrinsics("1,-1,3,4"); }), Contains("fy must be > 0"));
  CHECK_THAT(error_of([] { parse_intrinsics("1;2;3;4"); }), Contains("expected fx,fy,cx,cy"));
}

TEST_CASE("dataset parse: format and depth scale", "[dataset][parse]") {
  CHECK(parse_format("auto") == Format::auto_detect);
  CHECK(parse_format("TUM") == Format::tum);
  CHECK(parse_format(" replica ") == Format::replica);
  CHECK(parse_format("synthetic") == Format::synthetic);
  CHECK_THAT(error_of([] { parse_format("kitti"); }), Contains("dataset format 'kitti'"));
  CHECK(std::string(format_name(Format::replica)) == "replica");
  CHECK(parse_depth_scale("5000") == 5000.0);
  CHECK(parse_depth_scale("6553.5") == 6553.5);
  CHECK_THAT(error_of([] { parse_depth_scale("0"); }), Contains("depth scale '0'"));
  CHECK_THAT(error_of([] { parse_depth_scale("-3"); }), Contains("> 0"));
  CHECK_THAT(error_of([] { parse_depth_scale("abc"); }), Contains("depth scale 'abc'"));
}
