#include "mavis/pipelines/sim_export.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "mavis/base/errors.h"
#include "mavis/io/euroc_check.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/ply.h"
#include "mavis/io/tum_trajectory.h"
#include "mavis/sim/world.h"
#include "sim_export_test_util.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

namespace fs = std::filesystem;
using ::mavis::testing::PoseNear;
using ::mavis::testing::TestTempDir;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::MakeTinyScenario;
using testing::ReadTree;
using ::testing::ThrowsMessage;
using testing::TinyScenarioOptions;

// Runs an export that renders; the only UserError a fresh folder can give then is the World's
// missing OpenGL, which skips the test.
#define EXPORT_OR_SKIP(summary, ...)                                     \
  SimExportSummary summary;                                              \
  try {                                                                  \
    summary = ExportScenario(__VA_ARGS__);                               \
  } catch (const InvalidOptions&) {                                      \
    throw;                                                               \
  } catch (const InputError&) {                                          \
    throw;                                                               \
  } catch (const UserError& e) {                                         \
    GTEST_SKIP() << "no OpenGL rendering on this machine: " << e.what(); \
  }

fs::path FreshDir(const std::string& name) {
  const fs::path dir = TestTempDir() / name;
  fs::remove_all(dir);
  return dir;
}

SimExportOptions NoImages() {
  SimExportOptions options;
  options.write_images = false;
  return options;
}

// n samples of a rate over a duration, within one (the end points may or may not be in).
void ExpectCount(std::size_t n, double duration_s, double rate_hz, const std::string& what) {
  EXPECT_NEAR(static_cast<double>(n), duration_s * rate_hz, 1.0) << what;
}

// What every export of MakeTinyScenario must hold besides the images: every sensor stream at
// its rate with plausible values, the TUM ground truth, a clean dataset check and the byte count.
void ExpectSensorStreams(const fs::path& out, const SimExportSummary& summary, double duration_s) {
  ASSERT_THAT(summary.vehicle_dirs, ElementsAre(out / "mav0"));
  const io::EurocDataset dataset = io::ReadEurocDataset(out / "mav0");
  ASSERT_EQ(dataset.cameras.size(), 1u);
  ASSERT_EQ(dataset.imus.size(), 1u);
  ASSERT_EQ(dataset.ground_truths.size(), 1u);
  ASSERT_EQ(dataset.ranges.size(), 1u);
  ASSERT_EQ(dataset.altitudes.size(), 1u);
  ASSERT_EQ(dataset.navdata.size(), 1u);
  ExpectCount(dataset.imus[0].samples.size(), duration_s, 200.0, "imu0");
  ExpectCount(dataset.ground_truths[0].samples.size(), duration_s, 200.0, "ground truth");
  ExpectCount(dataset.ranges[0].samples.size(), duration_s, 25.0, "sonar0");
  ExpectCount(dataset.altitudes[0].samples.size(), duration_s, 50.0, "altimeter0");
  ExpectCount(dataset.navdata[0].samples.size(), duration_s, 200.0, "navdata0");
  EXPECT_EQ(summary.num_samples, static_cast<std::int64_t>(dataset.imus[0].samples.size() +
                                                           dataset.ground_truths[0].samples.size() +
                                                           dataset.ranges[0].samples.size() +
                                                           dataset.altitudes[0].samples.size() +
                                                           dataset.navdata[0].samples.size()));
  EXPECT_DOUBLE_EQ(dataset.imus[0].calibration.rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(dataset.imus[0].calibration.noise.gyro_noise_density,
                   ImuNoise{}.gyro_noise_density);

  // Plausible values: 1.5 m above the floor, moving at 0.5 m/s.
  int valid_ranges = 0;
  for (const RangeSample& s : dataset.ranges[0].samples) {
    if (!s.valid) continue;
    ++valid_ranges;
    EXPECT_NEAR(s.range_m, 1.5, 0.05);  // sigma 1 cm
  }
  EXPECT_GT(valid_ranges, 0.8 * duration_s * 25.0);
  for (const AltitudeSample& s : dataset.altitudes[0].samples) {
    EXPECT_NEAR(s.altitude_m, 1.5, 0.5);  // sigma 10 cm
  }
  for (std::size_t i = 20; i < dataset.navdata[0].samples.size(); ++i) {
    const NavdataSample& s = dataset.navdata[0].samples[i];
    EXPECT_NEAR(s.v_body.norm(), 0.5, 0.25) << "navdata " << i;  // sigma 5 cm/s per axis
    EXPECT_NEAR(s.altitude_m, 1.5, 0.06) << "navdata " << i;     // sigma 1 cm
  }
  for (const ImuSample& s : dataset.imus[0].samples) {
    EXPECT_NEAR(s.accel_body.z(), 9.81, 1.0);  // level flight: gravity plus a little noise
  }

  // The TUM copy of the ground truth, for evo.
  const Trajectory tum = io::ReadTumTrajectory(out / "mav0/groundtruth.tum");
  const std::vector<GroundTruthSample>& gt = dataset.ground_truths[0].samples;
  ASSERT_EQ(tum.size(), gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i) {
    EXPECT_EQ(tum[i].t_ns, gt[i].t_ns);
    EXPECT_THAT(tum[i].T_world_x, PoseNear(gt[i].T_world_body, 1e-9));
  }

  const io::EurocCheckReport report = io::CheckEurocDataset(out);
  EXPECT_EQ(report.num_errors, 0) << report.Summary();
  for (const io::DatasetIssue& issue : report.issues) {
    if (issue.severity == io::IssueSeverity::kError) ADD_FAILURE() << issue.ToString();
  }

  std::int64_t bytes = 0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(out)) {
    if (e.is_regular_file()) bytes += static_cast<std::int64_t>(e.file_size());
  }
  EXPECT_EQ(summary.bytes_written, bytes);
  EXPECT_NEAR(summary.simulated_s, duration_s, 1e-12);
  EXPECT_GT(summary.wall_time_s, summary.setup_time_s);
}

