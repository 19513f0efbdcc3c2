#pragma once

// HeightMap: the highest point of a mesh over each cell of a horizontal grid (world x, y; the
// world z axis points up). It is what keeps flights above the reconstructed geometry
// collision-free: a position is safe when the model under it, within a radius, stays a margin
// below it. Each triangle raises every cell its x-y bounding box touches to the triangle's
// highest vertex, so the map never underestimates the model.

#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/triangle_mesh.h"

namespace mavis::nbv {

class HeightMap {
 public:
  // cell_size_m > 0 (InvalidOptions). Cells no triangle touches hold `floor_z_m`.
  HeightMap(const TriangleMesh& mesh, double cell_size_m, double floor_z_m);

  // Highest model point within `radius_m` (in x-y, by whole cells) of (x, y); floor_z_m off
  // the map.
  double MaxHeightNear(double x, double y, double radius_m) const;
  // True when every point of segment a-b is at least `clearance_m` above the model within
  // `radius_m`, checked every half cell.
  bool SegmentClear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius_m,
                    double clearance_m) const;
  double max_height_m() const { return max_height_m_; }
  double floor_z_m() const { return floor_z_m_; }

 private:
  double cell_size_m_ = 1.0;
  double floor_z_m_ = 0.0;
  double max_height_m_ = 0.0;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();  // corner of cell (0, 0)
  int nx_ = 0;
  int ny_ = 0;
  std::vector<double> heights_;  // ny_ rows of nx_
};

}  // namespace mavis::nbv
