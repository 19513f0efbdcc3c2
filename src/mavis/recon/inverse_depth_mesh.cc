#include "mavis/recon/inverse_depth_mesh.h"

#include <algorithm>
#include <cmath>

#include "mavis/base/errors.h"

namespace mavis::recon {

namespace {

// A coarse occupancy grid to merge near-duplicate vertices and to find empty regions.
class PointGrid {
 public:
  PointGrid(int width, int height, double cell) : cell_(cell) {
    nx_ = std::max(1, static_cast<int>(std::ceil(width / cell)) + 1);
    ny_ = std::max(1, static_cast<int>(std::ceil(height / cell)) + 1);
    cells_.resize(static_cast<std::size_t>(nx_) * ny_);
  }
  bool HasNeighbour(const Eigen::Vector2d& p, double radius,
                    const std::vector<Eigen::Vector2d>& points) const {
    const int r = static_cast<int>(std::ceil(radius / cell_));
    const int cx = Cell(p.x(), nx_), cy = Cell(p.y(), ny_);
    for (int y = std::max(0, cy - r); y <= std::min(ny_ - 1, cy + r); ++y) {
      for (int x = std::max(0, cx - r); x <= std::min(nx_ - 1, cx + r); ++x) {
        for (int i : cells_[y * nx_ + x]) {
          if ((points[i] - p).squaredNorm() < radius * radius) return true;
        }
      }
    }
    return false;
  }
  void Add(const Eigen::Vector2d& p, int index) {
    cells_[Cell(p.y(), ny_) * nx_ + Cell(p.x(), nx_)].push_back(index);
  }

 private:
  int Cell(double v, int n) const { return std::clamp(static_cast<int>(v / cell_), 0, n - 1); }
  double cell_;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<int>> cells_;
};

}  // namespace

void DepthMeshOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(border_spacing_px, 0.0);
  MAVIS_CHECK_OPTION_GE(grid_spacing_px, 0.0);
  MAVIS_CHECK_OPTION_GE(min_vertex_distance_px, 0.0);
}

DepthMesh BuildDepthMesh(int width, int height, const std::vector<DepthAnchor>& anchors,
                         const std::vector<EdgePolyline>& edges, const DepthMeshOptions& options) {
  options.Check();
  MAVIS_CHECK(width > 1 && height > 1);
  DepthMesh out;
  std::vector<Eigen::Vector2d> points;
  std::vector<std::pair<int, int>> constraints;
  const double merge = options.min_vertex_distance_px;
  PointGrid grid(width, height, std::max(4.0, merge * 2.0));

  // Anchors first: they carry the measured depth.
  for (const DepthAnchor& a : anchors) {
    if (grid.HasNeighbour(a.uv_px, merge, points)) continue;
    out.anchor_vertex.push_back(static_cast<int>(points.size()));
    out.anchor_inverse_depth.push_back(a.inverse_depth);
    grid.Add(a.uv_px, static_cast<int>(points.size()));
    points.push_back(a.uv_px);
  }
  // Edge polylines: a sample near an existing vertex snaps to it, so constraints still chain.
  for (const EdgePolyline& line : edges) {
    int previous = -1;
    for (const Eigen::Vector2d& p : line) {
      int index = -1;
      if (grid.HasNeighbour(p, merge, points)) {
        double best = merge * merge;
        for (int i = static_cast<int>(points.size()) - 1; i >= 0; --i) {
          const double d2 = (points[i] - p).squaredNorm();
          if (d2 < best) {
            best = d2;
            index = i;
          }
        }
      }
      if (index < 0) {
        index = static_cast<int>(points.size());
        grid.Add(p, index);
        points.push_back(p);
      }
      if (previous >= 0 && previous != index) constraints.emplace_back(previous, index);
      previous = index;
    }
  }
  // The border, corners included, so the mesh covers the whole image.
  const double w = width - 1.0, h = height - 1.0;
  const int nx = std::max(1, static_cast<int>(std::round(w / options.border_spacing_px)));
  const int ny = std::max(1, static_cast<int>(std::round(h / options.border_spacing_px)));
  auto add_border = [&](const Eigen::Vector2d& p) {
    if (grid.HasNeighbour(p, merge, points)) return;
    grid.Add(p, static_cast<int>(points.size()));
    points.push_back(p);
  };
  for (int i = 0; i <= nx; ++i) {
    add_border({w * i / nx, 0.0});
    add_border({w * i / nx, h});
  }
  for (int j = 1; j < ny; ++j) {
    add_border({0.0, h * j / ny});
    add_border({w, h * j / ny});
  }
  if (options.grid_spacing_px > 0.0) {
    const double s = options.grid_spacing_px;
    for (double y = s * 0.5; y < h; y += s) {
      for (double x = s * 0.5; x < w; x += s) {
        const Eigen::Vector2d p(x, y);
        if (grid.HasNeighbour(p, 0.6 * s, points)) continue;
        grid.Add(p, static_cast<int>(points.size()));
        points.push_back(p);
      }
    }
  }
  out.mesh = BuildConstrainedDelaunay(points, constraints);
  out.inverse_depth.assign(out.mesh.vertices.size(), 0.0);
  out.triangle_valid.assign(out.mesh.triangles.size(), 1);
  return out;
}

}  // namespace mavis::recon
