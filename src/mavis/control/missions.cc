#include "mavis/control/missions.h"

#include <cmath>

#include "mavis/base/errors.h"

namespace mavis::control {

namespace {

Waypoint MakeWaypoint(const Eigen::Vector3d& p, double yaw, double radius, double hold) {
  Waypoint w;
  w.p_world = p;
  w.yaw_rad = yaw;
  w.acceptance_radius_m = radius;
  w.hold_time_s = hold;
  return w;
}

}  // namespace

std::vector<Waypoint> HoverMission(const Eigen::Vector3d& p_world, double duration_s,
                                   double yaw_rad) {
  MAVIS_CHECK_OPTION_GE(duration_s, 0.0);
  return {MakeWaypoint(p_world, yaw_rad, -1.0, duration_s)};
}

void SquareMissionOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(side_m, 0.0);
  MAVIS_CHECK_OPTION_GE(laps, 1);
  if (!center_world.allFinite() || !std::isfinite(yaw_rad)) {
    throw InvalidOptions("square mission: non-finite centre or yaw");
  }
}

std::vector<Waypoint> SquareMission(const SquareMissionOptions& o) {
  o.Check();
  const double h = 0.5 * o.side_m;
  const Eigen::Vector3d corners[4] = {{-h, -h, 0.0}, {h, -h, 0.0}, {h, h, 0.0}, {-h, h, 0.0}};
  std::vector<Waypoint> waypoints;
  for (int lap = 0; lap < o.laps; ++lap) {
    for (const Eigen::Vector3d& c : corners) {
      waypoints.push_back(
          MakeWaypoint(o.center_world + c, o.yaw_rad, o.acceptance_radius_m, o.hold_time_s));
    }
  }
  if (o.return_to_start) {
    waypoints.push_back(
        MakeWaypoint(o.center_world + corners[0], o.yaw_rad, o.acceptance_radius_m, o.hold_time_s));
  }
  return waypoints;
}

void LawnmowerMissionOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(length_m, 0.0);
  MAVIS_CHECK_OPTION_GE(width_m, 0.0);
  MAVIS_CHECK_OPTION_GT(lane_spacing_m, 0.0);
  if (!corner_world.allFinite() || !std::isfinite(yaw_rad)) {
    throw InvalidOptions("lawnmower mission: non-finite corner or yaw");
  }
}

std::vector<Waypoint> LawnmowerMission(const LawnmowerMissionOptions& o) {
  o.Check();
  // Evenly spread lanes, none further apart than lane_spacing_m; the 1e-9 keeps 1.0 / 0.5 at 2
  // gaps despite rounding.
  const int gaps = static_cast<int>(std::ceil(o.width_m / o.lane_spacing_m - 1e-9));
  const double spacing = gaps > 0 ? o.width_m / gaps : 0.0;
  std::vector<Waypoint> waypoints;
  for (int lane = 0; lane <= gaps; ++lane) {
    const double y = lane * spacing;
    const bool forward = lane % 2 == 0;
    const Eigen::Vector3d start =
        o.corner_world + Eigen::Vector3d(forward ? 0.0 : o.length_m, y, 0.0);
    const Eigen::Vector3d end =
        o.corner_world + Eigen::Vector3d(forward ? o.length_m : 0.0, y, 0.0);
    waypoints.push_back(MakeWaypoint(start, o.yaw_rad, o.acceptance_radius_m, o.hold_time_s));
    waypoints.push_back(MakeWaypoint(end, o.yaw_rad, o.acceptance_radius_m, o.hold_time_s));
  }
  return waypoints;
}

}  // namespace mavis::control
