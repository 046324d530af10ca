// Dataset format auto-detection and the format-independent open_dataset entry point.
#include "rtgs/dataset/dataset.hpp"

#include <fmt/format.h>

#include "detail.hpp"

namespace rtgs::dataset {

namespace fs = std::filesystem;

Format detect_format(const fs::path& dir) {
  detail::require_folder(dir, "dataset folder");
  std::error_code ec;
  if (fs::is_regular_file(dir / "rgb.txt", ec)) return Format::tum;
  if (fs::is_directory(dir / "results", ec) && fs::is_regular_file(dir / "traj.txt", ec)) return Format::replica;
  throw DatasetError(dir.string(), "cannot detect the dataset format: no rgb.txt (TUM RGB-D) and no results/ + "
                                   "traj.txt (Replica)");
}

Sequence open_dataset(const fs::path& dir, const DatasetOptions& options) {
  const Format f = options.format == Format::auto_detect ? detect_format(dir) : options.format;
  switch (f) {
    case Format::tum: return open_tum(dir, options);
    case Format::replica: return open_replica(dir, options);
    case Format::synthetic:
    case Format::auto_detect: break;
  }
  throw DatasetError(dir.string(), fmt::format("format '{}' cannot be opened from a folder", format_name(f)));
}

}  // namespace rtgs::dataset
