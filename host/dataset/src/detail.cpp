// Internal helpers of rtgs_dataset: strict text-line parsing and OpenCV image decoding/encoding.
#include "detail.hpp"

#include <memory>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "rtgs/dataset/imgio.hpp"
#include <opencv2/imgproc.hpp>

namespace rtgs::dataset::detail {

namespace {
std::string quote_line(const std::string& s) {
  std::string t = s;
  if (!t.empty() && t.back() == '\r') t.pop_back();
  if (t.size() > 80) t = t.substr(0, 77) + "...";
  return "'" + printable(t) + "'";
}
}  // namespace

std::string printable(std::string s) {
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return s;
}

std::vector<TextLine> read_text_lines(const fs::path& file, const char* what) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw DatasetError(file.string(), fmt::format("missing {}", what));
  if (fs::is_directory(file, ec)) throw DatasetError(file.string(), fmt::format("{} is a folder, not a file", what));
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DatasetError(file.string(), fmt::format("cannot open {}", what));
  return read_text_lines(in, file.string(), what);
}

std::vector<TextLine> read_text_lines(std::istream& in, const std::string& name, const char* what) {
  std::vector<TextLine> out;
  std::string s;
  size_t n = 0;
  while (std::getline(in, s)) {
    ++n;
    if (!s.empty() && s.back() == '\r') s.pop_back();
    size_t b = s.find_first_not_of(" \t");
    if (b == std::string::npos || s[b] == '#') continue;
    TextLine l;
    l.number = n;
    l.text = s;
    std::istringstream ss(s);
    std::string tok;
    while (ss >> tok) l.tokens.push_back(tok);
    out.push_back(std::move(l));
  }
  if (in.bad()) throw DatasetError(name, fmt::format("error reading {}", what));
  return out;
}

double parse_field(const fs::path& file, const TextLine& line, size_t index, const char* field) {
  const std::string& tok = line.tokens.at(index);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(tok.c_str(), &end);
  if (tok.empty() || end != tok.c_str() + tok.size())
    throw DatasetError(file.string(), line.number, fmt::format("{} '{}' is not a number", field, printable(tok)));
  if (!std::isfinite(v))
    throw DatasetError(file.string(), line.number, fmt::format("{} '{}' is not finite (NaN/Inf)", field, tok));
  return v;
}

void expect_fields(const fs::path& file, const TextLine& line, size_t n, const char* layout) {
  if (line.tokens.size() != n)
    throw DatasetError(file.string(), line.number,
                       fmt::format("expected {} fields ({}), got {} in {}", n, layout, line.tokens.size(),
                                   quote_line(line.text)));
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

fs::path normalised_folder(const fs::path& dir) {
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec);
  if (ec) p = dir;
  p = p.lexically_normal();
  if (p.filename().empty() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p;
}

void require_folder(const fs::path& dir, const char* what) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw DatasetError(dir.string(), fmt::format("{} does not exist", what));
  if (!fs::is_directory(dir, ec)) throw DatasetError(dir.string(), fmt::format("{} is not a folder", what));
}

cv::Mat read_image(const fs::path& file, int flags) {
  const std::string name = file.string();
  std::error_code ec;
  if (!fs::exists(file, ec)) throw DatasetError(name, "image file does not exist");
  if (fs::is_directory(file, ec)) throw DatasetError(name, "is a folder, not an image file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DatasetError(name, "cannot open image file");
  std::vector<uchar> bytes;
  try {
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::exception& e) {  // libstdc++'s filebuf throws on read errors
    throw DatasetError(name, fmt::format("error reading image file ({})", e.what()));
  }
  if (in.bad()) throw DatasetError(name, "error reading image file");
  if (bytes.empty()) throw DatasetError(name, "image file is empty");
  static const uchar kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() >= 8 && std::equal(kPng, kPng + 8, bytes.begin())) {
    // The last chunk must be IEND: length 0, "IEND", CRC.
    static const uchar kIend[8] = {0, 0, 0, 0, 'I', 'E', 'N', 'D'};
    if (bytes.size() < 20 || !std::equal(kIend, kIend + 8, bytes.end() - 12))
      throw DatasetError(name, "truncated PNG (does not end with an IEND chunk)");
  } else if (bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == 0xD8) {
    // EOI (FF D9) cannot occur inside entropy-coded data; allow a little trailing padding.
    bool eoi = false;
    const size_t from = bytes.size() > 64 ? bytes.size() - 64 : 1;
    for (size_t i = bytes.size() - 1; i > from && !eoi; --i) eoi = bytes[i - 1] == 0xFF && bytes[i] == 0xD9;
    if (!eoi) throw DatasetError(name, "truncated JPEG (no end-of-image marker)");
  }
  cv::Mat m;
  try {
    m = imgio::imdecode(bytes, flags);
  } catch (const imgio::Error& e) {
    throw DatasetError(name, fmt::format("cannot decode image ({})", e.what()));
  }
  if (m.empty()) throw DatasetError(name, "unreadable or corrupt image (decoder returned nothing)");
  return m;
}

namespace {
std::string describe(const cv::Mat& m) {
  const int d = m.depth();
  const char* dn = d == CV_8U ? "8-bit" : d == CV_16U ? "16-bit" : d == CV_32F ? "32-bit float" : "other-depth";
  return fmt::format("{} {}-channel", dn, m.channels());
}
}  // namespace

