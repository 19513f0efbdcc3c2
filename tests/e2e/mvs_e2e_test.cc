// The dense stage on a short flight around the house of the structure scene: 21 images on a
// circle with ground-truth poses and depth-derived sparse points, then linear MVS, fusion,
// Poisson and the model evaluation against the ground-truth structure.

#include <filesystem>

#include <gtest/gtest.h>

#include "mavis/eval/model_accuracy.h"
#include "mavis/pipelines/sim_export.h"
#include "mavis/recon/dense_reconstruction.h"
#include "mavis/sim/scenario.h"
#include "mvs_sim_scene.h"
#include "test_support.h"

namespace mavis {
namespace {

namespace fs = std::filesystem;

constexpr char kScenario[] = R"(
name: structure_mvs_short
duration_s: 20
seed: 1
scene: {generator: structure, seed: 1}
vehicles:
  - name: mav0
    type: quadrotor
    preset: bebop2
    trajectory:
      type: circle
      center_world: [0, 0, 4.0]
      radius_m: 11.0
      speed_mps: 3.6
      ramp_s: 1
      start_angle_deg: -90
      yaw: face_center
    sensors:
      cameras:
        - name: cam0
          preset: front_640x360
          resolution: [640, 368]
          intrinsics: [320, 320, 319.5, 183.5]
          rate_hz: 1
          T_body_sensor: {position: [0.1, 0, 0], rotation_rpy_deg: [-105, 0, -90]}
          grey: false
          colour: true
          depth: true
      ground_truth: {rate_hz: 50}
)";

TEST(MvsE2eTest, StructureCircleIsAccurateAndComplete) {
  const fs::path out = testing::TestTempDir() / "run";
  fs::remove_all(out);
  sim::Scenario scenario = sim::ParseScenarioYaml(kScenario, "structure_mvs_short.yaml");
  scenario.path.clear();  // parsed from a string: there is no file for the export to copy
  pipelines::SimExportOptions export_options;
  export_options.overwrite = true;
  try {
    pipelines::ExportScenario(scenario, out, export_options);
  } catch (const UserError& e) {
    GTEST_SKIP() << "cannot render the scene here: " << e.what();
  }
  const testing::SimMvsScene scene = testing::LoadSimMvsScene(out);
  ASSERT_EQ(scene.images.size(), 21u);
  ASSERT_FALSE(scene.ground_truth.triangles.empty());
  ASSERT_FALSE(scene.scene_mesh.triangles.empty());

  recon::DenseOptions options;
  options.poisson_depth = 7;  // keeps the test short; docs/mvs.md uses 9
  const recon::DenseResult result = recon::ReconstructDense(scene.model, scene.images, options);
  EXPECT_EQ(result.num_solved_images(), 21);
  ASSERT_FALSE(result.surface.triangles.empty());

  // tau = 5 cm: 1.5 px at the 11 m orbit radius with f = 320 px. Accuracy against the whole
  // scene (ground included) inside the structure's box grown by 2 tau.
  const eval::ModelAccuracy a = eval::EvaluateModelAccuracy(
      result.surface, scene.ground_truth, {.tau_m = 0.05, .crop_margin_m = 0.1}, &scene.scene_mesh);
  RecordProperty("mean_m", std::to_string(a.mean_m));
  RecordProperty("completeness_tau", std::to_string(a.completeness_tau));
  std::printf("mean %.4f m, RMS %.4f m, completeness %.1f %% (tau 5 cm), %.1f %% (10 cm)\n",
              a.mean_m, a.rms_m, 100 * a.completeness_tau, 100 * a.completeness_2tau);
  // Measured: mean 0.054 m, RMS 0.120 m, completeness 42.5 % (tau) and 50.3 % (2 tau); the
  // circle alone never sees the roof from above nor the hidden faces of the ground truth.
  EXPECT_LT(a.mean_m, 0.08);
  EXPECT_LT(a.rms_m, 0.18);
  EXPECT_GT(a.completeness_tau, 0.36);
  EXPECT_GT(a.completeness_2tau, 0.43);
  fs::remove_all(out);
}

}  // namespace
}  // namespace mavis
