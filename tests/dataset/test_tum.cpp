// Tests of the TUM RGB-D loader: association, camera table, undistortion, options and every error.
#include <catch2/catch.hpp>

#include <cmath>

#include "dataset_test_util.hpp"
#include "rtgs/dataset/dataset.hpp"
#include "rtgs/dataset/synthetic.hpp"
#include "rtgs/dataset/tum.hpp"

using namespace rtgs::dataset;
using namespace rtgs::dataset::test;
using Catch::Contains;

namespace {
/// A tiny synthetic sequence in TUM layout (32×24, `frames` frames) at dir/name.
fs::path tiny_tum(const TempDir& tmp, const std::string& name = "seq", int frames = 4, int w = 32, int h = 24) {
  const fs::path d = tmp / name;
  write_scene(d, Format::tum, frames, w, h);
  return d;
}
DatasetOptions opts_for(int w, int h) {
  DatasetOptions o;
  o.intrinsics = synthetic_intrinsics(w, h).pinhole();
  return o;
}
/// First listed file of a TUM list.
fs::path first_listed(const fs::path& dir, const std::string& list) {
  const auto lines = read_lines(dir / list);
  const std::string& l = lines.at(first_data_line(dir / list) - 1);
  return dir / l.substr(l.find(' ') + 1);
}
}  // namespace

TEST_CASE("dataset tum: MonoGS association and 32 fps subsampling", "[dataset][tum]") {
  const std::vector<double> rgb = {0.0, 0.02, 0.05, 0.10, 0.20, 0.30, 0.50};
  const std::vector<double> depth = {0.01, 0.049, 0.11, 0.40, 0.50};
  const std::vector<double> gt = {0.0, 0.06, 0.12, 0.21};
  const auto a = associate_tum(rgb, depth, &gt);
  REQUIRE(a.size() == 3);
  CHECK(a[0].rgb == 0);
  CHECK(a[0].depth == 0);
  CHECK(a[0].gt == size_t(0));
  CHECK(a[1].rgb == 2);  // rgb 0.02 associates but is only 0.02 s after 0.0: subsampled away
  CHECK(a[1].depth == 1);
  CHECK(a[1].gt == size_t(1));
  CHECK(a[2].rgb == 3);
  CHECK(a[2].depth == 2);
  CHECK(a[2].gt == size_t(2));
  // Without GT, rgb 0.5 (whose nearest GT is 0.29 s away) is kept too.
  const auto b = associate_tum(rgb, depth, nullptr);
  REQUIRE(b.size() == 4);
  CHECK(b[3].rgb == 6);
  CHECK(b[3].depth == 4);
  CHECK_FALSE(b[3].gt.has_value());
  // Strict limits: |dt| = 0.08 does not associate, a gap of exactly 1/32 s is subsampled away.
  CHECK(associate_tum({0.0}, {0.08}, nullptr).empty());
  CHECK(associate_tum({0.0, 0.03125, 0.0625}, {0.0, 0.03125, 0.0625}, nullptr).size() == 2);
  // Unsorted stamps, no one-to-one enforcement: both RGB frames pick depth 1.0.
  const auto c = associate_tum({1.0, 1.04}, {3.0, 1.0, 2.0}, nullptr);
  REQUIRE(c.size() == 2);
  CHECK(c[0].depth == 1);
  CHECK(c[1].depth == 1);
  CHECK(associate_tum({}, {1.0}, nullptr).empty());
}

TEST_CASE("dataset tum: camera table by folder name", "[dataset][tum]") {
  const auto fr1 = tum_camera_for("rgbd_dataset_freiburg1_desk");
  REQUIRE(fr1);
  CHECK(fr1->id == "fr1");
  CHECK(fr1->intrinsics.fx == 517.306408);
  CHECK(fr1->intrinsics.cy == 255.313989);
  CHECK(fr1->intrinsics.width == 640);
  CHECK(fr1->intrinsics.height == 480);
  CHECK(fr1->distortion.k3 == 1.163314);
  const auto fr2 = tum_camera_for("FR2_xyz");
  REQUIRE(fr2);
  CHECK(fr2->intrinsics.fy == 521.007327);
  CHECK(fr2->distortion.p2 == -0.0001);
  const auto fr3 = tum_camera_for("rgbd_dataset_freiburg3_long_office_household");
  REQUIRE(fr3);
  CHECK(fr3->intrinsics.fx == 535.4);
  CHECK_FALSE(fr3->distortion.any());
  CHECK_FALSE(tum_camera_for("my_sequence").has_value());
}

