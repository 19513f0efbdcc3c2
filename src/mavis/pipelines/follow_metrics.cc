// The metrics of a target-following run (follow.h) and its terminal summary.

#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mavis/pipelines/follow.h"

namespace mavis::pipelines {

namespace {

double Rms(double sum_sq, int n) { return n > 0 ? std::sqrt(sum_sq / n) : 0.0; }

// The targets (docs/coslam.md).
constexpr double kTargetRmsGoal = 0.3;   // m
constexpr double kRangeRmsGoal = 0.2;    // m
constexpr double kSpacingRmsGoal = 7.0;  // deg
constexpr double kInViewGoal = 0.95;

}  // namespace

FollowMetrics ComputeFollowMetrics(const FollowResult& r) {
  FollowMetrics m;
  m.scenario = r.scenario;
  m.controller_on_truth = r.controller_on_truth;
  m.num_robots = static_cast<int>(r.robots.size());
  m.simulated_s = r.simulated_s;
  m.wall_time_s = r.wall_time_s;
  m.init_s = r.init_ns >= 0 ? ToSeconds(r.init_ns - r.start_ns) : -1.0;
  m.settle_s = r.settle_s;
  m.min_target_points = r.min_target_points;
  m.desired_range_m = r.desired_range_m;
  m.spacing_deg = r.spacing_deg;
  m.image_width = r.image_width;
  m.image_height = r.image_height;
  m.events = r.events;
  const std::size_t n = r.robots.size();
  m.in_view_fraction.assign(n, 0.0);
  m.ate_m.assign(n, 0.0);
  m.tracked_fraction.assign(n, 0.0);

  double target_sq = 0.0, target_all_sq = 0.0, range_sq = 0.0, range_sum = 0.0;
  double spacing_sq = 0.0, spacing_sum = 0.0;
  int range_n = 0, spacing_n = 0, all_in_view = 0, valid_target = 0, hold = 0;
  std::vector<int> in_view(n, 0), tracked(n, 0);
  std::vector<double> ate_sq(n, 0.0);
  std::vector<double> step_ms;
  double front_end_sum = 0.0, world_sum = 0.0;
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const FollowSample& s = r.samples[k];
    if (k > 0) {  // the first step also initialises
      step_ms.push_back(s.timings.total_ms);
      front_end_sum += s.timings.front_end_ms;
    }
    world_sum += s.world_ms;
    for (std::size_t i = 0; i < n && i < s.robots.size(); ++i) {
      const FollowRobotSample& rs = s.robots[i];
      if (rs.pose_valid) {
        ++tracked[i];
        ate_sq[i] += (rs.p_est - rs.p_true).squaredNorm();
      }
    }
    if (s.target_measured) {
      target_all_sq += (s.target_est - s.target_true).head<2>().squaredNorm();
      ++m.target_ticks_all;
    }
    if (ToSeconds(s.t_ns - r.start_ns) < r.settle_s) continue;
    ++m.ticks_after_settle;
    if (s.target_valid) ++valid_target;
    if (s.target_measured && s.target_points > r.min_target_points) {
      target_sq += (s.target_est - s.target_true).head<2>().squaredNorm();
      ++m.target_ticks;
    }
    bool every = true;
    for (std::size_t i = 0; i < n && i < s.robots.size(); ++i) {
      const FollowRobotSample& rs = s.robots[i];
      const double e = rs.range_true_m - r.desired_range_m;
      range_sq += e * e;
      range_sum += e;
      ++range_n;
      const double es = rs.spacing_true_deg - r.spacing_deg;
      spacing_sq += es * es;
      spacing_sum += es;
      ++spacing_n;
      in_view[i] += rs.target_in_view ? 1 : 0;
      every = every && rs.target_in_view;
      hold += rs.hold.empty() ? 0 : 1;
    }
    all_in_view += every ? 1 : 0;
  }
  m.target_rms_m = Rms(target_sq, m.target_ticks);
  m.target_rms_all_m = Rms(target_all_sq, m.target_ticks_all);
  m.range_rms_m = Rms(range_sq, range_n);
  m.range_mean_m = range_n > 0 ? range_sum / range_n : 0.0;
  m.spacing_rms_deg = Rms(spacing_sq, spacing_n);
  m.spacing_mean_deg = spacing_n > 0 ? spacing_sum / spacing_n : 0.0;
  const int ticks = std::max(1, m.ticks_after_settle);
  m.in_view_all_fraction = static_cast<double>(all_in_view) / ticks;
  m.target_valid_fraction = static_cast<double>(valid_target) / ticks;
  m.hold_fraction = range_n > 0 ? static_cast<double>(hold) / range_n : 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    m.in_view_fraction[i] = static_cast<double>(in_view[i]) / ticks;
    m.ate_m[i] = Rms(ate_sq[i], tracked[i]);
    m.tracked_fraction[i] =
        r.samples.empty() ? 0.0 : static_cast<double>(tracked[i]) / r.samples.size();
  }
  if (!step_ms.empty()) {
    double sum = 0.0;
    for (double v : step_ms) sum += v;
    m.step_ms_mean = sum / step_ms.size();
    m.front_end_ms_mean = front_end_sum / step_ms.size();
    std::vector<double> sorted = step_ms;
    std::sort(sorted.begin(), sorted.end());
    m.step_ms_p90 = sorted[std::min(sorted.size() - 1, sorted.size() * 9 / 10)];
  }
  m.world_ms_mean = r.samples.empty() ? 0.0 : world_sum / r.samples.size();
  return m;
}

