#include "mavis/pipelines/follow_scenario.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include "mavis/base/errors.h"
#include "mavis/pipelines/internal/section_reader.h"

namespace mavis::pipelines {
namespace {

using Reader = internal::SectionReader;

void ParseOrbit(const Reader& r, const YAML::Node& node, control::OrbitControllerOptions* o) {
  r.CheckMap(node, "orbit",
             {"set_range_m", "spacing_deg", "nominal_speed_mps", "max_speed_mps", "min_speed_mps",
              "half_fov_deg", "direction"});
  o->set_range_m = r.Positive(node, "set_range_m", o->set_range_m);
  o->spacing_deg = r.Positive(node, "spacing_deg", o->spacing_deg);
  o->nominal_speed = r.Positive(node, "nominal_speed_mps", o->nominal_speed);
  o->max_speed = r.Positive(node, "max_speed_mps", o->max_speed);
  o->min_speed = r.Positive(node, "min_speed_mps", o->min_speed);
  o->half_fov_deg = r.Positive(node, "half_fov_deg", o->half_fov_deg);
  const std::string direction = r.String(node, "direction", "ccw");
  if (direction == "ccw") {
    o->direction = control::OrbitDirection::kCounterClockwise;
  } else if (direction == "cw") {
    o->direction = control::OrbitDirection::kClockwise;
  } else {
    r.Fail(node["direction"], fmt::format("unknown direction '{}'; known: ccw, cw", direction));
  }
}

void ParseCoSlam(const Reader& r, const YAML::Node& node, coslam::CoSlamOptions* o) {
  r.CheckMap(node, "coslam",
             {"seed", "target_min_points", "max_missing_frames", "target_radius_m",
              "target_innovation_gate", "refind_radius_px", "active_frames", "ba_in_background"});
  const int seed = r.Int(node, "seed", static_cast<int>(o->seed));
  if (seed < 0) r.Fail(node["seed"], "'seed' must be >= 0");
  o->seed = static_cast<std::uint64_t>(seed);
  o->target.min_points = r.Int(node, "target_min_points", o->target.min_points);
  o->max_missing_frames = r.Int(node, "max_missing_frames", o->max_missing_frames);
  o->target.radius_m = r.NonNegative(node, "target_radius_m", o->target.radius_m);
  o->target.innovation_gate =
      r.NonNegative(node, "target_innovation_gate", o->target.innovation_gate);
  o->refind_radius_px = r.NonNegative(node, "refind_radius_px", o->refind_radius_px);
  o->active_frames = r.Int(node, "active_frames", o->active_frames);
  o->ba_in_background = r.Bool(node, "ba_in_background", o->ba_in_background);
}

void ParseEvents(const Reader& r, const YAML::Node& node, FollowOptions* o) {
  if (!node.IsSequence()) r.Fail(node, "'events' must be a list");
  for (const YAML::Node& e : node) {
    r.CheckMap(e, "event", {"type", "robot", "start_s"});
    const std::string type = r.String(e, "type", "");
    if (type != "camera_stop") {
      r.Fail(e, fmt::format("unknown event type '{}'; known: camera_stop", type));
    }
    const std::string robot = r.String(e, "robot", "");
    if (robot.empty()) r.Fail(e, "a camera_stop event needs `robot`");
    o->camera_stops.push_back({.robot = robot, .start_s = r.NonNegative(e, "start_s", 0.0)});
  }
}

std::vector<std::string> Strings(const Reader& r, const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence()) r.Fail(node, fmt::format("'{}' must be a list of names", key));
  std::vector<std::string> out;
  for (const YAML::Node& n : node) {
    if (!n.IsScalar()) r.Fail(n, fmt::format("'{}' must be a list of names", key));
    out.push_back(n.as<std::string>());
  }
  return out;
}

FollowOptions ParseFollow(const Reader& r, const YAML::Node& node) {
  if (!node.IsMap()) r.Fail(node, "'flight' must be a map");
  if (r.String(node, "estimator", "") != "coslam") {
    r.Fail(node, "a following run needs `estimator: coslam` in its flight section");
  }
  r.CheckMap(node, "flight",
             {"estimator", "robots", "target", "controller_input", "settle_s", "min_target_points",
              "pose_timeout_s", "orbit", "coslam", "events"});
  FollowOptions o;
  if (const YAML::Node n = node["robots"]) o.robots = Strings(r, n, "robots");
  o.target = r.String(node, "target", o.target);
  const std::string input = r.String(node, "controller_input", "estimate");
  if (input == "truth") {
    o.controller_on_truth = true;
  } else if (input != "estimate") {
    r.Fail(node["controller_input"],
           fmt::format("unknown controller_input '{}'; known: estimate, truth", input));
  }
  o.settle_s = r.NonNegative(node, "settle_s", o.settle_s);
  o.min_target_points = r.Int(node, "min_target_points", o.min_target_points);
  o.pose_timeout_s = r.Positive(node, "pose_timeout_s", o.pose_timeout_s);
  if (const YAML::Node n = node["orbit"]) ParseOrbit(r, n, &o.orbit);
  if (const YAML::Node n = node["coslam"]) ParseCoSlam(r, n, &o.coslam);
  if (const YAML::Node n = node["events"]) ParseEvents(r, n, &o);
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

bool IsFollowScenario(const std::filesystem::path& path) {
  try {
    const YAML::Node root = LoadText(ReadText(path), path);
    if (!root.IsMap() || !root["flight"] || !root["flight"].IsMap()) return false;
    const YAML::Node e = root["flight"]["estimator"];
    return e && e.IsScalar() && e.as<std::string>() == "coslam";
  } catch (const std::exception&) {
    return false;
  }
}

FollowOptions ParseFollowSection(const std::string& text, const std::filesystem::path& path) {
  const YAML::Node root = LoadText(text, path);
  const Reader r(path);
  if (!root.IsMap() || !root["flight"]) return FollowOptions{};
  return ParseFollow(r, root["flight"]);
}

FollowScenario LoadFollowScenario(const std::filesystem::path& path,
                                  const ScenarioOverrides& overrides) {
  FollowScenario out;
  // The scenario first: it reports a missing or malformed file (or an unknown preset) by line.
  out.scenario = LoadScenarioWithOverrides(path, overrides);
  out.follow = ParseFollowSection(ReadText(path), path);
  return out;
}

}  // namespace mavis::pipelines
