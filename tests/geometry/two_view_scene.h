#pragma once

// Test helper: synthetic correspondences of two (or one) calibrated cameras with known truth,
// in normalised coordinates as a 640x480 camera with f = 500 px sees them.

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/rng.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/so3.h"

namespace mavis::testing {

inline constexpr double kFocalPx = 500.0;

inline bool InImage(const Eigen::Vector3d& X) {
  if (X.z() <= 0.1) return false;
  const double u = kFocalPx * X.x() / X.z(), v = kFocalPx * X.y() / X.z();
  return std::abs(u) < 320.0 && std::abs(v) < 240.0;
}

inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) { return SO3d::Hat(v); }

struct TwoViewScene {
  SE3d T_2_1;
  std::vector<Eigen::Vector3d> X_1;  // camera-1 coordinates
  std::vector<Eigen::Vector2d> x1, x2;
  Eigen::Matrix3d E() const { return Skew(T_2_1.translation()) * T_2_1.rotation().matrix(); }
};

// A small random motion (rotation up to ~0.25 rad, translation `baseline_m` in a random
// direction) and `n` points with depths in [2, 8] m visible in both images.
inline SE3d RandomSmallMotion(Rng& rng, double baseline_m) {
  Eigen::Vector3d dir(rng.Gaussian(), rng.Gaussian(), rng.Gaussian());
  dir.normalize();
  return SE3d(SO3d::Exp(rng.Gaussian3(0.1)), baseline_m * dir);
}

inline TwoViewScene MakeGeneralScene(Rng& rng, int n, const SE3d& T_2_1, double min_depth = 2.0,
                                     double max_depth = 8.0) {
  TwoViewScene scene;
  scene.T_2_1 = T_2_1;
  while (static_cast<int>(scene.x1.size()) < n) {
    const Eigen::Vector3d ray((rng.Uniform(0, 640) - 320) / kFocalPx,
                              (rng.Uniform(0, 480) - 240) / kFocalPx, 1.0);
    const Eigen::Vector3d X1 = ray * rng.Uniform(min_depth, max_depth);
    const Eigen::Vector3d X2 = T_2_1 * X1;
    if (!InImage(X2)) continue;
    scene.X_1.push_back(X1);
    scene.x1.push_back(X1.hnormalized());
    scene.x2.push_back(X2.hnormalized());
  }
  return scene;
}

// Points on the plane n^T X = d (camera 1), n unit, seen by both cameras.
inline TwoViewScene MakePlanarScene(Rng& rng, int n, const SE3d& T_2_1,
                                    const Eigen::Vector3d& normal_1, double d) {
  TwoViewScene scene;
  scene.T_2_1 = T_2_1;
  const Eigen::Vector3d nn = normal_1.normalized();
  while (static_cast<int>(scene.x1.size()) < n) {
    const Eigen::Vector3d ray((rng.Uniform(0, 640) - 320) / kFocalPx,
                              (rng.Uniform(0, 480) - 240) / kFocalPx, 1.0);
    if (nn.dot(ray) <= 0.05) continue;
    const Eigen::Vector3d X1 = ray * d / nn.dot(ray);
    const Eigen::Vector3d X2 = T_2_1 * X1;
    if (!InImage(X2)) continue;
    scene.X_1.push_back(X1);
    scene.x1.push_back(X1.hnormalized());
    scene.x2.push_back(X2.hnormalized());
  }
  return scene;
}

// Gaussian pixel noise on both views; then the given fraction of x2 replaced by random points.
// Returns the outlier mask.
inline std::vector<char> Corrupt(Rng& rng, TwoViewScene* scene, double noise_px,
                                 double outlier_ratio) {
  const int n = static_cast<int>(scene->x1.size());
  std::vector<char> outlier(n, 0);
  for (int i = 0; i < n; ++i) {
    scene->x1[i] += Eigen::Vector2d(rng.Gaussian(), rng.Gaussian()) * noise_px / kFocalPx;
    scene->x2[i] += Eigen::Vector2d(rng.Gaussian(), rng.Gaussian()) * noise_px / kFocalPx;
    if (rng.Uniform() < outlier_ratio) {
      outlier[i] = 1;
      scene->x2[i] = Eigen::Vector2d((rng.Uniform(0, 640) - 320) / kFocalPx,
                                     (rng.Uniform(0, 480) - 240) / kFocalPx);
    }
  }
  return outlier;
}

// Rotation angle between two rotations, degrees.
inline double RotationErrorDeg(const SO3d& a, const SO3d& b) {
  return (a.inverse() * b).angle() * 180.0 / M_PI;
}

// Angle between two directions, degrees.
inline double DirectionErrorDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = a.normalized().dot(b.normalized());
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace mavis::testing
