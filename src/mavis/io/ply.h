#pragma once

// PLY (Stanford polygon file) point clouds and triangle meshes, ASCII and binary.
//
// Reads the vertex element (x y z; nx ny nz; red green blue as uchar; any other scalar property
// as a float PointField) and the face element (`vertex_indices` or `vertex_index`, a list of any
// integer type; polygons are split into triangle fans). Other elements and list properties are
// skipped. Strict: a malformed header, truncated data, NaN or infinite values, colours outside
// uchar and out-of-range indices throw InputError naming the file and, for ASCII, the line; for
// binary, the byte offset and the element index ("mesh.ply: byte 1234, face 7: ...").

#include <filesystem>
#include <string>
#include <vector>

#include "mavis/geometry/point_cloud.h"
#include "mavis/geometry/triangle_mesh.h"

namespace mavis::io {

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

struct PlyWriteOptions {
  PlyFormat format = PlyFormat::kBinaryLittleEndian;
  // Positions and normals as 8-byte doubles; the default 4-byte floats keep ~0.1 mm at 1 km.
  bool double_precision = false;
  std::vector<std::string> comments = {};  // one "comment" header line each (no newlines)
};

// Vertices of any PLY file (a mesh's faces are skipped).
PointCloud ReadPlyPointCloud(const std::filesystem::path& path);
// Requires a face element.
TriangleMesh ReadPlyMesh(const std::filesystem::path& path);

// MAVIS_CHECKs that the data are consistent (IsConsistent()).
void WritePly(const std::filesystem::path& path, const PointCloud& cloud,
              const PlyWriteOptions& options = {});
void WritePly(const std::filesystem::path& path, const TriangleMesh& mesh,
              const PlyWriteOptions& options = {});

}  // namespace mavis::io
