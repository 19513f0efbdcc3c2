// The files of a target-following run's folder (follow.h).

#include <filesystem>
#include <sstream>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/io/tum_trajectory.h"
#include "mavis/pipelines/coslam_map_ply.h"
#include "mavis/pipelines/follow.h"
#include "mavis/pipelines/run_folder.h"

namespace mavis::pipelines {

namespace fs = std::filesystem;

namespace {

std::string TargetCsv(const FollowResult& r) {
  std::ostringstream out;
  out << "# t [s],valid,measured,points,dynamic,est x y z [m],vel x y z [m/s],true x y z [m]\n";
  for (const FollowSample& s : r.samples) {
    out << fmt::format(
        "{:.3f},{},{},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},"
        "{:.4f},{:.4f}\n",
        ToSeconds(s.t_ns - r.start_ns), s.target_valid ? 1 : 0, s.target_measured ? 1 : 0,
        s.target_points, s.num_dynamic, s.target_est.x(), s.target_est.y(), s.target_est.z(),
        s.target_vel_est.x(), s.target_vel_est.y(), s.target_vel_est.z(), s.target_true.x(),
        s.target_true.y(), s.target_true.z());
  }
  return out.str();
}

// One row per tick and robot: the orbit's range and spacing over time.
std::string OrbitCsv(const FollowResult& r) {
  std::ostringstream out;
  out << fmt::format("# desired range {:.4f} m, spacing {:.2f} deg, settle {:.1f} s\n",
                     r.desired_range_m, r.spacing_deg, r.settle_s);
  out << "# t [s],robot,pose_valid,camera_state,p_est x y [m],yaw_est [rad],p_true x y [m],"
         "yaw_true [rad],range_true [m],range_est [m],spacing_true [deg],in_view,dynamic_seen,"
         "v_cmd [m/s],omega_cmd [rad/s],hold\n";
  for (const FollowSample& s : r.samples) {
    for (std::size_t i = 0; i < s.robots.size(); ++i) {
      const FollowRobotSample& rs = s.robots[i];
      out << fmt::format(
          "{:.3f},{},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.3f},{},{},"
          "{:.4f},{:.4f},{}\n",
          ToSeconds(s.t_ns - r.start_ns), i, rs.pose_valid ? 1 : 0, rs.camera_state, rs.p_est.x(),
          rs.p_est.y(), rs.yaw_est, rs.p_true.x(), rs.p_true.y(), rs.yaw_true, rs.range_true_m,
          rs.range_est_m, rs.spacing_true_deg, rs.target_in_view ? 1 : 0, rs.num_dynamic_seen,
          rs.v_cmd, rs.omega_cmd, rs.hold.empty() ? "-" : rs.hold);
    }
  }
  return out.str();
}

std::string TimingCsv(const FollowResult& r) {
  std::ostringstream out;
  out << "# t [s],world_ms,front_end_ms,initialise_ms,pose_ms,classify_ms,grouping_ms,"
         "mapping_ms,ba_ms,target_ms,coslam_total_ms,control_ms\n";
  for (const FollowSample& s : r.samples) {
    const coslam::CoSlamTimings& t = s.timings;
    out << fmt::format(
        "{:.3f},{:.2f},{:.2f},{:.2f},{:.2f},{:.2f},{:.3f},{:.2f},{:.2f},{:.3f},"
        "{:.2f},{:.3f}\n",
        ToSeconds(s.t_ns - r.start_ns), s.world_ms, t.front_end_ms, t.initialise_ms, t.pose_ms,
        t.classify_ms, t.grouping_ms, t.mapping_ms, t.ba_ms, t.target_ms, t.total_ms, s.control_ms);
  }
  return out.str();
}

}  // namespace

void WriteFollowRun(const fs::path& out, const FollowResult& result, const FollowMetrics& metrics,
                    const fs::path& scenario_file) {
  for (std::size_t i = 0; i < result.robots.size(); ++i) {
    WriteTextFile(out / fmt::format("robot{}_estimate.tum", i),
                  io::FormatTumTrajectory(result.estimate[i]));
    WriteTextFile(out / fmt::format("robot{}_groundtruth.tum", i),
                  io::FormatTumTrajectory(result.ground_truth[i]));
  }
  WriteTextFile(out / "target_groundtruth.tum", io::FormatTumTrajectory(result.target_truth));
  WriteTextFile(out / "target.csv", TargetCsv(result));
  WriteTextFile(out / "orbit.csv", OrbitCsv(result));
  WriteTextFile(out / "timing.csv", TimingCsv(result));
  WriteTextFile(out / "map.ply", FormatCoSlamMapPly(result.map, result.dynamic_points));
  std::string events;
  for (const std::string& e : result.events) events += e + "\n";
  WriteTextFile(out / "events.txt", events);
  WriteTextFile(out / "metrics.json", FollowMetricsJson(metrics));
  if (!scenario_file.empty()) {
    std::error_code ec;
    fs::copy_file(scenario_file, out / "scenario.yaml", fs::copy_options::overwrite_existing, ec);
    if (ec) throw InputError(out / "scenario.yaml", 0, "cannot copy the scenario: " + ec.message());
  }
}

}  // namespace mavis::pipelines
