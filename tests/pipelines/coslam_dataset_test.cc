// `mavis coslam DATASET` (pipelines/coslam_dataset.h, apps/commands/coslam_command.cc): the frame
// synchronisation across cameras, the camera list, and bad input - every problem of a dataset is
// an InputError naming the file (and line). Tiny EuRoC datasets are written in the test's temp
// folder; their noise images share nothing, so the map never initialises, which the result
// reports with CoSlamSystem's reason.

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands/commands.h"
#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/pipelines/coslam_dataset.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr int kWidth = 160;
constexpr int kHeight = 120;
constexpr Timestamp kPeriod = 50'000'000;  // 20 Hz

// ---------------------------------------------------------------------------------------------
// Synchronisation

TEST(CoSlamSync, IdenticalStampsGiveOneStepPerFrame) {
  const std::vector<Timestamp> s = {0, kPeriod, 2 * kPeriod, 3 * kPeriod};
  const FrameSync sync = SynchroniseFrames({s, s, s}, 1'000'000);
  ASSERT_EQ(sync.t_ns.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(sync.t_ns[k], s[k]);
    EXPECT_EQ(sync.index[k], std::vector<int>({int(k), int(k), int(k)}));
  }
  EXPECT_EQ(sync.dropped, std::vector<int>({0, 0, 0}));
  EXPECT_EQ(sync.max_offset_ns, std::vector<Timestamp>({0, 0, 0}));
}

TEST(CoSlamSync, OffsetsWithinTheToleranceJoinAndTheLargestIsReported) {
  const std::vector<Timestamp> a = {0, kPeriod, 2 * kPeriod};
  const std::vector<Timestamp> b = {1'500'000, kPeriod - 2'000'000, 2 * kPeriod + 256};
  const FrameSync sync = SynchroniseFrames({a, b}, 3'000'000);
  ASSERT_EQ(sync.t_ns.size(), 3u);
  EXPECT_EQ(sync.t_ns, a);  // the first camera's stamps
  EXPECT_EQ(sync.max_offset_ns[1], 2'000'000);
  EXPECT_EQ(sync.dropped, std::vector<int>({0, 0}));
}

TEST(CoSlamSync, AFrameMissingInOneCameraDropsThatStepOnly) {
  const std::vector<Timestamp> a = {0, kPeriod, 2 * kPeriod, 3 * kPeriod};
  const std::vector<Timestamp> b = {0, 2 * kPeriod, 3 * kPeriod};  // frame 1 lost
  const FrameSync sync = SynchroniseFrames({a, b}, 1'000'000);
  EXPECT_EQ(sync.t_ns, std::vector<Timestamp>({0, 2 * kPeriod, 3 * kPeriod}));
  EXPECT_EQ(sync.index[1], std::vector<int>({2, 1}));
  EXPECT_EQ(sync.dropped, std::vector<int>({1, 0}));
}

TEST(CoSlamSync, OutsideTheToleranceNothingJoins) {
  const std::vector<Timestamp> a = {0, kPeriod, 2 * kPeriod};
  const std::vector<Timestamp> b = {5'000'000, kPeriod + 5'000'000, 2 * kPeriod - 1'000'000};
  const FrameSync sync = SynchroniseFrames({a, b}, 4'000'000);
  EXPECT_EQ(sync.t_ns, std::vector<Timestamp>({2 * kPeriod}));
  EXPECT_EQ(sync.dropped, std::vector<int>({2, 2}));
}

TEST(CoSlamSync, OfTwoFramesNearOneStepTheNearerJoins) {
  // Camera b runs at twice the rate: every other frame of it has no partner.
  const std::vector<Timestamp> a = {0, kPeriod, 2 * kPeriod};
  std::vector<Timestamp> b;
  for (int i = 0; i < 6; ++i) b.push_back(i * kPeriod / 2 + 100);
  const FrameSync sync = SynchroniseFrames({a, b}, kPeriod / 2);
  ASSERT_EQ(sync.t_ns.size(), 3u);
  EXPECT_EQ(sync.index[0][1], 0);
  EXPECT_EQ(sync.index[1][1], 2);
  EXPECT_EQ(sync.index[2][1], 4);
  EXPECT_EQ(sync.dropped, std::vector<int>({0, 3}));
}

