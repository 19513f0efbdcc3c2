#include "mavis/coslam/marker_frame.h"

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/coslam/camera_pose_estimator.h"
#include "mavis/coslam/metric_alignment.h"
#include "mavis/geometry/triangulation.h"

namespace mavis::coslam {

void MarkerFrameOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(min_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_GT(max_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(min_corners, 3);
  MAVIS_CHECK_OPTION_GE(max_views_per_corner, 2);
  MAVIS_CHECK_OPTION_GT(max_rms_m, 0.0);
}

MarkerWorldFrame::MarkerWorldFrame(std::vector<KnownMarker> markers,
                                   const MarkerFrameOptions& options)
    : options_(options) {
  options_.Check();
  for (const KnownMarker& m : markers) {
    if (!(m.size_m > 0.0)) {
      throw InvalidOptions(fmt::format("invalid option: marker {}: size {} m", m.id, m.size_m));
    }
    if (!markers_.emplace(m.id, m).second) {
      throw InvalidOptions(fmt::format("invalid option: marker {} is given twice", m.id));
    }
  }
}

void MarkerWorldFrame::Add(const CameraModel& camera, const SE3d& T_map_cam,
                           std::span<const features::AprilTagDetection> detections) {
  const SE3d T_cam_map = T_map_cam.inverse();
  for (const features::AprilTagDetection& d : detections) {
    if (!markers_.contains(d.id)) {
      ++num_unknown_;
      continue;
    }
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector3d ray;
      if (!camera.Unproject(d.corners_px[k], &ray)) continue;
      std::vector<View>& views = views_[{d.id, k}];
      views.push_back({T_cam_map, ray.head<2>() / ray.z(), MeanFocalPx(camera)});
      if (static_cast<int>(views.size()) > options_.max_views_per_corner)
        views.erase(views.begin());
    }
  }
}

MarkerFrameResult MarkerWorldFrame::Solve() const {
  MarkerFrameResult out;
  std::vector<Eigen::Vector3d> p_map, p_world;
  std::map<int, int> corners_of_marker;
  for (const auto& [key, views] : views_) {
    const auto [id, k] = key;
    std::vector<SE3d> poses;
    std::vector<Eigen::Vector2d> xn;
    double focal_sum = 0.0;
    for (const View& v : views) {
      poses.push_back(v.T_cam_map);
      xn.push_back(v.xn);
      focal_sum += v.focal_px;
    }
    TriangulationOptions to;
    to.focal_px = focal_sum / static_cast<double>(views.size());
    to.min_angle_deg = options_.min_angle_deg;
    to.max_error_px = options_.max_error_px;
    const TriangulatedPoint t = TriangulatePoint(poses, xn, to);
    if (!t.ok()) continue;
    const KnownMarker& m = markers_.at(id);
    p_map.push_back(t.point_world);
    p_world.push_back(m.T_world_marker * features::AprilTagCorners(m.size_m)[k]);
    ++corners_of_marker[id];
  }
  out.num_corners = static_cast<int>(p_map.size());
  for (const auto& [id, n] : corners_of_marker) out.num_markers += n == 4;
  if (out.num_corners < options_.min_corners || corners_of_marker.size() < 2) {
    out.reason = fmt::format(
        "{} marker corners triangulated on {} markers, need {} on 2 or more (markers seen "
        "from views {} deg apart)",
        out.num_corners, corners_of_marker.size(), options_.min_corners, options_.min_angle_deg);
    return out;
  }
  const MetricAlignment align = AlignPointsByScaleAndKabsch(p_map, p_world);
  if (!align.ok) {
    out.reason = "alignment: " + align.reason;
    return out;
  }
  out.rms_m = align.rms_m;
  if (align.rms_m > options_.max_rms_m) {
    out.reason = fmt::format(
        "the triangulated corners fit the known placement to {:.3f} m RMS, more than {:.3f} m "
        "(a marker moved, or a wrong placement or size?)",
        align.rms_m, options_.max_rms_m);
    return out;
  }
  out.ok = true;
  out.S_world_map = align.S_world_map;
  return out;
}

}  // namespace mavis::coslam
