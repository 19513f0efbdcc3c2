#include "mavis/control/waypoint_sequencer.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "mavis/base/errors.h"

namespace mavis::control {

void WaypointSequencerOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(default_acceptance_radius_m, 0.0);
  MAVIS_CHECK_OPTION_GE(default_hold_time_s, 0.0);
  MAVIS_CHECK_OPTION_GT(max_acceptance_speed_mps, 0.0);
}

WaypointSequencer::WaypointSequencer(std::vector<Waypoint> waypoints,
                                     const WaypointSequencerOptions& options)
    : waypoints_(std::move(waypoints)), options_(options) {
  options_.Check();
  if (waypoints_.empty()) throw InvalidOptions("waypoint sequencer: no waypoints");
  for (std::size_t i = 0; i < waypoints_.size(); ++i) {
    const Waypoint& w = waypoints_[i];
    if (!w.p_world.allFinite() || !std::isfinite(w.yaw_rad) ||
        !std::isfinite(w.acceptance_radius_m) || !std::isfinite(w.hold_time_s) ||
        w.acceptance_radius_m == 0.0) {
      throw InvalidOptions(fmt::format(
          "waypoint {}: non-finite position/yaw/radius/hold or zero acceptance radius", i));
    }
  }
  Restart();
}

double WaypointSequencer::Radius(const Waypoint& w) const {
  return w.acceptance_radius_m < 0.0 ? options_.default_acceptance_radius_m : w.acceptance_radius_m;
}

double WaypointSequencer::Hold(const Waypoint& w) const {
  return w.hold_time_s < 0.0 ? options_.default_hold_time_s : w.hold_time_s;
}

void WaypointSequencer::Select(int index) {
  const Waypoint& w = waypoints_[index];
  state_.index = index;
  state_.reference = PositionReference{};
  state_.reference.p_world = w.p_world;
  state_.reference.yaw_rad = w.yaw_rad;
  state_.hold_remaining_s = Hold(w);
  state_.inside = false;
  holding_ = false;
}

void WaypointSequencer::Restart() {
  state_ = SequencerState{};
  state_.num_waypoints = static_cast<int>(waypoints_.size());
  has_time_ = false;
  Select(0);
}

SequencerState WaypointSequencer::Update(Timestamp t_ns, const Eigen::Vector3d& p_world,
                                         const Eigen::Vector3d& v_world) {
  if ((has_time_ && t_ns < last_t_ns_) || !p_world.allFinite() || !v_world.allFinite()) {
    return state_;
  }
  has_time_ = true;
  last_t_ns_ = t_ns;
  const Waypoint& w = waypoints_[state_.index];
  state_.distance_m = (p_world - w.p_world).norm();
  if (state_.complete) return state_;
  state_.inside =
      state_.distance_m <= Radius(w) && v_world.norm() <= options_.max_acceptance_speed_mps;
  if (!state_.inside) {
    holding_ = false;
    state_.hold_remaining_s = Hold(w);
    return state_;
  }
  if (!holding_) {
    holding_ = true;
    hold_start_ns_ = t_ns;
  }
  state_.hold_remaining_s = std::max(0.0, Hold(w) - ToSeconds(t_ns - hold_start_ns_));
  if (state_.hold_remaining_s > 0.0) return state_;
  const int next = state_.index + 1;
  if (next < state_.num_waypoints) {
    Select(next);
  } else if (options_.loop) {
    Select(0);
  } else {
    state_.complete = true;
    return state_;
  }
  state_.distance_m = (p_world - waypoints_[state_.index].p_world).norm();
  return state_;
}

}  // namespace mavis::control