TEST(CoSlamSync, FewerThanTwoCamerasOrANegativeToleranceAreRejected) {
  EXPECT_THROW(SynchroniseFrames({{0, 1}}, 0), InvalidOptions);
  EXPECT_THROW(SynchroniseFrames({{0}, {0}}, -1), InvalidOptions);
}

// ---------------------------------------------------------------------------------------------
// The camera list

TEST(CoSlamCameraList, ParsesVehicleAndCameraItems) {
  const std::vector<CoSlamCameraRef> r = ParseCoSlamCameras("mav0/cam0, mav1/cam0,cam1");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].Label(), "mav0/cam0");
  EXPECT_EQ(r[1].Label(), "mav1/cam0");
  EXPECT_EQ(r[2].Label(), "mav0/cam1");  // a bare camera is mav0's
}

TEST(CoSlamCameraList, MalformedItemsAreNamed) {
  EXPECT_THAT([] { ParseCoSlamCameras("mav0/cam0,,mav1/cam0"); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("is empty")));
  EXPECT_THAT([] { ParseCoSlamCameras("mav0/cam0,mav1/"); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("'mav1/'")));
  EXPECT_THAT([] { ParseCoSlamCameras("a/b/c,mav0/cam0"); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("'a/b/c'")));
  EXPECT_THROW(ParseCoSlamStartPoses("truth"), InvalidOptions);
  EXPECT_EQ(ParseCoSlamStartPoses("none"), CoSlamStartPoses::kNone);
}

// ---------------------------------------------------------------------------------------------
// Datasets on disk

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

cv::Mat NoiseImage(std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat image(kHeight, kWidth, CV_8UC1);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      image.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(rng.UniformInt(0, 255));
    }
  }
  return image;
}

std::string CameraYaml(double x_m) {
  return fmt::format(
      "%YAML:1.0\n"
      "sensor_type: camera\n"
      "T_BS:\n  cols: 4\n  rows: 4\n"
      "  data: [1.0, 0.0, 0.0, {}, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]\n"
      "rate_hz: 20\n"
      "resolution: [{}, {}]\n"
      "camera_model: pinhole\n"
      "intrinsics: [100.0, 100.0, 79.5, 59.5]\n"
      "distortion_model: radial-tangential\n"
      "distortion_coefficients: [0.0, 0.0, 0.0, 0.0]\n",
      x_m, kWidth, kHeight);
}

// root/<mav>/<cam> with one noise image per stamp; csv_extra is appended to data.csv verbatim.
void WriteCamera(const fs::path& root, const std::string& mav, const std::string& cam,
                 const std::vector<Timestamp>& stamps, std::uint64_t seed, double x_m = 0.0,
                 const std::string& csv_extra = "") {
  const fs::path dir = root / mav / cam;
  WriteText(dir / "sensor.yaml", CameraYaml(x_m));
  fs::create_directories(dir / "data");
  std::string csv = "#timestamp [ns],filename\n";
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    const std::string file = fmt::format("{}.png", stamps[i]);
    csv += fmt::format("{},{}\n", stamps[i], file);
    cv::imwrite((dir / "data" / file).string(), NoiseImage(seed * 1000 + i));
  }
  WriteText(dir / "data.csv", csv + csv_extra);
}

std::vector<Timestamp> Stamps(int n, Timestamp offset = 0) {
  std::vector<Timestamp> s;
  for (int i = 0; i < n; ++i) s.push_back(kPeriod * (i + 1) + offset);
  return s;
}

fs::path FreshRoot(const std::string& name) {
  const fs::path root = testing::TestTempDir() / name;
  fs::remove_all(root);
  fs::create_directories(root);
  return root;
}

