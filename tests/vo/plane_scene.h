#pragma once

// Test helper: correspondences of points on a plane seen by two calibrated cameras with known
// R = R_c2_c1, t = t_c2_c1, plane normal n (camera 1, towards the plane) and distance d, in
// normalised coordinates (z = 1), as a 640x480 camera with f = 500 px would see them.

#include <vector>

#include <Eigen/Core>

#include "mavis/base/rng.h"
#include "mavis/geometry/so3.h"
#include "mavis/vo/planar_translation.h"

namespace mavis::vo::testing {

inline constexpr double kSceneFocalPx = 500.0;

struct PlaneScene {
  PlaneMotionPrior prior;  // R, n, d
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector2d> x1, x2;

  Eigen::Matrix3d H() const { return prior.R_c2_c1 + t * prior.n_c1.transpose() / prior.d_m; }
};

// n points uniform over the 640x480 image of camera 1, exactly mapped.
inline PlaneScene MakePlaneScene(Rng& rng, int n, const Eigen::Vector3d& t,
                                 const Eigen::Vector3d& rotation_vector,
                                 const Eigen::Vector3d& normal = Eigen::Vector3d(0.1, -0.05, 1.0),
                                 double d_m = 1.5) {
  PlaneScene scene;
  scene.prior.R_c2_c1 = SO3d::Exp(rotation_vector).matrix();
  scene.prior.n_c1 = normal.normalized();
  scene.prior.d_m = d_m;
  scene.t = t;
  while (static_cast<int>(scene.x1.size()) < n) {
    const Eigen::Vector2d x1((rng.Uniform(0, 640) - 320) / kSceneFocalPx,
                             (rng.Uniform(0, 480) - 240) / kSceneFocalPx);
    const Eigen::Vector3d ray = x1.homogeneous();
    const Eigen::Vector3d X1 = ray * d_m / scene.prior.n_c1.dot(ray);
    const Eigen::Vector3d X2 = scene.prior.R_c2_c1 * X1 + t;
    if (X2.z() <= 0.1) continue;
    scene.x1.push_back(x1);
    scene.x2.push_back(X2.hnormalized());
  }
  return scene;
}

}  // namespace mavis::vo::testing
