// The run folder of `mavis slam` (slam_run.h: WriteSlamRun) and the metrics as JSON and text.

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mavis/base/errors.h"
#include "mavis/io/ply.h"
#include "mavis/io/tum_trajectory.h"
#include "mavis/pipelines/run_folder.h"
#include "mavis/pipelines/slam_run.h"

namespace mavis::pipelines {
namespace fs = std::filesystem;

namespace {

using Json = nlohmann::ordered_json;

Rgb8 Colour(double x) {  // x in [0, 1]: blue, cyan, green, yellow, red
  x = std::clamp(x, 0.0, 1.0);
  const auto channel = [x](double centre) {
    return static_cast<std::uint8_t>(
        std::lround(255.0 * std::clamp(1.5 - std::abs(4.0 * x - centre), 0.0, 1.0)));
  };
  return Rgb8(channel(3.0), channel(2.0), channel(1.0));
}

double Sigma(const Eigen::Matrix3d& covariance) {
  const double trace = covariance.trace();
  return trace > 0.0 && std::isfinite(trace) ? std::sqrt(trace / 3.0) : 0.0;
}

std::string FormatHealthCsv(const SlamRunResult& r) {
  std::string out =
      "# t [s],state,reason,tracks,mapped,inliers,track_ratio,reprojection_rms [px],keyframes,"
      "points,keyframe,pose_valid,black\n";
  for (std::size_t i = 0; i < r.frames.size(); ++i) {
    const slam::FrameResult& f = r.frames[i];
    const slam::FrameHealth& h = f.health;
    out += fmt::format("{:.6f},{},{},{},{},{},{:.4f},{:.4f},{},{},{},{},{}\n",
                       ToSeconds(f.t_ns - r.start_ns), slam::ToString(f.state), CsvField(f.reason),
                       h.num_tracks, h.num_mapped_tracks, h.num_inliers, h.track_ratio,
                       h.reprojection_rms_px, h.num_keyframes, h.num_map_points,
                       f.is_keyframe ? 1 : 0, f.pose_valid ? 1 : 0, r.black[i] ? 1 : 0);
  }
  return out;
}

std::string FormatTimingsCsv(const SlamRunResult& r) {
  std::string out =
      "# t [s],undistort [ms],klt [ms],pose [ms],keyframe [ms],initialise [ms],relocalise [ms],"
      "total [ms],refind [ms]\n";
  for (const slam::FrameResult& f : r.frames) {
    const slam::StageTimings& s = f.timings;
    out += fmt::format("{:.6f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n",
                       ToSeconds(f.t_ns - r.start_ns), s.undistort_ms, s.klt_ms, s.pose_ms,
                       s.keyframe_ms, s.initialise_ms, s.relocalise_ms, s.total_ms, s.refind_ms);
  }
  return out;
}

PointCloud MapCloud(const SlamRunResult& r, MapColouring colouring) {
  PointCloud cloud;
  PointField first_seen{"first_seen_s", {}}, sigma{"sigma", {}}, observations{"observations", {}},
      grey{"grey", {}};
  float t_min = std::numeric_limits<float>::max(), t_max = -t_min;
  std::vector<double> sigmas;
  for (const slam::MapPointInfo& p : r.map_points) {
    if (!p.point_map.allFinite()) continue;
    cloud.points.push_back(p.point_map);
    const auto t_s = static_cast<float>(ToSeconds(p.first_seen_ns - r.start_ns));
    t_min = std::min(t_min, t_s);
    t_max = std::max(t_max, t_s);
    first_seen.values.push_back(t_s);
    sigmas.push_back(Sigma(p.covariance));
    sigma.values.push_back(static_cast<float>(sigmas.back()));
    observations.values.push_back(static_cast<float>(p.num_observations));
    grey.values.push_back(static_cast<float>(p.grey));
  }
  // Uncertainty on a log scale between the 5th and 95th percentiles.
  std::vector<double> sorted = sigmas;
  std::sort(sorted.begin(), sorted.end());
  const auto percentile = [&](double q) {
    return sorted.empty()
               ? 1.0
               : sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))];
  };
  const double lo = std::log(std::max(percentile(0.05), 1e-12));
  const double hi = std::log(std::max(percentile(0.95), 1e-12));
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    double x = 0.0;
    if (colouring == MapColouring::kAge) {
      x = t_max > t_min ? (first_seen.values[i] - t_min) / (t_max - t_min) : 0.0;
    } else {
      // Green (0.5) for the surest points to red (1.0) for the least sure.
      x = hi > lo ? 0.5 + 0.5 * (std::log(std::max(sigmas[i], 1e-12)) - lo) / (hi - lo) : 0.5;
    }
    cloud.colors.push_back(Colour(x));
  }
  cloud.fields = {first_seen, sigma, observations, grey};
  return cloud;
}