TEST_CASE("dataset tum: open, ground truth, options", "[dataset][tum]") {
  TempDir tmp("tum-open");
  const fs::path d = tiny_tum(tmp, "seq", 6);
  CHECK(detect_format(d) == Format::tum);
  const Sequence seq = open_dataset(d, opts_for(32, 24));
  CHECK(seq.format() == Format::tum);
  CHECK(seq.name() == "seq");
  REQUIRE(seq.size() == 6);
  CHECK(seq.has_ground_truth());
  CHECK(seq.depth_scale() == 5000.0);
  CHECK(seq.intrinsics().width == 32);
  CHECK(seq.intrinsics().height == 24);
  CHECK(seq.intrinsics().fx == Approx(25.6));
  CHECK_FALSE(seq.distortion().any());
  CHECK(seq.frame_info(2).timestamp == Approx(2.0 / 30.0).margin(1e-6));
  CHECK(open_tum(d.string() + "/", opts_for(32, 24)).name() == "seq");
  CHECK(open_tum(d / "rgb" / "..", opts_for(32, 24)).name() == "seq");
  CHECK_THAT(seq.frame_info(2).rgb_file, Contains("rgb"));
  const Frame f = seq.load(1);
  CHECK(f.rgb.c == 3);
  CHECK(f.depth.c == 1);
  CHECK(f.T_cw.has_value());

  DatasetOptions o = opts_for(32, 24);
  o.stride = 2;
  o.max_frames = 2;
  const Sequence sub = open_tum(d, o);
  REQUIRE(sub.size() == 2);
  CHECK(sub.frame_info(1).timestamp == Approx(seq.frame_info(2).timestamp));
  o = opts_for(32, 24);
  o.depth_scale = 2500.0;
  const Sequence scaled = open_tum(d, o);
  const Frame g = scaled.load(1);
  for (size_t i = 0; i < g.depth.data.size(); ++i) REQUIRE(g.depth.data[i] == Approx(2.0 * f.depth.data[i]));

  // No groundtruth.txt: allowed, frames have no pose, and the sequence says so.
  fs::remove(d / "groundtruth.txt");
  const Sequence nogt = open_tum(d, opts_for(32, 24));
  CHECK_FALSE(nogt.has_ground_truth());
  CHECK(nogt.size() == 6);
  CHECK_FALSE(nogt.frame_info(0).T_cw.has_value());
  bool noted = false;
  for (const auto& n : nogt.info().notes) noted = noted || n.find("no groundtruth.txt") != std::string::npos;
  CHECK(noted);
  CHECK_THAT(error_of([&] { (void)nogt.ground_truth(); }), Contains("no ground-truth"));
}

TEST_CASE("dataset tum: fr1 colour is undistorted, depth is not", "[dataset][tum]") {
  TempDir tmp("tum-undist");
  const fs::path d = tmp / "rgbd_dataset_freiburg1_synthetic";
  write_scene(d, Format::tum, 1, 640, 480);
  const Sequence und = open_tum(d);
  CHECK(und.distortion().any());
  CHECK(und.intrinsics().fx == 517.306408);
  DatasetOptions raw_opt;
  raw_opt.distortion = Distortion{};
  const Sequence raw_seq = open_tum(d, raw_opt);
  const Frame u = und.load(0), r = raw_seq.load(0);
  CHECK(u.depth.data == r.depth.data);  // MonoGS quirk: depth stays distorted
  // undistorted(p) = bilinear(raw, distort(p)) with the OpenCV model, new K = old K.
  const Intrinsics& K = und.intrinsics();
  const Distortion& D = und.distortion();
  double diff = 0, moved = 0;
  size_t n = 0;
  for (int y = 10; y < 470; y += 7)
    for (int x = 10; x < 630; x += 7) {
      const double xn = (x - K.cx) / K.fx, yn = (y - K.cy) / K.fy, r2 = xn * xn + yn * yn;
      const double rad = 1 + D.k1 * r2 + D.k2 * r2 * r2 + D.k3 * r2 * r2 * r2;
      const double xd = xn * rad + 2 * D.p1 * xn * yn + D.p2 * (r2 + 2 * xn * xn);
      const double yd = yn * rad + D.p1 * (r2 + 2 * yn * yn) + 2 * D.p2 * xn * yn;
      const double sx = K.fx * xd + K.cx, sy = K.fy * yd + K.cy;
      if (sx < 0 || sy < 0 || sx > 638 || sy > 478) continue;
      const int ix = int(sx), iy = int(sy);
      const double ax = sx - ix, ay = sy - iy;
      for (int c = 0; c < 3; ++c) {
        const double v = (1 - ay) * ((1 - ax) * r.rgb.at(c, iy, ix) + ax * r.rgb.at(c, iy, ix + 1)) +
                         ay * ((1 - ax) * r.rgb.at(c, iy + 1, ix) + ax * r.rgb.at(c, iy + 1, ix + 1));
        diff += std::abs(v - u.rgb.at(c, y, x));
        moved += std::abs(double(r.rgb.at(c, y, x)) - u.rgb.at(c, y, x));
        ++n;
      }
    }
  REQUIRE(n > 10000);
  CAPTURE(diff / double(n), moved / double(n));
  CHECK(diff / double(n) < 0.01);
  CHECK(moved / double(n) > 0.01);
}

