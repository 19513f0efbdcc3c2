#pragma once

// FieldReader: strict parsing of one line of a delimited text file (CSV, TUM, KITTI). Every error
// is an InputError naming the file, the line and the column, e.g.
//   "imu0/data.csv:12: column 3: 'abc' is not a number".
// Rejects a wrong field count, trailing characters, NaN and inf.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"

namespace mavis {

class FieldReader {
 public:
  // Splits `line` on `delimiter`; ' ' means any run of spaces and tabs. Whitespace around each
  // field is trimmed, and a trailing '\r' (Windows line end) is ignored.
  FieldReader(std::string_view line, const std::filesystem::path& path, std::int64_t line_no,
              char delimiter = ',');

  std::size_t size() const { return fields_.size(); }
  // Throws unless the line has exactly n fields (or, for the range form, lo..hi).
  void ExpectSize(std::size_t n) const;
  void ExpectSize(std::size_t lo, std::size_t hi) const;

  double Double(std::size_t i) const;  // finite only
  std::int64_t Int64(std::size_t i) const;
  Timestamp TimestampNs(std::size_t i) const { return Int64(i); }
  // Decimal seconds ("1403715273.262143") to nanoseconds, parsed exactly rather than through a
  // double so that 19-digit stamps survive.
  Timestamp SecondsAsNs(std::size_t i) const;
  Eigen::Vector3d Vector3(std::size_t first) const;
  const std::string& String(std::size_t i) const;

  [[noreturn]] void Fail(std::size_t column, const std::string& what) const;
  [[noreturn]] void Fail(const std::string& what) const;

 private:
  void CheckIndex(std::size_t i) const;

  std::vector<std::string> fields_;
  const std::filesystem::path& path_;  // not owned: a reader lives for one line of a loop
  std::int64_t line_no_;
};

// True for lines that carry no data: empty, only whitespace, or starting with '#'.
bool IsCommentOrBlank(std::string_view line);

}  // namespace mavis
