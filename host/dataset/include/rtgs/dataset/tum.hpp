// TUM RGB-D loader: list/ground-truth parsing, MonoGS association, fr1/fr2/fr3 camera table, RGB undistortion.
#pragma once

#include <cstddef>
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "rtgs/dataset/options.hpp"
#include "rtgs/dataset/sequence.hpp"

namespace rtgs::dataset {

/// MonoGS association limits: max |Δt| to the nearest depth / GT stamp, and the frame rate of
/// the subsampling (keep a frame only if its RGB time is > 1/rate after the last kept one).
inline constexpr double kTumMaxDt = 0.08;
inline constexpr double kTumFrameRate = 32.0;
inline constexpr double kTumDepthScale = 5000.0;

/// One "timestamp path" line of rgb.txt / depth.txt.
struct TumListEntry {
  double timestamp = 0;
  std::string path;  ///< as written in the file (relative to the sequence folder)
  size_t line = 0;   ///< 1-based line number in the file
};

/// Parses a TUM list file: '#' comment lines and blank lines skipped, every other line exactly
/// "timestamp path" with a finite timestamp. Throws DatasetError (missing file, bad line).
std::vector<TumListEntry> read_tum_list(const std::filesystem::path& file);
/// Same from a stream (the file's contents); `name` stands for the file in error messages.
std::vector<TumListEntry> read_tum_list(std::istream& in, const std::string& name);

/// Parses a TUM trajectory / groundtruth file, lines "timestamp tx ty tz qx qy qz qw"
/// (camera-to-world), into world->camera poses. Throws DatasetError naming file:line for a
/// wrong field count, non-numeric or NaN/Inf fields, or a quaternion of norm < 1e-6.
std::vector<TimedPose> read_tum_poses(const std::filesystem::path& file);
/// Same from a stream; `name` stands for the file in error messages.
std::vector<TimedPose> read_tum_poses(std::istream& in, const std::string& name);

/// One associated frame: indices into the rgb / depth / gt arrays.
struct TumAssociation {
  size_t rgb = 0, depth = 0;
  std::optional<size_t> gt;  ///< empty when no GT stamps were given
};

/// MonoGS association: for every RGB stamp (in the given order) the nearest depth stamp and the
/// nearest GT stamp (gt may be null = no GT: depth only); keep the triple if every |Δt| <
/// max_dt; then keep a triple only if its RGB time is > 1/frame_rate after the last kept one
/// (the first association is always kept). No one-to-one enforcement.
std::vector<TumAssociation> associate_tum(const std::vector<double>& rgb, const std::vector<double>& depth,
                                          const std::vector<double>* gt, double max_dt = kTumMaxDt,
                                          double frame_rate = kTumFrameRate);

/// A TUM camera of the table in the math doc §11.1 (640×480).
struct TumCamera {
  std::string id;  ///< "fr1", "fr2", "fr3"
  Intrinsics intrinsics;
  Distortion distortion;
};
/// Camera from a folder name containing "freiburg1"/"fr1", "freiburg2"/"fr2" or
/// "freiburg3"/"fr3" (case-insensitive); nullopt otherwise.
std::optional<TumCamera> tum_camera_for(const std::string& folder_name);

/// Opens a TUM RGB-D sequence folder (rgb.txt, depth.txt, optional groundtruth.txt). Missing
/// groundtruth.txt: frames have no pose (noted in info().notes); GT stamps then do not take part
/// in the association. Colour: 8-bit /255, undistorted (initUndistortRectifyMap + bilinear remap,
/// new K = old K) when the distortion is non-zero; depth: 16-bit / depth_scale, NOT undistorted
/// (MonoGS quirk). Throws DatasetError.
Sequence open_tum(const std::filesystem::path& dir, const DatasetOptions& options = {});

}  // namespace rtgs::dataset
