#include "mavis/pipelines/drone_flight_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mavis/geometry/umeyama.h"
#include "mavis/slam/slam_system.h"

namespace mavis::pipelines {

namespace {

double Rms(const std::vector<double>& e) {
  if (e.empty()) return 0.0;
  double s = 0.0;
  for (double x : e) s += x * x;
  return std::sqrt(s / static_cast<double>(e.size()));
}

double Max(const std::vector<double>& e) {
  return e.empty() ? 0.0 : *std::max_element(e.begin(), e.end());
}

}  // namespace

DroneFlightMetrics ComputeDroneFlightMetrics(const DroneFlightResult& result,
                                             const DroneFlightOptions& options) {
  DroneFlightMetrics m;
  m.scenario = result.scenario;
  m.path_type = result.path_type;
  m.plan = result.plan;
  m.controller_on_truth = result.controller_on_truth;
  m.path_complete = result.path_complete;
  m.landed = result.landed;
  m.init_failed = result.init_failed;
  m.aborted = result.aborted;
  m.abort_reason = result.abort_reason;
  m.completed = result.path_complete && result.landed && !result.aborted;
  m.simulated_s = result.simulated_s;
  m.wall_time_s = result.wall_time_s;

  // Tracking and estimation over the path.
  std::vector<double> track, track_xy, est;
  double nees_sum = 0.0;
  double clearance = 1e9;
  for (const DroneFlightSample& s : result.samples) {
    if (s.clearance_m >= 0.0 && s.phase != FlightPhase::kTakeoff &&
        s.phase != FlightPhase::kLanding) {
      clearance = std::min(clearance, s.clearance_m);
    }
    if (s.phase != FlightPhase::kPath) continue;
    track.push_back((s.p_true - s.p_ref).norm());
    track_xy.push_back((s.p_true - s.p_ref).head<2>().norm());
    const Eigen::Vector3d e = s.p_est - s.p_true;
    est.push_back(e.norm());
    const Eigen::Vector3d sigma = s.position_sigma.cwiseMax(1e-6);
    nees_sum += e.cwiseQuotient(sigma).squaredNorm();
  }
  m.path_rms_m = Rms(track);
  m.path_max_m = Max(track);
  m.path_rms_xy_m = Rms(track_xy);
  m.estimate_rms_m = Rms(est);
  m.estimate_max_m = Max(est);
  m.mean_position_nees = est.empty() ? 0.0 : nees_sum / static_cast<double>(est.size());
  m.min_clearance_m = clearance < 1e9 ? clearance : -1.0;
  if (result.path_start_ns >= 0) {
    const Timestamp end = result.path_end_ns >= 0
                              ? result.path_end_ns
                              : result.start_ns + FromSeconds(result.simulated_s);
    m.path_duration_s = ToSeconds(end - result.path_start_ns);
  }

  // SLAM and the true scale.
  const std::string kLost(slam::ToString(slam::TrackingState::kLost));
  const std::string kRelocalised(slam::ToString(slam::TrackingState::kRelocalised));
  std::vector<Eigen::Vector3d> map_points, true_points;
  bool lost = false;
  Timestamp blackout_end_ns = -1;
  if (!options.camera_blackouts.empty() && result.path_start_ns >= 0) {
    const TimeWindow& w = options.camera_blackouts.front();
    blackout_end_ns = result.path_start_ns + FromSeconds(w.start_s + w.duration_s);
  }
  // The scale the EKF is judged against is the map's scale over the part of the flight the
  // scale columns look at (up to the landing): a monocular map drifts in scale, and the landing's
  // frames near the floor would pull a whole-flight fit away from the scale the path was flown
  // with.
  const Timestamp truth_end_ns = result.landing_start_ns >= 0
                                     ? result.landing_start_ns
                                     : std::numeric_limits<Timestamp>::max();
  for (const DroneFrameRecord& f : result.frames) {
    if (!f.processed) continue;
    ++m.frames_processed;
    if (f.state == kLost) {
      ++m.frames_lost;
      lost = true;
    }
    if (f.state == kRelocalised) ++m.relocalisations;
    if (f.pose_valid) {
      ++m.frames_tracked;
      if (!f.black && f.t_ns < truth_end_ns) {
        map_points.push_back(f.p_map_body);
        true_points.push_back(f.p_true);
      }
      if (blackout_end_ns >= 0 && f.t_ns >= blackout_end_ns && m.relocalised_after_blackout_s < 0) {
        m.relocalised_after_blackout_s = ToSeconds(f.t_ns - blackout_end_ns);
      }
    }
  }
  (void)lost;
  if (map_points.size() >= 10) {
    const UmeyamaResult fit = AlignUmeyama(map_points, true_points, /*with_scale=*/true);
    if (fit.ok) m.true_scale = fit.S_target_source.scale();
  }
  m.scale_pairs = result.scale_pairs_accepted;
  m.scale_pairs_rejected = result.scale_pairs_rejected;
  m.ml_scale = result.ml_scale;
  if (result.init_start_ns >= 0 && result.slam_init_ns >= 0) {
    m.slam_init_s = ToSeconds(result.slam_init_ns - result.init_start_ns);
  }
  if (result.init_start_ns >= 0 && result.path_start_ns >= 0) {
    m.manoeuvre_s = ToSeconds(result.path_start_ns - result.init_start_ns);
  }
  if (m.true_scale > 0.0) {
    if (m.ml_scale > 0.0) m.ml_scale_error = m.ml_scale / m.true_scale - 1.0;
    // The last time the scale was outside 2 %: the scale is within from the next tick on.
    Timestamp last_outside = -1;
    bool any = false;
    // Up to the landing: the target is the scale the path is flown with.
    for (const DroneFlightSample& s : result.samples) {
      if (s.phase == FlightPhase::kLanding) break;
      if (s.scale <= 0.0) continue;
      const double err = s.scale / m.true_scale - 1.0;
      any = true;
      m.final_scale = s.scale;
      m.final_scale_error = err;
      if (std::abs(err) > 0.02) last_outside = s.t_ns;
    }
    if (any && result.init_start_ns >= 0) {
      Timestamp within_from = -1;
      for (const DroneFlightSample& s : result.samples) {
        if (s.scale > 0.0 && s.t_ns > last_outside) {
          within_from = s.t_ns;
          break;
        }
      }
      if (within_from >= 0) {
        m.time_to_scale_2pct_s = ToSeconds(within_from - result.init_start_ns);
        if (result.scale_init_ns >= 0) {
          m.time_to_scale_2pct_after_init_s =
              std::max(0.0, ToSeconds(within_from - result.scale_init_ns));
        }
        for (const DroneFlightSample& s : result.samples) {
          if (s.phase == FlightPhase::kLanding) break;
          if (s.scale > 0.0 && s.t_ns >= within_from) {
            m.max_scale_error_after_2pct =
                std::max(m.max_scale_error_after_2pct, std::abs(s.scale / m.true_scale - 1.0));
          }
        }
      }
    }
  }

  // Cost.
  const double ticks = std::max<double>(1.0, static_cast<double>(result.samples.size()));
  m.world_ms_per_tick = result.world_ms / ticks;
  m.ekf_ms_per_tick = result.ekf_ms / ticks;
  m.control_ms_per_tick = result.control_ms / ticks;
  if (m.frames_processed > 0) m.slam_ms_per_frame = result.slam_ms / m.frames_processed;
  for (const DroneFrameRecord& f : result.frames)
    m.slam_ms_max = std::max(m.slam_ms_max, f.slam_ms);
  return m;
}

std::string DroneFlightMetricsJson(const DroneFlightMetrics& m) {
  using nlohmann::json;
  const json j = {
      {"scenario", m.scenario},
      {"path", m.path_type},
      {"plan", m.plan},
      {"controller_input", m.controller_on_truth ? "truth" : "estimate"},
      {"completed", m.completed},
      {"path_complete", m.path_complete},
      {"landed", m.landed},
      {"init_failed", m.init_failed},
      {"aborted", m.aborted},
      {"abort_reason", m.abort_reason},
      {"simulated_s", m.simulated_s},
      {"path_duration_s", m.path_duration_s},
      {"tracking",
       {{"rms_m", m.path_rms_m}, {"max_m", m.path_max_m}, {"rms_xy_m", m.path_rms_xy_m}}},
      {"estimate",
       {{"rms_m", m.estimate_rms_m},
        {"max_m", m.estimate_max_m},
        {"mean_position_nees", m.mean_position_nees}}},
      {"scale",
       {{"true", m.true_scale},
        {"ml", m.ml_scale},
        {"ml_error", m.ml_scale_error},
        {"final", m.final_scale},
        {"final_error", m.final_scale_error},
        {"time_to_2pct_s", m.time_to_scale_2pct_s},
        {"time_to_2pct_after_init_s", m.time_to_scale_2pct_after_init_s},
        {"max_error_after_2pct", m.max_scale_error_after_2pct},
        {"manoeuvre_s", m.manoeuvre_s},
        {"pairs", m.scale_pairs},
        {"pairs_rejected", m.scale_pairs_rejected}}},
      {"slam",
       {{"init_after_s", m.slam_init_s},
        {"frames", m.frames_processed},
        {"tracked", m.frames_tracked},
        {"lost", m.frames_lost},
        {"relocalisations", m.relocalisations},
        {"relocalised_after_blackout_s", m.relocalised_after_blackout_s}}},
      {"min_clearance_m", m.min_clearance_m},
      {"timing_ms",
       {{"world_per_tick", m.world_ms_per_tick},
        {"slam_per_frame", m.slam_ms_per_frame},
        {"slam_max", m.slam_ms_max},
        {"ekf_per_tick", m.ekf_ms_per_tick},
        {"control_per_tick", m.control_ms_per_tick}}},
      {"wall_time_s", m.wall_time_s},
  };
  return j.dump(2) + "\n";
}

std::string FormatDroneFlightSummary(const DroneFlightMetrics& m) {
  std::string s;
  s += fmt::format("{} ({} path, plan {}, controller on the {})\n", m.scenario, m.path_type,
                   m.plan.substr(0, 1), m.controller_on_truth ? "truth" : "estimate");
  s += fmt::format("  completed          {}{}\n", m.completed ? "yes" : "no",
                   m.aborted       ? " (aborted: " + m.abort_reason + ")"
                   : m.init_failed ? " (no scale: initialisation failed)"
                                   : "");
  const double target = m.path_type == "hover" ? 0.05 : 0.10;
  s += fmt::format("  tracking RMS       {:.3f} m (target <= {:.2f}), max {:.3f} m{}\n",
                   m.path_rms_m, target, m.path_max_m,
                   m.path_type == "hover" ? "" : " (target <= 0.25)");
  s += fmt::format("  estimate RMS       {:.3f} m, max {:.3f} m, mean NEES {:.2f} (3 dof)\n",
                   m.estimate_rms_m, m.estimate_max_m, m.mean_position_nees);
  s += fmt::format("  scale              final error {:+.2f} % (ML {:+.2f} %, {} pairs)\n",
                   100.0 * m.final_scale_error, 100.0 * m.ml_scale_error, m.scale_pairs);
  s += fmt::format(
      "                     within 2 % for good {:.1f} s after the manoeuvre's "
      "start ({:.1f} s long), {:.1f} s after the scale's initialisation (target "
      "<= 10 s)\n",
      m.time_to_scale_2pct_s, m.manoeuvre_s, m.time_to_scale_2pct_after_init_s);
  s += fmt::format("  slam               {} frames, {} tracked, {} lost, {} relocalisations\n",
                   m.frames_processed, m.frames_tracked, m.frames_lost, m.relocalisations);
  if (m.relocalised_after_blackout_s >= 0.0) {
    s += fmt::format("  after the blackout tracking again in {:.2f} s\n",
                     m.relocalised_after_blackout_s);
  }
  s += fmt::format("  min clearance      {:.2f} m\n", m.min_clearance_m);
  s += fmt::format(
      "  cost               world {:.1f} ms/tick, slam {:.1f} ms/frame (max {:.0f}), "
      "ekf {:.2f} ms/tick, control {:.3f} ms/tick; {:.1f} s for {:.1f} simulated s\n",
      m.world_ms_per_tick, m.slam_ms_per_frame, m.slam_ms_max, m.ekf_ms_per_tick,
      m.control_ms_per_tick, m.wall_time_s, m.simulated_s);
  return s;
}

}  // namespace mavis::pipelines
