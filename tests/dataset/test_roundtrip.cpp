// Writes the synthetic scene in TUM and Replica layouts and reads it back with the loaders.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "dataset_test_util.hpp"
#include "rtgs/dataset/dataset.hpp"
#include "rtgs/dataset/parse.hpp"
#include "rtgs/dataset/synthetic.hpp"

using namespace rtgs::dataset;
using namespace rtgs::dataset::test;
using Catch::Contains;

namespace {
/// Reads "fx fy cx cy W H" from the intrinsics.txt the writer leaves next to the data.
DatasetOptions options_from_intrinsics_txt(const fs::path& dir, int& w, int& h) {
  const auto lines = read_lines(dir / "intrinsics.txt");
  const std::string& l = lines.at(first_data_line(dir / "intrinsics.txt") - 1);
  double fx, fy, cx, cy;
  REQUIRE(std::sscanf(l.c_str(), "%lf %lf %lf %lf %d %d", &fx, &fy, &cx, &cy, &w, &h) == 6);
  DatasetOptions o;
  o.intrinsics = Pinhole{fx, fy, cx, cy};
  // The comment shows the explicit option to pass, in the parse_intrinsics syntax.
  const std::string hint = lines.at(1);
  const std::string arg = hint.substr(hint.find("--intrinsics ") + 13);
  const Pinhole p = parse_intrinsics(arg);
  CHECK(p.fx == fx);
  CHECK(p.cy == cy);
  return o;
}

void compare(const Sequence& seq, const Sequence& ref, double depth_q, double max_rgb, double mean_rgb) {
  REQUIRE(seq.size() == ref.size());
  CHECK(seq.intrinsics().fx == ref.intrinsics().fx);
  CHECK(seq.intrinsics().cx == ref.intrinsics().cx);
  CHECK(seq.intrinsics().width == ref.intrinsics().width);
  CHECK(seq.intrinsics().height == ref.intrinsics().height);
  for (size_t k = 0; k < seq.size(); ++k) {
    const Frame a = seq.load(k), b = ref.load(k);
    REQUIRE(a.T_cw.has_value());
    CHECK((*a.T_cw - *b.T_cw).cwiseAbs().maxCoeff() < 1e-8);
    double dmax = 0, cmax = 0, csum = 0;
    for (size_t i = 0; i < a.depth.data.size(); ++i)
      dmax = std::max(dmax, double(std::abs(a.depth.data[i] - b.depth.data[i])));
    for (size_t i = 0; i < a.rgb.data.size(); ++i) {
      const double e = std::abs(a.rgb.data[i] - b.rgb.data[i]);
      cmax = std::max(cmax, e);
      csum += e;
    }
    CAPTURE(k, dmax, cmax, csum / double(a.rgb.data.size()));
    CHECK(dmax <= depth_q * 0.5 + 1e-6);
    CHECK(cmax <= max_rgb);
    CHECK(csum / double(a.rgb.data.size()) <= mean_rgb);
  }
}
}  // namespace

TEST_CASE("dataset roundtrip: synthetic scene through the TUM layout", "[dataset][roundtrip]") {
  TempDir tmp("rt-tum");
  SceneParams p;
  p.frames = 4;
  p.width = 40;
  p.height = 30;
  p.seed = 9;
  const fs::path d = tmp / "synthetic_tum";
  write_scene(d, Format::tum, p);
  for (const char* f : {"rgb.txt", "depth.txt", "groundtruth.txt", "intrinsics.txt"}) CHECK(fs::exists(d / f));
  CHECK(fs::exists(d / "rgb" / "0.100000.png"));
  CHECK(fs::exists(d / "depth" / "0.100000.png"));
  int w = 0, h = 0;
  const DatasetOptions o = options_from_intrinsics_txt(d, w, h);
  CHECK(w == 40);
  CHECK(h == 30);
  const Sequence seq = open_dataset(d, o);
  CHECK(seq.format() == Format::tum);
  const Sequence ref = make_synthetic_sequence(p);
  for (size_t k = 0; k < seq.size(); ++k) CHECK(seq.frame_info(k).timestamp == Approx(k / 30.0).margin(1e-6));
  // PNG: 8-bit rounding of colour, depth quantised to 1/5000 m.
  compare(seq, ref, 1.0 / 5000.0, 0.5 / 255.0 + 1e-6, 0.5 / 255.0);
}

TEST_CASE("dataset roundtrip: synthetic scene through the Replica layout", "[dataset][roundtrip]") {
  TempDir tmp("rt-replica");
  SceneParams p;
  p.frames = 3;
  p.width = 48;
  p.height = 32;
  const fs::path d = tmp / "synthetic_replica";
  write_scene(d, Format::replica, p);
  CHECK(fs::exists(d / "traj.txt"));
  CHECK(fs::exists(d / "results" / "frame000002.jpg"));
  CHECK(fs::exists(d / "results" / "depth000002.png"));
  CHECK(read_lines(d / "traj.txt").size() == 3);
  int w = 0, h = 0;
  const DatasetOptions o = options_from_intrinsics_txt(d, w, h);
  const Sequence seq = open_dataset(d, o);
  CHECK(seq.format() == Format::replica);
  // JPEG quality 95 with 4:2:0 chroma subsampling on a small, busy image: mean error ≈ 0.014,
  // worst pixel ≈ 0.18 (measured); the bounds leave room for other libjpeg versions.
  compare(seq, make_synthetic_sequence(p), 1.0 / 6553.5, 0.35, 0.03);
}

TEST_CASE("dataset roundtrip: write_scene argument errors", "[dataset][roundtrip][errors]") {
  TempDir tmp("rt-err");
  CHECK_THAT(error_of([&] { write_scene(tmp / "x", Format::synthetic, 1, 8, 8); }), Contains("format must be tum or replica"));
  CHECK_THAT(error_of([&] { write_scene(tmp / "x", Format::tum, 0, 8, 8); }), Contains("empty sequence"));
  write_file(tmp / "file", "x");
  CHECK_THAT(error_of([&] { write_scene(tmp / "file" / "sub", Format::tum, 1, 8, 8); }), Contains("cannot create folder"));
}