golden::Image<float> rgb_from_mat(const cv::Mat& m, const fs::path& file) {
  const int ch = m.channels();
  if (m.depth() != CV_8U || (ch != 1 && ch != 3 && ch != 4))
    throw DatasetError(file.string(), fmt::format("colour image must be 8-bit gray/RGB/RGBA, got {}", describe(m)));
  golden::Image<float> img(m.cols, m.rows, 3);
  const float k = 1.0f / 255.0f;
  float* r = img.plane(0);
  float* g = img.plane(1);
  float* b = img.plane(2);
  for (int y = 0; y < m.rows; ++y) {
    const uchar* p = m.ptr<uchar>(y);
    const size_t row = size_t(y) * size_t(m.cols);
    for (int x = 0; x < m.cols; ++x, p += ch) {
      if (ch == 1) {
        r[row + x] = g[row + x] = b[row + x] = float(p[0]) * k;
      } else {
        b[row + x] = float(p[0]) * k;
        g[row + x] = float(p[1]) * k;
        r[row + x] = float(p[2]) * k;
      }
    }
  }
  return img;
}

golden::Image<float> depth_from_mat(const cv::Mat& m, double scale, const fs::path& file) {
  if (m.depth() != CV_16U || m.channels() != 1)
    throw DatasetError(file.string(), fmt::format("depth image must be 16-bit single-channel, got {}", describe(m)));
  golden::Image<float> img(m.cols, m.rows, 1);
  const double inv = 1.0 / scale;
  for (int y = 0; y < m.rows; ++y) {
    const uint16_t* p = m.ptr<uint16_t>(y);
    float* o = img.plane(0) + size_t(y) * size_t(m.cols);
    for (int x = 0; x < m.cols; ++x) o[x] = float(double(p[x]) * inv);
  }
  return img;
}

cv::Mat mat_from_rgb(const golden::Image<float>& rgb) {
  cv::Mat m(rgb.h, rgb.w, CV_8UC3);
  for (int y = 0; y < rgb.h; ++y) {
    uchar* p = m.ptr<uchar>(y);
    for (int x = 0; x < rgb.w; ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = std::min(1.0f, std::max(0.0f, rgb.at(c, y, x)));
        p[3 * x + (2 - c)] = uchar(std::lround(v * 255.0f));
      }
  }
  return m;
}

cv::Mat mat_from_depth(const golden::Image<float>& depth, double scale) {
  cv::Mat m(depth.h, depth.w, CV_16UC1);
  for (int y = 0; y < depth.h; ++y) {
    uint16_t* p = m.ptr<uint16_t>(y);
    for (int x = 0; x < depth.w; ++x) {
      const double v = std::round(double(depth.at(0, y, x)) * scale);
      p[x] = (std::isfinite(v) && v > 0 && v <= 65535.0) ? uint16_t(v) : uint16_t(0);
    }
  }
  return m;
}

void write_image(const fs::path& file, const cv::Mat& m, const std::vector<int>& params) {
  bool ok = false;
  try {
    ok = imgio::imwrite(file.string(), m, params);
  } catch (const imgio::Error& e) {
    throw DatasetError(file.string(), fmt::format("cannot write image ({})", e.what()));
  }
  if (!ok) throw DatasetError(file.string(), "cannot write image");
}

Undistorter::Undistorter(const Intrinsics& in, const Distortion& d) {
  cv::Mat K = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
  cv::Mat D = (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
  cv::initUndistortRectifyMap(K, D, cv::Mat::eye(3, 3, CV_64F), K, cv::Size(in.width, in.height), CV_32FC1, map1,
                              map2);
}

cv::Mat Undistorter::apply(const cv::Mat& img) const {
  cv::Mat out;
  cv::remap(img, out, map1, map2, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}

golden::Image<float> load_rgb(const std::string& file, const Undistorter* und, int W, int H) {
  cv::Mat c = read_image(file, cv::IMREAD_UNCHANGED);
  if (c.depth() == CV_8U && c.channels() == 4) cv::cvtColor(c, c, cv::COLOR_BGRA2BGR);
  if (und && c.cols == W && c.rows == H && c.depth() == CV_8U) c = und->apply(c);
  return rgb_from_mat(c, file);
}

golden::Image<float> load_depth(const std::string& file, double scale) {
  return depth_from_mat(read_image(file, cv::IMREAD_UNCHANGED), scale, file);
}

double depth_scale_or(const DatasetOptions& o, double def) {
  if (!o.depth_scale) return def;
  const double s = *o.depth_scale;
  if (!std::isfinite(s) || s <= 0) throw DatasetError(fmt::format("depth scale {} must be finite and > 0", s));
  return s;
}

void check_pinhole(const Pinhole& p) {
  if (!std::isfinite(p.fx) || !std::isfinite(p.fy) || !std::isfinite(p.cx) || !std::isfinite(p.cy))
    throw DatasetError(fmt::format("intrinsics {},{},{},{}: every value must be finite", p.fx, p.fy, p.cx, p.cy));
  if (p.fx <= 0 || p.fy <= 0)
    throw DatasetError(fmt::format("intrinsics {},{},{},{}: fx and fy must be > 0", p.fx, p.fy, p.cx, p.cy));
}

Sequence image_sequence(SequenceInfo info, std::vector<FrameInfo> frames, const DatasetOptions& opt) {
  std::shared_ptr<const Undistorter> und;
  if (info.distortion.any()) und = std::make_shared<const Undistorter>(info.intrinsics, info.distortion);
  const double scale = info.depth_scale;
  const int W = info.intrinsics.width, H = info.intrinsics.height;
  Sequence::Loader loader = [und, scale, W, H](const FrameInfo& fi, Frame& f) {
    f.rgb = load_rgb(fi.rgb_file, und.get(), W, H);
    f.depth = load_depth(fi.depth_file, scale);
  };
  Sequence seq(std::move(info), std::move(frames), std::move(loader));
  if (opt.check_first_frame) (void)seq.load(0);
  return seq;
}

}  // namespace rtgs::dataset::detail
