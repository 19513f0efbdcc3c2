#include "mavis/recon/sfm_evaluation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include <fmt/format.h>

#include "mavis/geometry/umeyama.h"

namespace mavis::recon {

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

SfmAccuracy EvaluateSfm(const SparseModel& model, const std::vector<GroundTruthCamera>& truth) {
  SfmAccuracy accuracy;
  accuracy.num_ground_truth = static_cast<int>(truth.size());
  std::map<std::string, const GroundTruthCamera*> by_name;
  for (const GroundTruthCamera& camera : truth) by_name[camera.name] = &camera;
  std::map<std::uint32_t, const GroundTruthCamera*> truth_of_image;
  std::vector<Eigen::Vector3d> model_centers, truth_centers;
  std::vector<const SparseImage*> images;
  for (const SparseImage& image : model.images) {
    if (!image.registered) continue;
    const auto it = by_name.find(image.name);
    if (it == by_name.end()) continue;
    truth_of_image[image.id] = it->second;
    images.push_back(&image);
    model_centers.push_back(image.T_cam_world.inverse().translation());
    truth_centers.push_back(it->second->T_cam_world.inverse().translation());
  }
  accuracy.num_compared = static_cast<int>(images.size());
  const UmeyamaResult alignment = AlignUmeyama(model_centers, truth_centers, /*with_scale=*/true);
  if (!alignment.ok) {
    accuracy.message =
        fmt::format("cannot align {} camera centres: {}", images.size(), alignment.reason);
    return accuracy;
  }
  accuracy.S_truth_model = alignment.S_target_source;
  const Sim3d& S = accuracy.S_truth_model;
  std::vector<double> center_errors, rotation_errors;
  for (std::size_t k = 0; k < images.size(); ++k) {
    center_errors.push_back((S * model_centers[k] - truth_centers[k]).norm());
    const SE3d T_truth_cam = S.TransformPose(images[k]->T_cam_world.inverse());
    const SO3d R_world_cam_truth = truth_of_image[images[k]->id]->T_cam_world.inverse().rotation();
    rotation_errors.push_back((R_world_cam_truth.inverse() * T_truth_cam.rotation()).angle() *
                              180.0 / std::numbers::pi);
  }
  const auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (const double x : v) s += x;
    return v.empty() ? 0.0 : s / v.size();
  };
  accuracy.mean_center_error = mean(center_errors);
  accuracy.median_center_error = Median(center_errors);
  accuracy.max_center_error = *std::max_element(center_errors.begin(), center_errors.end());
  accuracy.mean_rotation_error_deg = mean(rotation_errors);
  accuracy.max_rotation_error_deg =
      *std::max_element(rotation_errors.begin(), rotation_errors.end());

  std::vector<double> reprojection;
  for (const SparsePoint& point : model.points) {
    const Eigen::Vector3d X = S * point.point_world;
    for (const TrackElement& element : point.track) {
      const auto it = truth_of_image.find(element.image_id);
      if (it == truth_of_image.end()) continue;
      const SparseImage* image = model.FindImage(element.image_id);
      if (image == nullptr || element.observation_index >= image->observations.size()) continue;
      const Eigen::Vector3d p = it->second->K * (it->second->T_cam_world * X);
      if (p.z() <= 0.0) continue;
      reprojection.push_back(
          (p.head<2>() / p.z() - image->observations[element.observation_index].uv_px).norm());
    }
  }
  accuracy.mean_truth_reprojection_px = mean(reprojection);
  accuracy.median_truth_reprojection_px = Median(reprojection);
  accuracy.ok = true;
  return accuracy;
}

}  // namespace mavis::recon
