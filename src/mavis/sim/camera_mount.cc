// Checks of the World's options structs (world.h). Nested checks are rethrown with the name of
// what failed in front ("vehicle 'mav0': camera 'cam0': invalid option: rate_hz = 0, must be >
// 0"), so a scenario with many sensors says which one is wrong.

#include <set>
#include <string>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/sim/world.h"

namespace mavis::sim {
namespace {

template <typename F>
void CheckNamed(const std::string& what, F&& check) {
  try {
    check();
  } catch (const InvalidOptions& e) {
    throw InvalidOptions(fmt::format("{}: {}", what, e.what()));
  }
}

constexpr const char* kFixedSensorNames[] = {"imu0", "sonar0", "altimeter0", "navdata0",
                                             "state_groundtruth_estimate0"};
constexpr const char* kFixedSensorKinds[] = {"IMU", "sonar", "altimeter", "navdata",
                                             "ground truth"};

}  // namespace

Timestamp CameraMount::window_ns() const {
  const int rows = camera ? camera->height() : 1;
  return FromSeconds(0.5 * render.exposure_time_s + 0.5 * (rows - 1) * render.line_delay_s);
}

void CameraMount::Check() const {
  if (name.empty()) throw InvalidOptions("a camera has an empty name");
  CheckNamed(fmt::format("camera '{}'", name), [&] {
    if (!camera) throw InvalidOptions("no camera model");
    MAVIS_CHECK_OPTION_GT(rate_hz, 0.0);
    MAVIS_CHECK_OPTION_GE(latency_s, 0.0);
    render.Check();
    if (!outputs.grey && !outputs.colour && !outputs.depth) {
      throw InvalidOptions("outputs has none of grey, colour, depth");
    }
    const Timestamp w_ns = window_ns();
    if (FromSeconds(latency_s) < w_ns) {
      throw InvalidOptions(fmt::format(
          "latency_s = {} is shorter than half the exposure plus half the readout ({} s): a "
          "frame cannot arrive before its exposure ends",
          latency_s, ToSeconds(w_ns)));
    }
  });
}

CameraCalibration CameraMount::calibration() const {
  // Simulated frames are stamped at mid-exposure on the IMU's clock: no time offset.
  return CameraCalibration{.name = name,
                           .camera = camera,
                           .T_body_cam = T_body_cam,
                           .rate_hz = rate_hz,
                           .time_offset_s = 0.0};
}

void SensorSuite::Check() const {
  std::set<std::string> names;
  for (const CameraMount& mount : cameras) {
    mount.Check();
    if (!names.insert(mount.name).second) {
      throw InvalidOptions(fmt::format("two cameras are named '{}'", mount.name));
    }
  }
  const bool present[] = {imu.has_value(), sonar.has_value(), altimeter.has_value(),
                          navdata.has_value(), ground_truth.has_value()};
  for (int i = 0; i < 5; ++i) {
    if (present[i] && names.contains(kFixedSensorNames[i])) {
      throw InvalidOptions(fmt::format("camera name '{}' is taken by the vehicle's {}",
                                       kFixedSensorNames[i], kFixedSensorKinds[i]));
    }
  }
  if (imu) CheckNamed("imu0", [&] { imu->Check(); });
  if (sonar) CheckNamed("sonar0", [&] { sonar->Check(); });
  if (altimeter) CheckNamed("altimeter0", [&] { altimeter->Check(); });
  if (navdata) CheckNamed("navdata0", [&] { navdata->Check(); });
  if (ground_truth) CheckNamed("state_groundtruth_estimate0", [&] { ground_truth->Check(); });
}

void VehicleOptions::Check() const {
  if (name.empty()) throw InvalidOptions("a vehicle has an empty name");
  CheckNamed(fmt::format("vehicle '{}'", name), [&] {
    switch (kind) {
      case VehicleKind::kQuadrotor:
        quadrotor.Check();
        quadrotor_options.Check();
        break;
      case VehicleKind::kGroundRobot:
        ground_robot.Check();
        ground_robot_options.Check();
        if (reference) throw InvalidOptions("a ground robot does not fly a reference trajectory");
        break;
      case VehicleKind::kKinematic:
        if (!reference) throw InvalidOptions("a kinematic vehicle needs a reference trajectory");
        MAVIS_CHECK_OPTION_GT(quadrotor_options.gravity_mps2, 0.0);
        break;
    }
    sensors.Check();
  });
}

void TargetOptions::Check() const {
  if (name.empty()) throw InvalidOptions("a target has an empty name");
  CheckNamed(fmt::format("target '{}'", name), [&] {
    if (mesh.empty()) throw InvalidOptions("no mesh");
    motion.Check();
  });
}

void WorldOptions::Check() const {
  CheckNamed("renderer", [&] { renderer.Check(); });
  std::set<std::string> names;
  for (const VehicleOptions& vehicle : vehicles) {
    vehicle.Check();
    if (!names.insert(vehicle.name).second) {
      throw InvalidOptions(fmt::format("two vehicles are named '{}'", vehicle.name));
    }
  }
  names.clear();
  for (const TargetOptions& target : targets) {
    target.Check();
    if (!names.insert(target.name).second) {
      throw InvalidOptions(fmt::format("two targets are named '{}'", target.name));
    }
  }
}

}  // namespace mavis::sim
