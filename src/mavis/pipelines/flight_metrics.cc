#include "mavis/pipelines/flight_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mavis/eval/ate.h"

namespace mavis::pipelines {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

double Rms(double sum_squares, int count) {
  return count > 0 ? std::sqrt(sum_squares / count) : 0.0;
}

TimingStats Timing(std::vector<double> ms) {
  TimingStats t;
  if (ms.empty()) return t;
  double sum = 0.0;
  for (double x : ms) sum += x;
  t.mean_ms = sum / static_cast<double>(ms.size());
  std::sort(ms.begin(), ms.end());
  t.p95_ms = ms[std::min(ms.size() - 1, static_cast<std::size_t>(0.95 * ms.size()))];
  t.max_ms = ms.back();
  return t;
}

double YawOf(const SO3d& R) {
  const Eigen::Matrix3d m = R.matrix();
  return std::atan2(m(1, 0), m(0, 0));
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// The true position at t by linear interpolation of the ground truth (clamped at its ends).
Eigen::Vector3d TruePositionAt(const Trajectory& truth, Timestamp t_ns) {
  if (t_ns <= truth.front().t_ns) return truth.front().T_world_x.translation();
  if (t_ns >= truth.back().t_ns) return truth.back().T_world_x.translation();
  auto it = std::lower_bound(truth.begin(), truth.end(), t_ns,
                             [](const StampedPose& p, Timestamp t) { return p.t_ns < t; });
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  const double alpha = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return (1.0 - alpha) * a.T_world_x.translation() + alpha * b.T_world_x.translation();
}

}  // namespace

FlightMetrics ComputeFlightMetrics(const VoFlightResult& result,
                                   const FlightMetricsOptions& options) {
  FlightMetrics m;
  m.scenario = result.scenario;
  m.mission = options.mission;
  m.duration_s = result.simulated_s;
  m.mission_complete = result.mission_complete;
  m.aborted = result.aborted;
  m.abort_reason = result.abort_reason;
  m.wall_time_s = result.wall_time_s;
  m.simulated_s_per_wall_s = result.wall_time_s > 0 ? result.simulated_s / result.wall_time_s : 0;
  const std::vector<FlightSample>& samples = result.samples;
  if (samples.empty()) return m;

  // Filter velocity and position against the truth at the ticks.
  double sum_v = 0.0, sum_v3 = 0.0, sum_hover = 0.0, sum_hover_xy = 0.0, sum_track = 0.0;
  double sum_tilt = 0.0;
  int n_hover = 0, n_track = 0;
  m.has_hover = options.mission == "hover";
  m.min_altitude_m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const FlightSample& s = samples[i];
    const double t_s = ToSeconds(s.t_ns - result.start_ns);
    const Eigen::Vector3d dv = s.v_est - s.v_true;
    sum_v += dv.head<2>().squaredNorm();
    sum_v3 += dv.squaredNorm();
    if (i > 0) m.distance_m += (s.p_true - samples[i - 1].p_true).head<2>().norm();
    m.max_position_error_m =
        std::max(m.max_position_error_m, (s.p_est - s.p_true).head<2>().norm());
    const Eigen::Vector3d up_true = s.R_true * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d up_est = s.R_est * Eigen::Vector3d::UnitZ();
    const double tilt_error_deg = AngleBetween(up_true, up_est) * kRadToDeg;
    sum_tilt += tilt_error_deg * tilt_error_deg;
    m.ahrs_tilt_max_deg = std::max(m.ahrs_tilt_max_deg, tilt_error_deg);
    m.max_tilt_deg =
        std::max(m.max_tilt_deg, AngleBetween(up_true, Eigen::Vector3d::UnitZ()) * kRadToDeg);
    m.min_altitude_m = std::min(m.min_altitude_m, s.p_true.z());
    if (i > 0) {
      const double dt = ToSeconds(s.t_ns - samples[i - 1].t_ns);
      if (s.coasting) m.coasting_s += dt;
      if (s.failsafe) m.failsafe_s += dt;
    }
    if (t_s >= options.settle_s) {
      const Eigen::Vector3d e = s.p_true - s.p_ref;
      sum_track += e.squaredNorm();
      ++n_track;
      m.max_altitude_error_m = std::max(m.max_altitude_error_m, std::abs(e.z()));
      if (m.has_hover) {
        sum_hover += e.squaredNorm();
        sum_hover_xy += e.head<2>().squaredNorm();
        m.hover_max_m = std::max(m.hover_max_m, e.norm());
        ++n_hover;
      }
    }
  }
  const int n = static_cast<int>(samples.size());
  m.velocity_rmse_mps = Rms(sum_v, n);
  m.velocity_rmse_3d_mps = Rms(sum_v3, n);
  m.hover_rms_m = Rms(sum_hover, n_hover);
  m.hover_rms_xy_m = Rms(sum_hover_xy, n_hover);
  m.tracking_rms_m = Rms(sum_track, n_track);
  m.ahrs_tilt_rms_deg = Rms(sum_tilt, n);
  const FlightSample& last = samples.back();
  m.final_position_error_m = (last.p_est - last.p_true).head<2>().norm();
  m.final_altitude_error_m = std::abs(last.p_est.z() - last.p_true.z());
  m.drift_percent = m.distance_m > 0.0 ? 100.0 * m.final_position_error_m / m.distance_m : 0.0;
  double yaw_error = YawOf(last.R_est) - YawOf(last.R_true);
  yaw_error = std::remainder(yaw_error, 2.0 * std::numbers::pi);
  m.ahrs_final_yaw_error_deg = std::abs(yaw_error) * kRadToDeg;

