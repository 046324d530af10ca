// Replica (NICE-SLAM release) loader: results/frameNNNNNN.jpg, results/depthNNNNNN.png, traj.txt.
#include "rtgs/dataset/replica.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <utility>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "detail.hpp"
#include "rtgs/golden/se3.hpp"

namespace rtgs::dataset {

namespace fs = std::filesystem;

Intrinsics replica_default_intrinsics() { return Intrinsics(Pinhole{600.0, 600.0, 599.5, 339.5}, 1200, 680); }

namespace {
std::vector<Mat4d> replica_trajectory_from(const std::vector<detail::TextLine>& lines, const fs::path& file) {
  std::vector<Mat4d> out;
  for (const detail::TextLine& l : lines) {
    detail::expect_fields(file, l, 16, "row-major 4x4 camera-to-world matrix");
    Mat4d c2w;
    for (int i = 0; i < 16; ++i) {
      const std::string field = fmt::format("matrix element ({},{})", i / 4, i % 4);
      c2w(i / 4, i % 4) = detail::parse_field(file, l, size_t(i), field.c_str());
    }
    if (std::abs(c2w(3, 0)) > 1e-6 || std::abs(c2w(3, 1)) > 1e-6 || std::abs(c2w(3, 2)) > 1e-6 ||
        std::abs(c2w(3, 3) - 1.0) > 1e-6)
      throw DatasetError(file.string(), l.number, "last matrix row is not 0 0 0 1");
    const golden::Mat3<double> R = c2w.block<3, 3>(0, 0);
    const double orth = (R.transpose() * R - golden::Mat3<double>::Identity()).cwiseAbs().maxCoeff();
    if (orth > 1e-3 || R.determinant() < 0)
      throw DatasetError(file.string(), l.number,
                         fmt::format("rotation block is not a rotation (|R^T R - I| = {:.3g}, det = {:.3g})", orth,
                                     R.determinant()));
    out.push_back(golden::se3_inverse<double>(c2w));
  }
  return out;
}
}  // namespace

std::vector<Mat4d> read_replica_trajectory(const fs::path& file) {
  return replica_trajectory_from(detail::read_text_lines(file, "trajectory file"), file);
}

std::vector<Mat4d> read_replica_trajectory(std::istream& in, const std::string& name) {
  return replica_trajectory_from(detail::read_text_lines(in, name, "trajectory file"), name);
}

namespace {
/// "frame000123.jpg" -> "000123"; empty if the name does not match prefix + digits + suffix.
std::string number_of(const std::string& name, const std::string& prefix, const std::string& suffix) {
  if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    return {};
  std::string d = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (!std::all_of(d.begin(), d.end(), [](unsigned char c) { return std::isdigit(c) != 0; })) return {};
  return d;
}
}  // namespace

Sequence open_replica(const fs::path& dir_in, const DatasetOptions& opt) {
  detail::require_folder(dir_in, "Replica scene folder");
  if (opt.stride == 0) throw DatasetError("frame stride must be >= 1");
  std::error_code ec;
  const fs::path dir = detail::normalised_folder(dir_in);
  const fs::path results = dir / "results", traj = dir / "traj.txt";
  detail::require_folder(results, "Replica results folder");
  const std::vector<Mat4d> poses = read_replica_trajectory(traj);

  std::vector<std::string> numbers;
  for (const auto& e : fs::directory_iterator(results, ec)) {
    const std::string n = number_of(e.path().filename().string(), "frame", ".jpg");
    if (!n.empty()) numbers.push_back(n);
  }
  if (ec) throw DatasetError(results.string(), fmt::format("cannot list folder ({})", ec.message()));
  std::sort(numbers.begin(), numbers.end());
  if (numbers.empty()) throw DatasetError(results.string(), "holds no frameNNNNNN.jpg images (empty sequence)");
  if (poses.size() < numbers.size())
    throw DatasetError(traj.string(), fmt::format("has {} poses but {} holds {} frames", poses.size(),
                                                  results.string(), numbers.size()));

  SequenceInfo info;
  info.format = Format::replica;
  info.root = dir;
  info.name = dir.filename().string();
  info.has_ground_truth = true;
  info.depth_scale = detail::depth_scale_or(opt, kReplicaDepthScale);
  if (opt.distortion) info.distortion = *opt.distortion;
  if (poses.size() > numbers.size())
    info.notes.push_back(fmt::format("{}: {} poses for {} frames, extra poses ignored", traj.string(), poses.size(),
                                     numbers.size()));

  std::vector<FrameInfo> frames;
  for (size_t k = 0; k < numbers.size(); k += opt.stride) {
    if (opt.max_frames && frames.size() >= opt.max_frames) break;
    FrameInfo fi;
    fi.timestamp = double(k) / kReplicaFps;
    fi.T_cw = poses[k];
    fi.rgb_file = (results / ("frame" + numbers[k] + ".jpg")).string();
    fi.depth_file = (results / ("depth" + numbers[k] + ".png")).string();
    if (!fs::exists(fi.depth_file, ec))
      throw DatasetError(fi.depth_file, fmt::format("missing depth image for {}", fi.rgb_file));
    frames.push_back(std::move(fi));
  }

  if (opt.intrinsics) {
    detail::check_pinhole(*opt.intrinsics);
    const cv::Mat first = detail::read_image(frames[0].rgb_file, cv::IMREAD_UNCHANGED);
    info.intrinsics = Intrinsics(*opt.intrinsics, first.cols, first.rows);
  } else {
    info.intrinsics = replica_default_intrinsics();
  }

  return detail::image_sequence(std::move(info), std::move(frames), opt);
}

}  // namespace rtgs::dataset
