// Parsers for rtgs-vp's string arguments (pose, intrinsics, image size): strict, and every
// error names the option and the offending text.
#pragma once

#include <array>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace rtgs::cli {

class ArgError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Exactly `n` comma-separated finite numbers.
inline std::vector<double> parse_numbers(const std::string& opt, const std::string& text, size_t n) {
  std::vector<double> v;
  size_t b = 0;
  while (true) {
    size_t e = text.find(',', b);
    std::string tok = text.substr(b, e == std::string::npos ? std::string::npos : e - b);
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (tok.empty() || end != tok.c_str() + tok.size() || !std::isfinite(x))
      throw ArgError(opt + ": '" + tok + "' is not a finite number (in '" + text + "')");
    v.push_back(x);
    if (e == std::string::npos) break;
    b = e + 1;
  }
  if (v.size() != n)
    throw ArgError(opt + ": expected " + std::to_string(n) + " comma-separated numbers, got " +
                   std::to_string(v.size()) + " in '" + text + "'");
  return v;
}

/// "WxH" with 1 <= W, H <= 16384.
inline std::array<int, 2> parse_size(const std::string& opt, const std::string& text) {
  auto x = text.find_first_of("xX");
  auto num = [&](const std::string& t) {
    char* end = nullptr;
    long v = std::strtol(t.c_str(), &end, 10);
    if (t.empty() || end != t.c_str() + t.size() || v < 1 || v > 16384)
      throw ArgError(opt + ": '" + text + "' is not WxH with 1..16384 pixels per side");
    return int(v);
  };
  if (x == std::string::npos) throw ArgError(opt + ": '" + text + "' is not WxH (e.g. 640x480)");
  return {num(text.substr(0, x)), num(text.substr(x + 1))};
}

}  // namespace rtgs::cli
