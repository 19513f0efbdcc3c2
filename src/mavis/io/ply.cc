#include "mavis/io/ply.h"

#include <algorithm>
#include <limits>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/io/internal/ply_header.h"
#include "mavis/io/internal/ply_sources.h"
#include "mavis/io/internal/text_file.h"

namespace mavis::io {

namespace {

using internal::PlyElement;
using internal::PlyHeader;
using internal::PlyProperty;
using internal::PlyType;

enum class Slot : std::uint8_t { kSkip, kX, kY, kZ, kNx, kNy, kNz, kRed, kGreen, kBlue, kField };

struct PropertyPlan {
  Slot slot = Slot::kSkip;
  int field = -1;  // index into PointCloud::fields for kField
};

// Where each vertex property goes; checks the header's choices against what PointCloud holds.
std::vector<PropertyPlan> PlanVertex(const PlyElement& vertex, std::uint64_t capacity,
                                     const std::filesystem::path& path, PointCloud* cloud) {
  static constexpr std::pair<std::string_view, Slot> kNamed[] = {
      {"x", Slot::kX},     {"y", Slot::kY},         {"z", Slot::kZ},
      {"nx", Slot::kNx},   {"ny", Slot::kNy},       {"nz", Slot::kNz},
      {"red", Slot::kRed}, {"green", Slot::kGreen}, {"blue", Slot::kBlue}};
  std::vector<PropertyPlan> plan(vertex.properties.size());
  int num_normals = 0;
  int num_colors = 0;
  for (std::size_t i = 0; i < vertex.properties.size(); ++i) {
    const PlyProperty& p = vertex.properties[i];
    if (p.is_list) {
      spdlog::debug("{}: skipping vertex list property '{}'", path.string(), p.name);
      continue;
    }
    for (const auto& [name, slot] : kNamed) {
      if (p.name == name) plan[i].slot = slot;
    }
    const Slot slot = plan[i].slot;
    if (slot == Slot::kNx || slot == Slot::kNy || slot == Slot::kNz) ++num_normals;
    if (slot == Slot::kRed || slot == Slot::kGreen || slot == Slot::kBlue) {
      ++num_colors;
      if (p.type != PlyType::kUint8) {
        throw InputError(path, p.line,
                         fmt::format("vertex property '{}' is {}; colours must be uchar", p.name,
                                     internal::PlyTypeName(p.type)));
      }
    }
    if (slot == Slot::kSkip) {
      plan[i] = {Slot::kField, static_cast<int>(cloud->fields.size())};
      cloud->fields.push_back({p.name, {}});
    }
  }
  for (const char* name : {"x", "y", "z"}) {
    const int i = vertex.Find(name);
    if (i < 0 || vertex.properties[static_cast<std::size_t>(i)].is_list) {
      throw InputError(path, vertex.line, fmt::format("vertex element has no scalar '{}'", name));
    }
  }
  if (num_normals != 0 && num_normals != 3) {
    throw InputError(path, vertex.line, "vertex element has some of nx, ny, nz but not all");
  }
  if (num_colors != 0 && num_colors != 3) {
    throw InputError(path, vertex.line, "vertex element has some of red, green, blue but not all");
  }
  const std::size_t n = capacity;
  cloud->points.assign(n, Eigen::Vector3d::Zero());
  if (num_normals == 3) cloud->normals.assign(n, Eigen::Vector3d::Zero());
  if (num_colors == 3) cloud->colors.assign(n, Rgb8::Zero());
  for (PointField& f : cloud->fields) f.values.assign(n, 0.0f);
  return plan;
}

template <typename Source>
void SkipList(Source& src, const PlyProperty& p) {
  const std::uint64_t n = src.Count(p.count_type);
  for (std::uint64_t k = 0; k < n; ++k) src.Value(p.type);
}

template <typename Source>
void ReadVertices(Source& src, const PlyElement& e, const std::vector<PropertyPlan>& plan,
                  PointCloud* cloud) {
  for (std::uint64_t i = 0; i < e.count; ++i) {
    src.BeginRow(e, i);
    for (std::size_t k = 0; k < e.properties.size(); ++k) {
      const PlyProperty& p = e.properties[k];
      if (p.is_list) {
        SkipList(src, p);
        continue;
      }
      const double v = src.Value(p.type);
      switch (plan[k].slot) {
        case Slot::kX:
          cloud->points[i].x() = v;
          break;
        case Slot::kY:
          cloud->points[i].y() = v;
          break;
        case Slot::kZ:
          cloud->points[i].z() = v;
          break;
        case Slot::kNx:
          cloud->normals[i].x() = v;
          break;
        case Slot::kNy:
          cloud->normals[i].y() = v;
          break;
        case Slot::kNz:
          cloud->normals[i].z() = v;
          break;
        case Slot::kRed:
          cloud->colors[i][0] = static_cast<std::uint8_t>(v);
          break;
        case Slot::kGreen:
          cloud->colors[i][1] = static_cast<std::uint8_t>(v);
          break;
        case Slot::kBlue:
          cloud->colors[i][2] = static_cast<std::uint8_t>(v);
          break;
        case Slot::kField: {
          const float f = static_cast<float>(v);
          if (!std::isfinite(f)) src.Fail(fmt::format("{} = {} overflows a float", p.name, v));
          cloud->fields[static_cast<std::size_t>(plan[k].field)].values[i] = f;
          break;
        }
        case Slot::kSkip:
          break;
      }
    }
    src.EndRow();
  }
}

int FaceIndexProperty(const PlyElement& face, const std::filesystem::path& path) {
  int index = face.Find("vertex_indices");
  if (index < 0) index = face.Find("vertex_index");
  if (index < 0) {
    throw InputError(path, face.line, "face element has no 'vertex_indices' list");
  }
  const PlyProperty& p = face.properties[static_cast<std::size_t>(index)];
  if (!p.is_list || internal::IsFloatType(p.type)) {
    throw InputError(path, p.line, fmt::format("'{}' must be a list of integers", p.name));
  }
  return index;
}

template <typename Source>
void ReadFaces(Source& src, const PlyElement& e, int index_property, std::uint64_t num_vertices,
               std::vector<Eigen::Vector3i>* triangles) {
  std::vector<int> polygon;
  for (std::uint64_t i = 0; i < e.count; ++i) {
    src.BeginRow(e, i);
    for (std::size_t k = 0; k < e.properties.size(); ++k) {
      const PlyProperty& p = e.properties[k];
      if (static_cast<int>(k) != index_property) {
        if (p.is_list) {
          SkipList(src, p);
        } else {
          src.Value(p.type);
        }
        continue;
      }
      const std::uint64_t n = src.Count(p.count_type);
      if (n < 3) src.Fail(fmt::format("a face needs at least 3 vertices, got {}", n));
      polygon.clear();
      for (std::uint64_t j = 0; j < n; ++j) {
        const double v = src.Value(p.type);
        if (v < 0 || v >= static_cast<double>(num_vertices)) {
          src.Fail(fmt::format("vertex index {} out of range (the file has {} vertices)", v,
                               num_vertices));
        }
        polygon.push_back(static_cast<int>(v));
      }
      // Polygons become triangle fans around their first vertex.
      for (std::size_t j = 1; j + 1 < polygon.size(); ++j) {
        triangles->emplace_back(polygon[0], polygon[j], polygon[j + 1]);
      }
    }
    src.EndRow();
  }
}

template <typename Source>
void SkipRows(Source& src, const PlyElement& e) {
  for (std::uint64_t i = 0; i < e.count; ++i) {
    src.BeginRow(e, i);
    for (const PlyProperty& p : e.properties) {
      if (p.is_list) {
        SkipList(src, p);
      } else {
        src.Value(p.type);
      }
    }
    src.EndRow();
  }
}

struct PlyData {
  PointCloud cloud;
  std::vector<Eigen::Vector3i> triangles;
  bool has_faces = false;
};

template <typename Source>
PlyData ReadBody(Source& src, const PlyHeader& header, const std::filesystem::path& path) {
  const PlyElement* vertex = header.Find("vertex");
  if (vertex == nullptr) throw InputError(path, header.num_lines, "no vertex element");
  if (vertex->count > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
    throw InputError(path, vertex->line, fmt::format("{} vertices are too many", vertex->count));
  }
  PlyData data;
  for (const PlyElement& e : header.elements) {
    // Arrays are sized by what the data can hold, not by the header's claim: a corrupt count
    // then fails where the data end instead of allocating gigabytes first.
    const std::uint64_t capacity =
        e.count == 0 ? 0 : std::min<std::uint64_t>(e.count, src.MaxRows(e) + 1);
    if (&e == vertex) {
      const std::vector<PropertyPlan> plan = PlanVertex(e, capacity, path, &data.cloud);
      ReadVertices(src, e, plan, &data.cloud);
    } else if (e.name == "face") {
      data.has_faces = true;
      const int index_property = FaceIndexProperty(e, path);
      data.triangles.reserve(capacity);
      ReadFaces(src, e, index_property, vertex->count, &data.triangles);
    } else {
      spdlog::debug("{}: skipping element '{}'", path.string(), e.name);
      SkipRows(src, e);
    }
  }
  src.Finish();
  return data;
}

PlyData ReadPly(const std::filesystem::path& path) {
  const std::string content = internal::ReadWholeFile(path);
  const PlyHeader header = internal::ParsePlyHeader(content, path);
  if (header.format == PlyFormat::kAscii) {
    internal::PlyAsciiSource src(std::string_view(content).substr(header.data_offset),
                                 header.num_lines, path);
    return ReadBody(src, header, path);
  }
  internal::PlyBinarySource src(content, header.data_offset,
                                header.format == PlyFormat::kBinaryBigEndian, path);
  return ReadBody(src, header, path);
}

}  // namespace

PointCloud ReadPlyPointCloud(const std::filesystem::path& path) { return ReadPly(path).cloud; }

TriangleMesh ReadPlyMesh(const std::filesystem::path& path) {
  PlyData data = ReadPly(path);
  if (!data.has_faces) throw InputError(path, 0, "no face element: not a mesh");
  TriangleMesh mesh;
  mesh.vertices = std::move(data.cloud.points);
  mesh.normals = std::move(data.cloud.normals);
  mesh.colors = std::move(data.cloud.colors);
  mesh.triangles = std::move(data.triangles);
  return mesh;
}

}  // namespace mavis::io