TEST(SimExport, ReadsBackWithEveryStreamAtItsRate) {
  const fs::path out = FreshDir("every_stream");
  const sim::Scenario scenario = MakeTinyScenario({.duration_s = 1.0});
  EXPORT_OR_SKIP(summary, scenario, out);
  ExpectSensorStreams(out, summary, 1.0);

  const io::EurocDataset dataset = io::ReadEurocDataset(out / "mav0");
  EXPECT_TRUE(dataset.warnings.empty());
  ASSERT_EQ(dataset.cameras.size(), 1u);
  EXPECT_TRUE(dataset.depth_cameras.empty());
  const io::EurocCameraStream& cam0 = dataset.cameras[0];
  ExpectCount(cam0.frames.size(), 1.0, 20.0, "cam0");
  EXPECT_EQ(summary.num_images, static_cast<std::int64_t>(cam0.frames.size()));
  EXPECT_EQ(summary.num_depth_maps, 0);
  // Calibration as the scenario states it.
  EXPECT_EQ(cam0.calibration.camera->width(), 160);
  EXPECT_EQ(cam0.calibration.camera->height(), 120);
  EXPECT_THAT(cam0.calibration.T_body_cam,
              PoseNear(scenario.world.vehicles[0].sensors.cameras[0].T_body_cam, 1e-12));
  EXPECT_DOUBLE_EQ(cam0.calibration.rate_hz, 20.0);
  for (std::size_t i = 0; i < cam0.frames.size(); i += 5) {
    const cv::Mat image = cam0.LoadImage(i, io::ImageReadMode::kUnchanged);
    EXPECT_EQ(image.type(), CV_8UC1);
    EXPECT_EQ(image.cols, 160);
    EXPECT_EQ(image.rows, 120);
    cv::Scalar mean, stddev;
    cv::meanStdDev(image, mean, stddev);
    EXPECT_GT(stddev[0], 5.0) << "frame " << i << " has no texture";
  }
  const io::EurocCheckReport report = io::CheckEurocDataset(out);
  EXPECT_EQ(report.num_warnings, 0) << report.Summary();
  for (const io::DatasetIssue& issue : report.issues) ADD_FAILURE() << issue.ToString();
}

