#pragma once

// A synthetic SfM scene without images: points on and around a textured box, cameras on an arc
// looking at it, keypoints as noisy projections, and verified pairs from the true
// correspondences (with a fraction of wrong matches), so that SfM can be checked against the
// true poses.

#include <cstdint>
#include <vector>

#include "mavis/geometry/se3.h"
#include "mavis/recon/sfm_problem.h"

namespace mavis::recon::testing {

struct SyntheticSceneOptions {
  int num_images = 10;
  int num_points = 600;
  double arc_deg = 90.0;       // cameras spread over this arc of a circle
  double radius_m = 6.0;       // of the camera circle, around the origin
  double noise_px = 0.3;       // keypoint noise
  double outlier_ratio = 0.0;  // wrong matches per pair, as a fraction of the true ones
  int min_shared = 20;         // pairs with fewer common points are not listed
  std::uint64_t seed = 1;
};

struct SyntheticScene {
  SfmProblem problem;
  std::vector<SE3d> T_cam_world;                   // truth, per image
  std::vector<Eigen::Vector3d> points_world;       // truth
  std::vector<std::vector<int>> point_of_feature;  // [image][feature]: point or -1 (clutter)
};

SyntheticScene MakeSyntheticScene(const SyntheticSceneOptions& options);

}  // namespace mavis::recon::testing
