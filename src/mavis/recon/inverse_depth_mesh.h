#pragma once

// The depth model of one reference image: a constrained Delaunay mesh over projected sparse
// points, edge samples, border and fill points, with one inverse depth (1/z, 1/m) per vertex.
// Inside a triangle the inverse depth is the barycentric mix of its vertices' values, which is
// exact for the plane through the three vertices (plane_homography.h).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "mavis/recon/constrained_delaunay.h"
#include "mavis/recon/edge_extraction.h"
#include "mavis/recon/plane_homography.h"

namespace mavis::recon {

// A sparse point seen by the reference image: its pixel and inverse depth there.
struct DepthAnchor {
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  double inverse_depth = 0.0;
};

struct DepthMeshOptions {
  double border_spacing_px = 40.0;  // vertices along the image border
  double grid_spacing_px = 24.0;    // fill vertices where no other vertex is this close; 0: none
  double min_vertex_distance_px = 3.0;  // closer vertices are merged (anchors win)
  void Check() const;
};

struct DepthMesh {
  PlanarMesh mesh;
  std::vector<double> inverse_depth;         // per vertex
  std::vector<int> anchor_vertex;            // vertex of each kept anchor
  std::vector<double> anchor_inverse_depth;  // its sparse value
  std::vector<std::uint8_t> triangle_valid;  // per triangle: 1 = keep for depth maps
};

// Builds the mesh for an image of width x height from anchors and edge polylines. Inverse
// depths start at zero; the solver initialises them.
DepthMesh BuildDepthMesh(int width, int height, const std::vector<DepthAnchor>& anchors,
                         const std::vector<EdgePolyline>& edges, const DepthMeshOptions& options);

// Inverse depth at barycentric coordinates `bary` of triangle t.
inline double InterpolateInverseDepth(const DepthMesh& m, int t, const Eigen::Vector3d& bary) {
  const Eigen::Vector3i& tri = m.mesh.triangles[t];
  return bary[0] * m.inverse_depth[tri[0]] + bary[1] * m.inverse_depth[tri[1]] +
         bary[2] * m.inverse_depth[tri[2]];
}

}  // namespace mavis::recon
