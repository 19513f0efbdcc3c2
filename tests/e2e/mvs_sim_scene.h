#pragma once

// A SparseModel with ground-truth poses from a `mavis sim` export (every mav*/cam0 with its
// cam0_depth), for measuring the dense stage apart from SfM: sparse points are image corners
// back-projected with the rendered depth (plus pixel noise), observed in every image whose depth
// map agrees with them. Also the images and the ground-truth structure mesh.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "mavis/geometry/sparse_model.h"
#include "mavis/geometry/triangle_mesh.h"
#include "mavis/io/euroc_sensor_yaml.h"
#include "mavis/io/ply.h"
#include "mavis/io/tum_trajectory.h"

namespace mavis::testing {

struct SimMvsScene {
  SparseModel model;
  std::vector<cv::Mat> images;  // BGR, like model.images
  std::vector<cv::Mat> depths;  // CV_32F metres
  TriangleMesh ground_truth;    // structure_gt.ply (empty when absent)
  TriangleMesh scene_mesh;      // scene_mesh.ply: everything, ground included (accuracy)
};

struct SimMvsSceneOptions {
  int corners_per_image = 400;
  double pixel_noise_px = 0.3;
  int min_track_length = 3;
  std::uint64_t seed = 1;
};

namespace internal {

inline std::vector<double> YamlNumbers(const std::string& text, const std::string& key,
                                       const std::filesystem::path& file) {
  const std::regex re(key + R"(:\s*\[([^\]]*)\])");
  std::smatch m;
  if (!std::regex_search(text, m, re)) throw InputError(file, 0, "no " + key);
  std::vector<double> out;
  std::stringstream ss(m[1].str());
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::stod(item));
  return out;
}

inline SE3d PoseAt(const Trajectory& trajectory, Timestamp t) {
  MAVIS_CHECK(!trajectory.empty());
  const auto it = std::lower_bound(trajectory.begin(), trajectory.end(), t,
                                   [](const StampedPose& p, Timestamp v) { return p.t_ns < v; });
  if (it == trajectory.begin()) return it->T_world_x;
  if (it == trajectory.end()) return trajectory.back().T_world_x;
  const StampedPose& a = *(it - 1);
  const StampedPose& b = *it;
  const double alpha = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return SE3d::Interpolate(a.T_world_x, b.T_world_x, alpha);
}

}  // namespace internal

