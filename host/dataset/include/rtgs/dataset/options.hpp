// Options shared by the dataset loaders (format, intrinsics/distortion/depth-scale overrides, frame selection).
#pragma once

#include <cstddef>
#include <optional>

#include "rtgs/dataset/sequence.hpp"

namespace rtgs::dataset {

struct DatasetOptions {
  /// auto_detect: TUM if <dir>/rgb.txt exists, Replica if <dir>/results/ and <dir>/traj.txt exist.
  Format format = Format::auto_detect;
  /// Replaces the loader's pinhole (TUM camera table / Replica default). The image size is then
  /// taken from the first colour image.
  std::optional<Pinhole> intrinsics;
  /// Replaces the distortion of the raw colour images (TUM: else from the camera table; give
  /// Distortion{} to switch undistortion off). Replica is never distorted unless given here.
  std::optional<Distortion> distortion;
  /// Raw depth units per metre (TUM 5000, Replica 6553.5 by default). Must be finite and > 0.
  std::optional<double> depth_scale;
  /// After the loader's own selection (TUM association and 32 fps subsampling): keep every
  /// stride-th frame, then at most max_frames of those (0 = all).
  size_t max_frames = 0;
  size_t stride = 1;
  /// Decode frame 0 while opening, so corrupt images / size mismatches are reported at once.
  /// (With explicit intrinsics frame 0's colour image is always decoded, for the image size.)
  bool check_first_frame = true;
};

}  // namespace rtgs::dataset
