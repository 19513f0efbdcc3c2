#include "mavis/recon/poisson_surface.h"

#include <algorithm>
#include <cmath>

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>

#include "mavis/base/errors.h"

namespace mavis::recon {

void PoissonOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(depth, 4);
  MAVIS_CHECK_OPTION_LE(depth, 14);
  MAVIS_CHECK_OPTION_GE(density_quantile, 0.0);
  MAVIS_CHECK_OPTION_LT(density_quantile, 1.0);
  MAVIS_CHECK_OPTION_GE(max_distance_m, 0.0);
  MAVIS_CHECK_OPTION_GE(num_threads, 1);
}

TriangleMesh PoissonSurface(const PointCloud& cloud, const PoissonOptions& options) {
  options.Check();
  MAVIS_CHECK(cloud.normals.size() == cloud.points.size(), "Poisson needs oriented points");
  TriangleMesh out;
  if (cloud.size() < 10) return out;
  open3d::geometry::PointCloud pcd;
  pcd.points_ = cloud.points;
  pcd.normals_ = cloud.normals;
  if (cloud.colors.size() == cloud.size()) {
    pcd.colors_.reserve(cloud.size());
    for (const Rgb8& c : cloud.colors) pcd.colors_.push_back(c.cast<double>() / 255.0);
  }
  auto [mesh, densities] = open3d::geometry::TriangleMesh::CreateFromPointCloudPoisson(
      pcd, static_cast<std::size_t>(options.depth), 0.0f, 1.1f, false, options.num_threads);
  if (!mesh || mesh->vertices_.empty()) return out;

  std::vector<bool> remove(mesh->vertices_.size(), false);
  if (options.density_quantile > 0.0 && densities.size() == mesh->vertices_.size()) {
    std::vector<double> sorted = densities;
    const std::size_t k = static_cast<std::size_t>(options.density_quantile * (sorted.size() - 1));
    std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
    const double threshold = sorted[k];
    for (std::size_t i = 0; i < densities.size(); ++i) remove[i] = densities[i] < threshold;
  }
  if (options.max_distance_m > 0.0) {
    open3d::geometry::KDTreeFlann tree(pcd);
    std::vector<int> index(1);
    std::vector<double> d2(1);
    const double max_d2 = options.max_distance_m * options.max_distance_m;
    for (std::size_t i = 0; i < mesh->vertices_.size(); ++i) {
      if (remove[i]) continue;
      if (tree.SearchKNN(mesh->vertices_[i], 1, index, d2) < 1 || d2[0] > max_d2) remove[i] = true;
    }
  }
  mesh->RemoveVerticesByMask(remove);
  mesh->RemoveUnreferencedVertices();
  if (!mesh->HasVertexNormals()) mesh->ComputeVertexNormals();

  out.vertices = mesh->vertices_;
  out.triangles = mesh->triangles_;
  if (mesh->HasVertexNormals()) out.normals = mesh->vertex_normals_;
  if (mesh->HasVertexColors()) {
    for (const Eigen::Vector3d& c : mesh->vertex_colors_) {
      out.colors.push_back((c * 255.0).array().round().min(255.0).max(0.0).cast<std::uint8_t>());
    }
  }
  return out;
}

}  // namespace mavis::recon
