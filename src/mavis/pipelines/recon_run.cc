#include "mavis/pipelines/recon_run.h"

#include <chrono>
#include <map>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "mavis/base/errors.h"
#include "mavis/io/colmap_text_model.h"
#include "mavis/io/ply.h"
#include "mavis/pipelines/run_folder.h"

namespace mavis::pipelines {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

class StageClock {
 public:
  explicit StageClock(std::vector<StageTiming>* timings) : timings_(timings) {}
  void Done(const std::string& stage) {
    const auto now = Clock::now();
    timings_->push_back({stage, std::chrono::duration<double>(now - last_).count()});
    last_ = now;
  }
  void Total() {
    timings_->push_back({"total", std::chrono::duration<double>(Clock::now() - start_).count()});
  }

 private:
  std::vector<StageTiming>* timings_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_ = start_;
};

}  // namespace

void ReconRunOptions::Check() const {
  input.Check();
  sift.Check();
  matching.Check();
  sfm.Check();
#ifdef MAVIS_RECON_DENSE
  if (dense) dense_options.Check();
#endif
}

void RescaleModelToImages(SparseModel* model, const std::vector<cv::Mat>& images,
                          const std::vector<std::string>& names) {
  std::map<std::string, const cv::Mat*> by_name;
  for (std::size_t i = 0; i < names.size(); ++i) by_name[names[i]] = &images[i];
  std::map<std::uint32_t, double> camera_scale;
  for (const SparseImage& image : model->images) {
    const auto it = by_name.find(image.name);
    const SparseCamera* camera = model->FindCamera(image.camera_id);
    if (it == by_name.end() || camera == nullptr || camera->width <= 0) continue;
    camera_scale.try_emplace(camera->id, static_cast<double>(it->second->cols) / camera->width);
  }
  for (SparseCamera& camera : model->cameras) {
    const auto it = camera_scale.find(camera.id);
    if (it == camera_scale.end() || std::abs(it->second - 1.0) < 1e-12) continue;
    const double s = it->second;
    camera.fx *= s;
    camera.fy *= s;
    camera.cx = (camera.cx + 0.5) * s - 0.5;
    camera.cy = (camera.cy + 0.5) * s - 0.5;
    camera.width = static_cast<int>(std::lround(camera.width * s));
    camera.height = static_cast<int>(std::lround(camera.height * s));
  }
  for (SparseImage& image : model->images) {
    const auto it = camera_scale.find(image.camera_id);
    if (it == camera_scale.end() || std::abs(it->second - 1.0) < 1e-12) continue;
    for (SparseObservation& o : image.observations) {
      o.uv_px = (o.uv_px.array() + 0.5) * it->second - 0.5;
    }
  }
}

