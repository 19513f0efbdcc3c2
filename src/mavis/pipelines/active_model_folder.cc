// The run folder of `mavis model` (active_model.h).

#include <filesystem>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mavis/io/ply.h"
#include "mavis/pipelines/active_model.h"
#include "mavis/pipelines/internal/capture_reconstruction.h"
#include "mavis/pipelines/run_folder.h"

namespace mavis::pipelines {
namespace {

// One vertex triple per face so that each face carries its own colour.
TriangleMesh CoverageMesh(const TriangleMesh& surface, const std::vector<nbv::FaceState>& states) {
  static const Rgb8 kColours[] = {Rgb8(214, 39, 40), Rgb8(255, 159, 28), Rgb8(44, 160, 44)};
  TriangleMesh mesh;
  for (std::size_t f = 0; f < surface.triangles.size() && f < states.size(); ++f) {
    const int base = static_cast<int>(mesh.vertices.size());
    for (int k = 0; k < 3; ++k) {
      mesh.vertices.push_back(surface.vertices[surface.triangles[f][k]]);
      mesh.colors.push_back(kColours[static_cast<int>(states[f])]);
    }
    mesh.triangles.emplace_back(base, base + 1, base + 2);
  }
  return mesh;
}

std::string PlanCsv(const nbv::NbvPlan& plan) {
  std::ostringstream out;
  out << "x_m,y_m,z_m,axis_x,axis_y,axis_z,plane,plane_z_m,gain_m2,overlap\n";
  for (const nbv::PlannedView& v : plan.views) {
    const Eigen::Vector3d p = v.T_world_cam.translation();
    const Eigen::Vector3d a = v.T_world_cam.rotation() * Eigen::Vector3d::UnitZ();
    out << fmt::format("{:.4f},{:.4f},{:.4f},{:.5f},{:.5f},{:.5f},{},{:.3f},{:.4f},{:.3f}\n", p.x(),
                       p.y(), p.z(), a.x(), a.y(), a.z(), v.plane_index, v.plane_z_m, v.gain_m2,
                       v.overlap);
  }
  return out.str();
}

}  // namespace

std::string FormatActiveModelMetricsJson(const ActiveModelResult& result) {
  nlohmann::json j;
  j["num_images"] = result.T_world_cams.size();
  j["flight_length_m"] = result.flight_length_m;
  j["min_distance_to_scene_m"] = result.min_distance_to_scene_m;
  j["stop_reason"] = result.stop_reason;
  j["wall_s"] = result.wall_s;
  j["camera_path"] = result.camera_path;
  j["flight_duration_s"] = result.flight_duration_s;
  j["observable_fraction_of_ground_truth"] = result.observable_fraction;
  for (const ActiveIteration& it : result.iterations) {
    nlohmann::json k;
    k["index"] = it.index;
    k["num_images"] = it.num_images;
    k["num_new_views"] = it.num_new_views;
    k["num_registered"] = it.num_registered;
    k["num_sparse_points"] = it.num_sparse_points;
    k["num_surface_faces"] = it.num_surface_faces;
    k["coverage"] = {{"reconstructed", it.coverage.reconstructed_fraction()},
                     {"weak", it.coverage.weak_fraction()},
                     {"unseen", it.coverage.unseen_fraction()},
                     {"area_m2", it.coverage.total_area_m2}};
    const eval::ModelAccuracy& a = it.accuracy;
    k["accuracy"] = {{"tau_m", a.tau_m},
                     {"mean_m", a.mean_m},
                     {"rms_m", a.rms_m},
                     {"median_m", a.median_m},
                     {"completeness_tau", a.completeness_tau},
                     {"completeness_2tau", a.completeness_2tau}};
    k["observable_completeness_tau"] = it.observable.completeness_tau;
    k["observable_completeness_2tau"] = it.observable.completeness_2tau;
    k["reused_depth_maps"] = it.num_reused_depth_maps;
    k["plan"] = {{"status", nbv::PlanStatusName(it.plan.status)},
                 {"message", it.plan.message},
                 {"views", it.plan.views.size()},
                 {"candidates", it.plan.num_candidates},
                 {"path_length_m", it.plan.path_length_m},
                 {"expected_gain_m2", it.plan.expected_gain_m2}};
    k["flight"] = {{"captured", it.flight.num_captured},
                   {"missed", it.flight.num_missed},
                   {"flight_s", it.flight.flight_s},
                   {"tracking_rms_m", it.flight.tracking_rms_m},
                   {"tracking_max_m", it.flight.tracking_max_m},
                   {"max_capture_error_m", it.flight.max_capture_error_m},
                   {"final_drift_m", it.flight.final_drift_m},
                   {"status", it.flight.status}};
    k["seconds"] = {{"render", it.flight.render_s},
                    {"reconstruction", it.recon_s},
                    {"mvs", it.mvs_s},
                    {"coverage", it.coverage_s},
                    {"planning", it.plan_s},
                    {"planning_cpu", it.plan_cpu_s}};
    j["iterations"].push_back(k);
  }
  return j.dump(2) + "\n";
}

void WriteActiveModelRun(const std::filesystem::path& out, const ActiveModelResult& result) {
  std::filesystem::create_directories(out);
  std::ostringstream table;
  table << "iteration,images,new_views,faces,reconstructed,weak,unseen,mean_m,rms_m,"
           "completeness_tau,completeness_2tau,observable_completeness_tau,"
           "observable_completeness_2tau,recon_s,mvs_s,coverage_s,plan_s,render_s\n";
  for (const ActiveIteration& it : result.iterations) {
    const std::filesystem::path dir = out / fmt::format("iter_{}", it.index);
    std::filesystem::create_directories(dir);
    if (!it.surface.triangles.empty()) {
      io::WritePly(dir / "model.ply", it.surface);
      io::WritePly(dir / "coverage.ply", CoverageMesh(it.surface, it.face_states));
    }
    if (!it.plan.views.empty()) WriteTextFile(dir / "plan.csv", PlanCsv(it.plan));
    table << fmt::format(
        "{},{},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.2f},{:.2f},"
        "{:.2f},{:.3f},{:.2f}\n",
        it.index, it.num_images, it.num_new_views, it.num_surface_faces,
        it.coverage.reconstructed_fraction(), it.coverage.weak_fraction(),
        it.coverage.unseen_fraction(), it.accuracy.mean_m, it.accuracy.rms_m,
        it.accuracy.completeness_tau, it.accuracy.completeness_2tau, it.observable.completeness_tau,
        it.observable.completeness_2tau, it.recon_s, it.mvs_s, it.coverage_s, it.plan_s,
        it.flight.render_s);
  }
  WriteTextFile(out / "iterations.csv", table.str());
  internal::WriteCapturePoses(out / "poses.tum", result.T_world_cams);
  std::ostringstream path;
  path << "x_m,y_m,z_m\n";
  for (const Eigen::Vector3d& p : result.flight_path_world) {
    path << fmt::format("{:.4f},{:.4f},{:.4f}\n", p.x(), p.y(), p.z());
  }
  WriteTextFile(out / "flight_path.csv", path.str());
  io::WritePly(out / "ground_truth.ply", result.ground_truth);
  io::WritePly(out / "ground_truth_observable.ply", result.observable_ground_truth);
  WriteTextFile(out / "metrics.json", FormatActiveModelMetricsJson(result));
}

}  // namespace mavis::pipelines
