// Linear triangle-mesh MVS of the structure scene (scenarios/structure_mvs.yaml: 100 images at
// 640x368) with ground-truth poses: per-stage times and accuracy/completeness against the
// ground-truth structure. The export is read from $MAVIS_MVS_SCENE (see bench/mvs.cmake).

#include <cstdlib>
#include <filesystem>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "mavis/eval/model_accuracy.h"
#include "mavis/io/ply.h"
#include "mavis/recon/dense_reconstruction.h"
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

void BM_LinearMvsStructure(benchmark::State& state) {
  const mavis::testing::SimMvsScene* scene = Scene();
  if (scene == nullptr) {
    state.SkipWithError(
        "set MAVIS_MVS_SCENE to an export of scenarios/structure_mvs.yaml (mavis sim ... --out)");
    return;
  }
  mavis::recon::DenseOptions options;
  options.num_threads = static_cast<int>(state.range(0));
  mavis::recon::DenseResult result;
  for (auto _ : state) {
    result = mavis::recon::ReconstructDense(scene->model, scene->images, options);
  }
  const mavis::recon::DenseTimings& t = result.timings;
  state.counters["images"] = static_cast<double>(scene->images.size());
  state.counters["solved"] = result.num_solved_images();
  state.counters["mesh_s"] = t.mesh_s;
  state.counters["solve_s"] = t.solve_s;
  state.counters["depth_wall_s"] = t.depth_s;
  state.counters["fusion_s"] = t.fusion_s;
  state.counters["poisson_s"] = t.poisson_s;
  state.counters["total_s"] = t.total_s;
  state.counters["cpu_s"] = t.cpu_s;
  state.counters["points"] = static_cast<double>(result.fused_points.size());
  double vertices = 0.0, photo0 = 0.0, photo1 = 0.0;
  for (const auto& s : result.images) {
    vertices += s.num_vertices;
    photo0 += s.initial_photo_rmse;
    photo1 += s.final_photo_rmse;
  }
  const double n = std::max(1, result.num_solved_images());
  state.counters["vertices_per_image"] = vertices / n;
  state.counters["photo_rmse_init"] = photo0 / n;
  state.counters["photo_rmse_final"] = photo1 / n;
  if (!result.surface.vertices.empty()) {
    for (double tau : {0.025, 0.05}) {
      const mavis::eval::ModelAccuracy a = mavis::eval::EvaluateModelAccuracy(
          result.surface, scene->ground_truth, {.tau_m = tau, .crop_margin_m = 2.0 * tau},
          &scene->scene_mesh);
      const std::string k = fmt::format("tau{:.0f}mm_", tau * 1000);
      state.counters[k + "mean_m"] = a.mean_m;
      state.counters[k + "rms_m"] = a.rms_m;
      state.counters[k + "compl"] = a.completeness_tau;
      state.counters[k + "compl2"] = a.completeness_2tau;
    }
    if (const char* out = std::getenv("MAVIS_MVS_OUT")) {
      mavis::io::WritePly(fs::path(out) / "mvs_surface.ply", result.surface);
      mavis::io::WritePly(fs::path(out) / "mvs_points.ply", result.fused_points);
    }
  }
}
BENCHMARK(BM_LinearMvsStructure)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