TEST(CoSlamDatasetInput, AMissingDatasetIsNamed) {
  const fs::path missing = testing::TestTempDir() / "no_such_dataset";
  EXPECT_THAT([&] { RunCoSlamOnDataset(missing); },
              ::testing::ThrowsMessage<InputError>(
                  AllOf(HasSubstr("no_such_dataset"), HasSubstr("no such dataset folder"))));
}

TEST(CoSlamDatasetInput, OneVehicleNeedsTheCamerasNamed) {
  const fs::path root = FreshRoot("one_vehicle");
  WriteCamera(root, "mav0", "cam0", Stamps(3), 1);
  EXPECT_THAT([&] { RunCoSlamOnDataset(root); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("--cameras mav0/cam0,mav0/cam1")));
}

TEST(CoSlamDatasetInput, AMissingVehicleOrCameraIsNamed) {
  const fs::path root = FreshRoot("missing_parts");
  WriteCamera(root, "mav0", "cam0", Stamps(3), 1);
  WriteCamera(root, "mav1", "cam0", Stamps(3), 2);
  CoSlamDatasetOptions options;
  options.cameras = ParseCoSlamCameras("mav0/cam0,mav2/cam0");
  EXPECT_THAT([&] { RunCoSlamOnDataset(root, options); },
              ::testing::ThrowsMessage<InputError>(
                  AllOf(HasSubstr("no mav2/ folder"), HasSubstr("mav0, mav1"))));
  options.cameras = ParseCoSlamCameras("mav0/cam0,mav1/cam3");
  EXPECT_THAT([&] { RunCoSlamOnDataset(root, options); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("no camera 'cam3'")));
  options.cameras = ParseCoSlamCameras("mav0/cam0,mav0/cam0");
  EXPECT_THAT([&] { RunCoSlamOnDataset(root, options); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("given twice")));
}

TEST(CoSlamDatasetInput, AMalformedCsvRowIsNamedByFileAndLine) {
  const fs::path root = FreshRoot("bad_csv");
  WriteCamera(root, "mav0", "cam0", Stamps(3), 1);
  WriteCamera(root, "mav1", "cam0", Stamps(3), 2, 0.0, "12x34,foo.png\n");
  EXPECT_THAT([&] { RunCoSlamOnDataset(root); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("mav1/cam0/data.csv:5")));
}

TEST(CoSlamDatasetInput, AnImageThatDoesNotDecodeIsNamedWithItsCsvLine) {
  const fs::path root = FreshRoot("bad_image");
  WriteCamera(root, "mav0", "cam0", Stamps(4), 1);
  WriteCamera(root, "mav1", "cam0", Stamps(4), 2);
  WriteText(root / "mav1" / "cam0" / "data" / fmt::format("{}.png", Stamps(4)[2]), "not a png");
  EXPECT_THAT([&] { RunCoSlamOnDataset(root); },
              ::testing::ThrowsMessage<InputError>(
                  AllOf(HasSubstr("mav1/cam0/data.csv:4"), HasSubstr("cannot be decoded"))));
}

TEST(CoSlamDatasetInput, CamerasWithoutCommonStampsCannotBeSynchronised) {
  const fs::path root = FreshRoot("no_common_stamps");
  WriteCamera(root, "mav0", "cam0", Stamps(3), 1);
  WriteCamera(root, "mav1", "cam0", Stamps(3, kPeriod / 2), 2);  // 25 ms off
  EXPECT_THAT([&] { RunCoSlamOnDataset(root); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("cannot be synchronised")));
}

