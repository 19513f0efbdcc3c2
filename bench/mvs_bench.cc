// Linear triangle-mesh MVS of the structure scene (scenarios/structure_mvs.yaml: 100 images at
// 640x368) with ground-truth poses: per-stage wall and CPU times, and accuracy/completeness
// against the ground-truth structure at each step of the pipeline, so that what limits the
// completeness can be read off:
//   visible     the rendered ground-truth depth of every image back-projected (the ceiling the
//               camera set allows: faces no camera sees cannot be reconstructed);
//   depth maps  every solved depth map back-projected, before the cross-view consistency test;
//   fused       the fused point cloud;
//   surface     the Poisson surface.
// The export is read from $MAVIS_MVS_SCENE (see bench/mvs.cmake). $MAVIS_MVS_OPTIONS overrides
// DenseOptions fields for experiments ("poisson_depth=8,max_neighbors=3"); $MAVIS_MVS_OUT
// receives the surface and fused-point PLY files.

#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "mavis/eval/model_accuracy.h"
#include "mavis/io/ply.h"
#include "mavis/recon/dense_reconstruction.h"
#include "mavis/recon/depth_fusion.h"
#include "mvs_sim_scene.h"

namespace {

namespace fs = std::filesystem;

const mavis::testing::SimMvsScene* Scene() {
  static const mavis::testing::SimMvsScene* scene = [] {
    const char* dir = std::getenv("MAVIS_MVS_SCENE");
    if (dir == nullptr || !fs::exists(fs::path(dir) / "structure_gt.ply"))
      return static_cast<mavis::testing::SimMvsScene*>(nullptr);
    return new mavis::testing::SimMvsScene(mavis::testing::LoadSimMvsScene(dir));
  }();
  return scene;
}

// "name=value,..." from $MAVIS_MVS_OPTIONS applied to the numeric DenseOptions fields.
void ApplyOverrides(mavis::recon::DenseOptions* o) {
  const char* text = std::getenv("MAVIS_MVS_OPTIONS");
  if (text == nullptr) return;
  std::map<std::string, double*> doubles = {
      {"min_triangulation_angle_deg", &o->min_triangulation_angle_deg},
      {"max_view_angle_deg", &o->max_view_angle_deg},
      {"grid_spacing_px", &o->grid_spacing_px},
      {"edge_sample_spacing_px", &o->edge_sample_spacing_px},
      {"sample_step_px", &o->sample_step_px},
      {"anchor_weight", &o->anchor_weight},
      {"smooth_weight", &o->smooth_weight},
      {"huber_intensity", &o->huber_intensity},
      {"max_photo_residual", &o->max_photo_residual},
      {"max_grazing_angle_deg", &o->max_grazing_angle_deg},
      {"min_texture_gradient", &o->min_texture_gradient},
      {"max_relative_depth_diff", &o->max_relative_depth_diff},
      {"max_normal_angle_deg", &o->max_normal_angle_deg},
      {"voxel_size_m", &o->voxel_size_m},
      {"poisson_density_quantile", &o->poisson_density_quantile},
      {"surface_max_distance_m", &o->surface_max_distance_m}};
  std::map<std::string, int*> ints = {{"min_neighbors", &o->min_neighbors},
                                      {"max_neighbors", &o->max_neighbors},
                                      {"pyramid_levels", &o->pyramid_levels},
                                      {"iterations", &o->iterations},
                                      {"fine_iterations", &o->fine_iterations},
                                      {"min_consistent_views", &o->min_consistent_views},
                                      {"fusion_check_views", &o->fusion_check_views},
                                      {"fusion_pixel_step", &o->fusion_pixel_step},
                                      {"poisson_depth", &o->poisson_depth}};
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = item.substr(0, eq);
    const double value = std::stod(item.substr(eq + 1));
    if (doubles.count(key)) {
      *doubles[key] = value;
    } else if (ints.count(key)) {
      *ints[key] = static_cast<int>(value);
    } else {
      fmt::print(stderr, "MAVIS_MVS_OPTIONS: unknown option {}\n", key);
    }
  }
}

// Every `step`-th pixel of each depth map in world coordinates, merged on a voxel grid.
mavis::TriangleMesh BackProject(const std::vector<cv::Mat>& depths,
                                const std::vector<mavis::recon::Pinhole>& cameras,
                                const std::vector<mavis::SE3d>& T_cam_world, int step,
                                double voxel_m) {
  mavis::PointCloud cloud;
  for (std::size_t i = 0; i < depths.size(); ++i) {
    if (depths[i].empty()) continue;
    const mavis::SE3d T_world_cam = T_cam_world[i].inverse();
    for (int y = 0; y < depths[i].rows; y += step) {
      for (int x = 0; x < depths[i].cols; x += step) {
        const float z = depths[i].at<float>(y, x);
        if (z <= 0.0f) continue;
        cloud.points.push_back(T_world_cam * (cameras[i].Ray({x, y}) * z));
      }
    }
  }
  mavis::TriangleMesh points;
  points.vertices = mavis::recon::VoxelDownsample(cloud, voxel_m).points;
  return points;
}

