// The top level of a scenario file: scene, vehicles (dynamics, start, trajectory, sensors) and
// targets. Trajectories and sensors are parsed in scenario_trajectory_yaml.cc and
// scenario_sensor_yaml.cc.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mavis/features/april_tag.h"
#include "mavis/sim/flatness.h"
#include "mavis/sim/internal/scenario_yaml_parts.h"
#include "mavis/sim/scenario.h"

namespace mavis::sim {
namespace {

using internal::YamlReader;

std::vector<MarkerPlacement> ParseMarkers(const YamlReader& r, const YAML::Node& node) {
  if (!node.IsSequence()) r.Fail(node, "scene 'markers' must be a list");
  std::vector<MarkerPlacement> out;
  for (const YAML::Node& m : node) {
    r.CheckMap(m, "a marker", {"id", "size_m", "position_world", "facing_world"});
    MarkerPlacement p;
    p.id = r.Int(m, "id", -1);
    if (p.id < 0 || p.id > 586)
      r.Fail(m, fmt::format("marker id {}: tag36h11 has ids 0..586", p.id));
    for (const MarkerPlacement& q : out) {
      if (q.id == p.id) r.Fail(m, fmt::format("marker {} is listed twice", p.id));
    }
    p.size_m = r.PositiveDouble(m, "size_m", p.size_m);
    r.Required(m, "position_world", "a marker");
    const Eigen::Vector3d position = r.Vector3(m, "position_world", Eigen::Vector3d::Zero());
    const Eigen::Vector3d facing = r.Vector3(m, "facing_world", Eigen::Vector3d::Zero());
    if (std::hypot(facing.x(), facing.y()) < 1e-6) {
      r.Fail(m, "a marker needs facing_world with a horizontal part (the wall's inward normal)");
    }
    p.T_world_marker = features::UprightMarkerPose(position, facing);
    out.push_back(p);
  }
  return out;
}

SceneSource ParseScene(const YamlReader& r, const YAML::Node& node) {
  r.CheckMap(node, "scene", {"generator", "seed", "texel_scale", "file", "markers"});
  SceneSource source;
  if (node["markers"]) source.markers = ParseMarkers(r, node["markers"]);
  if (node["file"]) {
    if (node["generator"] || node["seed"] || node["texel_scale"]) {
      r.Fail(node, "scene takes either 'file' or 'generator' (with 'seed', 'texel_scale')");
    }
    source.generator.clear();
    source.file = r.File(node, "file", "scene");
    return source;
  }
  source.generator = r.RequiredString(node, "generator", "scene (or give 'file')");
  const std::vector<std::string> names = BuiltinSceneNames();
  if (std::find(names.begin(), names.end(), source.generator) == names.end()) {
    r.Fail(node["generator"], fmt::format("unknown scene generator '{}'; known: {}",
                                          source.generator, fmt::join(names, ", ")));
  }
  source.generator_options.seed = r.Seed(node, "seed", source.generator_options.seed);
  source.generator_options.texel_scale =
      r.PositiveDouble(node, "texel_scale", source.generator_options.texel_scale);
  r.Checked(node, [&] { source.Check(); });
  return source;
}

GlRendererOptions ParseRenderer(const YamlReader& r, const YAML::Node& node) {
  r.CheckMap(node, "renderer",
             {"max_anisotropy", "mipmaps", "shadow_map_px", "near_m", "far_m", "background"});
  GlRendererOptions o;
  o.max_anisotropy = r.Int(node, "max_anisotropy", o.max_anisotropy);
  o.mipmaps = r.Bool(node, "mipmaps", o.mipmaps);
  o.shadow_map_px = r.Int(node, "shadow_map_px", o.shadow_map_px);
  o.near_m = r.PositiveDouble(node, "near_m", o.near_m);
  o.far_m = r.PositiveDouble(node, "far_m", o.far_m);
  o.background = r.Vector3(node, "background", o.background.cast<double>()).cast<float>();
  r.Checked(node, [&] { o.Check(); });
  return o;
}

void ParseQuadrotorParams(const YamlReader& r, const YAML::Node& node, QuadrotorParams* p) {
  r.CheckMap(
      node, "quadrotor params",
      {"mass_kg", "inertia_kg_m2", "arm_length_m", "thrust_coefficient", "torque_coefficient",
       "max_rotor_speed_rad_s", "min_rotor_speed_rad_s", "motor_time_constant_s",
       "linear_drag_n_per_mps", "ground_friction", "command_latency_s", "gains", "limits"});
  p->mass_kg = r.PositiveDouble(node, "mass_kg", p->mass_kg);
  p->inertia_kg_m2 = r.Vector3(node, "inertia_kg_m2", p->inertia_kg_m2);
  p->arm_length_m = r.PositiveDouble(node, "arm_length_m", p->arm_length_m);
  p->thrust_coefficient = r.PositiveDouble(node, "thrust_coefficient", p->thrust_coefficient);
  p->torque_coefficient = r.PositiveDouble(node, "torque_coefficient", p->torque_coefficient);
  p->max_rotor_speed_rad_s =
      r.PositiveDouble(node, "max_rotor_speed_rad_s", p->max_rotor_speed_rad_s);
  p->min_rotor_speed_rad_s =
      r.NonNegativeDouble(node, "min_rotor_speed_rad_s", p->min_rotor_speed_rad_s);
  p->motor_time_constant_s =
      r.NonNegativeDouble(node, "motor_time_constant_s", p->motor_time_constant_s);
  p->linear_drag_n_per_mps = r.Vector3(node, "linear_drag_n_per_mps", p->linear_drag_n_per_mps);
  p->ground_friction = r.NonNegativeDouble(node, "ground_friction", p->ground_friction);
  p->command_latency_s = r.NonNegativeDouble(node, "command_latency_s", p->command_latency_s);
  if (const YAML::Node g = node["gains"]) {
    r.CheckMap(g, "gains",
               {"roll_pitch_bandwidth_rad_s", "yaw_bandwidth_rad_s", "damping",
                "vertical_speed_gain", "velocity_gain", "position_gain", "position_damping_gain"});
    QuadrotorGains& k = p->gains;
    k.roll_pitch_bandwidth_rad_s =
        r.PositiveDouble(g, "roll_pitch_bandwidth_rad_s", k.roll_pitch_bandwidth_rad_s);
    k.yaw_bandwidth_rad_s = r.PositiveDouble(g, "yaw_bandwidth_rad_s", k.yaw_bandwidth_rad_s);
    k.damping = r.PositiveDouble(g, "damping", k.damping);
    k.vertical_speed_gain = r.PositiveDouble(g, "vertical_speed_gain", k.vertical_speed_gain);
    k.velocity_gain = r.PositiveDouble(g, "velocity_gain", k.velocity_gain);
    k.position_gain = r.PositiveDouble(g, "position_gain", k.position_gain);
    k.position_damping_gain = r.PositiveDouble(g, "position_damping_gain", k.position_damping_gain);
  }
  if (const YAML::Node l = node["limits"]) {
    r.CheckMap(
        l, "limits",
        {"max_tilt_deg", "max_yaw_rate_deg_s", "max_climb_rate_mps", "max_descent_rate_mps",
         "max_horizontal_speed_mps", "attitude_time_constant_s", "yaw_rate_time_constant_s"});
    QuadrotorLimits& m = p->limits;
    m.max_tilt_rad = r.Radians(l, "max_tilt_deg", m.max_tilt_rad);
    m.max_yaw_rate_rad_s = r.Radians(l, "max_yaw_rate_deg_s", m.max_yaw_rate_rad_s);
    m.max_climb_rate_mps = r.PositiveDouble(l, "max_climb_rate_mps", m.max_climb_rate_mps);
    m.max_descent_rate_mps = r.PositiveDouble(l, "max_descent_rate_mps", m.max_descent_rate_mps);
    m.max_horizontal_speed_mps =
        r.PositiveDouble(l, "max_horizontal_speed_mps", m.max_horizontal_speed_mps);
    m.attitude_time_constant_s =
        r.NonNegativeDouble(l, "attitude_time_constant_s", m.attitude_time_constant_s);
    m.yaw_rate_time_constant_s =
        r.NonNegativeDouble(l, "yaw_rate_time_constant_s", m.yaw_rate_time_constant_s);
  }
  r.Checked(node, [&] { p->Check(); });
}

void ParseGroundRobotParams(const YamlReader& r, const YAML::Node& node, GroundRobotParams* p) {
  r.CheckMap(
      node, "ground robot params",
      {"wheel_base_m", "max_wheel_speed_mps", "max_linear_speed_mps", "max_angular_speed_deg_s",
       "max_linear_accel_mps2", "max_angular_accel_deg_s2", "command_latency_s"});
  p->wheel_base_m = r.PositiveDouble(node, "wheel_base_m", p->wheel_base_m);
  p->max_wheel_speed_mps = r.PositiveDouble(node, "max_wheel_speed_mps", p->max_wheel_speed_mps);
  p->max_linear_speed_mps = r.PositiveDouble(node, "max_linear_speed_mps", p->max_linear_speed_mps);
  p->max_angular_speed_rad_s =
      r.Radians(node, "max_angular_speed_deg_s", p->max_angular_speed_rad_s);
  p->max_linear_accel_mps2 =
      r.PositiveDouble(node, "max_linear_accel_mps2", p->max_linear_accel_mps2);
  p->max_angular_accel_rad_s2 =
      r.Radians(node, "max_angular_accel_deg_s2", p->max_angular_accel_rad_s2);
  p->command_latency_s = r.NonNegativeDouble(node, "command_latency_s", p->command_latency_s);
  r.Checked(node, [&] { p->Check(); });
}

Timestamp StepNs(const YamlReader& r, const YAML::Node& node, Timestamp fallback) {
  if (!node["step_s"]) return fallback;
  const Timestamp step = FromSeconds(r.PositiveDouble(node, "step_s", 0.0));
  if (step <= 0) r.Fail(node["step_s"], "'step_s' must be at least 1 ns");
  return step;
}

void ParseQuadrotor(const YamlReader& r, const YAML::Node& node, const std::string& what,
                    VehicleOptions* v) {
  const std::string preset = r.String(node, "preset", "ardrone2");
  v->quadrotor =
      r.Checked(node["preset"] ? node["preset"] : node, [&] { return QuadrotorPreset(preset); });
  if (node["params"]) ParseQuadrotorParams(r, node["params"], &v->quadrotor);
  QuadrotorOptions& o = v->quadrotor_options;
  o.step_ns = StepNs(r, node, o.step_ns);

  // A trajectory starts the vehicle in the air at its start pose, at rest; without one the
  // vehicle waits on the floor for a pipeline's commands. `start` overrides either.
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  if (v->reference) {
    const KinematicState s0 =
        StateFromTrajectory(*v->reference, 0.0, v->reference_start_ns, o.gravity_mps2);
    position = s0.T_world_body.translation();
    yaw_rad = HeadingOf(s0.T_world_body.rotation());
  }
  bool on_ground = !v->reference;
  if (const YAML::Node start = node["start"]) {
    r.CheckMap(start, what + " start", {"position", "yaw_deg", "on_ground", "rotors_stopped"});
    position = r.Vector3(start, "position", position);
    yaw_rad = r.Radians(start, "yaw_deg", yaw_rad);
    on_ground = r.Bool(start, "on_ground", on_ground);
    o.rotors_start_stopped = r.Bool(start, "rotors_stopped", o.rotors_start_stopped);
  }
  o.start_ns = 0;
  o.T_world_body_initial = SE3d(SO3d::RotZ(yaw_rad), position);
  o.v_world_initial.setZero();
  o.start_on_ground = on_ground;
  r.Checked(node, [&] { o.Check(); });
}

void ParseGroundRobot(const YamlReader& r, const YAML::Node& node, const std::string& what,
                      VehicleOptions* v) {
  if (node["trajectory"]) {
    r.Fail(node["trajectory"],
           what + ": a ground robot takes no trajectory (it is driven by commands)");
  }
  const std::string preset = r.String(node, "preset", "irobot_create");
  if (preset != "irobot_create") {
    r.Fail(node["preset"],
           fmt::format("unknown ground robot preset '{}'; known: irobot_create", preset));
  }
  v->ground_robot = IRobotCreate();
  if (node["params"]) ParseGroundRobotParams(r, node["params"], &v->ground_robot);
  GroundRobotOptions& o = v->ground_robot_options;
  o.step_ns = StepNs(r, node, o.step_ns);
  if (const YAML::Node start = node["start"]) {
    r.CheckMap(start, what + " start", {"position", "yaw_deg"});
    if (const YAML::Node p = start["position"]) {
      if (!p.IsSequence() || (p.size() != 2 && p.size() != 3)) {
        r.Fail(p, "'position' of a ground robot must be [x, y] or [x, y, floor z]");
      }
      const std::vector<double> xyz = r.Numbers(p, "position");
      o.x_m = xyz[0];
      o.y_m = xyz[1];
      if (xyz.size() == 3) o.floor_height_m = xyz[2];
    }
    o.yaw_rad = r.Radians(start, "yaw_deg", o.yaw_rad);
  }
  o.start_ns = 0;
  r.Checked(node, [&] { o.Check(); });
}

VehicleOptions ParseVehicle(const YamlReader& r, const YAML::Node& node, int index,
                            const Scenario& scenario) {
  r.CheckMap(node, "vehicle",
             {"name", "type", "preset", "params", "step_s", "start", "trajectory", "mesh",
              "T_body_mesh", "sensors"});
  VehicleOptions v;
  v.name = r.RequiredString(node, "name", "vehicle");
  const std::string what = fmt::format("vehicle '{}'", v.name);
  const std::string type = r.RequiredString(node, "type", what);
  if (type != "quadrotor" && type != "ground_robot" && type != "kinematic") {
    r.Fail(node["type"], fmt::format("unknown vehicle type '{}'; known: quadrotor, ground_robot, "
                                     "kinematic",
                                     type));
  }
  v.reference_start_ns = scenario.world.start_ns;
  if (const YAML::Node t = node["trajectory"]; t && type != "ground_robot") {
    v.reference =
        internal::ParseTrajectory(r, t, {.default_duration_s = ToSeconds(scenario.duration_ns)});
  }
  if (type == "quadrotor") {
    v.kind = VehicleKind::kQuadrotor;
    ParseQuadrotor(r, node, what, &v);
  } else if (type == "ground_robot") {
    v.kind = VehicleKind::kGroundRobot;
    ParseGroundRobot(r, node, what, &v);
  } else {
    v.kind = VehicleKind::kKinematic;
    if (!v.reference) {
      r.Fail(node["trajectory"] ? node["trajectory"] : node,
             what +
                 ": a kinematic vehicle needs a trajectory (hover, circle, figure_eight, "
                 "lawnmower or smooth_random)");
    }
    for (const char* key : {"preset", "params", "step_s", "start"}) {
      if (node[key]) {
        r.Fail(node[key], fmt::format("{}: '{}' is not used by a kinematic vehicle (it moves "
                                      "exactly along its trajectory)",
                                      what, key));
      }
    }
  }
  v.mesh = r.String(node, "mesh", "");
  v.T_body_mesh = r.Pose(node, "T_body_mesh", v.T_body_mesh);
  if (node["sensors"]) v.sensors = internal::ParseSensors(r, node["sensors"], index, scenario.seed);
  r.Checked(node, [&] { v.Check(); });
  return v;
}

TargetOptions ParseTarget(const YamlReader& r, const YAML::Node& node) {
  r.CheckMap(node, "target",
             {"name", "mesh", "path", "waypoints", "center", "radius_m", "half_width_m",
              "half_depth_m", "clockwise", "speed_mps", "height_m", "start_offset_m", "start_s"});
  TargetOptions t;
  t.name = r.String(node, "name", t.name);
  t.mesh = r.String(node, "mesh", t.mesh);
  MovingTargetOptions& m = t.motion;
  const std::string path = r.String(node, "path", "circle");
  if (path == "circle") {
    m.path = TargetPath::kCircle;
  } else if (path == "figure_eight") {
    m.path = TargetPath::kFigureEight;
  } else if (path == "waypoints") {
    m.path = TargetPath::kWaypoints;
    const YAML::Node list = r.Required(node, "waypoints", "a target on a waypoints path");
    if (!list.IsSequence()) r.Fail(list, "'waypoints' must be a list of [x, y]");
    for (const YAML::Node& w : list) {
      if (!w.IsSequence() || w.size() != 2) r.Fail(w, "each waypoint must be [x, y]");
      const std::vector<double> xy = r.Numbers(w, "waypoints");
      m.waypoints.emplace_back(xy[0], xy[1]);
    }
  } else {
    r.Fail(node["path"],
           fmt::format("unknown target path '{}'; known: circle, figure_eight, waypoints", path));
  }
  if (node["waypoints"] && m.path != TargetPath::kWaypoints) {
    r.Fail(node["waypoints"], "'waypoints' needs path: waypoints");
  }
  m.center = r.Vector2(node, "center", m.center);
  m.radius_m = r.PositiveDouble(node, "radius_m", m.radius_m);
  m.half_width_m = r.PositiveDouble(node, "half_width_m", m.half_width_m);
  m.half_depth_m = r.PositiveDouble(node, "half_depth_m", m.half_depth_m);
  m.clockwise = r.Bool(node, "clockwise", m.clockwise);
  m.speed_mps = r.NonNegativeDouble(node, "speed_mps", m.speed_mps);
  m.height_m = r.Double(node, "height_m", m.height_m);
  m.start_offset_m = r.Double(node, "start_offset_m", m.start_offset_m);
  m.start_ns = FromSeconds(r.NonNegativeDouble(node, "start_s", 0.0));
  r.Checked(node, [&] { t.Check(); });
  return t;
}

}  // namespace

Scenario ParseScenarioYaml(const std::string& text, const std::filesystem::path& path) {
  const YamlReader r(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, "YAML syntax: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) throw InputError(path, 0, "empty scenario file");
  r.CheckMap(root, "scenario",
             {"name", "duration_s", "seed", "scene", "render_images", "renderer", "flight",
              "vehicles", "targets"});
  // `flight:` belongs to the flight pipelines (they read the same file); it is not checked here.
  Scenario s;
  s.path = path;
  s.name = r.String(root, "name", path.stem().string());
  r.Required(root, "duration_s", "scenario");
  s.duration_ns = FromSeconds(r.PositiveDouble(root, "duration_s", 0.0));
  s.seed = r.Seed(root, "seed", s.seed);
  s.scene = ParseScene(r, r.Required(root, "scene", "scenario"));
  s.world.start_ns = 0;
  s.world.render_images = r.Bool(root, "render_images", s.world.render_images);
  if (root["renderer"]) s.world.renderer = ParseRenderer(r, root["renderer"]);

  const YAML::Node vehicles = r.Required(root, "vehicles", "scenario");
  if (!vehicles.IsSequence() || vehicles.size() == 0) {
    r.Fail(vehicles, "'vehicles' must be a list of at least one vehicle");
  }
  std::set<std::string> names;
  for (const YAML::Node& v : vehicles) {
    VehicleOptions vehicle = ParseVehicle(r, v, static_cast<int>(s.world.vehicles.size()), s);
    if (!names.insert(vehicle.name).second) {
      r.Fail(v["name"], fmt::format("two vehicles are named '{}'", vehicle.name));
    }
    s.world.vehicles.push_back(std::move(vehicle));
  }
  if (const YAML::Node targets = root["targets"]) {
    if (!targets.IsSequence()) r.Fail(targets, "'targets' must be a list");
    names.clear();
    for (const YAML::Node& t : targets) {
      TargetOptions target = ParseTarget(r, t);
      if (!names.insert(target.name).second) {
        r.Fail(t, fmt::format("two targets are named '{}'", target.name));
      }
      s.world.targets.push_back(std::move(target));
    }
  }
  r.Checked(root, [&] { s.Check(); });
  return s;
}

Scenario LoadScenarioYaml(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open scenario file");
  std::stringstream text;
  text << in.rdbuf();
  return ParseScenarioYaml(text.str(), path);
}

}  // namespace mavis::sim
