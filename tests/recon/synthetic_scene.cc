#include "synthetic_scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mavis/base/rng.h"

namespace mavis::recon::testing {

namespace {

SE3d LookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - center).normalized();
  const Eigen::Vector3d up(0, 0, 1);
  const Eigen::Vector3d x = z.cross(up).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R_world_cam;
  R_world_cam << x, y, z;
  const SE3d T_world_cam(SO3d::FromMatrix(R_world_cam), center);
  return T_world_cam.inverse();
}

}  // namespace

SyntheticScene MakeSyntheticScene(const SyntheticSceneOptions& options) {
  Rng rng(options.seed);
  SyntheticScene scene;
  SparseCamera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 500.0;
  camera.cx = 319.5;
  camera.cy = 239.5;
  scene.problem.cameras.push_back(camera);
  for (int k = 0; k < options.num_points; ++k) {
    scene.points_world.emplace_back(rng.Uniform(-1.5, 1.5), rng.Uniform(-1.5, 1.5),
                                    rng.Uniform(-1.0, 1.0));
  }
  const double arc = options.arc_deg * std::numbers::pi / 180.0;
  std::vector<std::vector<int>> feature_of_point(options.num_images,
                                                 std::vector<int>(options.num_points, -1));
  for (int i = 0; i < options.num_images; ++i) {
    const double a = options.num_images > 1 ? -0.5 * arc + arc * i / (options.num_images - 1) : 0.0;
    const Eigen::Vector3d center(options.radius_m * std::cos(a), options.radius_m * std::sin(a),
                                 0.8 + 0.3 * std::sin(3.0 * a));
    scene.T_cam_world.push_back(
        LookAt(center, Eigen::Vector3d(0, 0, 0.1 * i / options.num_images)));
    SfmImage image;
    image.name = "image" + std::to_string(i) + ".png";
    std::vector<int> point_of_feature;
    // Keypoints in a shuffled order, with some clutter that matches nothing.
    std::vector<int> order(options.num_points);
    for (int k = 0; k < options.num_points; ++k) order[k] = k;
    for (int k = options.num_points - 1; k > 0; --k) {
      std::swap(order[k], order[rng.UniformInt(0, k)]);
    }
    for (const int k : order) {
      const Eigen::Vector3d p = scene.T_cam_world[i] * scene.points_world[k];
      if (p.z() <= 0.1) continue;
      const Eigen::Vector2d uv =
          ProjectToPixels(camera, p) +
          Eigen::Vector2d(rng.Gaussian(0, options.noise_px), rng.Gaussian(0, options.noise_px));
      if (uv.x() < 0 || uv.y() < 0 || uv.x() > camera.width - 1 || uv.y() > camera.height - 1)
        continue;
      feature_of_point[i][k] = static_cast<int>(image.uv_px.size());
      image.uv_px.push_back(uv);
      point_of_feature.push_back(k);
      if (rng.Uniform() < 0.1) {
        image.uv_px.emplace_back(rng.Uniform(0, camera.width - 1),
                                 rng.Uniform(0, camera.height - 1));
        point_of_feature.push_back(-1);
      }
    }
    scene.problem.images.push_back(std::move(image));
    scene.point_of_feature.push_back(std::move(point_of_feature));
  }
  for (int i = 0; i < options.num_images; ++i) {
    for (int j = i + 1; j < options.num_images; ++j) {
      ImagePairMatches pair;
      pair.image1 = i;
      pair.image2 = j;
      for (int k = 0; k < options.num_points; ++k) {
        if (feature_of_point[i][k] >= 0 && feature_of_point[j][k] >= 0) {
          pair.inliers.push_back({feature_of_point[i][k], feature_of_point[j][k]});
        }
      }
      if (static_cast<int>(pair.inliers.size()) < options.min_shared) continue;
      const int num_wrong = static_cast<int>(options.outlier_ratio * pair.inliers.size());
      const int n1 = static_cast<int>(scene.problem.images[i].uv_px.size());
      const int n2 = static_cast<int>(scene.problem.images[j].uv_px.size());
      for (int w = 0; w < num_wrong; ++w) {
        pair.inliers.push_back({static_cast<int>(rng.UniformInt(0, n1 - 1)),
                                static_cast<int>(rng.UniformInt(0, n2 - 1))});
      }
      pair.num_putative = static_cast<int>(pair.inliers.size());
      pair.verified = true;
      scene.problem.pairs.push_back(std::move(pair));
    }
  }
  return scene;
}

}  // namespace mavis::recon::testing
