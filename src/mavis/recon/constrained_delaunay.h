#pragma once

// 2D constrained Delaunay triangulation (CGAL) of the depth-mesh vertices of one image, with the
// edge polylines as constraints: the constraint pieces are edges of the result, so the piecewise
// planar depth can bend or break along them.

#include <utility>
#include <vector>

#include <Eigen/Core>

namespace mavis::recon {

// An edge shared by two triangles, with the vertex opposite to it in each.
struct InteriorEdge {
  int v0 = -1, v1 = -1;                // the edge
  int opposite0 = -1, opposite1 = -1;  // third vertex of triangle0 / triangle1
  int triangle0 = -1, triangle1 = -1;
  bool constrained = false;  // lies on a constraint (image edge)
};

struct PlanarMesh {
  // The input points first (same indices), then the points CGAL added where constraints cross.
  std::vector<Eigen::Vector2d> vertices;
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise in pixel coordinates (y down)
  std::vector<InteriorEdge> interior_edges;
  int num_constraint_edges = 0;  // triangulation edges on constraints
  int num_input_vertices = 0;
};

// points: distinct positions (near-duplicates merge into the first, which keeps its index: the
// others then map to it in the result's triangles). constraints: index pairs into points.
PlanarMesh BuildConstrainedDelaunay(const std::vector<Eigen::Vector2d>& points,
                                    const std::vector<std::pair<int, int>>& constraints);

}  // namespace mavis::recon
