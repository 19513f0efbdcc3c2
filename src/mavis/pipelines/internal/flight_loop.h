#pragma once

// What the closed-loop flights in the simulator (vo_flight, drone_flight) share around their
// control loop: finding the vehicle and the camera they fly on, the checks of a quadrotor left
// to the loop's commands, time windows (camera blackouts), the wall-clock timing of the loop's
// parts and the ground truth they record. Errors are InvalidOptions naming the vehicle, the
// camera or the window.

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/base/timestamp.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/trajectory.h"
#include "mavis/pipelines/vo_flight.h"
#include "mavis/sim/kinematic_state.h"
#include "mavis/sim/scenario.h"
#include "mavis/sim/world.h"

namespace mavis::pipelines::internal {

using Clock = std::chrono::steady_clock;

// Wall time since start, ms (the timing records of the loops).
inline double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The index of the vehicle called `name` in the scenario; empty: the first vehicle.
inline int FindVehicle(const sim::Scenario& scenario, const std::string& name) {
  const std::vector<sim::VehicleOptions>& vehicles = scenario.world.vehicles;
  if (vehicles.empty()) throw InvalidOptions("the scenario has no vehicle");
  if (name.empty()) return 0;
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    if (vehicles[i].name == name) return static_cast<int>(i);
  }
  throw InvalidOptions(fmt::format("the scenario has no vehicle '{}'", name));
}

// The camera called `name` on the vehicle; empty: its first camera.
inline const sim::CameraMount& FindMount(const sim::VehicleOptions& vehicle,
                                         const std::string& name) {
  const std::vector<sim::CameraMount>& cameras = vehicle.sensors.cameras;
  if (cameras.empty()) {
    throw InvalidOptions(fmt::format("vehicle '{}' has no camera to fly on", vehicle.name));
  }
  if (name.empty()) return cameras.front();
  for (const sim::CameraMount& mount : cameras) {
    if (mount.name == name) return mount;
  }
  throw InvalidOptions(fmt::format("vehicle '{}' has no camera '{}'", vehicle.name, name));
}

// A closed loop flies a quadrotor that waits for its commands: no scripted trajectory. The
// sensors each loop needs are its own checks.
inline void CheckClosedLoopQuadrotor(const sim::VehicleOptions& vehicle) {
  const std::string& name = vehicle.name;
  if (vehicle.kind != sim::VehicleKind::kQuadrotor) {
    throw InvalidOptions(fmt::format("vehicle '{}' is not a quadrotor", name));
  }
  if (vehicle.reference != nullptr) {
    throw InvalidOptions(fmt::format(
        "vehicle '{}' flies a trajectory; closed-loop flights need `trajectory: none`", name));
  }
}

// Each window must start at >= 0 s and last > 0 s; `what` names them ("camera blackout").
inline void CheckTimeWindows(const std::vector<TimeWindow>& windows, std::string_view what) {
  for (const TimeWindow& w : windows) {
    if (!(w.start_s >= 0.0) || !(w.duration_s > 0.0)) {
      throw InvalidOptions(fmt::format("{} at {} s for {} s: start must be >= 0 and duration > 0",
                                       what, w.start_s, w.duration_s));
    }
  }
}

inline bool InAnyWindow(const std::vector<TimeWindow>& windows, double t_s) {
  return std::any_of(windows.begin(), windows.end(),
                     [t_s](const TimeWindow& w) { return w.Contains(t_s); });
}

// The ground truth of the flown vehicle, T_world_body: the samples of its ground-truth sensor
// (which gives T_world_frame, turned back into the body frame), or, for a vehicle without that
// sensor, the simulator's state at each control tick.
class GroundTruthRecorder {
 public:
  explicit GroundTruthRecorder(const sim::VehicleOptions& vehicle)
      : has_sensor_(vehicle.sensors.ground_truth.has_value()),
        T_frame_body_(has_sensor_ ? vehicle.sensors.ground_truth->T_body_frame.inverse() : SE3d()) {
  }

  // True when m comes from the ground-truth sensor (its sample is appended to trajectory);
  // the caller passes every other measurement on.
  bool Record(const sim::WorldMeasurement& m, Trajectory& trajectory) const {
    if (m.sensor != kSensorName) return false;
    if (const auto* gt = std::get_if<GroundTruthSample>(&m.measurement)) {
      trajectory.push_back({gt->t_ns, gt->T_world_body * T_frame_body_});
    }
    return true;
  }

  // Once per control tick: the simulator's state when there is no ground-truth sensor.
  void RecordTick(Timestamp t_ns, const sim::KinematicState& truth, Trajectory& trajectory) const {
    if (!has_sensor_) trajectory.push_back({t_ns, truth.T_world_body});
  }

 private:
  static constexpr std::string_view kSensorName = "state_groundtruth_estimate0";
  bool has_sensor_ = false;
  SE3d T_frame_body_;
};

}  // namespace mavis::pipelines::internal
