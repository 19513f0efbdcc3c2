// The files of a toy-drone SLAM flight's run folder (drone_flight_metrics.h).

#include <filesystem>
#include <sstream>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/io/tum_trajectory.h"
#include "mavis/pipelines/drone_flight_metrics.h"
#include "mavis/pipelines/run_folder.h"

namespace mavis::pipelines {

namespace fs = std::filesystem;

namespace {

std::string FlightCsv(const DroneFlightResult& r) {
  std::ostringstream out;
  out << "# t [s],phase,p_ref x y z [m],p_est x y z [m],p_true x y z [m],v_est x y z [m/s],"
         "v_true x y z [m/s],yaw_est [rad],yaw_true [rad],sigma_p x y z [m],cmd roll pitch "
         "yaw_rate gaz,scale,scale_sigma,camera_blackout,clearance [m]\n";
  for (const DroneFlightSample& s : r.samples) {
    out << fmt::format(
        "{:.3f},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},"
        "{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.5f},{:.5f},{:.4f},{:.4f},{:.4f},{:.4f},"
        "{:.4f},{:.4f},{:.4f},{:.6f},{:.6f},{},{:.3f}\n",
        ToSeconds(s.t_ns - r.start_ns), FlightPhaseName(s.phase), s.p_ref.x(), s.p_ref.y(),
        s.p_ref.z(), s.p_est.x(), s.p_est.y(), s.p_est.z(), s.p_true.x(), s.p_true.y(),
        s.p_true.z(), s.v_est.x(), s.v_est.y(), s.v_est.z(), s.v_true.x(), s.v_true.y(),
        s.v_true.z(), s.yaw_est, s.yaw_true, s.position_sigma.x(), s.position_sigma.y(),
        s.position_sigma.z(), s.command.roll, s.command.pitch, s.command.yaw_rate, s.command.gaz,
        s.scale, s.scale_sigma, s.camera_blackout ? 1 : 0, s.clearance_m);
  }
  return out.str();
}

std::string FramesCsv(const DroneFlightResult& r) {
  std::ostringstream out;
  out << "# t [s],arrival [s],processed,black,state,pose_valid,p_map x y z,p_true x y z [m],"
         "ekf_status,inliers,keyframes,slam_ms,ekf_ms\n";
  for (const DroneFrameRecord& f : r.frames) {
    out << fmt::format(
        "{:.4f},{:.4f},{},{},{},{},{:.5f},{:.5f},{:.5f},{:.4f},{:.4f},{:.4f},{},{},"
        "{},{:.2f},{:.3f}\n",
        ToSeconds(f.t_ns - r.start_ns), ToSeconds(f.arrival_ns - r.start_ns), f.processed ? 1 : 0,
        f.black ? 1 : 0, f.state.empty() ? "-" : f.state, f.pose_valid ? 1 : 0, f.p_map_body.x(),
        f.p_map_body.y(), f.p_map_body.z(), f.p_true.x(), f.p_true.y(), f.p_true.z(),
        f.ekf_status.empty() ? "-" : f.ekf_status, f.num_inliers, f.num_keyframes, f.slam_ms,
        f.ekf_ms);
  }
  return out.str();
}

std::string ScaleCsv(const DroneFlightResult& r, const DroneFlightMetrics& m) {
  std::ostringstream out;
  out << fmt::format(
      "# true scale {:.6f} m per map unit (Sim(3) fit of the tracked frames up to the landing)\n",
      m.true_scale);
  out << "# t [s],scale [m/unit],sigma [m/unit],relative error\n";
  for (const DroneFlightSample& s : r.samples) {
    if (s.scale <= 0.0) continue;
    const double err = m.true_scale > 0.0 ? s.scale / m.true_scale - 1.0 : 0.0;
    out << fmt::format("{:.3f},{:.6f},{:.6f},{:.6f}\n", ToSeconds(s.t_ns - r.start_ns), s.scale,
                       s.scale_sigma, err);
  }
  return out.str();
}

std::string TimingCsv(const DroneFlightResult& r) {
  std::ostringstream out;
  out << "# stage,total [ms],count,mean [ms]\n";
  const double ticks = static_cast<double>(std::max<std::size_t>(1, r.samples.size()));
  int frames = 0;
  for (const DroneFrameRecord& f : r.frames) frames += f.processed ? 1 : 0;
  out << fmt::format("world_step,{:.1f},{},{:.3f}\n", r.world_ms, r.samples.size(),
                     r.world_ms / ticks);
  out << fmt::format("slam_frame,{:.1f},{},{:.3f}\n", r.slam_ms, frames,
                     frames > 0 ? r.slam_ms / frames : 0.0);
  out << fmt::format("ekf,{:.1f},{},{:.4f}\n", r.ekf_ms, r.samples.size(), r.ekf_ms / ticks);
  out << fmt::format("control,{:.1f},{},{:.4f}\n", r.control_ms, r.samples.size(),
                     r.control_ms / ticks);
  out << fmt::format("setup,{:.1f},1,{:.1f}\n", 1000.0 * r.setup_time_s, 1000.0 * r.setup_time_s);
  return out.str();
}

}  // namespace

void WriteDroneFlightRun(const fs::path& out, const DroneFlightResult& result,
                         const DroneFlightMetrics& metrics, const fs::path& scenario_file) {
  WriteTextFile(out / "reference.tum", io::FormatTumTrajectory(result.reference));
  WriteTextFile(out / "estimate.tum", io::FormatTumTrajectory(result.estimate));
  WriteTextFile(out / "groundtruth.tum", io::FormatTumTrajectory(result.ground_truth));
  WriteTextFile(out / "flight.csv", FlightCsv(result));
  WriteTextFile(out / "frames.csv", FramesCsv(result));
  WriteTextFile(out / "scale.csv", ScaleCsv(result, metrics));
  WriteTextFile(out / "timing.csv", TimingCsv(result));
  WriteTextFile(out / "metrics.json", DroneFlightMetricsJson(metrics));
  if (!scenario_file.empty()) {
    std::error_code ec;
    fs::copy_file(scenario_file, out / "scenario.yaml", fs::copy_options::overwrite_existing, ec);
    if (ec) throw InputError(out / "scenario.yaml", 0, "cannot copy the scenario: " + ec.message());
  }
}

}  // namespace mavis::pipelines