inline SimMvsScene LoadSimMvsScene(const std::filesystem::path& dir,
                                   const SimMvsSceneOptions& options = {}) {
  namespace fs = std::filesystem;
  SimMvsScene scene;
  std::vector<fs::path> vehicles;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_directory() && fs::exists(entry.path() / "cam0" / "data.csv")) {
      vehicles.push_back(entry.path());
    }
  }
  std::sort(vehicles.begin(), vehicles.end());
  std::uint32_t next_image_id = 1;
  for (const fs::path& vehicle : vehicles) {
    const fs::path yaml = vehicle / "cam0" / "sensor.yaml";
    const io::EurocSensorYaml sensor = io::ReadEurocSensorYaml(yaml, "cam0");
    std::ifstream in(yaml);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::vector<double> k = internal::YamlNumbers(text, "intrinsics", yaml);
    const std::vector<double> size = internal::YamlNumbers(text, "resolution", yaml);
    SparseCamera camera;
    camera.id = static_cast<std::uint32_t>(scene.model.cameras.size() + 1);
    camera.width = static_cast<int>(size.at(0));
    camera.height = static_cast<int>(size.at(1));
    camera.fx = k.at(0);
    camera.fy = k.at(1);
    camera.cx = k.at(2);
    camera.cy = k.at(3);
    scene.model.cameras.push_back(camera);
    const Trajectory gt = io::ReadTumTrajectory(vehicle / "groundtruth.tum");
    std::ifstream csv(vehicle / "cam0" / "data.csv");
    std::string line;
    while (std::getline(csv, line)) {
      if (line.empty() || line[0] == '#') continue;
      const auto comma = line.find(',');
      const Timestamp t = std::stoll(line.substr(0, comma));
      std::string name = line.substr(comma + 1);
      while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) name.pop_back();
      cv::Mat image = cv::imread((vehicle / "cam0" / "data" / name).string(), cv::IMREAD_COLOR);
      cv::Mat depth16 =
          cv::imread((vehicle / "cam0_depth" / "data" / name).string(), cv::IMREAD_ANYDEPTH);
      if (image.empty() || depth16.empty()) continue;
      cv::Mat depth;
      depth16.convertTo(depth, CV_32F, 1e-3);
      SparseImage si;
      si.id = next_image_id++;
      si.camera_id = camera.id;
      si.name = (fs::relative(vehicle, dir) / "cam0" / "data" / name).string();
      si.registered = true;
      si.T_cam_world = (internal::PoseAt(gt, t) * sensor.T_body_sensor).inverse();
      scene.model.images.push_back(si);
      scene.images.push_back(image);
      scene.depths.push_back(depth);
    }
  }
  if (fs::exists(dir / "structure_gt.ply"))
    scene.ground_truth = io::ReadPlyMesh(dir / "structure_gt.ply");
  if (fs::exists(dir / "scene_mesh.ply"))
    scene.scene_mesh = io::ReadPlyMesh(dir / "scene_mesh.ply");

  // Sparse points: corners with their depth, tracked by depth agreement.
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> noise(0.0, options.pixel_noise_px);
  SparseModel& model = scene.model;
  for (std::size_t i = 0; i < model.images.size(); ++i) {
    cv::Mat grey;
    cv::cvtColor(scene.images[i], grey, cv::COLOR_BGR2GRAY);
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(grey, corners, options.corners_per_image, 0.01, 8.0);
    const SparseCamera& ci = model.cameras[model.images[i].camera_id - 1];
    const SE3d T_world_cam = model.images[i].T_cam_world.inverse();
    for (const cv::Point2f& c : corners) {
      const float z = scene.depths[i].at<float>(cvRound(c.y), cvRound(c.x));
      if (z <= 0.0f) continue;
      const Eigen::Vector2d uv(c.x + noise(rng), c.y + noise(rng));
      const Eigen::Vector3d p_cam((uv.x() - ci.cx) / ci.fx * z, (uv.y() - ci.cy) / ci.fy * z, z);
      SparsePoint point;
      point.id = static_cast<std::int64_t>(model.points.size()) + 1;
      point.point_world = T_world_cam * p_cam;
      std::vector<std::pair<std::size_t, Eigen::Vector2d>> seen;
      for (std::size_t j = 0; j < model.images.size(); ++j) {
        const SparseCamera& cj = model.cameras[model.images[j].camera_id - 1];
        const Eigen::Vector3d q = model.images[j].T_cam_world * point.point_world;
        if (q.z() <= 0.1) continue;
        const Eigen::Vector2d p(cj.fx * q.x() / q.z() + cj.cx, cj.fy * q.y() / q.z() + cj.cy);
        const int x = cvRound(p.x()), y = cvRound(p.y());
        if (x < 0 || y < 0 || x >= cj.width || y >= cj.height) continue;
        const float zj = scene.depths[j].at<float>(y, x);
        if (zj <= 0.0f || std::abs(q.z() - zj) > 0.01 * zj + 0.02) continue;
        seen.emplace_back(j, p + Eigen::Vector2d(noise(rng), noise(rng)));
      }
      if (static_cast<int>(seen.size()) < options.min_track_length) continue;
      for (const auto& [j, p] : seen) {
        SparseImage& img = model.images[j];
        point.track.push_back({img.id, static_cast<std::uint32_t>(img.observations.size())});
        img.observations.push_back({p, point.id});
      }
      model.points.push_back(std::move(point));
    }
  }
  return scene;
}

}  // namespace mavis::testing