void Report(benchmark::State& state, const std::string& name, const mavis::TriangleMesh& model,
            const mavis::testing::SimMvsScene& scene) {
  for (double tau : {0.025, 0.05}) {
    const mavis::eval::ModelAccuracy a = mavis::eval::EvaluateModelAccuracy(
        model, scene.ground_truth, {.tau_m = tau, .crop_margin_m = 2.0 * tau}, &scene.scene_mesh);
    const std::string k = fmt::format("{}_tau{:.0f}mm_", name, tau * 1000);
    state.counters[k + "mean_m"] = a.mean_m;
    state.counters[k + "rms_m"] = a.rms_m;
    state.counters[k + "compl"] = a.completeness_tau;
    state.counters[k + "compl2"] = a.completeness_2tau;
    fmt::print(stderr,
               "{:<10} tau {:.3f} m: mean {:.4f} m, RMS {:.4f} m, median {:.4f} m, "
               "completeness {:.1f} % (tau) {:.1f} % (2 tau)\n",
               name, tau, a.mean_m, a.rms_m, a.median_m, 100 * a.completeness_tau,
               100 * a.completeness_2tau);
  }
}

void BM_LinearMvsStructure(benchmark::State& state) {
  const mavis::testing::SimMvsScene* scene = Scene();
  if (scene == nullptr) {
    state.SkipWithError(
        "set MAVIS_MVS_SCENE to an export of scenarios/structure_mvs.yaml (mavis sim ... --out)");
    return;
  }
  mavis::recon::DenseOptions options;
  options.num_threads = static_cast<int>(state.range(0));
  options.keep_depth_maps = true;
  ApplyOverrides(&options);
  mavis::recon::DenseResult result;
  for (auto _ : state) {
    result = mavis::recon::ReconstructDense(scene->model, scene->images, options);
  }
  const mavis::recon::DenseTimings& t = result.timings;
  state.counters["images"] = static_cast<double>(scene->images.size());
  state.counters["solved"] = result.num_solved_images();
  state.counters["depth_wall_s"] = t.depth_s;
  state.counters["fusion_s"] = t.fusion_s;
  state.counters["poisson_s"] = t.poisson_s;
  state.counters["total_s"] = t.total_s;
  state.counters["cpu_s"] = t.cpu_s;
  state.counters["points"] = static_cast<double>(result.fused_points.size());
  fmt::print(stderr,
             "CPU s: prepare {:.2f}, mesh {:.2f}, solve {:.2f}, raster {:.2f}, fusion {:.2f}, "
             "Poisson {:.2f}; total CPU {:.2f} s, wall {:.2f} s (depth {:.2f}, fusion {:.2f}, "
             "Poisson {:.2f})\n",
             t.prepare_cpu_s, t.mesh_cpu_s, t.solve_cpu_s, t.raster_cpu_s, t.fusion_cpu_s,
             t.poisson_cpu_s, t.cpu_s, t.total_s, t.depth_s, t.fusion_s, t.poisson_s);
  double vertices = 0.0, photo0 = 0.0, photo1 = 0.0, valid = 0.0;
  for (const auto& s : result.images) {
    vertices += s.num_vertices;
    photo0 += s.initial_photo_rmse;
    photo1 += s.final_photo_rmse;
    valid += s.valid_fraction;
  }
  const double n = std::max(1, result.num_solved_images());
  state.counters["vertices_per_image"] = vertices / n;
  state.counters["photo_rmse_init"] = photo0 / n;
  state.counters["photo_rmse_final"] = photo1 / n;
  state.counters["valid_fraction"] = valid / n;
  fmt::print(stderr,
             "{} of {} solved, {:.0f} vertices, {:.1f} % of the pixels with a depth, {} "
             "fused points\n",
             result.num_solved_images(), scene->images.size(), vertices / n, 100 * valid / n,
             result.fused_points.size());

  // What limits the completeness: the stages one after the other.
  std::vector<mavis::recon::Pinhole> cameras;
  std::vector<mavis::SE3d> poses;
  for (const mavis::SparseImage& image : scene->model.images) {
    const mavis::SparseCamera& c = scene->model.cameras[image.camera_id - 1];
    cameras.push_back({c.fx, c.fy, c.cx, c.cy});
    poses.push_back(image.T_cam_world);
  }
  const double voxel = 0.0125;
  Report(state, "visible", BackProject(scene->depths, cameras, poses, 2, voxel), *scene);
  std::vector<cv::Mat> estimated;
  for (const mavis::recon::DepthMap& m : result.depth_maps) estimated.push_back(m.depth);
  Report(state, "depthmaps", BackProject(estimated, cameras, poses, 2, voxel), *scene);
  mavis::TriangleMesh fused;
  fused.vertices = result.fused_points.points;
  if (!fused.vertices.empty()) Report(state, "fused", fused, *scene);
  if (!result.surface.vertices.empty()) {
    Report(state, "surface", result.surface, *scene);
    if (const char* out = std::getenv("MAVIS_MVS_OUT")) {
      mavis::io::WritePly(fs::path(out) / "mvs_surface.ply", result.surface);
      mavis::io::WritePly(fs::path(out) / "mvs_points.ply", result.fused_points);
    }
  }
}
BENCHMARK(BM_LinearMvsStructure)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
