// Shared helpers of the dataset tests: scratch folders, file edits, error capture.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "rtgs/dataset/errors.hpp"

namespace rtgs::dataset::test {

namespace fs = std::filesystem;

/// A fresh folder under $RTGS_BINARY_DIR/test_tmp/dataset (or the system temp folder), removed
/// at the end of the test.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    static int counter = 0;
    const char* b = std::getenv("RTGS_BINARY_DIR");
    const fs::path base = b ? fs::path(b) / "test_tmp" / "dataset" : fs::temp_directory_path() / "rtgs_dataset_tests";
    path = base / (tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  fs::path operator/(const std::string& s) const { return path / s; }
};

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

inline std::vector<std::string> read_lines(const fs::path& p) {
  std::vector<std::string> lines;
  std::istringstream in(read_file(p));
  std::string s;
  while (std::getline(in, s)) lines.push_back(s);
  return lines;
}

inline void write_lines(const fs::path& p, const std::vector<std::string>& lines) {
  std::string t;
  for (const auto& l : lines) t += l + "\n";
  write_file(p, t);
}

/// Replaces 1-based line `n` of a text file.
inline void replace_line(const fs::path& p, size_t n, const std::string& text) {
  auto lines = read_lines(p);
  lines.at(n - 1) = text;
  write_lines(p, lines);
}

/// 1-based number of the first line starting with `prefix` that is not a comment.
inline size_t first_data_line(const fs::path& p) {
  auto lines = read_lines(p);
  for (size_t i = 0; i < lines.size(); ++i)
    if (!lines[i].empty() && lines[i][0] != '#') return i + 1;
  return 0;
}

inline void truncate_to(const fs::path& p, double fraction) {
  const auto size = fs::file_size(p);
  fs::resize_file(p, static_cast<std::uintmax_t>(double(size) * fraction));
}

/// what() of the DatasetError thrown by f, "NO ERROR" if none, "WRONG TYPE: ..." for another type.
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const DatasetError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("WRONG TYPE: ") + e.what();
  }
  return "NO ERROR";
}

}  // namespace rtgs::dataset::test
