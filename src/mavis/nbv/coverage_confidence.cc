#include "mavis/nbv/coverage_confidence.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

#include "mavis/base/errors.h"
#include "mavis/nbv/face_geometry.h"

namespace mavis::nbv {
namespace {

std::uint64_t CellKey(const Eigen::Vector3i& cell) {
  // 21 bits per axis: +-1e6 cells, ample for any scene at centimetre cells.
  auto part = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFFu; };
  return (part(cell.x()) << 42) | (part(cell.y()) << 21) | part(cell.z());
}

}  // namespace

std::vector<double> FaceSupportConfidence(const TriangleMesh& mesh, const PointCloud& fused,
                                          double support_radius_m) {
  MAVIS_CHECK_OPTION_GT(support_radius_m, 0.0);
  const FaceGeometry geometry = ComputeFaceGeometry(mesh);
  std::vector<double> confidence(geometry.size(), 0.0);
  if (fused.points.empty()) return confidence;
  // Cells of twice the radius: every point within 2 r of a centroid lies in the 27 cells
  // around the centroid's cell.
  const double cell_size = 2.0 * support_radius_m;
  auto cell_of = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / cell_size)),
                           static_cast<int>(std::floor(p.y() / cell_size)),
                           static_cast<int>(std::floor(p.z() / cell_size)));
  };
  std::unordered_map<std::uint64_t, std::vector<int>> grid;
  for (std::size_t i = 0; i < fused.points.size(); ++i) {
    grid[CellKey(cell_of(fused.points[i]))].push_back(static_cast<int>(i));
  }
  for (std::size_t f = 0; f < geometry.size(); ++f) {
    const Eigen::Vector3d& c = geometry.centroids[f];
    const Eigen::Vector3i cell = cell_of(c);
    double best_sq = std::numeric_limits<double>::infinity();
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(CellKey(cell + Eigen::Vector3i(dx, dy, dz)));
          if (it == grid.end()) continue;
          for (const int i : it->second)
            best_sq = std::min(best_sq, (fused.points[i] - c).squaredNorm());
        }
      }
    }
    const double d = std::sqrt(best_sq);
    confidence[f] = std::clamp(2.0 - d / support_radius_m, 0.0, 1.0);
  }
  return confidence;
}

}  // namespace mavis::nbv
