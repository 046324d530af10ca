// TUM RGB-D loader: list/ground-truth parsing, MonoGS association, camera table, RGB undistortion.
#include "rtgs/dataset/tum.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "detail.hpp"
#include "rtgs/golden/se3.hpp"

namespace rtgs::dataset {

namespace fs = std::filesystem;
using detail::TextLine;

namespace {
std::vector<TumListEntry> tum_list_from(const std::vector<TextLine>& lines, const fs::path& file) {
  std::vector<TumListEntry> out;
  for (const TextLine& l : lines) {
    detail::expect_fields(file, l, 2, "timestamp path");
    out.push_back({detail::parse_field(file, l, 0, "timestamp"), l.tokens[1], l.number});
  }
  return out;
}

std::vector<TimedPose> tum_poses_from(const std::vector<TextLine>& lines, const fs::path& file) {
  std::vector<TimedPose> out;
  for (const TextLine& l : lines) {
    detail::expect_fields(file, l, 8, "timestamp tx ty tz qx qy qz qw");
    static const char* kNames[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
    double v[8];
    for (size_t i = 0; i < 8; ++i) v[i] = detail::parse_field(file, l, i, kNames[i]);
    const double qn = std::sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
    if (!(qn > 1e-6))
      throw DatasetError(file.string(), l.number,
                         fmt::format("quaternion ({}, {}, {}, {}) has norm {:.3g}: cannot be normalised", v[4], v[5],
                                     v[6], v[7], qn));
    out.push_back({v[0], golden::T_cw_from_tum<double>(v[1], v[2], v[3], v[4], v[5], v[6], v[7])});
  }
  return out;
}
}  // namespace

std::vector<TumListEntry> read_tum_list(const fs::path& file) {
  return tum_list_from(detail::read_text_lines(file, "list file"), file);
}

std::vector<TumListEntry> read_tum_list(std::istream& in, const std::string& name) {
  return tum_list_from(detail::read_text_lines(in, name, "list file"), name);
}

std::vector<TimedPose> read_tum_poses(const fs::path& file) {
  return tum_poses_from(detail::read_text_lines(file, "trajectory file"), file);
}

std::vector<TimedPose> read_tum_poses(std::istream& in, const std::string& name) {
  return tum_poses_from(detail::read_text_lines(in, name, "trajectory file"), name);
}

namespace {
/// Index (into the original array) of the stamp nearest to t, and |Δt|; stamps sorted by
/// `order`. Ties go to the earlier stamp.
std::pair<size_t, double> nearest(const std::vector<double>& stamps, const std::vector<size_t>& order, double t) {
  auto it = std::lower_bound(order.begin(), order.end(), t, [&](size_t i, double v) { return stamps[i] < v; });
  size_t best = order.front();
  double bd = std::numeric_limits<double>::infinity();
  if (it != order.end()) { best = *it; bd = std::abs(stamps[*it] - t); }
  if (it != order.begin()) {
    const size_t p = *(it - 1);
    const double d = std::abs(stamps[p] - t);
    if (d <= bd) { best = p; bd = d; }
  }
  return {best, bd};
}

std::vector<size_t> sorted_order(const std::vector<double>& v) {
  std::vector<size_t> o(v.size());
  std::iota(o.begin(), o.end(), size_t(0));
  std::stable_sort(o.begin(), o.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  return o;
}
}  // namespace

std::vector<TumAssociation> associate_tum(const std::vector<double>& rgb, const std::vector<double>& depth,
                                          const std::vector<double>* gt, double max_dt, double frame_rate) {
  std::vector<TumAssociation> all;
  if (rgb.empty() || depth.empty() || (gt && gt->empty())) return all;
  const std::vector<size_t> dord = sorted_order(depth);
  std::vector<size_t> gord;
  if (gt) gord = sorted_order(*gt);
  for (size_t i = 0; i < rgb.size(); ++i) {
    const auto [di, ddt] = nearest(depth, dord, rgb[i]);
    if (!(ddt < max_dt)) continue;
    TumAssociation a;
    a.rgb = i;
    a.depth = di;
    if (gt) {
      const auto [gi, gdt] = nearest(*gt, gord, rgb[i]);
      if (!(gdt < max_dt)) continue;
      a.gt = gi;
    }
    all.push_back(a);
  }
  std::vector<TumAssociation> kept;
  for (const TumAssociation& a : all)
    if (kept.empty() || rgb[a.rgb] - rgb[kept.back().rgb] > 1.0 / frame_rate) kept.push_back(a);
  return kept;
}

std::optional<TumCamera> tum_camera_for(const std::string& folder_name) {
  const std::string n = detail::lower(folder_name);
  auto has = [&](const char* a, const char* b) {
    return n.find(a) != std::string::npos || n.find(b) != std::string::npos;
  };
  TumCamera c;
  auto set = [&c](const char* id, double fx, double fy, double cx, double cy, Distortion d) {
    c.id = id;
    c.intrinsics = Intrinsics(Pinhole{fx, fy, cx, cy}, 640, 480);
    c.distortion = d;
  };
  if (has("freiburg1", "fr1"))
    set("fr1", 517.306408, 516.469215, 318.643040, 255.313989, {0.262383, -0.953104, -0.005358, 0.002628, 1.163314});
  else if (has("freiburg2", "fr2"))
    set("fr2", 520.90862, 521.007327, 325.141442, 249.701764, {0.2312, -0.7849, -0.0033, -0.0001, 0.9172});
  else if (has("freiburg3", "fr3"))
    set("fr3", 535.4, 539.2, 320.1, 247.6, {});
  else
    return std::nullopt;
  return c;
}

namespace {
std::string rel(const fs::path& dir, const std::string& p) { return (dir / p).string(); }
}  // namespace

Sequence open_tum(const fs::path& dir_in, const DatasetOptions& opt) {
  detail::require_folder(dir_in, "TUM sequence folder");
  if (opt.stride == 0) throw DatasetError("frame stride must be >= 1");
  std::error_code ec;
  const fs::path dir = detail::normalised_folder(dir_in);
  const fs::path rgb_txt = dir / "rgb.txt", depth_txt = dir / "depth.txt", gt_txt = dir / "groundtruth.txt";
  const std::vector<TumListEntry> rgb = read_tum_list(rgb_txt);
  const std::vector<TumListEntry> depth = read_tum_list(depth_txt);
  if (rgb.empty()) throw DatasetError(rgb_txt.string(), "lists no colour images (empty sequence)");
  if (depth.empty()) throw DatasetError(depth_txt.string(), "lists no depth images (empty sequence)");

  SequenceInfo info;
  info.format = Format::tum;
  info.root = dir;
  info.name = dir.filename().string();

  std::vector<TimedPose> gt;
  const bool has_gt = fs::exists(gt_txt, ec);
  if (has_gt) {
    gt = read_tum_poses(gt_txt);
    if (gt.empty()) throw DatasetError(gt_txt.string(), "present but lists no poses");
  } else {
    info.notes.push_back(fmt::format("{}: no groundtruth.txt, frames have no ground-truth pose", dir.string()));
  }
  info.has_ground_truth = has_gt;

  std::vector<double> trgb, tdepth, tgt;
  for (const auto& e : rgb) trgb.push_back(e.timestamp);
  for (const auto& e : depth) tdepth.push_back(e.timestamp);
  for (const auto& p : gt) tgt.push_back(p.timestamp);
  const std::vector<TumAssociation> assoc = associate_tum(trgb, tdepth, has_gt ? &tgt : nullptr);
  if (assoc.empty())
    throw DatasetError(rgb_txt.string(), fmt::format("no colour time stamp associates with a depth{} time stamp "
                                                     "within {} s (zero frames)",
                                                     has_gt ? " and a ground-truth" : "", kTumMaxDt));

  // Camera.
  const std::optional<TumCamera> cam = tum_camera_for(info.name);
  info.depth_scale = detail::depth_scale_or(opt, kTumDepthScale);
  if (opt.distortion) info.distortion = *opt.distortion;
  else if (cam) info.distortion = cam->distortion;
  bool size_from_image = false;
  if (opt.intrinsics) {
    detail::check_pinhole(*opt.intrinsics);
    info.intrinsics = Intrinsics(*opt.intrinsics, 0, 0);
    size_from_image = true;
  } else if (cam) {
    info.intrinsics = cam->intrinsics;
    info.notes.push_back(fmt::format("TUM camera {} (from the folder name)", cam->id));
  } else {
    throw DatasetError(dir.string(), std::string("unknown TUM camera (folder name contains none of freiburg1/2/3, "
                                                 "fr1/2/3): pass the intrinsics fx,fy,cx,cy explicitly") +
                                         (fs::exists(dir / "intrinsics.txt", ec) ? " (see intrinsics.txt in the folder)"
                                                                                 : ""));
  }

  // Frames, then the user's stride / count.
  std::vector<FrameInfo> frames;
  std::vector<size_t> rgb_line, depth_line;
  for (size_t k = 0; k < assoc.size(); k += opt.stride) {
    if (opt.max_frames && frames.size() >= opt.max_frames) break;
    const TumAssociation& a = assoc[k];
    FrameInfo fi;
    fi.timestamp = rgb[a.rgb].timestamp;
    fi.rgb_file = rel(dir, rgb[a.rgb].path);
    fi.depth_file = rel(dir, depth[a.depth].path);
    if (a.gt) fi.T_cw = gt[*a.gt].T_cw;
    frames.push_back(std::move(fi));
    rgb_line.push_back(rgb[a.rgb].line);
    depth_line.push_back(depth[a.depth].line);
  }
  for (size_t k = 0; k < frames.size(); ++k) {
    if (!fs::exists(frames[k].rgb_file, ec))
      throw DatasetError(rgb_txt.string(), rgb_line[k], fmt::format("listed image {} does not exist", frames[k].rgb_file));
    if (!fs::exists(frames[k].depth_file, ec))
      throw DatasetError(depth_txt.string(), depth_line[k],
                         fmt::format("listed image {} does not exist", frames[k].depth_file));
  }
  if (assoc.size() < rgb.size())
    info.notes.push_back(fmt::format("{} of {} colour frames kept after association and {} fps subsampling",
                                     assoc.size(), rgb.size(), kTumFrameRate));

  if (size_from_image) {
    const cv::Mat first = detail::read_image(frames[0].rgb_file, cv::IMREAD_UNCHANGED);
    info.intrinsics.width = first.cols;
    info.intrinsics.height = first.rows;
  }
  return detail::image_sequence(std::move(info), std::move(frames), opt);
}

}  // namespace rtgs::dataset
