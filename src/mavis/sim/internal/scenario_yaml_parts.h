#pragma once

// The pieces of the scenario loader (scenario.h), shared by its three .cc files: a YAML reader
// whose every error is an InputError at the offending node's line, and the parsers of
// trajectories and sensor suites.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include "mavis/base/errors.h"
#include "mavis/geometry/se3.h"
#include "mavis/sim/reference_trajectory.h"
#include "mavis/sim/world.h"

namespace mavis::sim::internal {

// Typed access to YAML maps; yaml-cpp marks are 0-based, messages are 1-based like editors.
// Maps are taken as const nodes: operator[] of a non-const node would insert missing keys.
class YamlReader {
 public:
  explicit YamlReader(std::filesystem::path path) : path_(std::move(path)) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& message) const;

  // `what` names the map in messages ("vehicle 'mav0'"); a key outside `known` is an error.
  void CheckMap(const YAML::Node& node, const std::string& what,
                const std::vector<std::string>& known) const;
  YAML::Node Required(const YAML::Node& map, const std::string& key, const std::string& what) const;

  std::string String(const YAML::Node& map, const std::string& key,
                     const std::string& fallback) const;
  std::string RequiredString(const YAML::Node& map, const std::string& key,
                             const std::string& what) const;
  double Double(const YAML::Node& map, const std::string& key, double fallback) const;
  double PositiveDouble(const YAML::Node& map, const std::string& key, double fallback) const;
  double NonNegativeDouble(const YAML::Node& map, const std::string& key, double fallback) const;
  // `key` ends in _deg (or _deg_s, ...); the value is returned in radians.
  double Radians(const YAML::Node& map, const std::string& key, double fallback_rad) const;
  int Int(const YAML::Node& map, const std::string& key, int fallback) const;
  std::uint64_t Seed(const YAML::Node& map, const std::string& key, std::uint64_t fallback) const;
  bool Bool(const YAML::Node& map, const std::string& key, bool fallback) const;
  std::vector<double> Numbers(const YAML::Node& node, const std::string& key) const;
  Eigen::VectorXd Vector(const YAML::Node& map, const std::string& key, int size,
                         const Eigen::VectorXd& fallback) const;
  Eigen::Vector3d Vector3(const YAML::Node& map, const std::string& key,
                          const Eigen::Vector3d& fallback) const {
    return Vector(map, key, 3, fallback);
  }
  Eigen::Vector2d Vector2(const YAML::Node& map, const std::string& key,
                          const Eigen::Vector2d& fallback) const {
    return Vector(map, key, 2, fallback);
  }
  // {position: [x, y, z], rotation_rpy_deg: [r, p, y]} (R = Rz Ry Rx) or
  // {matrix: [16 numbers, row-major 4x4]} (Kalibr/EuRoC T_BS); fallback when absent.
  SE3d Pose(const YAML::Node& map, const std::string& key, const SE3d& fallback) const;
  // Relative paths are relative to the folder of the file being read.
  std::filesystem::path File(const YAML::Node& map, const std::string& key,
                             const std::string& what) const;

  // Runs f(); an InvalidOptions it throws (a Check() failing) becomes an InputError at `node`.
  template <typename F>
  auto Checked(const YAML::Node& node, F&& f) const -> decltype(f()) {
    try {
      return f();
    } catch (const InvalidOptions& e) {
      Fail(node, e.what());
    }
  }

  const std::filesystem::path& path() const { return path_; }

 private:
  template <typename T>
  T As(const YAML::Node& node, const std::string& key, const char* type) const;

  std::filesystem::path path_;
};

// What the trajectory parser needs from the rest of the scenario.
struct TrajectoryContext {
  double default_duration_s = 10.0;  // the scenario's duration, for generators that take one
};

// A `trajectory:` map; null for `type: none`.
std::shared_ptr<const ReferenceTrajectory> ParseTrajectory(const YamlReader& r,
                                                           const YAML::Node& node,
                                                           const TrajectoryContext& context);

// The `sensors:` map of vehicle number `vehicle_index`; sensor seeds are combined with
// `scenario_seed` (ScenarioSensorSeed).
SensorSuite ParseSensors(const YamlReader& r, const YAML::Node& node, int vehicle_index,
                         std::uint64_t scenario_seed);

// Names of the camera presets (scenario_sensor_yaml.cc).
std::vector<std::string> CameraPresetNames();

}  // namespace mavis::sim::internal
