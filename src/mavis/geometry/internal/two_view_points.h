#pragma once

// Two-view point helpers shared by essential.cc and two_view_geometry.cc: the midpoint
// triangulation of normalised correspondences and the parallax angle. Fast enough to score
// every decomposition hypothesis on every inlier.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace mavis::internal {

struct TwoViewPoint {
  Eigen::Vector3d X_1 = Eigen::Vector3d::Zero();  // camera-1 coordinates, midpoint of the rays
  double depth_1 = 0.0;                           // along the ray of camera 1 (z of its point)
  double depth_2 = 0.0;                           // along the ray of camera 2
};

// x2 ~ R_2_1 x1 + t_2_1. False when the rays are (nearly) parallel: no depth can be told.
inline bool TriangulateMidpoint(const Eigen::Matrix3d& R_2_1, const Eigen::Vector3d& t_2_1,
                                const Eigen::Vector2d& x1, const Eigen::Vector2d& x2,
                                TwoViewPoint* point) {
  const Eigen::Vector3d a = R_2_1 * x1.homogeneous();  // ray 1 in camera 2
  const Eigen::Vector3d b = x2.homogeneous();
  // Minimise |lambda1 a + t - lambda2 b|^2 over the two depths.
  const double aa = a.squaredNorm(), bb = b.squaredNorm(), ab = a.dot(b);
  const double det = aa * bb - ab * ab;
  if (!(det > 1e-14 * aa * bb)) return false;
  const double at = a.dot(t_2_1), bt = b.dot(t_2_1);
  const double lambda1 = (-at * bb + ab * bt) / det;
  const double lambda2 = (aa * bt - ab * at) / det;
  const Eigen::Vector3d mid_2 = 0.5 * (lambda1 * a + t_2_1 + lambda2 * b);
  point->X_1 = R_2_1.transpose() * (mid_2 - t_2_1);
  point->depth_1 = lambda1;
  point->depth_2 = lambda2;
  return std::isfinite(lambda1) && std::isfinite(lambda2);
}

// Angle at X_1 between the rays to the two camera centres, degrees.
inline double ParallaxDeg(const Eigen::Vector3d& X_1, const Eigen::Vector3d& center2_1) {
  const Eigen::Vector3d r1 = X_1;
  const Eigen::Vector3d r2 = X_1 - center2_1;
  const double c = r1.dot(r2) / (r1.norm() * r2.norm());
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace mavis::internal
