#include "mavis/pipelines/drone_flight_scenario.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include "mavis/base/errors.h"
#include "mavis/pipelines/internal/section_reader.h"

namespace mavis::pipelines {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

using Reader = internal::SectionReader;

void ParsePath(const Reader& r, const YAML::Node& node, DronePathOptions* o) {
  r.CheckMap(node, "path",
             {"type", "center", "side_m", "radius_m", "half_diagonal_m", "laps", "hover_s",
              "speed_mps", "max_accel_mps2", "corner_radius_m", "end_hold_s"});
  const std::string type = r.String(node, "type", DronePathTypeName(o->type));
  if (type == "hover") {
    o->type = DronePathType::kHover;
  } else if (type == "square") {
    o->type = DronePathType::kSquare;
  } else if (type == "circle") {
    o->type = DronePathType::kCircle;
  } else if (type == "diamond") {
    o->type = DronePathType::kDiamond;
  } else {
    r.Fail(node["type"],
           fmt::format("unknown path type '{}'; known: hover, square, circle, diamond", type));
  }
  o->center_xy = r.Vector2(node, "center", o->center_xy);
  o->side_m = r.Positive(node, "side_m", o->side_m);
  o->radius_m = r.Positive(node, "radius_m", o->radius_m);
  o->half_diagonal_m = r.Positive(node, "half_diagonal_m", o->half_diagonal_m);
  o->laps = r.Int(node, "laps", o->laps);
  o->hover_s = r.Positive(node, "hover_s", o->hover_s);
  o->reference.speed_mps = r.Positive(node, "speed_mps", o->reference.speed_mps);
  o->reference.max_accel_mps2 = r.Positive(node, "max_accel_mps2", o->reference.max_accel_mps2);
  o->reference.corner_radius_m =
      r.NonNegative(node, "corner_radius_m", o->reference.corner_radius_m);
  o->reference.end_hold_s = r.NonNegative(node, "end_hold_s", o->reference.end_hold_s);
  r.Checked(node, [&] { o->Check(); });
}

void ParseInit(const Reader& r, const YAML::Node& node, DroneInitOptions* o) {
  r.CheckMap(node, "init",
             {"hover_s", "sideways_m", "vertical_m", "speed_mps", "hold_s", "snapshot_s",
              "max_laps", "sigma_slam", "sigma_metric", "min_pairs", "min_relative_sigma",
              "anchor_map", "anchor_sigma_m"});
  o->hover_s = r.Positive(node, "hover_s", o->hover_s);
  o->sideways_m = r.Double(node, "sideways_m", o->sideways_m);
  o->vertical_m = r.Double(node, "vertical_m", o->vertical_m);
  o->speed_mps = r.Positive(node, "speed_mps", o->speed_mps);
  o->hold_s = r.Positive(node, "hold_s", o->hold_s);
  o->snapshot_s = r.Positive(node, "snapshot_s", o->snapshot_s);
  o->init_max_laps = r.Int(node, "max_laps", o->init_max_laps);
  o->scale.sigma_slam = r.Positive(node, "sigma_slam", o->scale.sigma_slam);
  o->scale.sigma_metric = r.Positive(node, "sigma_metric", o->scale.sigma_metric);
  o->scale.min_pairs = r.Int(node, "min_pairs", o->scale.min_pairs);
  o->min_relative_scale_sigma =
      r.NonNegative(node, "min_relative_sigma", o->min_relative_scale_sigma);
  o->anchor_map = r.Bool(node, "anchor_map", o->anchor_map);
  o->anchor_sigma_m = r.Positive(node, "anchor_sigma_m", o->anchor_sigma_m);
  r.Checked(node, [&] { o->Check(); });
}

void ParseEkf(const Reader& r, const YAML::Node& node, fusion::DroneEkfOptions* o) {
  r.CheckMap(node, "ekf",
             {"navdata_velocity_sigma_mps", "slam_position_sigma_m", "slam_attitude_sigma_deg",
              "height_sigma_m", "accel_xy_psd", "accel_z_psd"});
  o->navdata_velocity_sigma_mps =
      r.Positive(node, "navdata_velocity_sigma_mps", o->navdata_velocity_sigma_mps);
  o->slam_position_sigma_m = r.Positive(node, "slam_position_sigma_m", o->slam_position_sigma_m);
  if (node["slam_attitude_sigma_deg"]) {
    o->slam_attitude_sigma_rad = r.Positive(node, "slam_attitude_sigma_deg", 1.0) * kDegToRad;
  }
  o->height_sigma_m = r.Positive(node, "height_sigma_m", o->height_sigma_m);
  o->accel_xy_psd = r.Positive(node, "accel_xy_psd", o->accel_xy_psd);
  o->accel_z_psd = r.Positive(node, "accel_z_psd", o->accel_z_psd);
  r.Checked(node, [&] { o->Check(); });
}

void ParseEvents(const Reader& r, const YAML::Node& node, DroneFlightOptions* o) {
  if (!node.IsSequence()) r.Fail(node, "'events' must be a list");
  for (const YAML::Node& e : node) {
    r.CheckMap(e, "event", {"type", "start_s", "duration_s"});
    const std::string type = r.String(e, "type", "");
    if (type != "camera_blackout") {
      r.Fail(e, fmt::format("unknown event type '{}'; known: camera_blackout", type));
    }
    o->camera_blackouts.push_back({.start_s = r.NonNegative(e, "start_s", 0.0),
                                   .duration_s = r.Positive(e, "duration_s", 1.0)});
  }
}

DroneFlightOptions ParseFlight(const Reader& r, const YAML::Node& node) {
  if (!node.IsMap()) r.Fail(node, "'flight' must be a map");
  if (r.String(node, "estimator", "") != "slam") {
    r.Fail(node, "a drone flight needs `estimator: slam` in its flight section");
  }
  r.CheckMap(node, "flight",
             {"estimator", "vehicle", "camera", "altitude_m", "control_rate_hz", "controller_input",
              "plan", "abort_distance_m", "takeoff_speed_mps", "landing_speed_mps", "path", "init",
              "ekf", "slam", "events"});
  DroneFlightOptions o;
  o.vehicle = r.String(node, "vehicle", o.vehicle);
  o.camera = r.String(node, "camera", o.camera);
  o.altitude_m = r.Positive(node, "altitude_m", o.altitude_m);
  o.control_rate_hz = r.Positive(node, "control_rate_hz", o.control_rate_hz);
  const std::string input = r.String(node, "controller_input", "estimate");
  if (input == "truth") {
    o.controller_on_truth = true;
  } else if (input != "estimate") {
    r.Fail(node["controller_input"],
           fmt::format("unknown controller_input '{}'; known: estimate, truth", input));
  }
  const std::string plan = r.String(node, "plan", "C");
  if (plan == "A") {
    o.ekf.plan = fusion::DelayPlan::kApplyOnArrival;
  } else if (plan == "B") {
    o.ekf.plan = fusion::DelayPlan::kReplay;
  } else if (plan == "C") {
    o.ekf.plan = fusion::DelayPlan::kFrameThenDeadReckon;
  } else {
    r.Fail(node["plan"], fmt::format("unknown plan '{}'; known: A, B, C", plan));
  }
  o.abort_distance_m = r.NonNegative(node, "abort_distance_m", o.abort_distance_m);
  o.takeoff_speed_mps = r.Positive(node, "takeoff_speed_mps", o.takeoff_speed_mps);
  o.landing_speed_mps = r.Positive(node, "landing_speed_mps", o.landing_speed_mps);
  if (const YAML::Node p = node["path"]) ParsePath(r, p, &o.path);
  if (const YAML::Node i = node["init"]) ParseInit(r, i, &o.init);
  if (const YAML::Node e = node["ekf"]) ParseEkf(r, e, &o.ekf);
  if (const YAML::Node s = node["slam"]) {
    r.CheckMap(s, "slam", {"seed"});
    const int seed = r.Int(s, "seed", static_cast<int>(o.slam.seed));
    if (seed < 0) r.Fail(s["seed"], "'seed' must be >= 0");
    o.slam.seed = static_cast<std::uint64_t>(seed);
  }
  if (const YAML::Node e = node["events"]) ParseEvents(r, e, &o);
  r.Checked(node, [&] { o.Check(); });
  return o;
}

YAML::Node LoadText(const std::string& text, const std::filesystem::path& path) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, e.msg);
  }
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

bool IsDroneFlightScenario(const std::filesystem::path& path) {
  try {
    const YAML::Node root = LoadText(ReadText(path), path);
    if (!root.IsMap() || !root["flight"] || !root["flight"].IsMap()) return false;
    const YAML::Node e = root["flight"]["estimator"];
    return e && e.IsScalar() && e.as<std::string>() == "slam";
  } catch (const std::exception&) {
    return false;
  }
}

DroneFlightOptions ParseDroneFlightSection(const std::string& text,
                                           const std::filesystem::path& path) {
  const YAML::Node root = LoadText(text, path);
  const Reader r(path);
  if (!root.IsMap() || !root["flight"]) {
    throw InputError(path, 1, "no flight section (a drone flight needs `estimator: slam`)");
  }
  return ParseFlight(r, root["flight"]);
}

DroneFlightScenario LoadDroneFlightScenario(const std::filesystem::path& path,
                                            const ScenarioOverrides& overrides) {
  DroneFlightScenario out;
  // The scenario first: it reports a missing or malformed file (or an unknown preset) by line.
  out.scenario = LoadScenarioWithOverrides(path, overrides);
  out.flight = ParseDroneFlightSection(ReadText(path), path);
  return out;
}

}  // namespace mavis::pipelines
