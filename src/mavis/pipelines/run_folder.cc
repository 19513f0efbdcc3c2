#include "mavis/pipelines/run_folder.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/io/tum_trajectory.h"

namespace mavis::pipelines {
namespace fs = std::filesystem;

namespace {

// ZYX Euler angles (roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d RollPitchYaw(const SO3d& R_world_body) {
  const Eigen::Matrix3d R = R_world_body.matrix();
  return {std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
          std::atan2(R(1, 0), R(0, 0))};
}

std::string Vec(const Eigen::Vector3d& v) { return fmt::format("{},{},{}", v.x(), v.y(), v.z()); }

// A path for a shell command line, in single quotes.
std::string Quoted(const fs::path& path) {
  std::string out = "'";
  for (char c : path.string()) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

}  // namespace

void PrepareRunFolder(const fs::path& out, bool overwrite) {
  std::error_code ec;
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec)) throw InputError(out, 0, "output exists and is not a folder");
    if (!overwrite && !fs::is_empty(out, ec)) {
      throw InputError(out, 0, "output folder is not empty (use --overwrite to replace the run)");
    }
  }
  fs::create_directories(out, ec);
  if (ec) throw InputError(out, 0, fmt::format("cannot create folder: {}", ec.message()));
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

void WriteTextFile(const fs::path& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw InputError(path, 0, "cannot open for writing");
  file << text;
  file.close();
  if (!file) throw InputError(path, 0, "write failed");
}

std::string FormatFlightCsv(const VoFlightResult& result) {
  std::ostringstream out;
  out << "# t [s],p_est x y z [m],v_est x y z [m/s],p_true x y z [m],v_true x y z [m/s],"
         "p_ref x y z [m],rpy_est [rad],rpy_true [rad],waypoint,coasting,camera_blackout,"
         "failsafe\n";
  for (const FlightSample& s : result.samples) {
    out << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", ToSeconds(s.t_ns - result.start_ns),
                       Vec(s.p_est), Vec(s.v_est), Vec(s.p_true), Vec(s.v_true), Vec(s.p_ref),
                       Vec(RollPitchYaw(s.R_est)), Vec(RollPitchYaw(s.R_true)), s.waypoint,
                       s.coasting ? 1 : 0, s.camera_blackout ? 1 : 0, s.failsafe ? 1 : 0);
  }
  return out.str();
}

std::string FormatFramesCsv(const std::vector<NavigatorFrame>& frames, Timestamp start_ns) {
  std::ostringstream out;
  out << "# t [s],dropped,vo_status,quality,num_tracks,num_inliers,height [m],"
         "v_vo x y z [m/s],sigma x y z [m/s],kf_status,vo [ms],kf [ms]\n";
  for (const NavigatorFrame& f : frames) {
    out << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", ToSeconds(f.t_ns - start_ns),
                       f.dropped ? 1 : 0, vo::ToString(f.vo_status), f.quality, f.num_tracks,
                       f.num_inliers, f.height_m, Vec(f.v_world_vo), Vec(f.sigma_mps),
                       f.kf_status ? std::string(fusion::ToString(*f.kf_status)) : "none", f.vo_ms,
                       f.kf_ms);
  }
  return out.str();
}

std::string FormatTimingCsv(const VoFlightResult& result) {
  std::ostringstream out;
  out << "# t [s],vo [ms],kf [ms],controller [ms]\n";
  std::size_t k = 0;
  for (const NavigatorFrame& f : result.frames) {
    double controller_ms = 0.0;
    while (k < result.samples.size() && result.samples[k].t_ns <= f.t_ns) {
      controller_ms += result.samples[k++].controller_ms;
    }
    out << fmt::format("{},{},{},{}\n", ToSeconds(f.t_ns - result.start_ns), f.vo_ms, f.kf_ms,
                       controller_ms);
  }
  return out.str();
}

void WriteFlightRun(const fs::path& out, const VoFlightResult& result, const FlightMetrics& metrics,
                    const fs::path& scenario_file) {
  io::TumWriteOptions tum;
  tum.comment = fmt::format("{}: estimated T_world_body (VO + KF + AHRS)", result.scenario);
  io::WriteTumTrajectory(out / "estimate.tum", result.estimate, tum);
  tum.comment = fmt::format("{}: true T_world_body", result.scenario);
  io::WriteTumTrajectory(out / "groundtruth.tum", result.ground_truth, tum);
  WriteTextFile(out / "metrics.json", FlightMetricsJson(metrics));
  WriteTextFile(out / "timing.csv", FormatTimingCsv(result));
  WriteTextFile(out / "flight.csv", FormatFlightCsv(result));
  WriteTextFile(out / "frames.csv", FormatFramesCsv(result.frames, result.start_ns));
  if (!scenario_file.empty()) {
    std::error_code ec;
    fs::copy_file(scenario_file, out / "scenario.yaml", fs::copy_options::overwrite_existing, ec);
    if (ec) throw InputError(scenario_file, 0, fmt::format("cannot copy: {}", ec.message()));
  }
}

FigureRun RunFigureScript(const fs::path& python, const fs::path& script, const fs::path& out) {
  FigureRun run;
  std::error_code ec;
  if (!fs::exists(python, ec)) {
    run.message = fmt::format("no figures: {} not found", python.string());
    return run;
  }
  if (!fs::exists(script, ec)) {
    run.message = fmt::format("no figures: plot script {} not found", script.string());
    return run;
  }
  const fs::path figures = out / "figures";
  fs::create_directories(figures, ec);
  if (ec) throw InputError(figures, 0, fmt::format("cannot create folder: {}", ec.message()));
  const fs::path log = figures / "plot.log";
  const std::string command =
      fmt::format("{} {} {} > {} 2>&1", Quoted(python), Quoted(script), Quoted(out), Quoted(log));
  const int status = std::system(command.c_str());
  if (status != 0) {
    run.message = fmt::format("no figures: the plot script failed (see {})", log.string());
    return run;
  }
  for (const fs::directory_entry& e : fs::directory_iterator(figures, ec)) {
    if (e.path().extension() == ".png") run.figures.push_back(e.path());
  }
  std::sort(run.figures.begin(), run.figures.end());
  run.ran = true;
  run.message = fmt::format("{} figures in {}", run.figures.size(), figures.string());
  return run;
}

}  // namespace mavis::pipelines