  // Raw VO velocity against the true mean velocity over each frame interval.
  if (!result.ground_truth.empty()) {
    double sum_vo = 0.0;
    for (const NavigatorFrame& f : result.frames) {
      if (!f.kf_status || f.t_velocity_ns <= 0) continue;
      const Timestamp half = f.t_ns - f.t_velocity_ns;
      const Timestamp t0 = f.t_ns - 2 * half;
      if (half <= 0) continue;
      const Eigen::Vector3d v_true =
          (TruePositionAt(result.ground_truth, f.t_ns) - TruePositionAt(result.ground_truth, t0)) /
          ToSeconds(2 * half);
      sum_vo += (f.v_world_vo - v_true).head<2>().squaredNorm();
      ++m.vo_velocity_count;
    }
    m.vo_velocity_rmse_mps = Rms(sum_vo, m.vo_velocity_count);
  }

  // Waypoints.
  for (std::size_t i = 0; i < result.waypoints.size(); ++i) {
    WaypointError w;
    w.index = static_cast<int>(i);
    const Eigen::Vector3d& p = result.waypoints[i].p_world;
    w.closest_m = std::numeric_limits<double>::infinity();
    for (const FlightSample& s : samples)
      w.closest_m = std::min(w.closest_m, (s.p_true - p).norm());
    for (const WaypointReached& r : result.reached) {
      if (r.index != w.index) continue;
      w.reached = true;
      w.t_s = ToSeconds(r.t_ns - result.start_ns);
      w.true_error_m = (r.p_true - p).norm();
      w.estimate_error_m = (r.p_est - p).norm();
      ++m.num_waypoints_reached;
      m.max_waypoint_error_m = std::max(m.max_waypoint_error_m, w.true_error_m);
      break;
    }
    m.waypoints.push_back(w);
  }

  // ATE, as flown and aligned.
  if (!result.ground_truth.empty() && !result.estimate.empty()) {
    eval::AteOptions ate;
    ate.alignment.mode = eval::AlignmentMode::kNone;
    const eval::AteResult raw = eval::ComputeAte(result.ground_truth, result.estimate, ate);
    ate.alignment.mode = eval::AlignmentMode::kSe3;
    const eval::AteResult aligned = eval::ComputeAte(result.ground_truth, result.estimate, ate);
    m.ate_ok = raw.ok();
    m.ate_rmse_m = raw.translation_m.rmse;
    m.ate_rotation_rmse_deg = raw.rotation_deg.rmse;
    m.ate_se3_rmse_m = aligned.ok() ? aligned.translation_m.rmse : 0.0;
  }

