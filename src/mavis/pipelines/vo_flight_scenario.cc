#include "mavis/pipelines/vo_flight_scenario.h"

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

MissionOptions ParseMission(const Reader& r, const YAML::Node& node) {
  r.CheckMap(
      node, "mission",
      {"type", "position", "altitude_m", "side_m", "laps", "length_m", "width_m", "lane_spacing_m",
       "points", "speed_mps", "yaw_deg", "acceptance_radius_m", "hold_time_s"});
  MissionOptions o;
  const std::string type = r.String(node, "type", "hover");
  if (type == "hover") {
    o.type = MissionType::kHover;
  } else if (type == "square") {
    o.type = MissionType::kSquare;
  } else if (type == "lawnmower") {
    o.type = MissionType::kLawnmower;
  } else if (type == "waypoints") {
    o.type = MissionType::kWaypoints;
  } else {
    r.Fail(
        node["type"],
        fmt::format("unknown mission type '{}'; known: hover, square, lawnmower, waypoints", type));
  }
  if (const YAML::Node p = node["position"]) o.position_xy = r.Vector(p, "position", 2);
  o.altitude_m = r.Positive(node, "altitude_m", o.altitude_m);
  o.side_m = r.Positive(node, "side_m", o.side_m);
  o.laps = r.Int(node, "laps", o.laps);
  o.length_m = r.Positive(node, "length_m", o.length_m);
  o.width_m = r.NonNegative(node, "width_m", o.width_m);
  o.lane_spacing_m = r.Positive(node, "lane_spacing_m", o.lane_spacing_m);
  if (const YAML::Node points = node["points"]) {
    if (!points.IsSequence() || points.size() == 0) {
      r.Fail(points, "'points' must be a non-empty list of [x, y, z]");
    }
    for (const YAML::Node& p : points) o.waypoints.push_back(r.Vector(p, "points", 3));
  }
  if (o.type == MissionType::kWaypoints && o.waypoints.empty()) {
    r.Fail(node, "a waypoints mission needs 'points'");
  }
  o.speed_mps = r.Positive(node, "speed_mps", o.speed_mps);
  o.yaw_rad = r.Double(node, "yaw_deg", o.yaw_rad / kDegToRad) * kDegToRad;
  o.acceptance_radius_m = r.Positive(node, "acceptance_radius_m", o.acceptance_radius_m);
  o.hold_time_s = r.NonNegative(node, "hold_time_s", o.hold_time_s);
  r.Checked(node, [&] { o.Check(); });
  return o;
}

void ParseEvents(const Reader& r, const YAML::Node& node, VoFlightOptions* o) {
  if (!node.IsSequence()) r.Fail(node, "'events' must be a list");
  for (const YAML::Node& e : node) {
    r.CheckMap(e, "event", {"type", "start_s", "duration_s"});
    const std::string type = r.String(e, "type", "");
    if (type != "camera_blackout") {
      r.Fail(e["type"] ? e["type"] : e,
             fmt::format("unknown event type '{}'; known: camera_blackout", type));
    }
    if (!e["start_s"] || !e["duration_s"]) r.Fail(e, "an event needs 'start_s' and 'duration_s'");
    o->camera_blackouts.push_back({.start_s = r.NonNegative(e, "start_s", 0.0),
                                   .duration_s = r.Positive(e, "duration_s", 1.0)});
  }
}

