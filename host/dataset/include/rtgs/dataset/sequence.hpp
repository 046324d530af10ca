// Frame / Sequence model shared by every dataset source: intrinsics, distortion, lazily loaded frames.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rtgs/dataset/errors.hpp"
#include "rtgs/golden/types.hpp"

namespace rtgs::dataset {

using Mat4d = golden::Mat4<double>;
using Vec3d = golden::Vec3<double>;

/// Where a sequence comes from. auto_detect is only meaningful as a loader option.
enum class Format { auto_detect, tum, replica, synthetic };
/// "auto", "tum", "replica", "synthetic".
const char* format_name(Format f);

/// Pinhole parameters without an image size (what a user passes as "fx,fy,cx,cy").
/// OpenCV convention: pixel (x, y) has its centre at integer coordinates.
struct Pinhole {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

/// Pinhole intrinsics plus the image size they belong to.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;

  Intrinsics() = default;
  Intrinsics(const Pinhole& p, int w, int h) : fx(p.fx), fy(p.fy), cx(p.cx), cy(p.cy), width(w), height(h) {}
  Pinhole pinhole() const { return {fx, fy, cx, cy}; }
  /// A golden camera with these intrinsics and the identity pose.
  template <class S = double> golden::Camera<S> camera() const {
    golden::Camera<S> c;
    c.width = width; c.height = height;
    c.fx = S(fx); c.fy = S(fy); c.cx = S(cx); c.cy = S(cy);
    return c;
  }
};

/// OpenCV radial-tangential distortion (k1, k2, p1, p2, k3). All zero = undistorted.
struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  bool any() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }
};

/// A pose with its time stamp (TUM trajectory line). T_cw is world->camera as everywhere in
/// the project; TUM files hold the camera-to-world inverse.
struct TimedPose {
  double timestamp = 0;
  Mat4d T_cw = Mat4d::Identity();
};

/// Per-frame metadata (no pixels): what a sequence keeps in memory for every frame.
struct FrameInfo {
  double timestamp = 0;
  std::optional<Mat4d> T_cw;  ///< ground-truth world->camera pose, if the dataset has one
  std::string rgb_file;       ///< source colour file (empty for the synthetic scene)
  std::string depth_file;     ///< source depth file (empty for the synthetic scene)
};

/// One loaded frame.
struct Frame {
  size_t index = 0;           ///< index within its Sequence
  double timestamp = 0;       ///< seconds
  golden::Image<float> rgb;   ///< 3 planes (R, G, B), values in [0, 1]
  golden::Image<float> depth; ///< 1 plane, metres along the camera z axis, 0 = invalid
  std::optional<Mat4d> T_cw;  ///< ground-truth world->camera pose, if available
  std::string rgb_file, depth_file;
};

/// Sequence-level description.
struct SequenceInfo {
  std::string name;              ///< e.g. the folder name, or "synthetic-seed1"
  Format format = Format::synthetic;
  std::filesystem::path root;    ///< dataset folder (empty for the synthetic scene)
  Intrinsics intrinsics;         ///< of the delivered (undistorted) images
  Distortion distortion;         ///< of the raw colour images (the loader removes it from RGB)
  double depth_scale = 1.0;      ///< raw depth units per metre (5000 TUM, 6553.5 Replica)
  bool has_ground_truth = false; ///< every frame has T_cw
  std::vector<std::string> notes;///< human-readable remarks (e.g. "no groundtruth.txt: ...")
};

/// A sequence of RGB-D frames whose pixels are produced on demand by a loader function (so a
/// long sequence does not sit in memory). Copies share the loader. load() is const and may be
/// called from several threads at once.
class Sequence {
 public:
  /// Fills frame.rgb and frame.depth for the given metadata; throws DatasetError.
  using Loader = std::function<void(const FrameInfo& info, Frame& frame)>;

  /// Throws DatasetError if frames is empty ("empty sequence").
  Sequence(SequenceInfo info, std::vector<FrameInfo> frames, Loader loader);

  const SequenceInfo& info() const { return info_; }
  const std::string& name() const { return info_.name; }
  Format format() const { return info_.format; }
  const Intrinsics& intrinsics() const { return info_.intrinsics; }
  const Distortion& distortion() const { return info_.distortion; }
  double depth_scale() const { return info_.depth_scale; }
  bool has_ground_truth() const { return info_.has_ground_truth; }
  size_t size() const { return frames_.size(); }

  /// Metadata of frame k; throws DatasetError if k >= size().
  const FrameInfo& frame_info(size_t k) const;
  /// Decodes frame k: rgb 3×H×W and depth 1×H×W at intrinsics().width × height. Throws
  /// DatasetError (index out of range, unreadable/corrupt image, wrong image size or type).
  Frame load(size_t k) const;
  /// Golden camera of frame k: the intrinsics and the ground-truth pose (identity without GT).
  golden::Camera<double> camera(size_t k) const;
  /// Ground-truth poses of all frames with time stamps; throws DatasetError without GT.
  std::vector<TimedPose> ground_truth() const;

  /// Every stride-th frame (starting at 0), at most max_frames of them (0 = no limit).
  /// Throws DatasetError if stride is 0.
  Sequence subset(size_t max_frames, size_t stride = 1) const;

 private:
  SequenceInfo info_;
  std::vector<FrameInfo> frames_;
  std::shared_ptr<const Loader> loader_;
};

}  // namespace rtgs::dataset