TEST_CASE("dataset tum: folder and list-file errors", "[dataset][tum][errors]") {
  TempDir tmp("tum-err1");
  CHECK_THAT(error_of([&] { (void)open_tum(tmp / "nope"); }), Contains("nope: TUM sequence folder does not exist"));
  CHECK_THAT(error_of([&] { (void)open_dataset(tmp / "nope"); }), Contains("does not exist"));
  write_file(tmp / "afile", "x");
  CHECK_THAT(error_of([&] { (void)open_tum(tmp / "afile"); }), Contains("is not a folder"));
  CHECK_THAT(error_of([&] { (void)detect_format(tmp.path); }), Contains("cannot detect the dataset format"));

  const fs::path d = tiny_tum(tmp, "seq", 3);
  const auto o = opts_for(32, 24);
  CHECK_THAT(error_of([&] { (void)open_tum(d); }), Contains("unknown TUM camera") && Contains("see intrinsics.txt"));
  const std::string rgb = read_file(d / "rgb.txt"), depth = read_file(d / "depth.txt");
  fs::remove(d / "rgb.txt");
  CHECK_THAT(error_of([&] { (void)open_tum(d, o); }), Contains("rgb.txt: missing list file"));
  write_file(d / "rgb.txt", rgb);
  fs::remove(d / "depth.txt");
  CHECK_THAT(error_of([&] { (void)open_tum(d, o); }), Contains("depth.txt: missing list file"));
  write_file(d / "depth.txt", depth);
  write_file(d / "rgb.txt", "# only a comment\n\n");
  CHECK_THAT(error_of([&] { (void)open_tum(d, o); }), Contains("rgb.txt: lists no colour images (empty sequence)"));
  write_file(d / "rgb.txt", rgb);

  const size_t l = first_data_line(d / "rgb.txt");
  replace_line(d / "rgb.txt", l + 1, "0.033333");
  CHECK_THAT(error_of([&] { (void)open_tum(d, o); }),
             Contains("rgb.txt:" + std::to_string(l + 1) + ": expected 2 fields (timestamp path), got 1"));
  replace_line(d / "rgb.txt", l + 1, "0.03x3 rgb/0.033333.png");
  CHECK_THAT(error_of([&] { (void)open_tum(d, o); }),
             Contains("rgb.txt:" + std::to_string(l + 1) + ": timestamp '0.03x3' is not a number"));
  replace_line(d / "rgb.txt", l + 1, "0.033333 rgb/missing.png");
  CHECK_THAT(error_of([&] { (void)open_tum(d, o); }),
             Contains("rgb.txt:" + std::to_string(l + 1) + ": listed image") && Contains("missing.png does not exist"));
  write_file(d / "rgb.txt", rgb);

  // Time stamps that never associate.
  std::string shifted = "# shifted\n";
  for (const auto& line : read_lines(d / "depth.txt"))
    if (!line.empty() && line[0] != '#') shifted += "1" + line + "\n";  // 0.03 -> 10.03 s
  write_file(d / "depth.txt", shifted);
  CHECK_THAT(error_of([&] { (void)open_tum(d, o); }), Contains("zero frames"));
  write_file(d / "depth.txt", depth);

  DatasetOptions bad = o;
  bad.stride = 0;
  CHECK_THAT(error_of([&] { (void)open_tum(d, bad); }), Contains("stride"));
  bad = o;
  bad.depth_scale = -1.0;
  CHECK_THAT(error_of([&] { (void)open_tum(d, bad); }), Contains("depth scale"));
  bad = o;
  bad.intrinsics->fx = 0;
  CHECK_THAT(error_of([&] { (void)open_tum(d, bad); }), Contains("fx and fy must be > 0"));
  const Sequence ok = open_tum(d, o);
  CHECK_THAT(error_of([&] { (void)ok.load(3); }), Contains("frame index 3 out of range"));
}

