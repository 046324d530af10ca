// Tests of the Replica loader: layout, trajectory parsing, options and every error.
#include <catch2/catch.hpp>

#include "dataset_test_util.hpp"
#include "rtgs/dataset/dataset.hpp"
#include "rtgs/dataset/replica.hpp"
#include "rtgs/dataset/synthetic.hpp"

using namespace rtgs::dataset;
using namespace rtgs::dataset::test;
using Catch::Contains;

namespace {
DatasetOptions opts_for(int w, int h) {
  DatasetOptions o;
  o.intrinsics = synthetic_intrinsics(w, h).pinhole();
  return o;
}
}  // namespace

TEST_CASE("dataset replica: default camera and open", "[dataset][replica]") {
  const Intrinsics k = replica_default_intrinsics();
  CHECK(k.width == 1200);
  CHECK(k.height == 680);
  CHECK(k.fx == 600.0);
  CHECK(k.fy == 600.0);
  CHECK(k.cx == 599.5);
  CHECK(k.cy == 339.5);

  TempDir tmp("rep-open");
  const fs::path d = tmp / "office0";
  write_scene(d, Format::replica, 5, 32, 24);
  CHECK(detect_format(d) == Format::replica);
  const Sequence s = open_dataset(d, opts_for(32, 24));
  CHECK(s.format() == Format::replica);
  CHECK(s.name() == "office0");
  REQUIRE(s.size() == 5);
  CHECK(s.depth_scale() == 6553.5);
  CHECK(s.has_ground_truth());
  CHECK(s.frame_info(3).timestamp == Approx(0.1));
  CHECK_THAT(s.frame_info(3).rgb_file, Contains("frame000003.jpg"));
  CHECK_THAT(s.frame_info(3).depth_file, Contains("depth000003.png"));
  DatasetOptions o = opts_for(32, 24);
  o.stride = 3;
  const Sequence sub = open_replica(d, o);
  REQUIRE(sub.size() == 2);
  CHECK_THAT(sub.frame_info(1).rgb_file, Contains("frame000003.jpg"));
  CHECK((*sub.frame_info(1).T_cw - *s.frame_info(3).T_cw).norm() < 1e-15);
  o.max_frames = 1;
  CHECK(open_replica(d, o).size() == 1);
  // Default camera is 1200x680: the 32x24 images do not match.
  CHECK_THAT(error_of([&] { (void)open_replica(d); }),
             Contains("frame000000.jpg: colour image is 32x24 (3 channels) but the intrinsics are for 1200x680"));
  // More poses than frames is fine (noted).
  fs::remove(d / "results" / "frame000004.jpg");
  const Sequence four = open_replica(d, opts_for(32, 24));
  CHECK(four.size() == 4);
  CHECK_FALSE(four.info().notes.empty());
}

TEST_CASE("dataset replica: trajectory errors", "[dataset][replica][errors]") {
  TempDir tmp("rep-traj");
  const fs::path d = tmp / "room0";
  write_scene(d, Format::replica, 3, 16, 12);
  const fs::path t = d / "traj.txt";
  const std::string orig = read_file(t);
  const auto o = opts_for(16, 12);
  auto with_line = [&](size_t n, const std::string& text) {
    write_file(t, orig);
    replace_line(t, n, text);
    return error_of([&] { (void)open_replica(d, o); });
  };
  const std::string I = "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1";
  CHECK(with_line(2, I) == "NO ERROR");
  CHECK_THAT(with_line(2, "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0"), Contains("traj.txt:2: expected 16 fields") && Contains("got 15"));
  CHECK_THAT(with_line(3, "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 0"), Contains("traj.txt:3: expected 16 fields"));
  CHECK_THAT(with_line(2, "1 0 0 0 0 1 0 0 0 0 1 q 0 0 0 1"), Contains("traj.txt:2: matrix element (2,3) 'q' is not a number"));
  CHECK_THAT(with_line(1, "1 0 0 nan 0 1 0 0 0 0 1 0 0 0 0 1"), Contains("traj.txt:1: matrix element (0,3) 'nan' is not finite"));
  CHECK_THAT(with_line(1, "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 -inf"), Contains("not finite"));
  CHECK_THAT(with_line(2, "1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1"), Contains("traj.txt:2: last matrix row is not 0 0 0 1"));
  CHECK_THAT(with_line(2, "2 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"), Contains("traj.txt:2: rotation block is not a rotation"));
  CHECK_THAT(with_line(2, "-1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"), Contains("traj.txt:2: rotation block is not a rotation"));
  write_file(t, orig);
  auto lines = read_lines(t);
  lines.pop_back();
  write_lines(t, lines);
  CHECK_THAT(error_of([&] { (void)open_replica(d, o); }), Contains("traj.txt: has 2 poses but") && Contains("3 frames"));
  fs::remove(t);
  CHECK_THAT(error_of([&] { (void)open_replica(d, o); }), Contains("traj.txt: missing trajectory file"));
  CHECK_THAT(error_of([&] { (void)detect_format(d); }), Contains("cannot detect"));
}

