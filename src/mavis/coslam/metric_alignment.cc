#include "mavis/coslam/metric_alignment.h"

#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/geometry/umeyama.h"

namespace mavis::coslam {
namespace {

// Least squares s in |a_i - a_j| = s |b_i - b_j| over all pairs; <= 0 when degenerate.
double PairwiseScale(std::span<const Eigen::Vector3d> b, std::span<const Eigen::Vector3d> a) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = i + 1; j < a.size(); ++j) {
      const double db = (b[i] - b[j]).norm();
      num += (a[i] - a[j]).norm() * db;
      den += db * db;
    }
  }
  return den > 1e-18 ? num / den : -1.0;
}

MetricAlignment Kabsch(double scale, const std::vector<Eigen::Vector3d>& source_scaled,
                       const std::vector<Eigen::Vector3d>& target) {
  MetricAlignment out;
  const UmeyamaResult r = AlignUmeyama(source_scaled, target, /*with_scale=*/false);
  if (!r.ok) {
    out.reason = r.reason;
    return out;
  }
  out.S_world_map = r.S_target_source * Sim3d(scale, SO3d(), Eigen::Vector3d::Zero());
  double sum = 0.0;
  for (std::size_t i = 0; i < target.size(); ++i) {
    sum += (r.S_target_source * source_scaled[i] - target[i]).squaredNorm();
  }
  out.rms_m = std::sqrt(sum / static_cast<double>(target.size()));
  out.ok = true;
  return out;
}

}  // namespace

MetricAlignment AlignPointsByScaleAndKabsch(std::span<const Eigen::Vector3d> points_map,
                                            std::span<const Eigen::Vector3d> points_world) {
  MAVIS_CHECK(points_map.size() == points_world.size(), "{} map points, {} world points",
              points_map.size(), points_world.size());
  MetricAlignment out;
  if (points_map.size() < 3) {
    out.reason = fmt::format("{} points, need 3", points_map.size());
    return out;
  }
  const double s = PairwiseScale(points_map, points_world);
  if (!(s > 0.0)) {
    out.reason = "all map points coincide: no scale";
    return out;
  }
  std::vector<Eigen::Vector3d> scaled, target(points_world.begin(), points_world.end());
  for (const Eigen::Vector3d& p : points_map) scaled.push_back(s * p);
  return Kabsch(s, scaled, target);
}

MetricAlignment AlignStartPoses(std::span<const SE3d> T_map_cam,
                                std::span<const SE3d> T_world_cam) {
  MAVIS_CHECK(T_map_cam.size() == T_world_cam.size(), "{} map poses, {} world poses",
              T_map_cam.size(), T_world_cam.size());
  MetricAlignment out;
  if (T_map_cam.size() < 2) {
    out.reason = fmt::format("{} cameras, need 2 for a scale", T_map_cam.size());
    return out;
  }
  std::vector<Eigen::Vector3d> c_map, c_world;
  for (std::size_t i = 0; i < T_map_cam.size(); ++i) {
    c_map.push_back(T_map_cam[i].translation());
    c_world.push_back(T_world_cam[i].translation());
  }
  const double s = PairwiseScale(c_map, c_world);
  if (!(s > 0.0)) {
    out.reason = "the cameras' map centres coincide: no scale";
    return out;
  }
  double mean_distance = 0.0;
  int pairs = 0;
  for (std::size_t i = 0; i < c_world.size(); ++i) {
    for (std::size_t j = i + 1; j < c_world.size(); ++j, ++pairs) {
      mean_distance += (c_world[i] - c_world[j]).norm();
    }
  }
  mean_distance /= pairs;
  // Axis tips weigh the orientations as much as the centres.
  std::vector<Eigen::Vector3d> source, target;
  for (std::size_t i = 0; i < T_map_cam.size(); ++i) {
    source.push_back(s * c_map[i]);
    target.push_back(c_world[i]);
    for (int k = 0; k < 3; ++k) {
      source.push_back(s * c_map[i] + mean_distance * T_map_cam[i].rotation().matrix().col(k));
      target.push_back(c_world[i] + mean_distance * T_world_cam[i].rotation().matrix().col(k));
    }
  }
  return Kabsch(s, source, target);
}

}  // namespace mavis::coslam