Json StageJson(const StageStats& s) {
  return Json{{"median_ms", s.median_ms},
              {"p90_ms", s.p90_ms},
              {"mean_ms", s.mean_ms},
              {"max_ms", s.max_ms}};
}

Json ErrorsJson(const SlamTrajectoryErrors& e) {
  if (!e.ok) return Json{{"ok", false}, {"reason", e.reason}, {"num_poses", e.num_poses}};
  const Eigen::Quaterniond& q = e.S_world_map.rotation().quaternion();
  const Eigen::Vector3d& t = e.S_world_map.translation();
  return Json{{"ok", true},
              {"num_poses", e.num_poses},
              {"ate_sim3_rmse_m", e.ate_rmse_m},
              {"path_length_m", e.path_length_m},
              {"ate_percent_of_path", e.ate_percent},
              {"ate_rotation_rmse_deg", e.ate_rotation_rmse_deg},
              {"rpe_translation_rmse_m", e.rpe_translation_rmse_m},
              {"rpe_rotation_rmse_deg", e.rpe_rotation_rmse_deg},
              {"S_world_map",
               {{"scale", e.scale},
                {"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                {"translation", {t.x(), t.y(), t.z()}}}}};
}

}  // namespace

MapColouring ParseMapColouring(const std::string& name) {
  if (name == "age") return MapColouring::kAge;
  if (name == "uncertainty") return MapColouring::kUncertainty;
  throw InvalidOptions(
      fmt::format("invalid option: map colouring '{}', expected age or uncertainty", name));
}

std::string SlamMetricsJson(const SlamRunResult& r) {
  const SlamRunMetrics& m = r.metrics;
  Json j{{"dataset", r.dataset.string()},
         {"format", ToString(r.format)},
         {"camera", r.camera},
         {"mapping_thread", r.mapping_thread},
         {"frames", m.num_frames},
         {"black_frames", m.num_black_frames},
         {"duration_s", m.duration_s},
         {"states", m.states},
         {"pose_frames", m.num_pose_frames},
         {"initialised", m.initialised},
         {"init_s", m.init_s},
         {"tracked_to_end", m.tracked_to_end},
         {"lost_frames", m.num_lost_frames},
         {"relocalisations", m.num_relocalisations},
         {"maps", m.num_maps},
         {"last_map_start_s", m.last_map_start_s},
         {"last_reason", m.last_reason},
         {"keyframes", m.num_keyframes},
         {"map_points", m.num_map_points},
         {"mean_inliers", m.mean_health_inliers},
         {"mean_reprojection_rms_px", m.mean_reprojection_rms_px},
         {"has_ground_truth", m.has_ground_truth}};
  if (m.has_ground_truth) {
    j["ground_truth"] = r.ground_truth_source;
    j["path_length_m"] = m.path_length_m;
    j["motion_start_s"] = m.motion_start_s;
    j["init_after_motion_s"] = m.init_after_motion_s;
    j["frame_errors"] = ErrorsJson(m.frames);
    j["keyframe_errors"] = ErrorsJson(m.keyframes);
  }
  Json blackouts = Json::array();
  for (const BlackoutRecovery& b : m.blackouts) {
    blackouts.push_back(Json{{"start_s", b.window.start_s},
                             {"duration_s", b.window.duration_s},
                             {"lost", b.lost},
                             {"recovered", b.recovered},
                             {"relocalised", b.relocalised},
                             {"recovery_s", b.recovery_s}});
  }
  j["blackouts"] = blackouts;
  Json timings = Json::object();
  for (const auto& [name, s] : m.timings) timings[name] = StageJson(s);
  j["timings"] = timings;
  j["wall_time_s"] = m.wall_time_s;
  j["frames_per_s"] = m.frames_per_s;
  j["flush_s"] = m.flush_s;
  j["notes"] = r.notes;
  return j.dump(2) + "\n";
}

std::string FormatSlamSummary(const SlamRunResult& r) {
  const SlamRunMetrics& m = r.metrics;
  std::string s = fmt::format("slam on {} ({} {}, {} frames, {:.1f} s, {}):\n", r.dataset.string(),
                              ToString(r.format), r.camera, m.num_frames, m.duration_s,
                              r.mapping_thread ? "mapping thread" : "single thread");
  std::string states;
  for (const auto& [name, count] : m.states) {
    states += fmt::format("{}{} {}", states.empty() ? "" : ", ", name, count);
  }
  s += fmt::format("  states           {}\n", states);
  if (!m.initialised) {
    s += fmt::format("  NOT INITIALISED  {}\n",
                     m.last_reason.empty() ? "no reason given" : m.last_reason);
  } else {
    s += fmt::format("  initialised      at {:.2f} s", m.init_s);
    if (m.init_after_motion_s > -1e9 && m.motion_start_s >= 0.0) {
      s += fmt::format(" ({:.2f} s after the camera started moving; target <= 2 s)",
                       m.init_after_motion_s);
    }
    s += "\n";
    s += fmt::format("  map              {} keyframes, {} points\n", m.num_keyframes,
                     m.num_map_points);
    if (!m.tracked_to_end) {
      s += fmt::format("  last frame       no pose: {}\n", r.frames.back().reason);
    }
  }
  if (m.has_ground_truth) {
    s += fmt::format("  true path        {:.2f} m\n", m.path_length_m);
    if (m.frames.ok) {
      s += fmt::format(
          "  ATE (Sim3)       {:.4f} m = {:.2f} % of the {:.2f} m tracked, scale {:.4f}, {} "
          "poses\n",
          m.frames.ate_rmse_m, m.frames.ate_percent, m.frames.path_length_m, m.frames.scale,
          m.frames.num_poses);
      s += fmt::format("  RPE              {:.4f} m, {:.3f} deg per pair\n",
                       m.frames.rpe_translation_rmse_m, m.frames.rpe_rotation_rmse_deg);
    } else {
      s += fmt::format("  ATE              not computed: {}\n", m.frames.reason);
    }
    if (m.keyframes.ok) {
      s += fmt::format("  keyframe ATE     {:.4f} m = {:.2f} % of the path\n",
                       m.keyframes.ate_rmse_m, m.keyframes.ate_percent);
    }
  }
  for (const BlackoutRecovery& b : m.blackouts) {
    s += fmt::format("  blackout {:.1f}+{:.1f} s ", b.window.start_s, b.window.duration_s);
    if (b.recovered) {
      s += fmt::format("{} {:.2f} s after the images returned (target <= 1 s)\n",
                       b.relocalised ? "relocalised" : "tracked again", b.recovery_s);
    } else {
      s += fmt::format("NOT recovered{}\n", b.lost ? " (lost)" : "");
    }
  }
  if (const auto it = m.timings.find("total"); it != m.timings.end()) {
    s += fmt::format(
        "  per frame        median {:.2f} ms, p90 {:.2f} ms, max {:.1f} ms; {:.1f} frames/s with "
        "image reading\n",
        it->second.median_ms, it->second.p90_ms, it->second.max_ms, m.frames_per_s);
  }
  return s;
}

void WriteSlamRun(const fs::path& out, const SlamRunResult& r, MapColouring colouring) {
  const std::string source = r.dataset.string() + " " + r.camera;
  io::TumWriteOptions tum;
  tum.comment = source + ": T_map_cam of every frame with a pose (mavis slam; map frame, no scale)";
  io::WriteTumTrajectory(out / "frames.tum", r.frame_trajectory, tum);
  tum.comment = source + ": T_map_cam of the keyframes at the end (mavis slam; map frame)";
  io::WriteTumTrajectory(out / "keyframes.tum", r.keyframe_trajectory, tum);
  if (!r.ground_truth.empty()) {
    tum.comment = source + ": true T_world_cam at the frame stamps (" + r.ground_truth_source + ")";
    io::WriteTumTrajectory(out / "groundtruth.tum", r.ground_truth, tum);
  }
  io::PlyWriteOptions ply;
  ply.comments = {"mavis slam map points in the map frame (no metric scale)",
                  colouring == MapColouring::kAge
                      ? "colour: when first seen, blue oldest to red newest"
                      : "colour: uncertainty, green surest to red least sure",
                  "first_seen_s: seconds after the first image; sigma: sqrt(trace(cov)/3)"};
  io::WritePly(out / "map.ply", MapCloud(r, colouring), ply);
  WriteTextFile(out / "health.csv", FormatHealthCsv(r));
  WriteTextFile(out / "timings.csv", FormatTimingsCsv(r));
  WriteTextFile(out / "metrics.json", SlamMetricsJson(r));
}

}  // namespace mavis::pipelines
