// Shared by the build's generators (rtgs-regmap-gen, rtgs-blocks-gen): fail with the
// generator's name, read numbers and strings of a YAML node.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

// GCC 12 false positive inside yaml-cpp iterators (see common/src/config.cpp).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic ignored "-Wdangling-pointer"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace rtgs::gen {

inline const char*& program() {
  static const char* p = "rtgs-gen";
  return p;
}

[[noreturn]] inline void fail(const std::string& m) {
  std::fprintf(stderr, "%s: error: %s\n", program(), m.c_str());
  std::exit(1);
}

/// n[key] as an unsigned number (decimal or 0x hex); fails naming `where` and the key.
inline uint64_t num(const YAML::Node& n, const char* key, const std::string& where) {
  if (!n[key]) fail(fmt::format("{}: missing '{}'", where, key));
  try {
    std::string s = n[key].as<std::string>();
    size_t pos = 0;
    uint64_t v = std::stoull(s, &pos, 0);
    if (pos != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    fail(fmt::format("{}: '{}' is not a number", where, key));
  }
}

/// The generator's start: names it for fail(), checks the three arguments, loads the YAML.
inline YAML::Node start(const char* name, int argc, char** argv, const char* input) {
  program() = name;
  if (argc != 4) fail(fmt::format("usage: {} {} out_header.h out_doc.md", name, input));
  try {
    return YAML::LoadFile(argv[1]);
  } catch (const YAML::Exception& e) {
    fail(fmt::format("{}: {}", argv[1], e.what()));
  }
}

inline std::string str(const YAML::Node& n, const char* key, const std::string& def = "") {
  return n[key] ? n[key].as<std::string>() : def;
}

}  // namespace rtgs::gen