TEST_CASE("dataset tum: ground-truth file errors", "[dataset][tum][errors]") {
  TempDir tmp("tum-err2");
  const fs::path d = tiny_tum(tmp, "seq", 3);
  const auto o = opts_for(32, 24);
  const fs::path g = d / "groundtruth.txt";
  const std::string orig = read_file(g);
  const size_t l = first_data_line(g) + 1;
  const std::string at = "groundtruth.txt:" + std::to_string(l) + ": ";
  auto with_line = [&](const std::string& text) {
    write_file(g, orig);
    replace_line(g, l, text);
    return error_of([&] { (void)open_tum(d, o); });
  };
  CHECK_THAT(with_line("0.033333 1 2 3 0 0 0"), Contains(at + "expected 8 fields"));
  CHECK_THAT(with_line("0.033333 1 2 3 0 0 0 1 5"), Contains(at + "expected 8 fields"));
  CHECK_THAT(with_line("0.033333 1 2 3 0 zero 0 1"), Contains(at + "qy 'zero' is not a number"));
  CHECK_THAT(with_line("0.033333 1 nan 3 0 0 0 1"), Contains(at + "ty 'nan' is not finite"));
  CHECK_THAT(with_line("0.033333 1 2 3 0 0 0 inf"), Contains(at + "qw 'inf' is not finite"));
  CHECK_THAT(with_line("0.033333 1 2 3 0 0 0 0"), Contains(at + "quaternion") && Contains("cannot be normalised"));
  CHECK_THAT(with_line("0.033333 1 2 3 1e-9 0 0 0"), Contains("cannot be normalised"));
  write_file(g, "# nothing\n");
  CHECK_THAT(error_of([&] { (void)open_tum(d, o); }), Contains("groundtruth.txt: present but lists no poses"));
  // Every message is one line.
  CHECK(with_line("0.033333 1 2 3 0 0 0 0").find('\n') == std::string::npos);
  // A comment line with garbage is fine.
  write_file(g, orig);
  replace_line(g, 1, "# any text 1 2 3");
  CHECK(open_tum(d, o).size() == 3);
}

TEST_CASE("dataset tum: image errors", "[dataset][tum][errors]") {
  TempDir tmp("tum-err3");
  const fs::path d = tiny_tum(tmp, "seq", 2);
  const fs::path other = tiny_tum(tmp, "small", 1, 16, 12);
  const auto o = opts_for(32, 24);
  const fs::path rgb0 = first_listed(d, "rgb.txt"), depth0 = first_listed(d, "depth.txt");
  const std::string rgb_bytes = read_file(rgb0), depth_bytes = read_file(depth0);
  auto restore = [&] {
    write_file(rgb0, rgb_bytes);
    write_file(depth0, depth_bytes);
  };
  auto err = [&](const DatasetOptions& opt) { return error_of([&] { (void)open_tum(d, opt); }); };

  write_file(rgb0, "this is not an image");
  CHECK_THAT(err(o), Contains(rgb0.filename().string() + ": unreadable or corrupt image"));
  restore();
  truncate_to(rgb0, 0.6);
  CHECK_THAT(err(o), Contains(rgb0.filename().string() + ": truncated PNG"));
  restore();
  write_file(rgb0, "");
  CHECK_THAT(err(o), Contains("image file is empty"));
  restore();
  {  // Corrupt data inside a structurally complete PNG (CRC / zlib errors).
    std::string b = rgb_bytes;
    for (size_t i = 60; i < b.size() - 20; i += 3) b[i] = char(b[i] ^ 0x5a);
    write_file(rgb0, b);
    CHECK_THAT(err(o), Contains("unreadable or corrupt image"));
  }
  restore();
  write_file(depth0, rgb_bytes);  // an 8-bit colour PNG as depth
  CHECK_THAT(err(o), Contains(depth0.filename().string() +
                              ": depth image must be 16-bit single-channel, got 8-bit 3-channel"));
  restore();
  write_file(rgb0, depth_bytes);  // a 16-bit PNG as colour
  CHECK_THAT(err(o), Contains("colour image must be 8-bit"));
  restore();
  write_file(depth0, read_file(first_listed(other, "depth.txt")));
  CHECK_THAT(err(o), Contains(depth0.filename().string() + ": depth image is 16x12 but the colour image is 32x24"));
  restore();
  // Explicit intrinsics take the size from frame 0; a later frame of another size is an error.
  const fs::path rgb1 = d / "rgb" / "0.033333.png";
  write_file(rgb1, read_file(first_listed(other, "rgb.txt")));
  const Sequence s = open_tum(d, o);
  CHECK_THAT(error_of([&] { (void)s.load(1); }), Contains("colour image is 16x12") && Contains("32x24"));
  // Only frame 0 is decoded while opening: a corrupt later frame is reported by load().
  write_file(rgb1, "garbage");
  const Sequence s1 = open_tum(d, o);
  CHECK_THAT(error_of([&] { (void)s1.load(1); }), Contains("0.033333.png: unreadable or corrupt image"));
  // check_first_frame = false: with a known camera nothing is decoded while opening.
  fs::rename(d, tmp / "rgbd_dataset_freiburg3_lazy");
  const fs::path d3 = tmp / "rgbd_dataset_freiburg3_lazy";
  write_file(d3 / "rgb" / "0.000000.png", "garbage");
  DatasetOptions lazy;
  lazy.check_first_frame = false;
  const Sequence s2 = open_tum(d3, lazy);
  CHECK_THAT(error_of([&] { (void)s2.load(0); }), Contains("unreadable or corrupt image"));
  // ... but explicit intrinsics need frame 0's size.
  lazy.intrinsics = o.intrinsics;
  CHECK_THAT(error_of([&] { (void)open_tum(d3, lazy); }), Contains("0.000000.png: unreadable or corrupt image"));
  fs::remove(d3 / "rgb" / "0.000000.png");
  CHECK_THAT(error_of([&] { (void)s2.load(0); }), Contains("image file does not exist"));
  CHECK_THAT(error_of([&] { (void)open_tum(d3, lazy); }), Contains("rgb.txt:") && Contains("does not exist"));
}