  // Camera blackouts: the error grown over each window.
  for (const TimeWindow& w : options.camera_blackouts) {
    double before = -1.0, after = -1.0;
    for (const FlightSample& s : samples) {
      const double t_s = ToSeconds(s.t_ns - result.start_ns);
      const double e = (s.p_est - s.p_true).head<2>().norm();
      if (t_s <= w.start_s) before = e;
      if (after < 0.0 && t_s >= w.start_s + w.duration_s) after = e;
    }
    if (before < 0.0 || after < 0.0) continue;
    m.blackout_drift_m.push_back(after - before);
    m.max_blackout_drift_m = std::max(m.max_blackout_drift_m, after - before);
  }

  // Counts and timings.
  m.vo_status = result.counts.vo_status;
  m.velocity_updates = result.counts.velocity_updates;
  m.sonar_updates = result.counts.sonar_updates;
  m.frames = result.counts.frames;
  m.frames_dropped = result.counts.frames_dropped;
  m.floor_rebases = result.counts.floor_rebases;
  std::vector<double> vo_ms, kf_ms, controller_ms;
  for (const NavigatorFrame& f : result.frames) {
    if (!f.dropped) vo_ms.push_back(f.vo_ms);
    kf_ms.push_back(f.kf_ms);
  }
  for (const FlightSample& s : samples) controller_ms.push_back(s.controller_ms);
  m.vo_timing = Timing(std::move(vo_ms));
  m.kf_timing = Timing(std::move(kf_ms));
  m.controller_timing = Timing(std::move(controller_ms));
  return m;
}

std::string FlightMetricsJson(const FlightMetrics& m) {
  using nlohmann::json;
  auto timing = [](const TimingStats& t) {
    return json{{"mean_ms", t.mean_ms}, {"p95_ms", t.p95_ms}, {"max_ms", t.max_ms}};
  };
  json waypoints = json::array();
  for (const WaypointError& w : m.waypoints) {
    waypoints.push_back({{"index", w.index},
                         {"reached", w.reached},
                         {"t_s", w.t_s},
                         {"true_error_m", w.true_error_m},
                         {"estimate_error_m", w.estimate_error_m},
                         {"closest_m", w.closest_m}});
  }
  json j = {
      {"scenario", m.scenario},
      {"mission", m.mission},
      {"duration_s", m.duration_s},
      {"distance_m", m.distance_m},
      {"mission_complete", m.mission_complete},
      {"aborted", m.aborted},
      {"abort_reason", m.abort_reason},
      {"velocity_rmse_mps", m.velocity_rmse_mps},
      {"velocity_rmse_3d_mps", m.velocity_rmse_3d_mps},
      {"vo_velocity_rmse_mps", m.vo_velocity_rmse_mps},
      {"vo_velocity_count", m.vo_velocity_count},
      {"final_position_error_m", m.final_position_error_m},
      {"max_position_error_m", m.max_position_error_m},
      {"drift_percent", m.drift_percent},
      {"final_altitude_error_m", m.final_altitude_error_m},
      {"tracking_rms_m", m.tracking_rms_m},
      {"max_altitude_error_m", m.max_altitude_error_m},
      {"max_tilt_deg", m.max_tilt_deg},
      {"min_altitude_m", m.min_altitude_m},
      {"coasting_s", m.coasting_s},
      {"failsafe_s", m.failsafe_s},
      {"waypoints", waypoints},
      {"num_waypoints_reached", m.num_waypoints_reached},
      {"max_waypoint_error_m", m.max_waypoint_error_m},
      {"ate",
       {{"ok", m.ate_ok},
        {"rmse_m", m.ate_rmse_m},
        {"se3_rmse_m", m.ate_se3_rmse_m},
        {"rotation_rmse_deg", m.ate_rotation_rmse_deg}}},
      {"ahrs",
       {{"tilt_rms_deg", m.ahrs_tilt_rms_deg},
        {"tilt_max_deg", m.ahrs_tilt_max_deg},
        {"final_yaw_error_deg", m.ahrs_final_yaw_error_deg}}},
      {"blackout_drift_m", m.blackout_drift_m},
      {"max_blackout_drift_m", m.max_blackout_drift_m},
      {"vo_status", m.vo_status},
      {"velocity_updates", m.velocity_updates},
      {"sonar_updates", m.sonar_updates},
      {"frames", m.frames},
      {"frames_dropped", m.frames_dropped},
      {"floor_rebases", m.floor_rebases},
      {"timing",
       {{"vo", timing(m.vo_timing)},
        {"kf", timing(m.kf_timing)},
        {"controller", timing(m.controller_timing)},
        {"simulated_s_per_wall_s", m.simulated_s_per_wall_s},
        {"wall_time_s", m.wall_time_s}}},
  };
  if (m.has_hover) {
    j["hover"] = {
        {"rms_m", m.hover_rms_m}, {"rms_xy_m", m.hover_rms_xy_m}, {"max_m", m.hover_max_m}};
  }
  return j.dump(2) + "\n";
}