TEST(SimExport, SensorStreamsReadBackWithoutImages) {
  const fs::path out = FreshDir("no_images");
  const SimExportSummary summary =
      ExportScenario(MakeTinyScenario({.duration_s = 1.0}), out, NoImages());
  ExpectSensorStreams(out, summary, 1.0);
  EXPECT_EQ(summary.num_images, 0);
  const io::EurocDataset dataset = io::ReadEurocDataset(out / "mav0");
  ASSERT_EQ(dataset.cameras.size(), 1u);
  EXPECT_TRUE(dataset.cameras[0].frames.empty());
  EXPECT_TRUE(fs::exists(out / "mav0/cam0/sensor.yaml"));
}

TEST(SimExport, GroundTruthEqualsTheWorldsState) {
  const fs::path out = FreshDir("ground_truth");
  const sim::Scenario scenario = MakeTinyScenario({.duration_s = 0.5});
  ExportScenario(scenario, out, NoImages());
  const io::EurocDataset dataset = io::ReadEurocDataset(out / "mav0");
  ASSERT_EQ(dataset.ground_truths.size(), 1u);
  const std::vector<GroundTruthSample>& gt = dataset.ground_truths[0].samples;
  ASSERT_GT(gt.size(), 90u);

  sim::WorldOptions options = scenario.world;
  options.render_images = false;
  sim::World world(sim::BuildScenarioScene(scenario), options);
  for (const GroundTruthSample& sample : gt) {
    world.StepTo(sample.t_ns);
    const sim::KinematicState state = world.VehicleState(0);
    EXPECT_THAT(sample.T_world_body, PoseNear(state.T_world_body, 1e-9)) << sample.t_ns;
    EXPECT_LT((sample.v_world_body - state.v_world).norm(), 1e-9) << sample.t_ns;
  }
  EXPECT_NEAR((gt.front().T_world_body.translation() - Eigen::Vector3d(1.0, 0.0, 1.5)).norm(), 0.0,
              0.05);
}

TEST(SimExport, WithoutAGroundTruthSensorTheTumFileHoldsTheTrueStatePerStep) {
  const fs::path out = FreshDir("no_ground_truth");
  sim::Scenario scenario = MakeTinyScenario({.duration_s = 0.3});
  scenario.world.vehicles[0].sensors.ground_truth.reset();
  SimExportOptions options = NoImages();
  options.step_ns = 50'000'000;
  ExportScenario(scenario, out, options);
  EXPECT_FALSE(fs::exists(out / "mav0/state_groundtruth_estimate0"));
  const Trajectory tum = io::ReadTumTrajectory(out / "mav0/groundtruth.tum");
  ASSERT_EQ(tum.size(), 7u);  // start and the end of each of the six 50 ms steps

  sim::WorldOptions world_options = scenario.world;
  world_options.render_images = false;
  sim::World world(sim::BuildScenarioScene(scenario), world_options);
  for (std::size_t i = 0; i < tum.size(); ++i) {
    EXPECT_EQ(tum[i].t_ns, static_cast<Timestamp>(i) * 50'000'000);
    world.StepTo(tum[i].t_ns);
    EXPECT_THAT(tum[i].T_world_x, PoseNear(world.VehicleState(0).T_world_body, 1e-9));
  }
}

TEST(SimExport, TwoVehiclesWriteTwoMavFolders) {
  const fs::path out = FreshDir("two_vehicles");
  const SimExportSummary summary =
      ExportScenario(MakeTinyScenario({.num_vehicles = 2, .duration_s = 0.5}), out, NoImages());
  EXPECT_THAT(summary.vehicle_dirs, ElementsAre(out / "mav0", out / "mav1"));
  EXPECT_THAT(io::ListEurocMavFolders(out), ElementsAre(out / "mav0", out / "mav1"));
  for (const char* mav : {"mav0", "mav1"}) {
    const io::EurocDataset dataset = io::ReadEurocDataset(out / mav);
    ASSERT_EQ(dataset.imus.size(), 1u) << mav;
    ExpectCount(dataset.imus[0].samples.size(), 0.5, 200.0, mav);
    ASSERT_EQ(dataset.cameras.size(), 1u) << mav;
    EXPECT_TRUE(dataset.cameras[0].frames.empty()) << "--no-images writes no frames";
    EXPECT_TRUE(fs::exists(out / mav / "groundtruth.tum"));
  }
  // Each vehicle flies its own circle (centres 3 m apart).
  const Trajectory t0 = io::ReadTumTrajectory(out / "mav0/groundtruth.tum");
  const Trajectory t1 = io::ReadTumTrajectory(out / "mav1/groundtruth.tum");
  ASSERT_EQ(t0.size(), t1.size());
  EXPECT_NEAR((t1[0].T_world_x.translation() - t0[0].T_world_x.translation()).x(), 3.0, 1e-9);
  EXPECT_EQ(io::CheckEurocDataset(out).num_errors, 0);
}

