#include "mavis/recon/depth_fusion.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <unordered_map>

#include "mavis/base/errors.h"

namespace mavis::recon {

void FusionOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(min_consistent_views, 1);
  MAVIS_CHECK_OPTION_GT(max_relative_depth_diff, 0.0);
  MAVIS_CHECK_OPTION_GT(max_normal_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_LE(max_normal_angle_deg, 90.0);
  MAVIS_CHECK_OPTION_GE(pixel_step, 1);
  MAVIS_CHECK_OPTION_GE(voxel_size_m, 0.0);
  MAVIS_CHECK_OPTION_GE(num_threads, 1);
}

namespace {

PointCloud FuseOne(const std::vector<DepthMap>& maps, const std::vector<int>& others,
                   const cv::Mat& colour, int i, const FusionOptions& o, FusionSummary* summary) {
  PointCloud cloud;
  const DepthMap& map = maps[i];
  const SE3d T_world_cam = map.T_cam_world.inverse();
  const Eigen::Matrix3d R_world_cam = T_world_cam.rotation().matrix();
  const double cos_max = std::cos(o.max_normal_angle_deg * M_PI / 180.0);
  std::vector<SE3d> T_other_cam;
  for (int j : others) T_other_cam.push_back(maps[j].T_cam_world * T_world_cam);
  for (int y = 0; y < map.height(); y += o.pixel_step) {
    const float* row = map.depth.ptr<float>(y);
    const cv::Vec3f* nrow = map.normal.ptr<cv::Vec3f>(y);
    for (int x = 0; x < map.width(); x += o.pixel_step) {
      const float z = row[x];
      if (z <= 0.0f) continue;
      const Eigen::Vector3d ray = map.camera.Ray({x, y});
      const Eigen::Vector3d n(nrow[x][0], nrow[x][1], nrow[x][2]);
      if (-n.dot(ray.normalized()) < cos_max) continue;
      ++summary->num_candidates;
      const Eigen::Vector3d p_cam = ray * z;
      int consistent = 0;
      for (std::size_t k = 0; k < others.size(); ++k) {
        const DepthMap& other = maps[others[k]];
        const Eigen::Vector3d q = T_other_cam[k] * p_cam;
        if (q.z() <= 0.0) continue;
        const float zo = other.DepthAt(other.camera.Project(q));
        if (zo <= 0.0f) continue;
        if (std::abs(q.z() - zo) <= o.max_relative_depth_diff * zo) ++consistent;
      }
      if (consistent < o.min_consistent_views) continue;
      ++summary->num_consistent;
      cloud.points.push_back(T_world_cam * p_cam);
      cloud.normals.push_back(R_world_cam * n);
      if (colour.empty()) {
        cloud.colors.emplace_back(200, 200, 200);
      } else if (colour.type() == CV_8UC3) {
        const cv::Vec3b c = colour.at<cv::Vec3b>(y, x);
        cloud.colors.emplace_back(c[2], c[1], c[0]);
      } else {
        const std::uint8_t g = colour.at<std::uint8_t>(y, x);
        cloud.colors.emplace_back(g, g, g);
      }
    }
  }
  return cloud;
}

}  // namespace

PointCloud FuseDepthMaps(const std::vector<DepthMap>& maps,
                         const std::vector<std::vector<int>>& check_views,
                         const std::vector<cv::Mat>& colours, const FusionOptions& options,
                         FusionSummary* summary) {
  options.Check();
  MAVIS_CHECK(check_views.size() == maps.size());
  MAVIS_CHECK(colours.empty() || colours.size() == maps.size());
  std::vector<PointCloud> parts(maps.size());
  std::vector<FusionSummary> sums(maps.size());
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int i = next++; i < static_cast<int>(maps.size()); i = next++) {
      if (maps[i].depth.empty()) continue;
      const cv::Mat colour = colours.empty() ? cv::Mat() : colours[i];
      parts[i] = FuseOne(maps, check_views[i], colour, i, options, &sums[i]);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < options.num_threads; ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();

  PointCloud cloud;
  FusionSummary total;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    cloud.points.insert(cloud.points.end(), parts[i].points.begin(), parts[i].points.end());
    cloud.normals.insert(cloud.normals.end(), parts[i].normals.begin(), parts[i].normals.end());
    cloud.colors.insert(cloud.colors.end(), parts[i].colors.begin(), parts[i].colors.end());
    total.num_candidates += sums[i].num_candidates;
    total.num_consistent += sums[i].num_consistent;
  }
  if (summary != nullptr) *summary = total;
  if (options.voxel_size_m > 0.0) return VoxelDownsample(cloud, options.voxel_size_m);
  return cloud;
}

PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_size_m) {
  MAVIS_CHECK(voxel_size_m > 0.0 && cloud.IsConsistent());
  struct Acc {
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    int count = 0;
  };
  auto key = [&](const Eigen::Vector3d& p) {
    const auto q = (p / voxel_size_m).array().floor().cast<std::int64_t>();
    return (static_cast<std::uint64_t>(q.x() & 0x1FFFFF) << 42) |
           (static_cast<std::uint64_t>(q.y() & 0x1FFFFF) << 21) |
           static_cast<std::uint64_t>(q.z() & 0x1FFFFF);
  };
  std::unordered_map<std::uint64_t, int> index;
  std::vector<Acc> acc;
  index.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto [it, inserted] =
        index.try_emplace(key(cloud.points[i]), static_cast<int>(acc.size()));
    if (inserted) acc.emplace_back();
    Acc& a = acc[it->second];
    a.p += cloud.points[i];
    if (!cloud.normals.empty()) a.n += cloud.normals[i];
    if (!cloud.colors.empty()) a.c += cloud.colors[i].cast<double>();
    ++a.count;
  }
  PointCloud out;
  for (const Acc& a : acc) {
    out.points.push_back(a.p / a.count);
    if (!cloud.normals.empty()) {
      const double norm = a.n.norm();
      out.normals.push_back(norm > 0.0 ? Eigen::Vector3d(a.n / norm) : Eigen::Vector3d::UnitZ());
    }
    if (!cloud.colors.empty()) {
      out.colors.push_back((a.c / a.count).array().round().cast<std::uint8_t>().matrix());
    }
  }
  return out;
}

}  // namespace mavis::recon
