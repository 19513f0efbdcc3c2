// The writing half of ply.h.

#include <bit>
#include <cstring>
#include <iterator>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/io/internal/ply_header.h"
#include "mavis/io/internal/text_file.h"
#include "mavis/io/ply.h"

namespace mavis::io {

namespace {

using internal::PlyType;

struct Column {
  std::string name;
  PlyType type;
};

class PlyWriter {
 public:
  explicit PlyWriter(const PlyWriteOptions& options)
      : ascii_(options.format == PlyFormat::kAscii),
        swap_(!ascii_ && (options.format == PlyFormat::kBinaryBigEndian) !=
                             (std::endian::native == std::endian::big)) {
    const char* format = ascii_                                          ? "ascii"
                         : options.format == PlyFormat::kBinaryBigEndian ? "binary_big_endian"
                                                                         : "binary_little_endian";
    out_ = fmt::format("ply\nformat {} 1.0\ncomment written by mavis\n", format);
    for (const std::string& c : options.comments) {
      MAVIS_CHECK(c.find_first_of("\r\n") == std::string::npos, "comment with a newline: '{}'", c);
      out_.append("comment ").append(c).append("\n");
    }
  }

  void Element(const std::string& name, std::size_t count, const std::vector<Column>& columns) {
    fmt::format_to(std::back_inserter(out_), "element {} {}\n", name, count);
    for (const Column& c : columns) {
      fmt::format_to(std::back_inserter(out_), "property {} {}\n", internal::PlyTypeName(c.type),
                     c.name);
    }
  }
  void FaceElement(std::size_t count) {
    fmt::format_to(std::back_inserter(out_),
                   "element face {}\nproperty list uchar int vertex_indices\n", count);
  }
  void EndHeader(std::size_t data_bytes_hint) {
    out_.append("end_header\n");
    out_.reserve(out_.size() + data_bytes_hint);
    first_in_row_ = true;
  }

  void Put(double v, PlyType type) {
    if (ascii_) {
      if (!first_in_row_) out_.push_back(' ');
      first_in_row_ = false;
      auto it = std::back_inserter(out_);
      switch (type) {
        case PlyType::kFloat32:
          fmt::format_to(it, "{}", static_cast<float>(v));  // shortest text of the float
          break;
        case PlyType::kFloat64:
          fmt::format_to(it, "{}", v);
          break;
        default:
          fmt::format_to(it, "{}", static_cast<std::int64_t>(v));
      }
      return;
    }
    switch (type) {
      case PlyType::kUint8:
        Bytes(static_cast<std::uint8_t>(v));
        break;
      case PlyType::kInt32:
        Bytes(static_cast<std::int32_t>(v));
        break;
      case PlyType::kFloat32:
        Bytes(static_cast<float>(v));
        break;
      case PlyType::kFloat64:
        Bytes(v);
        break;
      default:
        MAVIS_CHECK(false, "the writer has no {} columns", internal::PlyTypeName(type));
    }
  }
  void EndRow() {
    if (ascii_) out_.push_back('\n');
    first_in_row_ = true;
  }

  const std::string& content() const { return out_; }

 private:
  template <typename T>
  void Bytes(T value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    if (swap_) {
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    }
    out_.append(bytes, sizeof(T));
  }

  bool ascii_;
  bool swap_;
  bool first_in_row_ = true;
  std::string out_;
};

bool IsPlainName(const std::string& name) {
  return !name.empty() && name.find_first_of(" \t\r\n") == std::string::npos;
}

std::vector<Column> VertexColumns(bool normals, bool colors, const std::vector<PointField>& fields,
                                  const PlyWriteOptions& options) {
  const PlyType real = options.double_precision ? PlyType::kFloat64 : PlyType::kFloat32;
  std::vector<Column> columns = {{"x", real}, {"y", real}, {"z", real}};
  if (normals) columns.insert(columns.end(), {{"nx", real}, {"ny", real}, {"nz", real}});
  if (colors) {
    columns.insert(
        columns.end(),
        {{"red", PlyType::kUint8}, {"green", PlyType::kUint8}, {"blue", PlyType::kUint8}});
  }
  for (const PointField& f : fields) {
    MAVIS_CHECK(IsPlainName(f.name), "point field name '{}' is empty or has spaces", f.name);
    for (const Column& c : columns) {
      MAVIS_CHECK(c.name != f.name, "point field '{}' repeats a column name", f.name);
    }
    columns.push_back({f.name, PlyType::kFloat32});
  }
  return columns;
}

void PutVertex(PlyWriter& w, const std::vector<Column>& columns, const Eigen::Vector3d& p,
               const Eigen::Vector3d* n, const Rgb8* c) {
  w.Put(p.x(), columns[0].type);
  w.Put(p.y(), columns[1].type);
  w.Put(p.z(), columns[2].type);
  if (n != nullptr) {
    w.Put(n->x(), columns[0].type);
    w.Put(n->y(), columns[0].type);
    w.Put(n->z(), columns[0].type);
  }
  if (c != nullptr) {
    for (int k = 0; k < 3; ++k) w.Put((*c)[k], PlyType::kUint8);
  }
}

}  // namespace

void WritePly(const std::filesystem::path& path, const PointCloud& cloud,
              const PlyWriteOptions& options) {
  MAVIS_CHECK(cloud.IsConsistent(), "point cloud arrays of different lengths");
  const bool normals = !cloud.normals.empty();
  const bool colors = !cloud.colors.empty();
  const std::vector<Column> columns = VertexColumns(normals, colors, cloud.fields, options);
  PlyWriter w(options);
  w.Element("vertex", cloud.size(), columns);
  w.EndHeader(cloud.size() * columns.size() * 8);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    PutVertex(w, columns, cloud.points[i], normals ? &cloud.normals[i] : nullptr,
              colors ? &cloud.colors[i] : nullptr);
    for (const PointField& f : cloud.fields) w.Put(f.values[i], PlyType::kFloat32);
    w.EndRow();
  }
  internal::WriteWholeFile(path, w.content());
}

void WritePly(const std::filesystem::path& path, const TriangleMesh& mesh,
              const PlyWriteOptions& options) {
  MAVIS_CHECK(mesh.IsConsistent(), "mesh arrays of different lengths or indices out of range");
  const bool normals = !mesh.normals.empty();
  const bool colors = !mesh.colors.empty();
  const std::vector<Column> columns = VertexColumns(normals, colors, {}, options);
  PlyWriter w(options);
  w.Element("vertex", mesh.vertices.size(), columns);
  w.FaceElement(mesh.triangles.size());
  w.EndHeader(mesh.vertices.size() * columns.size() * 8 + mesh.triangles.size() * 13);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    PutVertex(w, columns, mesh.vertices[i], normals ? &mesh.normals[i] : nullptr,
              colors ? &mesh.colors[i] : nullptr);
    w.EndRow();
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    w.Put(3, PlyType::kUint8);
    for (int k = 0; k < 3; ++k) w.Put(t[k], PlyType::kInt32);
    w.EndRow();
  }
  internal::WriteWholeFile(path, w.content());
}

}  // namespace mavis::io
