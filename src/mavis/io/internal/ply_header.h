#pragma once

// The header of a PLY file: format, elements and their properties, and where the data start.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mavis/io/ply.h"

namespace mavis::io::internal {

enum class PlyType : std::uint8_t {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kFloat32,
  kFloat64
};

std::size_t PlyTypeSize(PlyType type);
const char* PlyTypeName(PlyType type);  // "uchar", "float", ... as mavis writes them
inline bool IsFloatType(PlyType type) {
  return type == PlyType::kFloat32 || type == PlyType::kFloat64;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // of the value, or of the list items
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;  // lists only
  std::int64_t line = 0;                 // header line of "property ..."
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  std::int64_t line = 0;  // header line of "element ..."

  // Index of the property named `name`, or -1.
  int Find(std::string_view name) const;
  // Smallest number of bytes one binary row can take (lists empty).
  std::size_t MinRowBytes() const;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;  // first byte after "end_header\n"
  std::int64_t num_lines = 0;   // lines of the header, so ASCII data start at num_lines + 1

  const PlyElement* Find(std::string_view name) const;  // nullptr when absent
};

// Throws InputError(path, header line, ...) for anything but a well-formed header.
PlyHeader ParsePlyHeader(std::string_view content, const std::filesystem::path& path);

}  // namespace mavis::io::internal