std::string FollowMetricsJson(const FollowMetrics& m) {
  nlohmann::json j;
  j["scenario"] = m.scenario;
  j["controller_input"] = m.controller_on_truth ? "truth" : "estimate";
  j["num_robots"] = m.num_robots;
  j["simulated_s"] = m.simulated_s;
  j["wall_time_s"] = m.wall_time_s;
  j["init_s"] = m.init_s;
  j["settle_s"] = m.settle_s;
  j["ticks_after_settle"] = m.ticks_after_settle;
  j["target"] = {{"min_points", m.min_target_points},
                 {"ticks", m.target_ticks},
                 {"position_rms_m", m.target_rms_m},
                 {"ticks_any_points", m.target_ticks_all},
                 {"position_rms_any_points_m", m.target_rms_all_m},
                 {"valid_fraction", m.target_valid_fraction},
                 {"goal_rms_m", kTargetRmsGoal}};
  j["orbit"] = {
      {"desired_range_m", m.desired_range_m},       {"range_error_rms_m", m.range_rms_m},
      {"range_error_mean_m", m.range_mean_m},       {"spacing_deg", m.spacing_deg},
      {"spacing_error_rms_deg", m.spacing_rms_deg}, {"spacing_error_mean_deg", m.spacing_mean_deg},
      {"hold_fraction", m.hold_fraction},           {"goal_range_rms_m", kRangeRmsGoal},
      {"goal_spacing_rms_deg", kSpacingRmsGoal}};
  j["in_view"] = {{"every_camera_fraction", m.in_view_all_fraction},
                  {"per_robot_fraction", m.in_view_fraction},
                  {"goal_fraction", kInViewGoal}};
  j["ate_m"] = m.ate_m;
  j["tracked_fraction"] = m.tracked_fraction;
  j["timing"] = {{"image_width", m.image_width},
                 {"image_height", m.image_height},
                 {"coslam_step_ms_mean", m.step_ms_mean},
                 {"coslam_step_ms_p90", m.step_ms_p90},
                 {"front_end_ms_mean", m.front_end_ms_mean},
                 {"world_ms_mean", m.world_ms_mean}};
  j["events"] = m.events;
  return j.dump(2) + "\n";
}

std::string FormatFollowSummary(const FollowMetrics& m) {
  std::ostringstream out;
  // Without ticks after the settle time there is nothing to judge.
  const auto mark = [&m](bool ok) {
    return m.ticks_after_settle == 0 ? "no ticks" : ok ? "met" : "NOT met";
  };
  out << fmt::format("follow {}: {} robots, {:.1f} s simulated in {:.1f} s, controller on {}\n",
                     m.scenario, m.num_robots, m.simulated_s, m.wall_time_s,
                     m.controller_on_truth ? "truth" : "estimates");
  out << fmt::format("  map initialised    {}\n",
                     m.init_s >= 0 ? fmt::format("at {:.1f} s", m.init_s) : "never");
  out << fmt::format("  metrics after      {:.0f} s ({} ticks)\n", m.settle_s,
                     m.ticks_after_settle);
  out << fmt::format("  target error RMS   {:.3f} m over {} ticks with > {} points (< {} m: {})\n",
                     m.target_rms_m, m.target_ticks, m.min_target_points, kTargetRmsGoal,
                     m.target_ticks > 0 ? mark(m.target_rms_m < kTargetRmsGoal) : "no ticks");
  out << fmt::format("  range error RMS    {:.3f} m (mean {:+.3f}, set {:.2f} m; < {} m: {})\n",
                     m.range_rms_m, m.range_mean_m, m.desired_range_m, kRangeRmsGoal,
                     mark(m.range_rms_m < kRangeRmsGoal));
  out << fmt::format(
      "  spacing error RMS  {:.1f} deg (mean {:+.1f}, set {:.0f} deg; < {} deg: {})\n",
      m.spacing_rms_deg, m.spacing_mean_deg, m.spacing_deg, kSpacingRmsGoal,
      mark(m.spacing_rms_deg < kSpacingRmsGoal));
  out << fmt::format("  target in view     {:.1f} % of ticks in every camera (>= 95 %: {})\n",
                     100.0 * m.in_view_all_fraction, mark(m.in_view_all_fraction >= kInViewGoal));
  for (std::size_t i = 0; i < m.ate_m.size(); ++i) {
    out << fmt::format("  robot {} ATE        {:.3f} m (tracked {:.0f} % of steps)\n", i,
                       m.ate_m[i], 100.0 * m.tracked_fraction[i]);
  }
  out << fmt::format(
      "  CoSLAM step        {:.1f} ms mean, {:.1f} ms p90 ({}x{}, front end {:.1f})\n",
      m.step_ms_mean, m.step_ms_p90, m.image_width, m.image_height, m.front_end_ms_mean);
  out << fmt::format("  robots holding     {:.1f} % of robot-ticks\n", 100.0 * m.hold_fraction);
  for (const std::string& e : m.events) {
    if (e.find("camera stopped") != std::string::npos || e.find("lost") != std::string::npos) {
      out << fmt::format("  event              {}\n", e);
    }
  }
  return out.str();
}

}  // namespace mavis::pipelines