TEST(SimExport, SameScenarioGivesByteIdenticalFiles) {
  const sim::Scenario scenario = MakeTinyScenario({.duration_s = 0.5});
  const fs::path a = FreshDir("same_a");
  const fs::path b = FreshDir("same_b");
  EXPORT_OR_SKIP(first, scenario, a);
  ExportScenario(scenario, b);
  const auto files_a = ReadTree(a);
  const auto files_b = ReadTree(b);
  EXPECT_GT(files_a.size(), 15u);  // images, csv, yaml, tum, ply
  ASSERT_EQ(files_a.size(), files_b.size());
  for (const auto& [name, content] : files_a) {
    ASSERT_TRUE(files_b.contains(name)) << name;
    EXPECT_TRUE(files_b.at(name) == content) << name << " differs";
  }
}

TEST(SimExport, ExportWithoutImagesIsDeterministicToo) {
  const sim::Scenario scenario = MakeTinyScenario({.num_vehicles = 2, .duration_s = 0.3});
  const fs::path a = FreshDir("same_noimg_a");
  const fs::path b = FreshDir("same_noimg_b");
  ExportScenario(scenario, a, NoImages());
  ExportScenario(scenario, b, NoImages());
  EXPECT_EQ(ReadTree(a), ReadTree(b));
}

TEST(SimExport, DepthAndColourCameras) {
  const fs::path out = FreshDir("depth_colour");
  EXPORT_OR_SKIP(
      summary, MakeTinyScenario({.duration_s = 0.3, .grey = false, .colour = true, .depth = true}),
      out);
  const io::EurocDataset dataset = io::ReadEurocDataset(out / "mav0");
  ASSERT_EQ(dataset.cameras.size(), 1u);
  ASSERT_EQ(dataset.depth_cameras.size(), 1u);
  const io::EurocDepthStream& depth = dataset.depth_cameras[0];
  EXPECT_EQ(depth.name, "cam0_depth");
  EXPECT_EQ(depth.frames.size(), dataset.cameras[0].frames.size());
  EXPECT_EQ(summary.num_depth_maps, static_cast<std::int64_t>(depth.frames.size()));
  ASSERT_FALSE(depth.frames.empty());
  EXPECT_EQ(dataset.cameras[0].LoadImage(0, io::ImageReadMode::kUnchanged).type(), CV_8UC3);
  // Looking straight down from 1.48 m (body at 1.5 m, camera 2 cm below it) onto the floor.
  const cv::Mat z = depth.LoadDepth(0);
  ASSERT_EQ(z.type(), CV_32FC1);
  EXPECT_EQ(z.cols, 160);
  EXPECT_NEAR(z.at<float>(60, 80), 1.48, 0.002);  // millimetre PNG
  EXPECT_EQ(io::CheckEurocDataset(out).num_errors, 0);
}

TEST(SimExport, WritesTheSceneMeshInWorldCoordinates) {
  const fs::path out = FreshDir("scene_mesh");
  const sim::Scenario scenario = MakeTinyScenario({.duration_s = 0.1});
  ExportScenario(scenario, out, NoImages());
  const TriangleMesh mesh = io::ReadPlyMesh(out / "scene_mesh.ply");
  const sim::Scene scene = sim::BuildScenarioScene(scenario);
  EXPECT_EQ(static_cast<int>(mesh.triangles.size()), scene.num_triangles());
  Eigen::AlignedBox3d bounds;
  for (const Eigen::Vector3d& p : mesh.vertices) bounds.extend(p);
  EXPECT_LT((bounds.min() - scene.Bounds().min()).norm(), 1e-3);
  EXPECT_LT((bounds.max() - scene.Bounds().max()).norm(), 1e-3);
  EXPECT_FALSE(fs::exists(out / "structure_gt.ply")) << "the floor scene has no structure";
  EXPECT_FALSE(fs::exists(out / "scenario.yaml")) << "a scenario built in code has no file";
}

