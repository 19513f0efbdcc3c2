#include "mavis/io/field_reader.h"

#include <charconv>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "mavis/base/errors.h"

namespace mavis {

namespace {

// GCC and Clang both have a 128-bit integer; __extension__ keeps -Wpedantic quiet about it.
__extension__ using Int128 = __int128;

std::string_view Trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

}  // namespace

bool IsCommentOrBlank(std::string_view line) {
  const std::string_view t = Trim(line);
  return t.empty() || t.front() == '#';
}

FieldReader::FieldReader(std::string_view line, const std::filesystem::path& path,
                         std::int64_t line_no, char delimiter)
    : path_(path), line_no_(line_no) {
  line = Trim(line);
  if (delimiter == ' ') {
    std::size_t pos = 0;
    while (pos < line.size()) {
      const auto start = line.find_first_not_of(" \t", pos);
      if (start == std::string_view::npos) break;
      auto end = line.find_first_of(" \t", start);
      if (end == std::string_view::npos) end = line.size();
      fields_.emplace_back(line.substr(start, end - start));
      pos = end;
    }
    return;
  }
  std::size_t pos = 0;
  while (true) {
    const auto end = line.find(delimiter, pos);
    fields_.emplace_back(Trim(line.substr(pos, end == std::string_view::npos ? end : end - pos)));
    if (end == std::string_view::npos) break;
    pos = end + 1;
  }
}

void FieldReader::ExpectSize(std::size_t n) const {
  if (fields_.size() != n) Fail(fmt::format("expected {} fields, got {}", n, fields_.size()));
}

void FieldReader::ExpectSize(std::size_t lo, std::size_t hi) const {
  if (fields_.size() < lo || fields_.size() > hi) {
    Fail(fmt::format("expected {} to {} fields, got {}", lo, hi, fields_.size()));
  }
}

void FieldReader::CheckIndex(std::size_t i) const {
  if (i >= fields_.size()) {
    Fail(fmt::format("missing column {} (the line has {} fields)", i + 1, fields_.size()));
  }
}

double FieldReader::Double(std::size_t i) const {
  CheckIndex(i);
  const std::string& s = fields_[i];
  double value = 0.0;
  const char* begin = s.data();
  const char* end = s.data() + s.size();
  if (!s.empty() && *begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (s.empty() || ec == std::errc::invalid_argument || ptr != end) {
    Fail(i, fmt::format("'{}' is not a number", s));
  }
  if (ec == std::errc::result_out_of_range || !std::isfinite(value)) {
    Fail(i, fmt::format("'{}' is not a finite number", s));
  }
  return value;
}

std::int64_t FieldReader::Int64(std::size_t i) const {
  CheckIndex(i);
  const std::string& s = fields_[i];
  std::int64_t value = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec == std::errc::invalid_argument || ptr != s.data() + s.size()) {
    Fail(i, fmt::format("'{}' is not an integer", s));
  }
  if (ec == std::errc::result_out_of_range) Fail(i, fmt::format("'{}' is out of range", s));
  return value;
}

Timestamp FieldReader::SecondsAsNs(std::size_t i) const {
  CheckIndex(i);
  const std::string& s = fields_[i];
  // Parsed digit by digit, never through a double: a 19-digit EuRoC stamp written as seconds
  // (plain "1403715273.262142976" or exponent form "1.403715273262142976e+09") comes back exact.
  std::string_view body = s;
  const bool negative = !body.empty() && body.front() == '-';
  if (!body.empty() && (body.front() == '-' || body.front() == '+')) body.remove_prefix(1);
  int exponent = 0;
  if (const auto e = body.find_first_of("eE"); e != std::string_view::npos) {
    const std::string_view exp_text = body.substr(e + 1);
    const char* first = exp_text.data();
    if (!exp_text.empty() && exp_text.front() == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, exp_text.data() + exp_text.size(), exponent);
    if (exp_text.empty() || ec != std::errc() || ptr != exp_text.data() + exp_text.size()) {
      Fail(i, fmt::format("'{}' is not a time in seconds", s));
    }
    body = body.substr(0, e);
  }
  const auto dot = body.find('.');
  const std::string_view whole = body.substr(0, dot);
  const std::string_view frac =
      dot == std::string_view::npos ? std::string_view{} : body.substr(dot + 1);
  auto all_digits = [](std::string_view v) {
    return v.find_first_not_of("0123456789") == std::string_view::npos;
  };
  if ((whole.empty() && frac.empty()) || !all_digits(whole) || !all_digits(frac) ||
      exponent < -30 || exponent > 30) {
    Fail(i, fmt::format("'{}' is not a time in seconds", s));
  }
  // value = digits * 10^(exponent - frac.size()) s = digits * 10^shift ns.
  Int128 digits = 0;
  int dropped = 0;  // digits beyond what an int128 needs; they only affect rounding below 1 ns
  bool round_up = false;
  for (const std::string_view part : {whole, frac}) {
    for (const char c : part) {
      if (digits < static_cast<Int128>(1e30)) {
        digits = digits * 10 + (c - '0');
      } else {
        if (dropped == 0) round_up = c >= '5';
        ++dropped;
      }
    }
  }
  int shift = 9 + exponent - static_cast<int>(frac.size()) + dropped;
  for (; shift > 0; --shift) {
    digits *= 10;
    if (digits > static_cast<Int128>(std::numeric_limits<std::int64_t>::max())) {
      Fail(i, fmt::format("'{}' is out of range for a nanosecond timestamp", s));
    }
  }
  for (; shift < 0; ++shift) {
    round_up = digits % 10 >= 5;
    digits /= 10;
  }
  if (round_up) ++digits;  // to the nearest nanosecond
  if (digits > static_cast<Int128>(std::numeric_limits<std::int64_t>::max())) {
    Fail(i, fmt::format("'{}' is out of range for a nanosecond timestamp", s));
  }
  const auto total = static_cast<std::int64_t>(digits);
  return negative ? -total : total;
}

Eigen::Vector3d FieldReader::Vector3(std::size_t first) const {
  return {Double(first), Double(first + 1), Double(first + 2)};
}

const std::string& FieldReader::String(std::size_t i) const {
  CheckIndex(i);
  return fields_[i];
}

void FieldReader::Fail(std::size_t column, const std::string& what) const {
  throw InputError(path_, line_no_, fmt::format("column {}: {}", column + 1, what));
}

void FieldReader::Fail(const std::string& what) const { throw InputError(path_, line_no_, what); }

}  // namespace mavis
