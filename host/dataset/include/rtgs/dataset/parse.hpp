// Strict parsers for the dataset-related strings of the command line (intrinsics, format).
#pragma once

#include <string>

#include "rtgs/dataset/sequence.hpp"

namespace rtgs::dataset {

/// "fx,fy,cx,cy": exactly four comma-separated finite numbers (surrounding blanks allowed),
/// fx > 0 and fy > 0. Throws DatasetError("intrinsics '<text>': ...").
Pinhole parse_intrinsics(const std::string& text);

/// "auto", "tum", "replica" or "synthetic" (case-insensitive). Throws DatasetError.
Format parse_format(const std::string& text);

/// A depth scale: one finite number > 0. Throws DatasetError.
double parse_depth_scale(const std::string& text);

}  // namespace rtgs::dataset
