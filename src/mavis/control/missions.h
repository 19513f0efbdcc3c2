#pragma once

// Waypoint lists for the WaypointSequencer: hover, a square, a lawnmower sweep. World frame,
// z up; all waypoints at the given height, yaw held.

#include <vector>

#include <Eigen/Core>

#include "mavis/control/waypoint_sequencer.h"

namespace mavis::control {

// One waypoint held for duration_s (acceptance radius: the sequencer's default).
std::vector<Waypoint> HoverMission(const Eigen::Vector3d& p_world, double duration_s,
                                   double yaw_rad = 0.0);

struct SquareMissionOptions {
  Eigen::Vector3d center_world = Eigen::Vector3d(0.0, 0.0, 1.0);
  double side_m = 1.0;
  double yaw_rad = 0.0;
  int laps = 1;
  bool return_to_start = true;        // end on the first corner again
  double acceptance_radius_m = -1.0;  // < 0: the sequencer's default
  double hold_time_s = -1.0;

  void Check() const;
};

// Corners counter-clockwise seen from above, from (-side/2, -side/2) of the centre.
std::vector<Waypoint> SquareMission(const SquareMissionOptions& options);

struct LawnmowerMissionOptions {
  Eigen::Vector3d corner_world = Eigen::Vector3d(0.0, 0.0, 1.0);  // start of the first lane
  double length_m = 2.0;                                          // lane length, along world x
  double width_m = 1.0;         // extent across the lanes, along world y
  double lane_spacing_m = 0.5;  // at most; lanes are spread evenly over the width
  double yaw_rad = 0.0;
  double acceptance_radius_m = -1.0;
  double hold_time_s = -1.0;

  void Check() const;
};

// Lanes along +x and -x alternately, stepping along +y; two waypoints per lane.
std::vector<Waypoint> LawnmowerMission(const LawnmowerMissionOptions& options);

}  // namespace mavis::control