std::string FormatFlightSummary(const FlightMetrics& m) {
  std::string out =
      fmt::format("{} ({}): {:.1f} s, {:.2f} m flown{}{}\n", m.scenario, m.mission, m.duration_s,
                  m.distance_m, m.mission_complete ? ", mission complete" : "",
                  m.aborted ? ", ABORTED: " + m.abort_reason : "");
  out += fmt::format(
      "  velocity RMSE      {:.3f} m/s (filter), {:.3f} m/s (raw VO)   target <= 0.05\n",
      m.velocity_rmse_mps, m.vo_velocity_rmse_mps);
  if (m.has_hover) {
    // A hover travels only its jitter: a drift in % of that says nothing.
    out += fmt::format("  position drift     {:.3f} m at the end (estimate - true)\n",
                       m.final_position_error_m);
  } else {
    out +=
        fmt::format("  position drift     {:.3f} m = {:.2f} % of distance          target <= 2 %\n",
                    m.final_position_error_m, m.drift_percent);
  }
  if (m.has_hover) {
    out += fmt::format(
        "  hover RMS error    {:.3f} m (xy {:.3f}, max {:.3f})         target <= 0.05\n",
        m.hover_rms_m, m.hover_rms_xy_m, m.hover_max_m);
  }
  if (m.waypoints.size() > 1) {
    out += fmt::format(
        "  waypoints reached  {} of {}, worst true error {:.3f} m      target <= 0.10\n",
        m.num_waypoints_reached, m.waypoints.size(), m.max_waypoint_error_m);
  }
  if (!m.blackout_drift_m.empty()) {
    out += fmt::format("  blackout drift     {:.3f} m (worst window)\n", m.max_blackout_drift_m);
  }
  out += fmt::format("  ATE                {:.3f} m as flown, {:.3f} m SE(3)-aligned\n",
                     m.ate_rmse_m, m.ate_se3_rmse_m);
  out += fmt::format("  AHRS tilt error    {:.2f} deg RMS, {:.2f} max; yaw {:.2f} deg at the end\n",
                     m.ahrs_tilt_rms_deg, m.ahrs_tilt_max_deg, m.ahrs_final_yaw_error_deg);
  out += fmt::format(
      "  VO per frame       {:.2f} ms mean, {:.2f} p95; KF {:.3f} ms; controller "
      "{:.4f} ms\n",
      m.vo_timing.mean_ms, m.vo_timing.p95_ms, m.kf_timing.mean_ms, m.controller_timing.mean_ms);
  std::string statuses;
  for (const auto& [name, count] : m.vo_status) {
    statuses += fmt::format("{}{} {}", statuses.empty() ? "" : ", ", name, count);
  }
  out += fmt::format("  VO frames          {} ({} dropped): {}\n", m.frames, m.frames_dropped,
                     statuses);
  if (m.coasting_s > 0.0) {
    out += fmt::format("  coasting           {:.2f} s without VO velocity, {:.2f} s held level\n",
                       m.coasting_s, m.failsafe_s);
  }
  out +=
      fmt::format("  simulation         {:.2f} simulated s per wall s\n", m.simulated_s_per_wall_s);
  return out;
}

}  // namespace mavis::pipelines
