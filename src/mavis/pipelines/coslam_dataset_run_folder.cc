// The run folder of `mavis coslam DATASET` (coslam_dataset.h: WriteCoSlamDatasetRun), the
// metrics as JSON and the terminal summary.

#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mavis/io/tum_trajectory.h"
#include "mavis/pipelines/coslam_dataset.h"
#include "mavis/pipelines/coslam_map_ply.h"
#include "mavis/pipelines/run_folder.h"

namespace mavis::pipelines {
namespace fs = std::filesystem;

namespace {

using Json = nlohmann::ordered_json;

Json ErrorsJson(const SlamTrajectoryErrors& e) {
  Json j;
  j["ok"] = e.ok;
  if (!e.ok) {
    j["reason"] = e.reason;
    return j;
  }
  j["num_poses"] = e.num_poses;
  j["ate_rmse_m"] = e.ate_rmse_m;
  j["ate_percent_of_path"] = e.ate_percent;
  j["ate_rotation_rmse_deg"] = e.ate_rotation_rmse_deg;
  j["scale"] = e.scale;
  j["rpe_translation_rmse_m"] = e.rpe_translation_rmse_m;
  j["rpe_rotation_rmse_deg"] = e.rpe_rotation_rmse_deg;
  return j;
}

std::string HealthCsv(const CoSlamDatasetResult& r) {
  std::ostringstream out;
  out << "# t [s],camera,state,reason,pose_valid,x [m],y [m],z [m],features,mapped,"
         "static_inliers,static_outliers,refound,dynamic,reprojection_rms [px],inter_camera,"
         "group,initialised,static_points,dynamic_points\n";
  for (const CoSlamDatasetStep& s : r.steps) {
    for (std::size_t c = 0; c < s.cameras.size(); ++c) {
      const coslam::CameraResult& cr = s.cameras[c];
      const coslam::CameraHealth& h = cr.health;
      const Eigen::Vector3d p = cr.T_world_cam.translation();
      out << fmt::format(
          "{:.6f},{},{},{},{},{:.5f},{:.5f},{:.5f},{},{},{},{},{},{},{:.4f},{},{},{},{},{}\n",
          ToSeconds(s.t_ns - r.start_ns), c, coslam::ToString(cr.state),
          CsvField(cr.reason.empty() && !s.initialised ? s.reason : cr.reason),
          cr.pose_valid ? 1 : 0, p.x(), p.y(), p.z(), h.num_features, h.num_mapped,
          h.num_static_inliers, h.num_static_outliers, h.num_refound, h.num_dynamic,
          h.reprojection_rms_px, h.inter_camera_pose ? 1 : 0, cr.group_id, s.initialised ? 1 : 0,
          s.map.num_static, s.map.num_dynamic);
    }
  }
  return out.str();
}

std::string TimingCsv(const CoSlamDatasetResult& r) {
  std::ostringstream out;
  out << "# t [s],front_end_ms,initialise_ms,pose_ms,classify_ms,grouping_ms,mapping_ms,ba_ms,"
         "target_ms,total_ms\n";
  for (const CoSlamDatasetStep& s : r.steps) {
    const coslam::CoSlamTimings& t = s.timings;
    out << fmt::format("{:.6f},{:.2f},{:.2f},{:.2f},{:.2f},{:.3f},{:.2f},{:.2f},{:.3f},{:.2f}\n",
                       ToSeconds(s.t_ns - r.start_ns), t.front_end_ms, t.initialise_ms, t.pose_ms,
                       t.classify_ms, t.grouping_ms, t.mapping_ms, t.ba_ms, t.target_ms,
                       t.total_ms);
  }
  return out.str();
}

std::string RigCsv(const CoSlamDatasetResult& r) {
  std::ostringstream out;
  out << "# t [s],camera_a,camera_b,calibrated [m],estimated [m],scale\n";
  for (const RigPairMetrics& p : r.metrics.rig_pairs) {
    std::size_t i = 0;
    for (const CoSlamDatasetStep& s : r.steps) {
      if (!s.cameras[p.camera_a].pose_valid || !s.cameras[p.camera_b].pose_valid) continue;
      if (i >= p.distance_m.size()) break;
      out << fmt::format("{:.6f},{},{},{:.5f},{:.5f},{:.5f}\n", ToSeconds(s.t_ns - r.start_ns),
                         p.camera_a, p.camera_b, p.calibrated_m, p.distance_m[i], p.scale);
      ++i;
    }
  }
  return out.str();
}

}  // namespace

std::string CoSlamDatasetMetricsJson(const CoSlamDatasetResult& r) {
  const CoSlamDatasetMetrics& m = r.metrics;
  Json j;
  j["dataset"] = r.dataset.string();
  j["num_cameras"] = m.num_cameras;
  j["num_steps"] = m.num_steps;
  j["duration_s"] = r.steps.empty() ? 0.0 : ToSeconds(r.steps.back().t_ns - r.start_ns);
  j["dropped_frames"] = m.dropped_frames;
  j["sync_max_offset_s"] = m.sync_max_offset_s;
  j["initialised"] = m.initialised;
  j["init_s"] = m.init_s;
  j["metric_map"] = m.metric_map;
  if (m.markers.used) {
    Json jm;
    Json det = Json::object();
    for (const auto& [id, count] : m.markers.detections) det[std::to_string(id)] = count;
    jm["detections"] = det;
    jm["solved"] = m.markers.result.ok;
    jm["applied"] = m.markers.applied;
    if (!m.markers.result.ok) jm["reason"] = m.markers.result.reason;
    jm["num_markers"] = m.markers.result.num_markers;
    jm["num_corners"] = m.markers.result.num_corners;
    jm["corner_rms_m"] = m.markers.result.rms_m;
    jm["scale"] = m.markers.result.S_world_map.scale();
    j["markers"] = jm;
  }
  if (!m.init_reason.empty()) j["last_init_reason"] = m.init_reason;
  j["has_ground_truth"] = m.has_ground_truth;
  Json cams = Json::array();
  for (std::size_t c = 0; c < m.cameras.size(); ++c) {
    const CoSlamCameraMetrics& cm = m.cameras[c];
    Json jc;
    jc["label"] = cm.label;
    jc["start_pose"] = r.cameras[c].start_pose_source;
    jc["num_pose_steps"] = cm.num_pose_steps;
    jc["tracked_share"] =
        cm.num_steps > 0 ? static_cast<double>(cm.num_pose_steps) / cm.num_steps : 0.0;
    jc["states"] = cm.states;
    jc["first_pose_s"] = cm.first_pose_s;
    if (!cm.last_reason.empty()) jc["last_reason"] = cm.last_reason;
    jc["mean_static_inliers"] = cm.mean_static_inliers;
    jc["mean_reprojection_rms_px"] = cm.mean_reprojection_rms_px;
    if (m.has_ground_truth) {
      jc["path_length_m"] = cm.path_length_m;
      jc["metric"] = ErrorsJson(cm.metric);
      jc["sim3"] = ErrorsJson(cm.sim3);
    }
    cams.push_back(jc);
  }
  j["cameras"] = cams;
  Json rig = Json::array();
  for (const RigPairMetrics& p : m.rig_pairs) {
    rig.push_back({{"camera_a", p.camera_a},
                   {"camera_b", p.camera_b},
                   {"calibrated_m", p.calibrated_m},
                   {"num_steps", p.num_steps},
                   {"scale", p.scale},
                   {"mean_m", p.mean_m},
                   {"rms_error_m", p.rms_error_m},
                   {"max_abs_error_m", p.max_abs_error_m},
                   {"relative_rotation_rms_deg", p.relative_rotation_rms_deg}});
  }
  j["rig_pairs"] = rig;
  Json depths = Json::array();
  for (const DepthStats& d : m.depths) {
    depths.push_back({{"camera", d.camera},
                      {"num_points", d.num_points},
                      {"num_behind", d.num_behind},
                      {"p10_m", d.p10_m},
                      {"median_m", d.median_m},
                      {"p90_m", d.p90_m}});
  }
  j["static_point_depths"] = depths;
  j["map"] = {{"static", m.final_static},
              {"dynamic", m.final_dynamic},
              {"uncertain", m.final_uncertain},
              {"dynamic_observations", m.num_dynamic_observations}};
  Json timings;
  for (const auto& [name, s] : m.timings) {
    timings[name] = {{"median_ms", s.median_ms},
                     {"p90_ms", s.p90_ms},
                     {"max_ms", s.max_ms},
                     {"mean_ms", s.mean_ms}};
  }
  j["timings"] = timings;
  j["wall_time_s"] = m.wall_time_s;
  j["steps_per_s"] = m.steps_per_s;
  j["notes"] = r.notes;
  return j.dump(2) + "\n";
}

std::string FormatCoSlamDatasetSummary(const CoSlamDatasetResult& r) {
  const CoSlamDatasetMetrics& m = r.metrics;
  std::ostringstream out;
  out << fmt::format("coslam on {}: {} cameras, {} steps ({:.1f} s), {:.1f} steps/s\n",
                     r.dataset.string(), m.num_cameras, m.num_steps,
                     r.steps.empty() ? 0.0 : ToSeconds(r.steps.back().t_ns - r.start_ns),
                     m.steps_per_s);
  int dropped = 0;
  for (const int d : m.dropped_frames) dropped += d;
  out << fmt::format("  synchronised     dropped frames {} (per camera {}), max offset {:.2f} ms\n",
                     dropped, fmt::join(m.dropped_frames, "/"), m.sync_max_offset_s * 1e3);
  if (m.initialised) {
    out << fmt::format("  map              initialised at {:.2f} s, {}; {} static, {} dynamic\n",
                       m.init_s,
                       m.markers.applied ? "metric (markers)"
                       : m.metric_map    ? "metric (known start poses)"
                                         : "up to scale",
                       m.final_static, m.final_dynamic);
  } else {
    out << fmt::format("  map              NOT initialised: {}\n", m.init_reason);
  }
  if (m.markers.used) {
    std::vector<std::string> seen;
    for (const auto& [id, count] : m.markers.detections)
      seen.push_back(fmt::format("{}: {}", id, count));
    out << fmt::format(
        "  markers          images per id {{{}}}; {}\n", fmt::join(seen, ", "),
        m.markers.result.ok
            ? fmt::format("world frame from {} markers ({} corners), scale {:.4f}, "
                          "corner RMS {:.4f} m",
                          m.markers.result.num_markers, m.markers.result.num_corners,
                          m.markers.result.S_world_map.scale(), m.markers.result.rms_m)
            : "no world frame: " + m.markers.result.reason);
  }
  for (std::size_t c = 0; c < m.cameras.size(); ++c) {
    const CoSlamCameraMetrics& cm = m.cameras[c];
    std::string ate;
    if (m.has_ground_truth) {
      ate = cm.metric.ok ? fmt::format(", ATE metric {:.3f} m", cm.metric.ate_rmse_m)
                         : ", ATE metric -";
      ate += cm.sim3.ok ? fmt::format(", Sim3 {:.3f} m ({:.2f}% of {:.2f} m)", cm.sim3.ate_rmse_m,
                                      cm.sim3.ate_percent, cm.path_length_m)
                        : fmt::format(", Sim3 - ({})", cm.sim3.reason);
    }
    out << fmt::format("  camera {} {:10s} pose on {}/{} steps, {:.0f} inliers, {:.2f} px{}\n", c,
                       cm.label, cm.num_pose_steps, cm.num_steps, cm.mean_static_inliers,
                       cm.mean_reprojection_rms_px, ate);
    if (cm.num_pose_steps < cm.num_steps && !cm.last_reason.empty()) {
      out << fmt::format("    last reason without a pose: {}\n", cm.last_reason);
    }
  }
  for (const RigPairMetrics& p : m.rig_pairs) {
    out << fmt::format(
        "  rig {}-{}          calibrated {:.4f} m, estimated {:.4f} m mean (scale {:.3f}), "
        "RMS error {:.4f} m, max {:.4f} m over {} steps, rotation {:.2f} deg RMS\n",
        p.camera_a, p.camera_b, p.calibrated_m, p.mean_m, p.scale, p.rms_error_m, p.max_abs_error_m,
        p.num_steps, p.relative_rotation_rms_deg);
  }
  for (const DepthStats& d : m.depths) {
    out << fmt::format(
        "  depths camera {}   {} static points in front ({} behind): p10 {:.2f}, median {:.2f}, "
        "p90 {:.2f} m\n",
        d.camera, d.num_points, d.num_behind, d.p10_m, d.median_m, d.p90_m);
  }
  const auto it = m.timings.find("total");
  if (it != m.timings.end()) {
    out << fmt::format("  step time        median {:.1f} ms, p90 {:.1f} ms\n", it->second.median_ms,
                       it->second.p90_ms);
  }
  return out.str();
}

void WriteCoSlamDatasetRun(const fs::path& out, const CoSlamDatasetResult& r) {
  std::string cameras = "# index, camera, start pose\n";
  for (std::size_t c = 0; c < r.cameras.size(); ++c) {
    const CoSlamDatasetCamera& cam = r.cameras[c];
    cameras += fmt::format("{},{},{}\n", c, cam.ref.Label(), CsvField(cam.start_pose_source));
    WriteTextFile(out / fmt::format("cam{}_estimate.tum", c),
                  io::FormatTumTrajectory(cam.estimate));
    if (!cam.ground_truth.empty()) {
      WriteTextFile(out / fmt::format("cam{}_groundtruth.tum", c),
                    io::FormatTumTrajectory(cam.ground_truth));
    }
  }
  WriteTextFile(out / "cameras.txt", cameras);
  WriteTextFile(out / "health.csv", HealthCsv(r));
  WriteTextFile(out / "timing.csv", TimingCsv(r));
  if (!r.metrics.rig_pairs.empty()) WriteTextFile(out / "rig.csv", RigCsv(r));
  WriteTextFile(out / "map.ply", FormatCoSlamMapPly(r.map, r.dynamic_points));
  std::string events;
  for (const std::string& e : r.events) events += e + "\n";
  for (const std::string& n : r.notes) events += "note: " + n + "\n";
  WriteTextFile(out / "events.txt", events);
  WriteTextFile(out / "metrics.json", CoSlamDatasetMetricsJson(r));
}

}  // namespace mavis::pipelines