void ParseVo(const Reader& r, const YAML::Node& node, vo::FlowOdometryOptions* o) {
  r.CheckMap(node, "vo",
             {"max_features", "min_distance_px", "klt_window_px", "klt_levels", "method",
              "ransac_threshold_px", "residual_threshold_px", "min_tracks", "min_inliers",
              "min_inlier_ratio", "max_frame_gap_s", "good_num_inliers", "sonar_step_threshold_m",
              "sonar_max_hold_s", "seed"});
  o->tracker.detector.max_features = r.Int(node, "max_features", o->tracker.detector.max_features);
  o->tracker.detector.min_distance_px =
      r.Positive(node, "min_distance_px", o->tracker.detector.min_distance_px);
  o->tracker.klt.window_size_px = r.Int(node, "klt_window_px", o->tracker.klt.window_size_px);
  o->tracker.klt.num_levels = r.Int(node, "klt_levels", o->tracker.klt.num_levels);
  if (node["method"]) {
    const std::string method = r.String(node, "method", "");
    if (method == "planar_points") {
      o->method = vo::FlowMethod::kPlanarPoints;
    } else if (method == "homography_entries") {
      o->method = vo::FlowMethod::kHomographyEntries;
    } else if (method == "differential_flow") {
      o->method = vo::FlowMethod::kDifferentialFlow;
    } else {
      r.Fail(node["method"], fmt::format("unknown vo method '{}'; known: planar_points, "
                                         "homography_entries, differential_flow",
                                         method));
    }
  }
  o->ransac_threshold_px = r.Positive(node, "ransac_threshold_px", o->ransac_threshold_px);
  o->residual_threshold_px = r.Positive(node, "residual_threshold_px", o->residual_threshold_px);
  o->min_tracks = r.Int(node, "min_tracks", o->min_tracks);
  o->min_inliers = r.Int(node, "min_inliers", o->min_inliers);
  o->min_inlier_ratio = r.NonNegative(node, "min_inlier_ratio", o->min_inlier_ratio);
  o->max_frame_gap_s = r.Positive(node, "max_frame_gap_s", o->max_frame_gap_s);
  o->good_num_inliers = r.Int(node, "good_num_inliers", o->good_num_inliers);
  o->sonar.step_threshold_m = r.Positive(node, "sonar_step_threshold_m", o->sonar.step_threshold_m);
  o->sonar.max_hold_s = r.Positive(node, "sonar_max_hold_s", o->sonar.max_hold_s);
  o->seed = static_cast<std::uint64_t>(r.Int(node, "seed", static_cast<int>(o->seed)));
  r.Checked(node, [&] { o->Check(); });
}

void ParseKf(const Reader& r, const YAML::Node& node, FlowNavigatorOptions* o) {
  r.CheckMap(
      node, "kf",
      {"accel_noise_psd", "vertical_accel_noise_psd", "estimate_accel_bias", "bias_random_walk_psd",
       "min_velocity_quality", "sonar_sigma_m", "velocity_sigma_scale", "min_velocity_sigma_mps",
       "vo_vertical_velocity", "rebase_after_rejections"});
  fusion::FlowKalmanFilterOptions& kf = o->kf;
  kf.horizontal.accel_noise_psd =
      r.Positive(node, "accel_noise_psd", kf.horizontal.accel_noise_psd);
  kf.vertical.accel_noise_psd =
      r.Positive(node, "vertical_accel_noise_psd", kf.vertical.accel_noise_psd);
  kf.horizontal.estimate_accel_bias =
      r.Bool(node, "estimate_accel_bias", kf.horizontal.estimate_accel_bias);
  kf.horizontal.bias_random_walk_psd =
      r.Positive(node, "bias_random_walk_psd", kf.horizontal.bias_random_walk_psd);
  kf.min_velocity_quality = r.NonNegative(node, "min_velocity_quality", kf.min_velocity_quality);
  kf.sonar_sigma_m = r.Positive(node, "sonar_sigma_m", kf.sonar_sigma_m);
  kf.rebase_after_rejections = r.Int(node, "rebase_after_rejections", kf.rebase_after_rejections);
  o->velocity_sigma_scale = r.Positive(node, "velocity_sigma_scale", o->velocity_sigma_scale);
  o->min_velocity_sigma_mps = r.Positive(node, "min_velocity_sigma_mps", o->min_velocity_sigma_mps);
  o->vo_vertical_velocity = r.Bool(node, "vo_vertical_velocity", o->vo_vertical_velocity);
  r.Checked(node, [&] { kf.Check(); });
}

void ParseAhrs(const Reader& r, const YAML::Node& node, FlowNavigatorOptions* o) {
  r.CheckMap(node, "ahrs", {"kp_rad_s", "ki_rad_s2", "acceleration_from_filter"});
  o->ahrs.kp_rad_s = r.NonNegative(node, "kp_rad_s", o->ahrs.kp_rad_s);
  o->ahrs.ki_rad_s2 = r.NonNegative(node, "ki_rad_s2", o->ahrs.ki_rad_s2);
  o->ahrs_acceleration_from_filter =
      r.Bool(node, "acceleration_from_filter", o->ahrs_acceleration_from_filter);
  r.Checked(node, [&] { o->ahrs.Check(); });
}

