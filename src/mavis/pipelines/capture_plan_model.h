#pragma once

// A fixed capture plan flown in the simulated `structure` scene and reconstructed with the same
// pipeline as the active loop (active_model.h): the thesis' hand-designed baselines
// (nbv/baseline_plans.h: Grid-Downward, Grid-Multi-Angle, Rectangle-Dense, Rectangle-Sparse,
// 2-Circles) for its Tables 6.2 and 6.3, each judged against the same ground truth.

#include <filesystem>
#include <string>
#include <vector>

#include "mavis/eval/model_accuracy.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/triangle_mesh.h"
#include "mavis/nbv/baseline_plans.h"
#include "mavis/pipelines/active_model.h"

namespace mavis::pipelines {

struct CapturePlanModelResult {
  std::string name;
  std::vector<SE3d> T_world_cams;  // flight order
  double path_length_m = 0.0;      // through the views in order
  double min_distance_to_scene_m = 0.0;
  int num_registered = 0;
  int num_sparse_points = 0;
  TriangleMesh surface;
  eval::ModelAccuracy accuracy;    // against the whole structure mesh
  eval::ModelAccuracy observable;  // completeness against its observable part
  double observable_fraction = 0.0;
  double render_s = 0.0;
  double recon_s = 0.0;  // features + matching + SfM + MVS
  double mvs_s = 0.0;
  double wall_s = 0.0;
  std::string failure;  // non-empty: the reconstruction failed (the numbers above are empty)
};

// Renders the views with options.camera in the scene of options.scene_seed and reconstructs them
// with options' SIFT, matching, SfM and dense settings. Throws std::runtime_error when no OpenGL
// context exists, InvalidOptions for bad options or fewer than three views.
CapturePlanModelResult RunCapturePlanModel(const ActiveModelOptions& options,
                                           const std::string& name,
                                           const std::vector<SE3d>& T_world_cams);

// A baseline plan laid out around the box of the scene's ground truth (house and gate; the box
// fields of `layout` are replaced), then flown and reconstructed as above.
CapturePlanModelResult RunBaselineModel(const ActiveModelOptions& options,
                                        nbv::BaselinePlanKind kind,
                                        nbv::BaselinePlanOptions layout = {});

// out/model.ply, out/poses.tum, out/metrics.json.
void WriteCapturePlanModelRun(const std::filesystem::path& out,
                              const CapturePlanModelResult& result);
std::string FormatCapturePlanMetricsJson(const CapturePlanModelResult& result);

}  // namespace mavis::pipelines
