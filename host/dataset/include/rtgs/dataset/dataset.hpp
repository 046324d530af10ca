// Opening a dataset folder of any supported format (auto-detection between TUM RGB-D and Replica).
#pragma once

#include <filesystem>

#include "rtgs/dataset/options.hpp"
#include "rtgs/dataset/replica.hpp"
#include "rtgs/dataset/sequence.hpp"
#include "rtgs/dataset/tum.hpp"

namespace rtgs::dataset {

/// tum if <dir>/rgb.txt exists, replica if <dir>/results/ and <dir>/traj.txt exist. Throws
/// DatasetError if dir does not exist / is not a folder, or neither layout matches.
Format detect_format(const std::filesystem::path& dir);

/// Opens dir with options.format (auto-detected if auto_detect); Format::synthetic is rejected
/// (use make_synthetic_sequence). Throws DatasetError.
Sequence open_dataset(const std::filesystem::path& dir, const DatasetOptions& options = {});

}  // namespace rtgs::dataset