TEST_CASE("dataset replica: folder and image errors", "[dataset][replica][errors]") {
  TempDir tmp("rep-img");
  CHECK_THAT(error_of([&] { (void)open_replica(tmp / "none"); }), Contains("Replica scene folder does not exist"));
  const fs::path d = tmp / "room1";
  write_scene(d, Format::replica, 2, 16, 12);
  const auto o = opts_for(16, 12);
  const fs::path jpg = d / "results" / "frame000000.jpg", png = d / "results" / "depth000000.png";
  const std::string jb = read_file(jpg), pb = read_file(png);
  auto restore = [&] {
    write_file(jpg, jb);
    write_file(png, pb);
  };
  auto err = [&] { return error_of([&] { (void)open_replica(d, o); }); };
  truncate_to(jpg, 0.7);
  CHECK_THAT(err(), Contains("frame000000.jpg: truncated JPEG"));
  restore();
  write_file(jpg, std::string(200, 'x'));
  CHECK_THAT(err(), Contains("frame000000.jpg: unreadable or corrupt image"));
  restore();
  truncate_to(png, 0.5);
  CHECK_THAT(err(), Contains("depth000000.png: truncated PNG"));
  restore();
  write_file(png, jb);
  CHECK_THAT(err(), Contains("depth000000.png: depth image must be 16-bit single-channel"));
  restore();
  fs::remove(d / "results" / "depth000001.png");
  CHECK_THAT(err(), Contains("depth000001.png: missing depth image for") && Contains("frame000001.jpg"));
  write_scene(tmp / "other", Format::replica, 1, 8, 6);
  write_file(d / "results" / "depth000001.png", read_file(tmp / "other" / "results" / "depth000000.png"));
  const Sequence s = open_replica(d, o);
  CHECK_THAT(error_of([&] { (void)s.load(1); }), Contains("depth000001.png: depth image is 8x6 but the colour image is 16x12"));
  CHECK_THAT(error_of([&] { (void)s.load(2); }), Contains("out of range"));
  fs::remove(jpg);
  fs::remove(d / "results" / "frame000001.jpg");
  CHECK_THAT(err(), Contains("results: holds no frameNNNNNN.jpg images (empty sequence)"));
  fs::remove_all(d / "results");
  CHECK_THAT(err(), Contains("results: Replica results folder does not exist"));
}

TEST_CASE("dataset replica: in-memory traj.txt parser (issue 8)", "[dataset][replica]") {
  std::istringstream in("1 0 0 0.5 0 1 0 0 0 0 1 0 0 0 0 1\n");
  const auto T = read_replica_trajectory(in, "traj.txt");
  REQUIRE(T.size() == 1);
  CHECK(T[0](0, 3) == -0.5);
  std::istringstream nan("1 0 0 nan 0 1 0 0 0 0 1 0 0 0 0 1\n");
  CHECK_THAT(error_of([&] { (void)read_replica_trajectory(nan, "traj.txt"); }),
             Contains("traj.txt:1: matrix element (0,3) 'nan' is not finite"));
}