ReconRunResult RunRecon(const fs::path& images_or_dataset, const ReconRunOptions& options,
                        const ReconProgress& progress) {
  options.Check();
  ReconRunResult result;
  StageClock clock(&result.timings);
  const auto stage_progress = [&progress](const std::string& stage) {
    return [&progress, stage](int done, int total) {
      if (progress) progress(stage, done, total);
    };
  };
  ReconInput input = LoadReconInput(images_or_dataset, options.input, stage_progress("images"));
  clock.Done("images");
  result.image_root = input.image_root;
  result.calibration_source = input.calibration_source;
  result.ground_truth_source = input.ground_truth_source;
  result.num_images = static_cast<int>(input.names.size());
  // Images in the order of model.images, for the dense stage.
  std::vector<cv::Mat> model_images;

  if (!options.from_colmap.empty()) {
    result.model = io::ReadColmapTextModel(options.from_colmap);
    clock.Done("read_model");
    RescaleModelToImages(&result.model, input.images, input.names);
    std::map<std::string, int> index_of;
    for (int i = 0; i < result.num_images; ++i) index_of[input.names[i]] = i;
    int found = 0;
    for (const SparseImage& image : result.model.images) {
      const auto it = index_of.find(image.name);
      model_images.push_back(it == index_of.end() ? cv::Mat() : input.images[it->second]);
      found += it != index_of.end();
    }
    if (found < 2) {
      throw InputError(options.from_colmap / "images.txt", 0,
                       fmt::format("{} of its {} images are in {}; need at least 2", found,
                                   result.model.images.size(), input.image_root.string()));
    }
    result.sfm.num_images = static_cast<int>(result.model.images.size());
    result.sfm.num_registered = result.model.NumRegistered();
    result.sfm.num_points = static_cast<int>(result.model.points.size());
    result.sfm.mean_reprojection_error_px = result.model.MeanReprojectionErrorPx();
    result.sfm.success = true;
  } else {
    const std::vector<recon::ImageFeatures> features =
        recon::ExtractFeatures(input.images, options.sift, stage_progress("features"));
    clock.Done("features");
    for (const auto& f : features) result.num_features += f.size();
    recon::MatchingOptions matching = options.matching;
    if (!input.calibrated) matching.model = recon::VerificationModel::kFundamental;
    recon::SfmProblem problem;
    problem.cameras = input.cameras;
    problem.pairs = recon::MatchImagePairs(features, input.cameras, input.image_camera, matching,
                                           stage_progress("matching"));
    clock.Done("matching");
    result.num_pairs = static_cast<int>(problem.pairs.size());
    for (const auto& pair : problem.pairs) {
      result.num_verified_pairs += pair.verified ? 1 : 0;
      recon::ImagePairMatches summary = pair;
      summary.inliers.clear();
      summary.num_putative = pair.num_putative;
      summary.message = pair.verified ? std::to_string(pair.inliers.size()) : pair.message;
      result.pairs.push_back(std::move(summary));
    }
    for (int i = 0; i < result.num_images; ++i) {
      recon::SfmImage image;
      image.name = input.names[i];
      image.camera_index = input.image_camera[i];
      image.uv_px = features[i].uv_px;
      image.colors = features[i].colors;
      image.descriptors = features[i].descriptors;
      problem.images.push_back(std::move(image));
    }
    recon::SfmResult sfm;
    if (!input.known_T_cam_world.empty()) {
      sfm = recon::RunKnownPoseSfm(problem, input.known_T_cam_world, options.sfm,
                                   stage_progress("sfm"));
    } else {
      sfm = recon::RunIncrementalSfm(problem, options.sfm, stage_progress("sfm"));
    }
    clock.Done("sfm");
    if (!sfm.report.success) {
      throw InputError(input.image_root, 0,
                       fmt::format("structure from motion failed: {} ({} of {} image pairs "
                                   "verified)",
                                   sfm.report.message.empty() ? "fewer than 2 images registered"
                                                              : sfm.report.message,
                                   result.num_verified_pairs, result.num_pairs));
    }
    result.model = std::move(sfm.model);
    result.sfm = std::move(sfm.report);
    model_images = input.images;
  }
  if (!input.ground_truth.empty()) {
    result.accuracy = recon::EvaluateSfm(result.model, input.ground_truth);
    if (!result.accuracy->ok) spdlog::warn("recon: no pose errors: {}", result.accuracy->message);
  }
#ifdef MAVIS_RECON_DENSE
  if (options.dense) {
    for (std::size_t i = 0; i < model_images.size(); ++i) {
      if (!result.model.images[i].registered) model_images[i] = cv::Mat();
    }
    result.dense = recon::ReconstructDense(result.model, model_images, options.dense_options,
                                           stage_progress("mvs"));
    result.has_dense = true;
    clock.Done("mvs");
  }
#endif
  clock.Total();
  return result;
}

