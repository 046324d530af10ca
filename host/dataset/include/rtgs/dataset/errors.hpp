// DatasetError: the one exception type of rtgs_dataset; its message names the file (and line).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace rtgs::dataset {

/// Thrown for every problem with a dataset on disk or a dataset argument. what() is one line:
/// "<file>:<line>: <message>" for text files, "<file>: <message>" otherwise, or just the message
/// when no file is involved. file() / line() give the parts (line() is 0 when not applicable).
class DatasetError : public std::runtime_error {
 public:
  explicit DatasetError(const std::string& message);
  DatasetError(const std::string& file, const std::string& message);
  DatasetError(const std::string& file, size_t line, const std::string& message);

  const std::string& file() const { return file_; }
  size_t line() const { return line_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_, message_;
  size_t line_ = 0;
};

}  // namespace rtgs::dataset
