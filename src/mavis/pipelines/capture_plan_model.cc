#include "mavis/pipelines/capture_plan_model.h"

#include <chrono>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "mavis/base/errors.h"
#include "mavis/io/ply.h"
#include "mavis/pipelines/internal/capture_reconstruction.h"
#include "mavis/pipelines/internal/structure_studio.h"
#include "mavis/pipelines/run_folder.h"

namespace mavis::pipelines {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

CapturePlanModelResult FlyAndReconstruct(const ActiveModelOptions& options,
                                         internal::StructureStudio* studio, const std::string& name,
                                         const std::vector<SE3d>& T_world_cams,
                                         Clock::time_point start) {
  if (T_world_cams.size() < 3) {
    throw InvalidOptions(fmt::format("invalid option: the plan '{}' has {} views, need >= 3", name,
                                     T_world_cams.size()));
  }
  CapturePlanModelResult result;
  result.name = name;
  result.T_world_cams = T_world_cams;
  result.observable_fraction = studio->observable_fraction();
  std::vector<Eigen::Vector3d> path;
  for (const SE3d& T : T_world_cams) path.push_back(T.translation());
  for (std::size_t i = 1; i < path.size(); ++i)
    result.path_length_m += (path[i] - path[i - 1]).norm();
  result.min_distance_to_scene_m = studio->MinDistanceToScene(path);

  internal::CaptureState state;
  auto t = Clock::now();
  for (const SE3d& T : T_world_cams) {
    state.images.push_back(studio->Render(T));
    state.T_world_cams.push_back(T);
  }
  result.render_s = SecondsSince(t);
  spdlog::info("model: {}: reconstructing {} images", name, T_world_cams.size());
  t = Clock::now();
  const internal::CaptureReconstructionOptions recon_options =
      internal::ReconstructionOptionsOf(options, /*reuse_depth_maps=*/false);
  internal::CaptureReconstruction rec = internal::ReconstructCapture(recon_options, &state);
  result.recon_s = SecondsSince(t);
  result.mvs_s = rec.mvs_s;
  if (!rec.failure.empty()) {
    result.failure = rec.failure;
    result.wall_s = SecondsSince(start);
    return result;
  }
  result.num_registered = rec.model.NumRegistered();
  result.num_sparse_points = static_cast<int>(rec.model.points.size());
  result.surface = std::move(rec.dense.surface);
  const internal::ModelEvaluation evaluation = studio->Evaluate(result.surface);
  result.accuracy = evaluation.accuracy;
  result.observable = evaluation.observable;
  result.wall_s = SecondsSince(start);
  return result;
}

}  // namespace

CapturePlanModelResult RunCapturePlanModel(const ActiveModelOptions& options,
                                           const std::string& name,
                                           const std::vector<SE3d>& T_world_cams) {
  options.Check();
  const auto start = Clock::now();
  internal::StructureStudio studio(options.scene_seed, options.texel_scale, options.camera,
                                   options.tau_m);
  return FlyAndReconstruct(options, &studio, name, T_world_cams, start);
}

CapturePlanModelResult RunBaselineModel(const ActiveModelOptions& options,
                                        nbv::BaselinePlanKind kind,
                                        nbv::BaselinePlanOptions layout) {
  options.Check();
  const auto start = Clock::now();
  internal::StructureStudio studio(options.scene_seed, options.texel_scale, options.camera,
                                   options.tau_m);
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : studio.ground_truth().vertices) box.extend(v);
  layout.box_min = box.min();
  layout.box_max = box.max();
  const nbv::BaselinePlan plan = nbv::MakeBaselinePlan(kind, layout);
  return FlyAndReconstruct(options, &studio, nbv::BaselinePlanName(kind), plan.T_world_cams, start);
}

std::string FormatCapturePlanMetricsJson(const CapturePlanModelResult& r) {
  nlohmann::json j;
  j["plan"] = r.name;
  j["num_images"] = r.T_world_cams.size();
  j["num_registered"] = r.num_registered;
  j["num_sparse_points"] = r.num_sparse_points;
  j["path_length_m"] = r.path_length_m;
  j["min_distance_to_scene_m"] = r.min_distance_to_scene_m;
  j["failure"] = r.failure;
  j["observable_fraction_of_ground_truth"] = r.observable_fraction;
  j["accuracy"] = {{"tau_m", r.accuracy.tau_m},
                   {"mean_m", r.accuracy.mean_m},
                   {"rms_m", r.accuracy.rms_m},
                   {"median_m", r.accuracy.median_m},
                   {"completeness_tau", r.accuracy.completeness_tau},
                   {"completeness_2tau", r.accuracy.completeness_2tau}};
  j["observable_completeness_tau"] = r.observable.completeness_tau;
  j["observable_completeness_2tau"] = r.observable.completeness_2tau;
  j["seconds"] = {
      {"render", r.render_s}, {"reconstruction", r.recon_s}, {"mvs", r.mvs_s}, {"wall", r.wall_s}};
  return j.dump(2) + "\n";
}

void WriteCapturePlanModelRun(const std::filesystem::path& out,
                              const CapturePlanModelResult& result) {
  std::filesystem::create_directories(out);
  if (!result.surface.triangles.empty()) io::WritePly(out / "model.ply", result.surface);
  internal::WriteCapturePoses(out / "poses.tum", result.T_world_cams);
  WriteTextFile(out / "metrics.json", FormatCapturePlanMetricsJson(result));
}

}  // namespace mavis::pipelines
