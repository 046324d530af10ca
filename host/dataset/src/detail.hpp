// Internal helpers of rtgs_dataset: strict text-line parsing and OpenCV image decoding/encoding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rtgs/dataset/errors.hpp"
#include "rtgs/dataset/options.hpp"
#include "rtgs/dataset/sequence.hpp"

namespace rtgs::dataset::detail {

namespace fs = std::filesystem;

/// A non-blank, non-comment line split at whitespace.
struct TextLine {
  size_t number = 0;  ///< 1-based
  std::string text;
  std::vector<std::string> tokens;
};

/// Reads file (what = "list file", "trajectory", ... for the error message); skips blank lines
/// and lines whose first non-blank character is '#'. Throws DatasetError if missing/unreadable.
std::vector<TextLine> read_text_lines(const fs::path& file, const char* what);
/// Same from a stream; `name` stands for the file in error messages.
std::vector<TextLine> read_text_lines(std::istream& in, const std::string& name, const char* what);

/// Parses one token as a finite double; throws DatasetError(file, line, ...) naming the field.
double parse_field(const fs::path& file, const TextLine& line, size_t index, const char* field);

/// Checks line.tokens.size() == n; throws DatasetError(file, line, ...) quoting the line.
void expect_fields(const fs::path& file, const TextLine& line, size_t n, const char* layout);

/// Copy with control characters replaced by '?' (user text quoted in a one-line message).
std::string printable(std::string s);

/// Lower-case copy.
std::string lower(std::string s);

/// Absolute, lexically normalised folder path without a trailing separator (symlinks kept, so
/// the name the user gave is the one used for camera detection).
fs::path normalised_folder(const fs::path& dir);

/// Throws DatasetError if dir does not exist or is not a folder.
void require_folder(const fs::path& dir, const char* what);

/// Reads and decodes an image file with cv::imdecode (flags as cv::imread), after checking that
/// a PNG ends with its IEND chunk and a JPEG with its EOI marker (truncation); throws
/// DatasetError naming the file for a missing, unreadable, truncated or undecodable image.
cv::Mat read_image(const fs::path& file, int flags);

/// 8-bit 1/3/4-channel BGR(A) → 3-plane RGB float in [0, 1]. Throws DatasetError otherwise.
golden::Image<float> rgb_from_mat(const cv::Mat& m, const fs::path& file);
/// 16-bit single-channel → metres (value / scale). Throws DatasetError otherwise.
golden::Image<float> depth_from_mat(const cv::Mat& m, double scale, const fs::path& file);

/// RGB float [0,1] → 8-bit BGR; depth metres → 16-bit (round(z·scale), 0 if out of range).
cv::Mat mat_from_rgb(const golden::Image<float>& rgb);
cv::Mat mat_from_depth(const golden::Image<float>& depth, double scale);
/// cv::imwrite with an error check.
void write_image(const fs::path& file, const cv::Mat& m, const std::vector<int>& params = {});

/// OpenCV undistortion maps (initUndistortRectifyMap with new K = old K, CV_32FC1) shared by
/// every frame of a sequence; apply() is a bilinear remap (border: constant 0) and is const.
struct Undistorter {
  cv::Mat map1, map2;
  Undistorter(const Intrinsics& in, const Distortion& d);
  cv::Mat apply(const cv::Mat& img) const;
};

/// Reads a colour image (8-bit, BGRA reduced to BGR), undistorts it if und is set and the size
/// is W×H, and converts it to RGB float. Throws DatasetError.
golden::Image<float> load_rgb(const std::string& file, const Undistorter* und, int W, int H);
/// Reads a 16-bit depth PNG as metres. Throws DatasetError.
golden::Image<float> load_depth(const std::string& file, double scale);

/// Validates an optional depth-scale override (finite, > 0) and returns it or the default.
double depth_scale_or(const DatasetOptions& o, double def);
/// Validates an optional pinhole override (finite, fx, fy > 0).
void check_pinhole(const Pinhole& p);

/// A sequence of image files (TUM, Replica): lazy loader of colour (undistorted when the
/// sequence has distortion) and depth; frame 0 decoded now when opt.check_first_frame.
Sequence image_sequence(SequenceInfo info, std::vector<FrameInfo> frames, const DatasetOptions& opt);

}  // namespace rtgs::dataset::detail
