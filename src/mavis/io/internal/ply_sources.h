#pragma once

// Value sources for the PLY reader: the same element loop runs over ASCII text (errors name the
// line) and binary data of either byte order (errors name the byte offset). Both name the element
// row ("face 7") as well.

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <utility>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/io/internal/ply_header.h"

namespace mavis::io::internal {

class PlyAsciiSource {
 public:
  PlyAsciiSource(std::string_view data, std::int64_t header_lines,
                 const std::filesystem::path& path)
      : data_(data), line_no_(header_lines), path_(path) {}

  // How many rows the rest of the data can start: a row takes at least one character and a
  // newline.
  std::uint64_t MaxRows(const PlyElement& /*element*/) const {
    const std::size_t rest = pos_ < data_.size() ? data_.size() - pos_ : 0;
    return (rest + 1) / 2;
  }

  void BeginRow(const PlyElement& element, std::uint64_t index) {
    element_ = &element;
    index_ = index;
    while (true) {
      if (pos_ >= data_.size()) {
        ++line_no_;
        Fail(fmt::format("the file ends; the header declares {} rows", element.count));
      }
      BeginLine();
      if (line_.find_first_not_of(" \t\r") != std::string_view::npos) return;
    }
  }

  double Value(PlyType type) {
    const std::string_view token = NextToken();
    if (IsFloatType(type)) {
      const char* begin = token.data();
      if (*begin == '+') ++begin;
      double value = 0.0;
      const auto [ptr, ec] = std::from_chars(begin, token.data() + token.size(), value);
      if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(value) ||
          (type == PlyType::kFloat32 && !std::isfinite(static_cast<float>(value)))) {
        Fail(fmt::format("'{}' is not a finite {}", token, PlyTypeName(type)));
      }
      return type == PlyType::kFloat32 ? static_cast<float>(value) : value;
    }
    std::int64_t value = 0;
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size() || !InRange(value, type)) {
      Fail(fmt::format("'{}' is not a {}", token, PlyTypeName(type)));
    }
    return static_cast<double>(value);
  }

  std::uint64_t Count(PlyType type) {
    const double n = Value(type);
    if (n < 0) Fail(fmt::format("list count {} is negative", n));
    return static_cast<std::uint64_t>(n);
  }

  void EndRow() {
    if (line_.find_first_not_of(" \t\r", cursor_) != std::string_view::npos) {
      Fail("more values than the header's properties");
    }
  }

  void Finish() {
    element_ = nullptr;
    while (pos_ < data_.size()) {
      BeginLine();
      if (line_.find_first_not_of(" \t\r") != std::string_view::npos) {
        Fail("data after the last element");
      }
    }
  }

  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(path_, line_no_,
                     element_ ? fmt::format("{} {}: {}", element_->name, index_, what) : what);
  }

 private:
  static bool InRange(std::int64_t v, PlyType type) {
    switch (type) {
      case PlyType::kInt8:
        return v >= -128 && v <= 127;
      case PlyType::kUint8:
        return v >= 0 && v <= 255;
      case PlyType::kInt16:
        return v >= -32768 && v <= 32767;
      case PlyType::kUint16:
        return v >= 0 && v <= 65535;
      case PlyType::kInt32:
        return v >= std::numeric_limits<std::int32_t>::min() &&
               v <= std::numeric_limits<std::int32_t>::max();
      case PlyType::kUint32:
        return v >= 0 && v <= std::numeric_limits<std::uint32_t>::max();
      default:
        return true;
    }
  }

  void BeginLine() {
    auto end = data_.find('\n', pos_);
    if (end == std::string_view::npos) end = data_.size();
    line_ = data_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++line_no_;
    cursor_ = 0;
  }

  std::string_view NextToken() {
    const auto start = line_.find_first_not_of(" \t\r", cursor_);
    if (start == std::string_view::npos) Fail("fewer values than the header's properties");
    auto end = line_.find_first_of(" \t\r", start);
    if (end == std::string_view::npos) end = line_.size();
    cursor_ = end;
    return line_.substr(start, end - start);
  }

  std::string_view data_;
  std::size_t pos_ = 0;
  std::string_view line_;
  std::size_t cursor_ = 0;
  std::int64_t line_no_;
  const std::filesystem::path& path_;
  const PlyElement* element_ = nullptr;
  std::uint64_t index_ = 0;
};

class PlyBinarySource {
 public:
  PlyBinarySource(std::string_view data, std::size_t offset, bool big_endian,
                  const std::filesystem::path& path)
      : data_(data),
        pos_(offset),
        swap_(big_endian != (std::endian::native == std::endian::big)),
        path_(path) {}

  // How many rows the rest of the data can start (each takes at least MinRowBytes).
  std::uint64_t MaxRows(const PlyElement& element) const {
    return (data_.size() - pos_) / element.MinRowBytes();
  }

  void BeginRow(const PlyElement& element, std::uint64_t index) {
    element_ = &element;
    index_ = index;
  }

  double Value(PlyType type) {
    switch (type) {
      case PlyType::kInt8:
        return Read<std::int8_t>();
      case PlyType::kUint8:
        return Read<std::uint8_t>();
      case PlyType::kInt16:
        return Read<std::int16_t>();
      case PlyType::kUint16:
        return Read<std::uint16_t>();
      case PlyType::kInt32:
        return Read<std::int32_t>();
      case PlyType::kUint32:
        return Read<std::uint32_t>();
      case PlyType::kFloat32: {
        const float v = Read<float>();
        if (!std::isfinite(v)) FailAt(pos_ - 4, fmt::format("float {} is not finite", v));
        return v;
      }
      case PlyType::kFloat64: {
        const double v = Read<double>();
        if (!std::isfinite(v)) FailAt(pos_ - 8, fmt::format("double {} is not finite", v));
        return v;
      }
    }
    return 0.0;
  }

  std::uint64_t Count(PlyType type) {
    const double n = Value(type);
    if (n < 0) FailAt(pos_ - PlyTypeSize(type), fmt::format("list count {} is negative", n));
    return static_cast<std::uint64_t>(n);
  }

  void EndRow() {}

  void Finish() {
    if (pos_ != data_.size()) {
      throw InputError(
          path_, 0,
          fmt::format("byte {}: {} bytes after the last element", pos_, data_.size() - pos_));
    }
  }

  [[noreturn]] void Fail(const std::string& what) const { FailAt(pos_, what); }

 private:
  [[noreturn]] void FailAt(std::size_t offset, const std::string& what) const {
    throw InputError(path_, 0,
                     element_
                         ? fmt::format("byte {}, {} {}: {}", offset, element_->name, index_, what)
                         : fmt::format("byte {}: {}", offset, what));
  }

  template <typename T>
  T Read() {
    if (data_.size() - pos_ < sizeof(T)) {
      FailAt(pos_, fmt::format("the file ends inside the element ({} bytes)", data_.size()));
    }
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, data_.data() + pos_, sizeof(T));
    if (swap_) {
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    }
    pos_ += sizeof(T);
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    return value;
  }

  std::string_view data_;
  std::size_t pos_;
  bool swap_;
  const std::filesystem::path& path_;
  const PlyElement* element_ = nullptr;
  std::uint64_t index_ = 0;
};

}  // namespace mavis::io::internal