TEST_CASE("dataset tum: known camera whose size differs from the images", "[dataset][tum][errors]") {
  TempDir tmp("tum-err4");
  const fs::path d = tiny_tum(tmp, "rgbd_dataset_freiburg3_tiny", 1);
  CHECK_THAT(error_of([&] { (void)open_tum(d); }),
             Contains("colour image is 32x24 (3 channels) but the intrinsics are for 640x480"));
  // With explicit intrinsics the fr3 name no longer matters.
  CHECK(open_tum(d, opts_for(32, 24)).size() == 1);
}

TEST_CASE("dataset tum: in-memory list and trajectory parsers (issue 8)", "[dataset][tum]") {
  std::istringstream list("# comment\n1.5 rgb/a.png\n\n2.5\trgb/b.png\r\n");
  const auto l = read_tum_list(list, "rgb.txt");
  REQUIRE(l.size() == 2);
  CHECK(l[1].timestamp == 2.5);
  CHECK(l[1].path == "rgb/b.png");
  CHECK(l[1].line == 4);
  std::istringstream bad("1.5 rgb/a.png\n2.5\n");
  CHECK_THAT(error_of([&] { (void)read_tum_list(bad, "rgb.txt"); }), Contains("rgb.txt:2: expected 2 fields"));
  std::istringstream gt("0 1 2 3 0 0 0 1\n");
  const auto p = read_tum_poses(gt, "gt.txt");
  REQUIRE(p.size() == 1);
  CHECK(p[0].T_cw(0, 3) == -1.0);
  // A quoted line with control characters stays one printable line.
  std::istringstream ctl("1 2 \x1b[2J\x01\n");
  const std::string e = error_of([&] { (void)read_tum_list(ctl, "rgb.txt"); });
  CHECK_THAT(e, Contains("rgb.txt:1: expected 2 fields") && Contains("'1 2 ?[2J?'"));
}

TEST_CASE("dataset tum: an image path that is a folder names it (issue 8)", "[dataset][tum][errors]") {
  TempDir tmp("tum-folder-img");
  const fs::path d = tiny_tum(tmp, "seq", 2);
  const fs::path rgb0 = first_listed(d, "rgb.txt");
  fs::remove(rgb0);
  fs::create_directory(rgb0);
  CHECK_THAT(error_of([&] { (void)open_tum(d, opts_for(32, 24)); }),
             Contains(rgb0.filename().string() + ": is a folder, not an image file"));
}
