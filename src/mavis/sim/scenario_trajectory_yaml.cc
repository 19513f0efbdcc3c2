// The `trajectory:` map of a scenario vehicle: one generator of trajectory_generators.h, its
// keys the option names of that generator with angles in degrees (_rad -> _deg).

#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mavis/sim/internal/scenario_yaml_parts.h"
#include "mavis/sim/trajectory_generators.h"

namespace mavis::sim::internal {
namespace {

const std::vector<std::string> kTrajectoryTypes = {"none",         "hover",     "circle",
                                                   "figure_eight", "lawnmower", "smooth_random"};

// The keys every type takes besides its own.
std::vector<std::string> Keys(std::vector<std::string> own) {
  own.insert(own.begin(), {"type", "excitation"});
  return own;
}

Excitation ParseExcitation(const YamlReader& r, const YAML::Node& map) {
  Excitation e;
  const YAML::Node node = map["excitation"];
  if (!node) return e;
  r.CheckMap(node, "excitation", {"amplitude_m", "yaw_amplitude_deg", "frequency_hz"});
  e.amplitude_m = r.NonNegativeDouble(node, "amplitude_m", e.amplitude_m);
  e.yaw_amplitude_rad = r.Radians(node, "yaw_amplitude_deg", e.yaw_amplitude_rad);
  if (e.yaw_amplitude_rad < 0.0)
    r.Fail(node["yaw_amplitude_deg"], "'yaw_amplitude_deg' must be >= 0");
  e.frequency_hz = r.PositiveDouble(node, "frequency_hz", e.frequency_hz);
  return e;
}

YawMode ParseYawMode(const YamlReader& r, const YAML::Node& node) {
  const std::string name = node.IsScalar() ? node.Scalar() : std::string();
  if (name == "constant") return YawMode::kConstant;
  if (name == "constant_rate") return YawMode::kConstantRate;
  if (name == "tangent") return YawMode::kTangent;
  if (name == "face_center") return YawMode::kFaceCenter;
  r.Fail(node, fmt::format("unknown yaw mode '{}'; known: constant, constant_rate, tangent, "
                           "face_center",
                           name));
}

// `yaw: tangent` or `yaw: {mode: tangent, yaw_deg: -90, yaw_rate_deg_s: 0}`.
YawReference ParseYaw(const YamlReader& r, const YAML::Node& map, YawReference yaw) {
  const YAML::Node node = map["yaw"];
  if (!node) return yaw;
  if (node.IsScalar()) {
    yaw.mode = ParseYawMode(r, node);
    return yaw;
  }
  r.CheckMap(node, "yaw", {"mode", "yaw_deg", "yaw_rate_deg_s"});
  if (node["mode"]) yaw.mode = ParseYawMode(r, node["mode"]);
  yaw.yaw_rad = r.Radians(node, "yaw_deg", yaw.yaw_rad);
  yaw.yaw_rate_rad_s = r.Radians(node, "yaw_rate_deg_s", yaw.yaw_rate_rad_s);
  return yaw;
}

}  // namespace

std::shared_ptr<const ReferenceTrajectory> ParseTrajectory(const YamlReader& r,
                                                           const YAML::Node& node,
                                                           const TrajectoryContext& context) {
  if (!node.IsMap()) r.Fail(node, "trajectory must be a map");
  const std::string type = r.RequiredString(node, "type", "trajectory");
  if (type == "none") {
    r.CheckMap(node, "trajectory", {"type"});
    return nullptr;
  }
  if (type == "hover") {
    r.CheckMap(node, "hover trajectory", Keys({"position_world", "yaw_deg", "duration_s"}));
    HoverOptions o;
    o.position_world = r.Vector3(node, "position_world", o.position_world);
    o.yaw_rad = r.Radians(node, "yaw_deg", o.yaw_rad);
    o.duration_s = r.PositiveDouble(node, "duration_s", context.default_duration_s);
    o.excitation = ParseExcitation(r, node);
    return r.Checked(node, [&] { return std::make_shared<HoverTrajectory>(o); });
  }
  if (type == "circle") {
    r.CheckMap(node, "circle trajectory",
               Keys({"center_world", "radius_m", "speed_mps", "duration_s", "ramp_s", "clockwise",
                     "start_angle_deg", "yaw"}));
    CircleOptions o;
    o.center_world = r.Vector3(node, "center_world", o.center_world);
    o.radius_m = r.PositiveDouble(node, "radius_m", o.radius_m);
    o.speed_mps = r.PositiveDouble(node, "speed_mps", o.speed_mps);
    o.duration_s = r.PositiveDouble(node, "duration_s", context.default_duration_s);
    o.ramp_s = r.NonNegativeDouble(node, "ramp_s", o.ramp_s);
    o.clockwise = r.Bool(node, "clockwise", o.clockwise);
    o.start_angle_rad = r.Radians(node, "start_angle_deg", o.start_angle_rad);
    o.yaw = ParseYaw(r, node, o.yaw);
    o.excitation = ParseExcitation(r, node);
    return r.Checked(node, [&] { return std::make_shared<CircleTrajectory>(o); });
  }
  if (type == "figure_eight") {
    r.CheckMap(node, "figure_eight trajectory",
               Keys({"center_world", "half_width_m", "half_depth_m", "speed_mps", "duration_s",
                     "ramp_s", "yaw"}));
    FigureEightOptions o;
    o.center_world = r.Vector3(node, "center_world", o.center_world);
    o.half_width_m = r.PositiveDouble(node, "half_width_m", o.half_width_m);
    o.half_depth_m = r.PositiveDouble(node, "half_depth_m", o.half_depth_m);
    o.speed_mps = r.PositiveDouble(node, "speed_mps", o.speed_mps);
    o.duration_s = r.PositiveDouble(node, "duration_s", context.default_duration_s);
    o.ramp_s = r.NonNegativeDouble(node, "ramp_s", o.ramp_s);
    o.yaw = ParseYaw(r, node, o.yaw);
    o.excitation = ParseExcitation(r, node);
    return r.Checked(node, [&] { return std::make_shared<FigureEightTrajectory>(o); });
  }
  if (type == "lawnmower") {
    r.CheckMap(
        node, "lawnmower trajectory",
        Keys({"start_world", "row_length_m", "row_spacing_m", "num_rows", "speed_mps", "yaw_deg"}));
    LawnmowerOptions o;
    o.start_world = r.Vector3(node, "start_world", o.start_world);
    o.row_length_m = r.PositiveDouble(node, "row_length_m", o.row_length_m);
    o.row_spacing_m = r.PositiveDouble(node, "row_spacing_m", o.row_spacing_m);
    o.num_rows = r.Int(node, "num_rows", o.num_rows);
    o.speed_mps = r.PositiveDouble(node, "speed_mps", o.speed_mps);
    o.yaw_rad = r.Radians(node, "yaw_deg", o.yaw_rad);
    o.excitation = ParseExcitation(r, node);
    return r.Checked(node,
                     [&] { return std::make_shared<PolynomialTrajectory>(MakeLawnmower(o)); });
  }
  if (type == "smooth_random") {
    r.CheckMap(node, "smooth_random trajectory",
               Keys({"box_min_world", "box_max_world", "num_waypoints", "min_step_m", "speed_mps",
                     "min_segment_s", "max_yaw_step_deg", "max_acceleration_mps2", "seed"}));
    SmoothRandomOptions o;
    o.box_min_world = r.Vector3(node, "box_min_world", o.box_min_world);
    o.box_max_world = r.Vector3(node, "box_max_world", o.box_max_world);
    o.num_waypoints = r.Int(node, "num_waypoints", o.num_waypoints);
    o.min_step_m = r.NonNegativeDouble(node, "min_step_m", o.min_step_m);
    o.speed_mps = r.PositiveDouble(node, "speed_mps", o.speed_mps);
    o.min_segment_s = r.PositiveDouble(node, "min_segment_s", o.min_segment_s);
    o.max_yaw_step_rad = r.Radians(node, "max_yaw_step_deg", o.max_yaw_step_rad);
    o.max_acceleration_mps2 =
        r.PositiveDouble(node, "max_acceleration_mps2", o.max_acceleration_mps2);
    o.seed = r.Seed(node, "seed", o.seed);
    o.excitation = ParseExcitation(r, node);
    return r.Checked(node,
                     [&] { return std::make_shared<PolynomialTrajectory>(MakeSmoothRandom(o)); });
  }
  r.Fail(node["type"], fmt::format("unknown trajectory type '{}'; known: {}", type,
                                   fmt::join(kTrajectoryTypes, ", ")));
}

}  // namespace mavis::sim::internal
