#pragma once

// The camera poses of the rendered coslam e2e tests (groups, markers): a camera on a circle
// around the arena's centre at 1.2 m height, looking radially outwards and 5 deg down, z up in
// the world (optical frame: x right, y down, z forward).

#include <cmath>

#include <Eigen/Geometry>

#include "mavis/geometry/se3.h"

namespace mavis::testing {

inline SE3d OutwardCameraOnCircle(double angle_rad, double radius_m) {
  constexpr double kDownRad = 5.0 * M_PI / 180.0;
  const double a = angle_rad;
  const Eigen::Vector3d eye(radius_m * std::cos(a), radius_m * std::sin(a), 1.2);
  const Eigen::Vector3d z =
      Eigen::Vector3d(std::cos(a), std::sin(a), -std::tan(kDownRad)).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x, y, z;
  return SE3d(Eigen::Quaterniond(R), eye);
}

}  // namespace mavis::testing