void ParseController(const Reader& r, const YAML::Node& node,
                     control::CascadedPositionControllerOptions* o) {
  r.CheckMap(node, "controller",
             {"position_gain_xy", "position_gain_z", "velocity_kp_xy", "velocity_ki_xy",
              "velocity_kd_xy", "velocity_kp_z", "velocity_ki_z", "max_tilt_deg",
              "max_climb_rate_mps", "max_descent_rate_mps"});
  o->position_gain_xy = r.NonNegative(node, "position_gain_xy", o->position_gain_xy);
  o->position_gain_z = r.NonNegative(node, "position_gain_z", o->position_gain_z);
  o->velocity_xy.kp = r.NonNegative(node, "velocity_kp_xy", o->velocity_xy.kp);
  o->velocity_xy.ki = r.NonNegative(node, "velocity_ki_xy", o->velocity_xy.ki);
  o->velocity_xy.kd = r.NonNegative(node, "velocity_kd_xy", o->velocity_xy.kd);
  o->velocity_z.kp = r.NonNegative(node, "velocity_kp_z", o->velocity_z.kp);
  o->velocity_z.ki = r.NonNegative(node, "velocity_ki_z", o->velocity_z.ki);
  o->max_tilt_rad = r.Positive(node, "max_tilt_deg", o->max_tilt_rad / kDegToRad) * kDegToRad;
  o->max_climb_rate_mps = r.Positive(node, "max_climb_rate_mps", o->max_climb_rate_mps);
  o->max_descent_rate_mps = r.Positive(node, "max_descent_rate_mps", o->max_descent_rate_mps);
  r.Checked(node, [&] { o->Check(); });
}

VoFlightOptions ParseFlight(const Reader& r, const YAML::Node& node) {
  r.CheckMap(
      node, "flight",
      {"vehicle", "camera", "control_rate_hz", "settle_s", "stop_after_complete_s",
       "abort_distance_m", "mission", "events", "vo", "kf", "ahrs", "controller", "sequencer"});
  VoFlightOptions o;
  o.vehicle = r.String(node, "vehicle", o.vehicle);
  o.camera = r.String(node, "camera", o.camera);
  o.control_rate_hz = r.Positive(node, "control_rate_hz", o.control_rate_hz);
  o.settle_s = r.NonNegative(node, "settle_s", o.settle_s);
  if (node["stop_after_complete_s"]) {
    o.stop_after_complete_s = r.NonNegative(node, "stop_after_complete_s", 0.0);
  }
  o.failsafe_after_coasting_s =
      r.NonNegative(node, "failsafe_after_coasting_s", o.failsafe_after_coasting_s);
  o.abort_distance_m = r.NonNegative(node, "abort_distance_m", o.abort_distance_m);
  if (const YAML::Node m = node["mission"]) o.mission = ParseMission(r, m);
  if (const YAML::Node e = node["events"]) ParseEvents(r, e, &o);
  if (const YAML::Node v = node["vo"]) ParseVo(r, v, &o.navigator.vo);
  if (const YAML::Node k = node["kf"]) ParseKf(r, k, &o.navigator);
  if (const YAML::Node a = node["ahrs"]) ParseAhrs(r, a, &o.navigator);
  if (const YAML::Node c = node["controller"]) ParseController(r, c, &o.controller);
  if (const YAML::Node s = node["sequencer"]) {
    r.CheckMap(s, "sequencer", {"max_acceptance_speed_mps"});
    o.sequencer.max_acceptance_speed_mps =
        r.Positive(s, "max_acceptance_speed_mps", o.sequencer.max_acceptance_speed_mps);
  }
  r.Checked(node, [&] { o.Check(); });
  return o;
}

}  // namespace

VoFlightOptions ParseFlightSection(const std::string& text, const std::filesystem::path& path) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, e.msg);
  }
  const Reader r(path);
  if (!root.IsMap()) return VoFlightOptions{};
  const YAML::Node flight = root["flight"];
  if (!flight) return VoFlightOptions{};
  return ParseFlight(r, flight);
}

FlightScenario LoadFlightScenario(const std::filesystem::path& path,
                                  const ScenarioOverrides& overrides) {
  FlightScenario out;
  // The scenario first: it reports a missing or malformed file by name and line.
  out.scenario = LoadScenarioWithOverrides(path, overrides);
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  out.flight = ParseFlightSection(text.str(), path);
  return out;
}

}  // namespace mavis::pipelines
