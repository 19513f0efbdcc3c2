#include "mavis/nbv/height_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mavis/base/errors.h"

namespace mavis::nbv {

HeightMap::HeightMap(const TriangleMesh& mesh, double cell_size_m, double floor_z_m)
    : cell_size_m_(cell_size_m), floor_z_m_(floor_z_m), max_height_m_(floor_z_m) {
  MAVIS_CHECK_OPTION_GT(cell_size_m, 0.0);
  if (mesh.triangles.empty()) return;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(mesh.vertices[t[k]].head<2>());
      hi = hi.cwiseMax(mesh.vertices[t[k]].head<2>());
    }
  }
  origin_ = lo;
  nx_ = static_cast<int>(std::floor((hi.x() - lo.x()) / cell_size_m)) + 1;
  ny_ = static_cast<int>(std::floor((hi.y() - lo.y()) / cell_size_m)) + 1;
  heights_.assign(static_cast<std::size_t>(nx_) * ny_, floor_z_m);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    Eigen::Vector2d tlo = mesh.vertices[t[0]].head<2>();
    Eigen::Vector2d thi = tlo;
    double top = mesh.vertices[t[0]].z();
    for (int k = 1; k < 3; ++k) {
      tlo = tlo.cwiseMin(mesh.vertices[t[k]].head<2>());
      thi = thi.cwiseMax(mesh.vertices[t[k]].head<2>());
      top = std::max(top, mesh.vertices[t[k]].z());
    }
    const int i0 = std::clamp(static_cast<int>((tlo.x() - origin_.x()) / cell_size_m), 0, nx_ - 1);
    const int i1 = std::clamp(static_cast<int>((thi.x() - origin_.x()) / cell_size_m), 0, nx_ - 1);
    const int j0 = std::clamp(static_cast<int>((tlo.y() - origin_.y()) / cell_size_m), 0, ny_ - 1);
    const int j1 = std::clamp(static_cast<int>((thi.y() - origin_.y()) / cell_size_m), 0, ny_ - 1);
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        double& h = heights_[static_cast<std::size_t>(j) * nx_ + i];
        h = std::max(h, top);
      }
    }
    max_height_m_ = std::max(max_height_m_, top);
  }
}

double HeightMap::MaxHeightNear(double x, double y, double radius_m) const {
  if (heights_.empty()) return floor_z_m_;
  const int reach = static_cast<int>(std::ceil(std::max(0.0, radius_m) / cell_size_m_));
  const int ci = static_cast<int>(std::floor((x - origin_.x()) / cell_size_m_));
  const int cj = static_cast<int>(std::floor((y - origin_.y()) / cell_size_m_));
  double best = floor_z_m_;
  for (int j = std::max(0, cj - reach); j <= std::min(ny_ - 1, cj + reach); ++j) {
    for (int i = std::max(0, ci - reach); i <= std::min(nx_ - 1, ci + reach); ++i) {
      best = std::max(best, heights_[static_cast<std::size_t>(j) * nx_ + i]);
    }
  }
  return best;
}

bool HeightMap::SegmentClear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius_m,
                             double clearance_m) const {
  const double length = (b - a).head<2>().norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(length / (0.5 * cell_size_m_))));
  for (int s = 0; s <= steps; ++s) {
    const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(s) / steps);
    if (p.z() < MaxHeightNear(p.x(), p.y(), radius_m) + clearance_m) return false;
  }
  return true;
}

}  // namespace mavis::nbv