TEST(SimExport, WritesTheStructureGroundTruth) {
  const fs::path out = FreshDir("structure");
  const sim::Scenario scenario = MakeTinyScenario({.duration_s = 0.1, .scene = "structure"});
  ExportScenario(scenario, out, NoImages());
  const TriangleMesh structure = io::ReadPlyMesh(out / "structure_gt.ply");
  const sim::WorldMesh expected = sim::StructureGroundTruth(sim::BuildScenarioScene(scenario));
  EXPECT_EQ(structure.triangles.size(), expected.triangles.size());
  ASSERT_EQ(structure.vertices.size(), expected.vertices.size());
  for (std::size_t i = 0; i < expected.vertices.size(); i += 97) {
    EXPECT_LT((structure.vertices[i] - expected.vertices[i]).norm(), 1e-4);
  }
}

TEST(SimExport, RefusesANonEmptyFolderUnlessOverwriting) {
  const fs::path out = FreshDir("overwrite");
  ExportScenario(MakeTinyScenario({.duration_s = 0.4}), out, NoImages());
  { std::ofstream(out / "notes.txt") << "mine"; }
  EXPECT_THAT([&] { ExportScenario(MakeTinyScenario({.duration_s = 0.2}), out, NoImages()); },
              ThrowsMessage<UserError>(AllOf(HasSubstr(out.string()), HasSubstr("--overwrite"))));

  SimExportOptions overwrite = NoImages();
  overwrite.overwrite = true;
  ExportScenario(MakeTinyScenario({.duration_s = 0.2}), out, overwrite);
  // The shorter run replaced the longer one (no stale rows) and left other files alone.
  ExpectCount(io::ReadEurocDataset(out / "mav0").imus[0].samples.size(), 0.2, 200.0, "imu0");
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
}

TEST(SimExport, RefusesAFileAsOutput) {
  const fs::path file = TestTempDir() / "a_file";
  { std::ofstream(file) << "x"; }
  EXPECT_THAT([&] { ExportScenario(MakeTinyScenario({.duration_s = 0.1}), file, NoImages()); },
              ThrowsMessage<InputError>(HasSubstr("a_file")));
}

TEST(SimExport, ReportsProgressUpToTheDuration) {
  const fs::path out = FreshDir("progress");
  SimExportOptions options = NoImages();
  options.step_ns = 40'000'000;
  std::vector<Timestamp> done;
  ExportScenario(MakeTinyScenario({.duration_s = 0.5}), out, options,
                 [&](Timestamp done_ns, Timestamp total_ns) {
                   EXPECT_EQ(total_ns, 500'000'000);
                   done.push_back(done_ns);
                 });
  ASSERT_EQ(done.size(), 13u);  // 12 steps of 40 ms, then the last 20 ms
  EXPECT_EQ(done.front(), 40'000'000);
  EXPECT_EQ(done.back(), 500'000'000);
  EXPECT_TRUE(std::is_sorted(done.begin(), done.end()));
}

TEST(SimExport, StepSizeDoesNotChangeTheData) {
  const sim::Scenario scenario = MakeTinyScenario({.duration_s = 0.3});
  const fs::path a = FreshDir("step_a");
  const fs::path b = FreshDir("step_b");
  SimExportOptions coarse = NoImages();
  coarse.step_ns = 100'000'000;
  SimExportOptions fine = NoImages();
  fine.step_ns = 1'000'000;
  ExportScenario(scenario, a, coarse);
  ExportScenario(scenario, b, fine);
  EXPECT_EQ(ReadTree(a / "mav0/imu0"), ReadTree(b / "mav0/imu0"));
  EXPECT_EQ(ReadTree(a / "mav0/state_groundtruth_estimate0"),
            ReadTree(b / "mav0/state_groundtruth_estimate0"));
  EXPECT_EQ(ReadTree(a / "mav0/sonar0"), ReadTree(b / "mav0/sonar0"));
}

TEST(SimExportOptions, RejectsANonPositiveStep) {
  SimExportOptions options;
  options.step_ns = 0;
  EXPECT_THAT([&] { options.Check(); }, ThrowsMessage<InvalidOptions>(HasSubstr("step_ns")));
}

}  // namespace
}  // namespace mavis::pipelines
