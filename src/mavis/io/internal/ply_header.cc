#include "mavis/io/internal/ply_header.h"

#include <charconv>

#include <fmt/format.h>

#include "mavis/base/errors.h"

namespace mavis::io::internal {

namespace {

bool ParseType(std::string_view name, PlyType* type) {
  struct Entry {
    std::string_view name;
    PlyType type;
  };
  // Both the PLY 1.0 names and the sized aliases that VTK, Open3D and PCL write.
  static constexpr Entry kTypes[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const Entry& e : kTypes) {
    if (e.name == name) {
      *type = e.type;
      return true;
    }
  }
  return false;
}

std::vector<std::string_view> SplitWords(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t pos = 0;
  while (pos < line.size()) {
    const auto start = line.find_first_not_of(" \t", pos);
    if (start == std::string_view::npos) break;
    auto end = line.find_first_of(" \t", start);
    if (end == std::string_view::npos) end = line.size();
    words.push_back(line.substr(start, end - start));
    pos = end;
  }
  return words;
}

}  // namespace

std::size_t PlyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

const char* PlyTypeName(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
      return "char";
    case PlyType::kUint8:
      return "uchar";
    case PlyType::kInt16:
      return "short";
    case PlyType::kUint16:
      return "ushort";
    case PlyType::kInt32:
      return "int";
    case PlyType::kUint32:
      return "uint";
    case PlyType::kFloat32:
      return "float";
    case PlyType::kFloat64:
      return "double";
  }
  return "?";
}

int PlyElement::Find(std::string_view property) const {
  for (std::size_t i = 0; i < properties.size(); ++i) {
    if (properties[i].name == property) return static_cast<int>(i);
  }
  return -1;
}

std::size_t PlyElement::MinRowBytes() const {
  std::size_t bytes = 0;
  for (const PlyProperty& p : properties) bytes += PlyTypeSize(p.is_list ? p.count_type : p.type);
  return bytes;
}

const PlyElement* PlyHeader::Find(std::string_view name) const {
  for (const PlyElement& e : elements) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

PlyHeader ParsePlyHeader(std::string_view content, const std::filesystem::path& path) {
  PlyHeader header;
  bool has_format = false;
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  while (true) {
    if (pos >= content.size()) {
      throw InputError(path, line_no, "the header has no end_header line");
    }
    auto end = content.find('\n', pos);
    if (end == std::string_view::npos) end = content.size();
    std::string_view line = content.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    auto fail = [&](const std::string& what) -> InputError { return {path, line_no, what}; };
    if (line_no == 1) {
      if (line != "ply") throw fail("not a PLY file: the first line must be 'ply'");
      continue;
    }
    const std::vector<std::string_view> words = SplitWords(line);
    if (words.empty()) throw fail("empty header line");
    const std::string_view keyword = words[0];
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "end_header") {
      if (!has_format) throw fail("end_header before the format line");
      if (header.elements.empty()) throw fail("the header declares no element");
      for (const PlyElement& element : header.elements) {
        if (element.count > 0 && element.properties.empty()) {
          throw InputError(
              path, element.line,
              fmt::format("element '{}' has {} rows but no property", element.name, element.count));
        }
      }
      header.data_offset = std::min(pos, content.size());
      header.num_lines = line_no;
      return header;
    }
    if (keyword == "format") {
      if (has_format) throw fail("a second format line");
      if (words.size() != 3 || words[2] != "1.0") {
        throw fail("expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      }
      if (words[1] == "ascii") {
        header.format = PlyFormat::kAscii;
      } else if (words[1] == "binary_little_endian") {
        header.format = PlyFormat::kBinaryLittleEndian;
      } else if (words[1] == "binary_big_endian") {
        header.format = PlyFormat::kBinaryBigEndian;
      } else {
        throw fail(fmt::format("unknown PLY format '{}'", words[1]));
      }
      has_format = true;
      continue;
    }
    if (keyword == "element") {
      if (words.size() != 3) throw fail("expected 'element <name> <count>'");
      PlyElement element;
      element.name = std::string(words[1]);
      element.line = line_no;
      const std::string_view count = words[2];
      const auto [ptr, ec] =
          std::from_chars(count.data(), count.data() + count.size(), element.count);
      if (ec != std::errc() || ptr != count.data() + count.size()) {
        throw fail(fmt::format("element count '{}' is not a non-negative integer", count));
      }
      if (header.Find(element.name) != nullptr) {
        throw fail(fmt::format("element '{}' declared twice", element.name));
      }
      header.elements.push_back(std::move(element));
      continue;
    }
    if (keyword == "property") {
      if (header.elements.empty()) throw fail("property before any element");
      PlyElement& element = header.elements.back();
      PlyProperty property;
      property.line = line_no;
      if (words.size() == 5 && words[1] == "list") {
        property.is_list = true;
        if (!ParseType(words[2], &property.count_type) || IsFloatType(property.count_type)) {
          throw fail(fmt::format("list count type '{}' is not an integer type", words[2]));
        }
        if (!ParseType(words[3], &property.type)) {
          throw fail(fmt::format("unknown property type '{}'", words[3]));
        }
        property.name = std::string(words[4]);
      } else if (words.size() == 3 && words[1] != "list") {
        if (!ParseType(words[1], &property.type)) {
          throw fail(fmt::format("unknown property type '{}'", words[1]));
        }
        property.name = std::string(words[2]);
      } else {
        throw fail(
            "expected 'property <type> <name>' or 'property list <count type> <type> <name>'");
      }
      if (element.Find(property.name) >= 0) {
        throw fail(fmt::format("property '{}' declared twice in element '{}'", property.name,
                               element.name));
      }
      element.properties.push_back(std::move(property));
      continue;
    }
    throw fail(fmt::format("unknown header keyword '{}'", keyword));
  }
}

}  // namespace mavis::io::internal