std::string FormatReconMetricsJson(const ReconRunResult& result) {
  nlohmann::json j;
  j["image_root"] = result.image_root.string();
  j["calibration"] = result.calibration_source;
  j["num_images"] = result.num_images;
  j["num_features"] = result.num_features;
  j["num_pairs"] = result.num_pairs;
  j["num_verified_pairs"] = result.num_verified_pairs;
  const recon::SfmReport& s = result.sfm;
  j["sfm"] = {{"num_registered", s.num_registered},
              {"num_points", s.num_points},
              {"num_tracks", s.num_tracks},
              {"mean_reprojection_error_px", s.mean_reprojection_error_px},
              {"mean_track_length", s.mean_track_length},
              {"num_local_ba", s.num_local_ba},
              {"num_global_ba", s.num_global_ba},
              {"unregistered", s.unregistered},
              {"timings_s",
               {{"initialization", s.timings.initialization_s},
                {"registration", s.timings.registration_s},
                {"triangulation", s.timings.triangulation_s},
                {"bundle_adjustment", s.timings.bundle_adjustment_s},
                {"filtering", s.timings.filtering_s},
                {"total", s.timings.total_s}}}};
  if (s.initial_pair.first >= 0) {
    j["sfm"]["initial_pair"] = {result.model.images[s.initial_pair.first].name,
                                result.model.images[s.initial_pair.second].name};
  }
  if (result.accuracy && result.accuracy->ok) {
    const recon::SfmAccuracy& a = *result.accuracy;
    j["ground_truth"] = {{"source", result.ground_truth_source},
                         {"num_compared", a.num_compared},
                         {"num_ground_truth", a.num_ground_truth},
                         {"sim3_scale", a.S_truth_model.scale()},
                         {"mean_center_error", a.mean_center_error},
                         {"median_center_error", a.median_center_error},
                         {"max_center_error", a.max_center_error},
                         {"mean_rotation_error_deg", a.mean_rotation_error_deg},
                         {"max_rotation_error_deg", a.max_rotation_error_deg},
                         {"mean_truth_reprojection_px", a.mean_truth_reprojection_px},
                         {"median_truth_reprojection_px", a.median_truth_reprojection_px}};
  }
#ifdef MAVIS_RECON_DENSE
  if (result.has_dense) {
    const recon::DenseTimings& t = result.dense.timings;
    j["dense"] = {{"num_solved_images", result.dense.num_solved_images()},
                  {"num_fused_points", result.dense.fused_points.size()},
                  {"num_surface_vertices", result.dense.surface.vertices.size()},
                  {"timings_s",
                   {{"mesh", t.mesh_s},
                    {"solve", t.solve_s},
                    {"depth", t.depth_s},
                    {"fusion", t.fusion_s},
                    {"poisson", t.poisson_s},
                    {"total", t.total_s}}},
                  {"cpu_s",
                   {{"prepare", t.prepare_cpu_s},
                    {"mesh", t.mesh_cpu_s},
                    {"solve", t.solve_cpu_s},
                    {"raster", t.raster_cpu_s},
                    {"fusion", t.fusion_cpu_s},
                    {"poisson", t.poisson_cpu_s},
                    {"total", t.cpu_s}}}};
  }
#endif
  nlohmann::json timings = nlohmann::json::object();
  for (const StageTiming& t : result.timings) timings[t.stage] = t.seconds;
  j["timings_s"] = timings;
  return j.dump(2) + "\n";
}

void WriteReconRun(const fs::path& out, const ReconRunResult& result) {
  io::WriteColmapTextModel(out / "sparse", result.model);
  io::WriteSparsePly(out / "sparse.ply", result.model);
  std::string csv = "stage,seconds\n";
  for (const StageTiming& t : result.timings) csv += fmt::format("{},{:.3f}\n", t.stage, t.seconds);
  WriteTextFile(out / "timings.csv", csv);
  WriteTextFile(out / "metrics.json", FormatReconMetricsJson(result));
  std::string pairs = "image1,image2,putative,verified,inliers_or_reason\n";
  for (const recon::ImagePairMatches& p : result.pairs) {
    pairs += fmt::format("{},{},{},{},\"{}\"\n", p.image1, p.image2, p.num_putative,
                         p.verified ? 1 : 0, p.message);
  }
  WriteTextFile(out / "pairs.csv", pairs);
  std::string unregistered;
  for (const std::string& line : result.sfm.unregistered) unregistered += line + "\n";
  WriteTextFile(out / "unregistered.txt", unregistered);
#ifdef MAVIS_RECON_DENSE
  if (result.has_dense) {
    std::error_code ec;
    fs::create_directories(out / "dense", ec);
    if (ec) throw InputError(out / "dense", 0, "cannot create folder: " + ec.message());
    if (result.dense.fused_points.size() > 0)
      io::WritePly(out / "dense" / "fused.ply", result.dense.fused_points);
    if (!result.dense.surface.vertices.empty())
      io::WritePly(out / "dense" / "mesh.ply", result.dense.surface);
  }
#endif
}

}  // namespace mavis::pipelines