// Dropped frames are counted and reported; a map that cannot initialise is a result with the
// system's reason, not an error.
TEST(CoSlamDatasetRun, DroppedFramesAndAMapThatNeverInitialisesAreReported) {
  const fs::path root = FreshRoot("dropped");
  std::vector<Timestamp> b = Stamps(6);
  b.erase(b.begin() + 2);  // mav1 lost its third frame
  WriteCamera(root, "mav0", "cam0", Stamps(6), 1);
  WriteCamera(root, "mav1", "cam0", b, 2);
  const CoSlamDatasetResult r = RunCoSlamOnDataset(root);
  const CoSlamDatasetMetrics& m = r.metrics;
  EXPECT_EQ(m.num_steps, 5);
  EXPECT_EQ(m.dropped_frames, std::vector<int>({1, 0}));
  EXPECT_FALSE(m.initialised);
  EXPECT_FALSE(m.init_reason.empty());
  EXPECT_FALSE(m.has_ground_truth);
  ASSERT_EQ(m.cameras.size(), 2u);
  EXPECT_EQ(m.cameras[0].num_pose_steps, 0);
  // Two vehicles without ground truth: nothing is known about where they start.
  EXPECT_EQ(r.cameras[0].start_pose_source, "none (no ground truth)");
  const std::string summary = FormatCoSlamDatasetSummary(r);
  EXPECT_THAT(summary, HasSubstr("NOT initialised"));
  EXPECT_THAT(summary, HasSubstr("dropped frames 1"));
  bool reported = false;
  for (const std::string& e : r.events) reported = reported || e.find("1 of 6 frames") != e.npos;
  EXPECT_TRUE(reported);

  const fs::path out = testing::TestTempDir() / "dropped_run";
  fs::remove_all(out);
  fs::create_directories(out);
  WriteCoSlamDatasetRun(out, r);
  for (const char* f : {"cam0_estimate.tum", "cam1_estimate.tum", "health.csv", "timing.csv",
                        "map.ply", "events.txt", "metrics.json", "cameras.txt"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
}

// One vehicle without ground truth (a stereo rig): the bodies sit at the identity and the
// cameras at their calibrated mounts; the rig pair is checked against the calibrated baseline.
TEST(CoSlamDatasetRun, ARigWithoutGroundTruthStartsAtItsCalibration) {
  const fs::path root = FreshRoot("rig");
  WriteCamera(root, "mav0", "cam0", Stamps(3), 1, 0.0);
  WriteCamera(root, "mav0", "cam1", Stamps(3), 2, 0.11);
  CoSlamDatasetOptions options;
  options.cameras = ParseCoSlamCameras("mav0/cam0,mav0/cam1");
  const CoSlamDatasetResult r = RunCoSlamOnDataset(root, options);
  ASSERT_EQ(r.cameras.size(), 2u);
  EXPECT_EQ(r.cameras[1].start_pose_source, "calibration (body at identity)");
  ASSERT_TRUE(r.cameras[1].T_world_cam_start.has_value());
  EXPECT_NEAR(r.cameras[1].T_world_cam_start->translation().x(), 0.11, 1e-12);
  ASSERT_EQ(r.metrics.rig_pairs.size(), 1u);
  EXPECT_NEAR(r.metrics.rig_pairs[0].calibrated_m, 0.11, 1e-12);
  EXPECT_EQ(r.metrics.rig_pairs[0].num_steps, 0);  // never initialised on noise
}

// The command: bad input reaches main() as a UserError (exit code 2 there).
TEST(CoSlamCommand, BadInputIsAUserError) {
  const fs::path root = FreshRoot("cli");
  WriteCamera(root, "mav0", "cam0", Stamps(3), 1);
  const auto run = [](std::vector<std::string> args) {
    CLI::App app;
    apps::RegisterCoslamCommand(app);
    std::vector<const char*> argv = {"mavis"};
    for (const std::string& a : args) argv.push_back(a.c_str());
    app.parse(static_cast<int>(argv.size()), argv.data());
  };
  EXPECT_THROW(run({"coslam", (root / "missing").string(), "--no-progress"}), InputError);
  EXPECT_THROW(run({"coslam", root.string(), "--cameras", "mav0/cam0,,x", "--no-progress"}),
               InvalidOptions);
  EXPECT_THROW(run({"coslam", root.string(), "--no-progress"}), InputError);  // one vehicle
}

}  // namespace
}  // namespace mavis::pipelines
