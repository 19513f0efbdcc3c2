#include "mavis/pipelines/active_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/cameras/pinhole_camera.h"
#include "mavis/nbv/coverage_confidence.h"
#include "mavis/recon/sfm_problem.h"
#include "mavis/sim/camera_renderer.h"
#include "mavis/sim/gl_renderer.h"
#include "mavis/sim/scene_generators.h"

namespace mavis::pipelines {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPi = 3.14159265358979323846;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

TriangleMesh ToMesh(const sim::WorldMesh& w) {
  TriangleMesh mesh;
  mesh.vertices = w.vertices;
  mesh.triangles = w.triangles;
  return mesh;
}

// Images, their features and the verified pairs so far: each reconstruction only adds the new
// images' features and the pairs they form.
struct CaptureState {
  std::vector<cv::Mat> images;
  std::vector<SE3d> T_world_cams;
  std::vector<recon::ImageFeatures> features;
  std::map<std::pair<int, int>, recon::ImagePairMatches> pairs;
};

SparseCamera MakeSparseCamera(const nbv::CameraView& c) {
  SparseCamera camera;
  camera.id = 1;
  camera.width = c.width;
  camera.height = c.height;
  camera.fx = c.fx;
  camera.fy = c.fy;
  camera.cx = c.cx;
  camera.cy = c.cy;
  return camera;
}

// Pairs (i, j), i < j, of each image with its nearest views whose optical axes agree.
std::vector<std::pair<int, int>> PosePairs(const std::vector<SE3d>& T_world_cams, int neighbors,
                                           double max_axis_angle_deg) {
  const double cos_max = std::cos(max_axis_angle_deg * kPi / 180.0);
  std::vector<std::pair<int, int>> pairs;
  const int n = static_cast<int>(T_world_cams.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d axis_i = T_world_cams[i].rotation() * Eigen::Vector3d::UnitZ();
    std::vector<std::pair<double, int>> near;
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const Eigen::Vector3d axis_j = T_world_cams[j].rotation() * Eigen::Vector3d::UnitZ();
      if (axis_i.dot(axis_j) < cos_max) continue;
      near.emplace_back((T_world_cams[i].translation() - T_world_cams[j].translation()).norm(), j);
    }
    std::sort(near.begin(), near.end());
    for (int k = 0; k < std::min<int>(neighbors, static_cast<int>(near.size())); ++k) {
      pairs.emplace_back(std::min(i, near[k].second), std::max(i, near[k].second));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

struct Reconstruction {
  SparseModel model;
  recon::DenseResult dense;
  double mvs_s = 0.0;
  std::string failure;  // non-empty: SfM failed
};

Reconstruction Reconstruct(const ActiveModelOptions& options, CaptureState* state) {
  const int n = static_cast<int>(state->images.size());
  for (int i = static_cast<int>(state->features.size()); i < n; ++i) {
    state->features.push_back(recon::DetectSiftFeatures(state->images[i], options.sift));
  }
  const SparseCamera camera = MakeSparseCamera(options.camera);
  for (const auto& [i, j] :
       PosePairs(state->T_world_cams, options.match_neighbors, options.match_max_axis_angle_deg)) {
    if (state->pairs.count({i, j}) != 0) continue;
    const std::vector<recon::FeatureMatch> putative = recon::MatchDescriptors(
        state->features[i].descriptors, state->features[j].descriptors, options.matching);
    state->pairs[{i, j}] = recon::VerifyMatches(i, j, camera, camera, state->features[i],
                                                state->features[j], putative, options.matching);
  }
  recon::SfmProblem problem;
  problem.cameras = {camera};
  for (int i = 0; i < n; ++i) {
    recon::SfmImage image;
    image.name = fmt::format("image_{:04d}.png", i);
    image.camera_index = 0;
    image.uv_px = state->features[i].uv_px;
    image.colors = state->features[i].colors;
    problem.images.push_back(std::move(image));
  }
  for (const auto& [key, pair] : state->pairs) {
    if (pair.verified) problem.pairs.push_back(pair);
  }
  std::vector<std::optional<SE3d>> known;
  for (const SE3d& T : state->T_world_cams) known.emplace_back(T.inverse());
  Reconstruction result;
  recon::SfmResult sfm = recon::RunKnownPoseSfm(problem, known, options.sfm);
  if (!sfm.report.success) {
    result.failure = sfm.report.message.empty() ? "known-pose SfM failed" : sfm.report.message;
    return result;
  }
  result.model = std::move(sfm.model);
  std::vector<cv::Mat> images = state->images;
  for (int i = 0; i < n; ++i) {
    if (!result.model.images[i].registered) images[i] = cv::Mat();
  }
  const auto t = Clock::now();
  result.dense = recon::ReconstructDense(result.model, images, options.dense);
  result.mvs_s = SecondsSince(t);
  return result;
}

std::vector<nbv::CameraView> Views(const ActiveModelOptions& options,
                                   const std::vector<SE3d>& T_world_cams) {
  std::vector<nbv::CameraView> views;
  for (const SE3d& T : T_world_cams) views.push_back(nbv::WithPose(options.camera, T));
  return views;
}

}  // namespace

void ActiveModelOptions::Check() const {
  camera.Check();
  MAVIS_CHECK_OPTION_GE(initial_views, 3);
  MAVIS_CHECK_OPTION_GT(circle_radius_m, 0.0);
  MAVIS_CHECK_OPTION_GT(circle_height_m, 0.0);
  MAVIS_CHECK_OPTION_GE(max_iterations, 0);
  MAVIS_CHECK_OPTION_GE(views_per_iteration, 1);
  MAVIS_CHECK_OPTION_GE(min_coverage_gain, 0.0);
  MAVIS_CHECK_OPTION_GT(region_half_size_m, 0.0);
  MAVIS_CHECK_OPTION_GT(region_height_m, 0.0);
  MAVIS_CHECK_OPTION_GE(match_neighbors, 1);
  MAVIS_CHECK_OPTION_GT(confidence_radius_m, 0.0);
  MAVIS_CHECK_OPTION_GT(tau_m, 0.0);
  sift.Check();
  sfm.Check();
  dense.Check();
  coverage.Check();
}

ActiveModelResult RunActiveModel(const ActiveModelOptions& options,
                                 const ActiveModelProgress& progress) {
  options.Check();
  const auto start = Clock::now();
  auto say = [&](const std::string& message) {
    spdlog::info("model: {}", message);
    if (progress) progress(message);
  };
  ActiveModelResult result;
  const sim::Scene scene = sim::MakeStructureScene(
      sim::SceneGeneratorOptions{.seed = options.scene_seed, .texel_scale = options.texel_scale});
  result.ground_truth = ToMesh(sim::StructureGroundTruth(scene));
  const TriangleMesh scene_mesh = ToMesh(sim::ExtractWorldMesh(scene, ""));
  std::string error;
  std::unique_ptr<sim::GlRenderer> renderer = sim::GlRenderer::Create(scene, {}, &error);
  if (!renderer) throw std::runtime_error("no OpenGL context for rendering: " + error);
  auto pinhole = std::make_shared<PinholeCamera>(
      Eigen::Vector4d(options.camera.fx, options.camera.fy, options.camera.cx, options.camera.cy),
      options.camera.width, options.camera.height);
  sim::CameraRenderer camera_renderer(renderer.get(), pinhole);
  const sim::RenderOutputs outputs{.grey = false, .colour = true, .depth = false};

  CaptureState state;
  auto capture = [&](const SE3d& T_world_cam, int iteration) {
    state.images.push_back(camera_renderer.Render(T_world_cam, 0, outputs).colour);
    state.T_world_cams.push_back(T_world_cam);
    result.T_world_cams.push_back(T_world_cam);
    result.image_iteration.push_back(iteration);
  };

  // 0. The initial circle, counter-clockwise from the south.
  auto t = Clock::now();
  for (int i = 0; i < options.initial_views; ++i) {
    const double a = -0.5 * kPi + 2.0 * kPi * i / options.initial_views;
    const Eigen::Vector3d p =
        options.look_at_world + Eigen::Vector3d(options.circle_radius_m * std::cos(a),
                                                options.circle_radius_m * std::sin(a), 0.0);
    const Eigen::Vector3d position(p.x(), p.y(), options.circle_height_m);
    capture(nbv::LookAt(position, options.look_at_world), 0);
    result.flight_path_world.push_back(position);
  }
  double render_s = SecondsSince(t);
  int new_views = options.initial_views;

  nbv::NbvPlannerOptions planner = options.planner;
  planner.region_min = options.look_at_world -
                       Eigen::Vector3d(options.region_half_size_m, options.region_half_size_m, 0.0);
  planner.region_min.z() = planner.ground_z_m - 0.5;
  planner.region_max = options.look_at_world +
                       Eigen::Vector3d(options.region_half_size_m, options.region_half_size_m, 0.0);
  planner.region_max.z() = planner.ground_z_m + options.region_height_m;
  planner.max_views = options.views_per_iteration;

  const eval::ModelAccuracyOptions accuracy_options{
      .tau_m = options.tau_m, .sample_spacing_m = 0.0, .crop_margin_m = 2.0 * options.tau_m};
  for (int iteration = 0;; ++iteration) {
    ActiveIteration it;
    it.index = iteration;
    it.num_images = static_cast<int>(state.images.size());
    it.num_new_views = new_views;
    it.render_s = render_s;
    say(fmt::format("iteration {}: reconstructing {} images", iteration, it.num_images));
    t = Clock::now();
    Reconstruction rec = Reconstruct(options, &state);
    it.recon_s = SecondsSince(t);
    it.mvs_s = rec.mvs_s;
    if (!rec.failure.empty()) {
      result.stop_reason = "reconstruction failed: " + rec.failure;
      result.iterations.push_back(std::move(it));
      break;
    }
    it.num_registered = rec.model.NumRegistered();
    it.num_sparse_points = static_cast<int>(rec.model.points.size());
    it.surface = std::move(rec.dense.surface);
    it.num_surface_faces = static_cast<int>(it.surface.triangles.size());

    t = Clock::now();
    const std::vector<nbv::CameraView> views = Views(options, state.T_world_cams);
    const nbv::CoverageResult coverage =
        nbv::EvaluateCoverage(it.surface, views, options.coverage,
                              it.surface.triangles.empty()
                                  ? std::vector<double>{}
                                  : nbv::FaceSupportConfidence(it.surface, rec.dense.fused_points,
                                                               options.confidence_radius_m));
    it.coverage = nbv::SummarizeInBox(coverage, planner.region_min, planner.region_max);
    for (const nbv::FaceCoverage& f : coverage.faces) it.face_states.push_back(f.state);
    it.coverage_s = SecondsSince(t);
    if (!it.surface.triangles.empty()) {
      it.accuracy = eval::EvaluateModelAccuracy(it.surface, result.ground_truth, accuracy_options,
                                                &scene_mesh);
    }
    say(
        fmt::format("iteration {}: {} faces, region {:.1f}% reconstructed, {:.1f}% weak; "
                    "completeness {:.1f}% / {:.1f}% at tau / 2 tau, mean error {:.3f} m",
                    iteration, it.num_surface_faces, 100.0 * it.coverage.reconstructed_fraction(),
                    100.0 * it.coverage.weak_fraction(), 100.0 * it.accuracy.completeness_tau,
                    100.0 * it.accuracy.completeness_2tau, it.accuracy.mean_m));

    const bool last = iteration >= options.max_iterations;
    const bool small_gain =
        iteration > 0 && it.coverage.reconstructed_fraction() -
                                 result.iterations.back().coverage.reconstructed_fraction() <
                             options.min_coverage_gain;
    if (last || small_gain) {
      result.stop_reason = last ? fmt::format("{} iterations flown", options.max_iterations)
                                : "coverage gain below min_coverage_gain";
      result.iterations.push_back(std::move(it));
      break;
    }
    t = Clock::now();
    it.plan = nbv::PlanNextBestViews(it.surface, coverage, views, options.camera,
                                     result.flight_path_world.back(), planner);
    it.plan_s = SecondsSince(t);
    if (it.plan.status != nbv::PlanStatus::kOk) {
      result.stop_reason =
          fmt::format("planner: {}: {}", nbv::PlanStatusName(it.plan.status), it.plan.message);
      result.iterations.push_back(std::move(it));
      break;
    }
    say(fmt::format("iteration {}: planned {} views on {} plane(s) in {:.2f} s, path {:.1f} m",
                    iteration, it.plan.views.size(), it.plan.plane_heights_m.size(), it.plan_s,
                    it.plan.path_length_m));
    // Fly the plan (kinematic: the camera is where the plan says) and capture.
    t = Clock::now();
    result.flight_path_world.insert(result.flight_path_world.end(), it.plan.path_world.begin() + 1,
                                    it.plan.path_world.end());
    for (const nbv::PlannedView& v : it.plan.views) capture(v.T_world_cam, iteration + 1);
    render_s = SecondsSince(t);
    new_views = static_cast<int>(it.plan.views.size());
    result.iterations.push_back(std::move(it));
  }
  double length = 0.0;
  for (std::size_t i = 1; i < result.flight_path_world.size(); ++i) {
    length += (result.flight_path_world[i] - result.flight_path_world[i - 1]).norm();
  }
  result.flight_length_m = length;
  // Closest approach: the path sampled every 0.1 m against the whole true scene.
  const eval::SurfaceDistance distance(scene_mesh);
  double min_distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < result.flight_path_world.size(); ++i) {
    const Eigen::Vector3d a = result.flight_path_world[i];
    const Eigen::Vector3d b =
        i + 1 < result.flight_path_world.size() ? result.flight_path_world[i + 1] : a;
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.1)));
    for (int s = 0; s <= steps; ++s) {
      min_distance = std::min(min_distance, distance.Distance(a + (b - a) * (double(s) / steps)));
    }
  }
  result.min_distance_to_scene_m = min_distance;
  result.wall_s = SecondsSince(start);
  return result;
}

}  // namespace mavis::pipelines
