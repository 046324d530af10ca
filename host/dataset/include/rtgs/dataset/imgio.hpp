// Image encoding and decoding (OpenCV's imgcodecs) loaded on first use: libopencv_imgcodecs
// brings in GDAL and ~140 other libraries whose start-up costs every process ~0.1 s, so it
// lives in a small plug-in (librtgs_imgcodecs.so) that only a process reading or writing an
// image loads. Same results as calling cv::imdecode / imwrite / imencode directly.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace rtgs::imgio {

/// OpenCV threw (the message), or the plug-in cannot be loaded (where it was looked for).
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// cv::imdecode: an empty Mat when the data do not decode.
cv::Mat imdecode(const std::vector<uchar>& bytes, int flags);
/// cv::imwrite: false when the file cannot be written (unknown extension, unwritable path).
bool imwrite(const std::string& path, const cv::Mat& m, const std::vector<int>& params = {});
/// cv::imencode.
bool imencode(const std::string& ext, const cv::Mat& m, std::vector<uchar>& buf, const std::vector<int>& params = {});

}  // namespace rtgs::imgio
