// Strict parsers for the dataset-related strings of the command line (intrinsics, format, depth scale).
#include "rtgs/dataset/parse.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <vector>

#include <fmt/format.h>

#include "detail.hpp"

namespace rtgs::dataset {

namespace {
std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

/// Finite number or nullopt-like failure (returns false).
bool to_number(const std::string& tok, double& v) {
  const std::string t = trim(tok);
  if (t.empty()) return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size() && std::isfinite(v);
}
}  // namespace

Pinhole parse_intrinsics(const std::string& text) {
  auto fail = [&](const std::string& why) {
    throw DatasetError(fmt::format("intrinsics '{}': {} (expected fx,fy,cx,cy, e.g. 525,525,319.5,239.5)",
                                   detail::printable(text), why));
  };
  std::vector<std::string> toks;
  size_t b = 0;
  while (true) {
    const size_t e = text.find(',', b);
    toks.push_back(text.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  if (toks.size() != 4) fail(fmt::format("{} comma-separated values instead of 4", toks.size()));
  double v[4];
  static const char* kNames[4] = {"fx", "fy", "cx", "cy"};
  for (int i = 0; i < 4; ++i)
    if (!to_number(toks[size_t(i)], v[i]))
      fail(fmt::format("{} = '{}' is not a finite number", kNames[i], detail::printable(trim(toks[size_t(i)]))));
  if (v[0] <= 0) fail("fx must be > 0");
  if (v[1] <= 0) fail("fy must be > 0");
  return {v[0], v[1], v[2], v[3]};
}

Format parse_format(const std::string& text) {
  const std::string t = detail::lower(trim(text));
  if (t == "auto") return Format::auto_detect;
  if (t == "tum") return Format::tum;
  if (t == "replica") return Format::replica;
  if (t == "synthetic") return Format::synthetic;
  throw DatasetError(
      fmt::format("dataset format '{}': expected auto, tum, replica or synthetic", detail::printable(text)));
}

double parse_depth_scale(const std::string& text) {
  double v = 0;
  if (!to_number(text, v) || v <= 0)
    throw DatasetError(
        fmt::format("depth scale '{}': expected one finite number > 0 (e.g. 5000)", detail::printable(text)));
  return v;
}

}  // namespace rtgs::dataset
