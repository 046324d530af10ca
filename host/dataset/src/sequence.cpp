// DatasetError and the Sequence container (lazy per-frame loading, frame selection).
#include "rtgs/dataset/sequence.hpp"

#include <utility>

#include <fmt/format.h>

#include "rtgs/dataset/errors.hpp"

namespace rtgs::dataset {

DatasetError::DatasetError(const std::string& message) : std::runtime_error(message), message_(message) {}

DatasetError::DatasetError(const std::string& file, const std::string& message)
    : std::runtime_error(file + ": " + message), file_(file), message_(message) {}

DatasetError::DatasetError(const std::string& file, size_t line, const std::string& message)
    : std::runtime_error(fmt::format("{}:{}: {}", file, line, message)), file_(file), message_(message),
      line_(line) {}

const char* format_name(Format f) {
  switch (f) {
    case Format::auto_detect: return "auto";
    case Format::tum: return "tum";
    case Format::replica: return "replica";
    case Format::synthetic: return "synthetic";
  }
  return "?";
}

Sequence::Sequence(SequenceInfo info, std::vector<FrameInfo> frames, Loader loader)
    : info_(std::move(info)), frames_(std::move(frames)),
      loader_(std::make_shared<const Loader>(std::move(loader))) {
  if (frames_.empty()) throw DatasetError(fmt::format("sequence '{}' is empty (no frames)", info_.name));
  if (!*loader_) throw DatasetError(fmt::format("sequence '{}' has no frame loader", info_.name));
}

const FrameInfo& Sequence::frame_info(size_t k) const {
  if (k >= frames_.size())
    throw DatasetError(fmt::format("frame index {} out of range (sequence '{}' has {} frames)", k, info_.name,
                                   frames_.size()));
  return frames_[k];
}

Frame Sequence::load(size_t k) const {
  const FrameInfo& fi = frame_info(k);
  Frame f;
  f.index = k;
  f.timestamp = fi.timestamp;
  f.T_cw = fi.T_cw;
  f.rgb_file = fi.rgb_file;
  f.depth_file = fi.depth_file;
  (*loader_)(fi, f);
  const Intrinsics& in = info_.intrinsics;
  const std::string rgb_name = fi.rgb_file.empty() ? fmt::format("{} frame {}", info_.name, k) : fi.rgb_file;
  const std::string depth_name = fi.depth_file.empty() ? fmt::format("{} frame {}", info_.name, k) : fi.depth_file;
  if (f.rgb.c != 3 || f.rgb.w != in.width || f.rgb.h != in.height)
    throw DatasetError(rgb_name, fmt::format("colour image is {}x{} ({} channels) but the intrinsics are for {}x{}",
                                             f.rgb.w, f.rgb.h, f.rgb.c, in.width, in.height));
  if (f.depth.c != 1 || f.depth.w != f.rgb.w || f.depth.h != f.rgb.h)
    throw DatasetError(depth_name, fmt::format("depth image is {}x{} but the colour image is {}x{}", f.depth.w,
                                               f.depth.h, f.rgb.w, f.rgb.h));
  return f;
}

golden::Camera<double> Sequence::camera(size_t k) const {
  const FrameInfo& fi = frame_info(k);
  golden::Camera<double> c = info_.intrinsics.camera<double>();
  if (fi.T_cw) c.set_T_cw(*fi.T_cw);
  return c;
}

std::vector<TimedPose> Sequence::ground_truth() const {
  if (!info_.has_ground_truth) throw DatasetError(fmt::format("sequence '{}' has no ground-truth poses", info_.name));
  std::vector<TimedPose> out;
  out.reserve(frames_.size());
  for (const FrameInfo& fi : frames_) out.push_back({fi.timestamp, fi.T_cw.value_or(Mat4d::Identity())});
  return out;
}

Sequence Sequence::subset(size_t max_frames, size_t stride) const {
  if (stride == 0) throw DatasetError(fmt::format("sequence '{}': frame stride must be >= 1", info_.name));
  std::vector<FrameInfo> sel;
  for (size_t k = 0; k < frames_.size() && (max_frames == 0 || sel.size() < max_frames); k += stride)
    sel.push_back(frames_[k]);
  Sequence s = *this;
  s.frames_ = std::move(sel);
  return s;
}

}  // namespace rtgs::dataset
