#pragma once

// WaypointSequencer: flies a list of waypoints one after the other. A waypoint is reached when
// the vehicle has stayed within its acceptance radius (and below the acceptance speed) for its
// hold time; leaving the radius during the hold restarts the hold. After the last waypoint the
// mission is complete and the reference stays on it (hover), unless the options loop the list.
// The reference is the waypoint itself (a set point, no feed-forward): the position loop's
// speed limit shapes the flight between waypoints. Frames: world, z up; times int64 ns.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/control/cascaded_position_controller.h"

namespace mavis::control {

struct Waypoint {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  double acceptance_radius_m = -1.0;  // < 0: the sequencer's default
  double hold_time_s = -1.0;          // < 0: the sequencer's default
};

struct WaypointSequencerOptions {
  double default_acceptance_radius_m = 0.10;
  double default_hold_time_s = 0.5;
  double max_acceptance_speed_mps = 0.3;  // also require |v| below this to count as reached
  bool loop = false;                      // restart at the first waypoint when done

  void Check() const;
};

struct SequencerState {
  PositionReference reference;
  int index = 0;  // current waypoint
  int num_waypoints = 0;
  bool complete = false;
  bool inside = false;            // within the acceptance radius and speed
  double hold_remaining_s = 0.0;  // of the current waypoint
  double distance_m = 0.0;        // to the current waypoint
};

class WaypointSequencer {
 public:
  // Throws InvalidOptions for an empty list or a non-finite waypoint (naming its index).
  WaypointSequencer(std::vector<Waypoint> waypoints, const WaypointSequencerOptions& options = {});

  // Advances with the vehicle's state; times must not decrease (an older time is ignored and the
  // current state returned).
  SequencerState Update(Timestamp t_ns, const Eigen::Vector3d& p_world,
                        const Eigen::Vector3d& v_world = Eigen::Vector3d::Zero());
  const SequencerState& state() const { return state_; }
  const PositionReference& reference() const { return state_.reference; }
  bool complete() const { return state_.complete; }
  const std::vector<Waypoint>& waypoints() const { return waypoints_; }
  void Restart();

 private:
  double Radius(const Waypoint& w) const;
  double Hold(const Waypoint& w) const;
  void Select(int index);

  std::vector<Waypoint> waypoints_;
  WaypointSequencerOptions options_;
  SequencerState state_;
  bool holding_ = false;
  Timestamp hold_start_ns_ = 0;
  bool has_time_ = false;
  Timestamp last_t_ns_ = 0;
};

}  // namespace mavis::control
