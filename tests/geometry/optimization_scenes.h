#pragma once

// Synthetic scenes with known truth shared by the optimiser tests.

#include <cmath>
#include <utility>

#include <Eigen/Core>

#include "mavis/base/rng.h"
#include "mavis/geometry/se3.h"
#include "test_support.h"

namespace mavis::testing {

// A world point seen by T_cam_world at normalised (x, y) in [-range, range]^2 and depth in
// [near, far] metres.
inline Eigen::Vector3d RandomPointInView(Rng& rng, const SE3d& T_cam_world, double range = 0.6,
                                         double near = 2.0, double far = 8.0) {
  const double depth = rng.Uniform(near, far);
  const Eigen::Vector3d p_cam(rng.Uniform(-range, range) * depth,
                              rng.Uniform(-range, range) * depth, depth);
  return T_cam_world.inverse() * p_cam;
}

inline Eigen::Vector2d Project(const SE3d& T_cam_world, const Eigen::Vector3d& p_world) {
  const Eigen::Vector3d p = T_cam_world * p_world;
  return p.head<2>() / p.z();
}

// T * Exp of a step of exactly `angle_rad` and `translation_m` in random directions.
inline SE3d PerturbPose(Rng& rng, const SE3d& T, double angle_rad, double translation_m) {
  SE3d::Tangent delta;
  delta.head<3>() = translation_m * RandomUnitVector(rng);
  delta.tail<3>() = angle_rad * RandomUnitVector(rng);
  return T * SE3d::Exp(delta);
}

// Two-sided 95 % bounds of a chi-square variable with `dof` degrees of freedom
// (Wilson-Hilferty; relative error below 1e-3 for dof >= 6).
inline std::pair<double, double> ChiSquareBounds95(double dof) {
  constexpr double kZ = 1.959963984540054;  // standard normal 97.5 % quantile
  const double a = 2.0 / (9.0 * dof);
  const auto quantile = [&](double z) {
    const double c = 1.0 - a + z * std::sqrt(a);
    return dof * c * c * c;
  };
  return {quantile(-kZ), quantile(kZ)};
}

}  // namespace mavis::testing
