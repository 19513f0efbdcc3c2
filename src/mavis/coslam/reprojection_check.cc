#include "mavis/coslam/reprojection_check.h"

#include <cmath>

#include <Eigen/Dense>

#include "mavis/base/errors.h"

namespace mavis::coslam {
namespace {

struct Projection {
  Eigen::Vector2d residual;             // observed - predicted, pixels
  Eigen::Matrix<double, 2, 3> J_world;  // d uv / d p_world
  Eigen::Matrix2d S;                    // innovation covariance
};

std::optional<Projection> Project(const PointEstimate& point, const PointView& view,
                                  double pixel_variance) {
  MAVIS_CHECK(view.camera != nullptr, "view without a camera");
  MAVIS_CHECK(pixel_variance > 0.0, "pixel variance {} must be > 0", pixel_variance);
  const SE3d T_cam_world = view.T_world_cam.inverse();
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> J_cam;
  if (!view.camera->Project(T_cam_world * point.p_world, &uv, &J_cam)) return std::nullopt;
  Projection p;
  p.residual = view.uv - uv;
  p.J_world = J_cam * T_cam_world.rotation().matrix();
  p.S = p.J_world * point.covariance * p.J_world.transpose() +
        pixel_variance * Eigen::Matrix2d::Identity();
  if (!(p.S.determinant() > 0.0) || !p.residual.allFinite()) return std::nullopt;
  return p;
}

}  // namespace

std::optional<double> MahalanobisReprojection(const PointEstimate& point, const PointView& view,
                                              double pixel_variance) {
  const std::optional<Projection> p = Project(point, view, pixel_variance);
  if (!p) return std::nullopt;
  return std::sqrt(p->residual.dot(p->S.ldlt().solve(p->residual)));
}

bool IsStaticConsistent(const PointEstimate& point, std::span<const PointView> views,
                        double pixel_variance, double gate) {
  if (views.empty()) return false;
  for (const PointView& v : views) {
    const std::optional<double> d = MahalanobisReprojection(point, v, pixel_variance);
    if (!d || *d > gate) return false;
  }
  return true;
}

bool RefinePointSequential(const PointView& view, double pixel_variance, double gate,
                           PointEstimate* point) {
  MAVIS_CHECK(point != nullptr);
  const std::optional<Projection> p = Project(*point, view, pixel_variance);
  if (!p) return false;
  const Eigen::Matrix2d S_inv = p->S.inverse();
  if (std::sqrt(p->residual.dot(S_inv * p->residual)) > gate) return false;
  const Eigen::Matrix<double, 3, 2> G = point->covariance * p->J_world.transpose() * S_inv;
  point->p_world += G * p->residual;
  const Eigen::Matrix3d updated = point->covariance - G * p->J_world * point->covariance;
  point->covariance = 0.5 * (updated + updated.transpose());  // keep it symmetric
  return true;
}

}  // namespace mavis::coslam
