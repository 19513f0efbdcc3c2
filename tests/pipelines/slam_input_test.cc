// Bad input to `mavis slam` (pipelines/slam_run.h, apps/commands/slam_command.cc): every
// problem of a dataset is an InputError naming the file and line, which the CLI turns into one
// line and exit code 2. Tiny EuRoC and KITTI datasets are written in the test's temp folder.

#include <cstdlib>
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
#include "mavis/pipelines/slam_dataset.h"
#include "mavis/pipelines/slam_run.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr int kWidth = 160;
constexpr int kHeight = 120;

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

cv::Mat NoiseImage(int width, int height, std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat image(height, width, CV_8UC1);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      image.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(rng.UniformInt(0, 255));
    }
  }
  return image;
}

std::string CameraYaml() {
  return fmt::format(
      "%YAML:1.0\n"
      "sensor_type: camera\n"
      "T_BS:\n  cols: 4\n  rows: 4\n"
      "  data: [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]\n"
      "rate_hz: 20\n"
      "resolution: [{}, {}]\n"
      "camera_model: pinhole\n"
      "intrinsics: [100.0, 100.0, 79.5, 59.5]\n"
      "distortion_model: radial-tangential\n"
      "distortion_coefficients: [0.0, 0.0, 0.0, 0.0]\n",
      kWidth, kHeight);
}

// mav0/cam0 with one image per stamp; `bad` maps a row to what goes wrong with its image.
enum class Bad { kNone, kEmptyFile, kWrongSize, kNotAnImage };
fs::path WriteEuroc(const std::string& name, const std::vector<std::int64_t>& stamps,
                    int bad_row = -1, Bad bad = Bad::kNone) {
  const fs::path root = testing::TestTempDir() / name;
  fs::remove_all(root);
  const fs::path cam = root / "mav0" / "cam0";
  WriteText(cam / "sensor.yaml", CameraYaml());
  std::string csv = "#timestamp [ns],filename\n";
  fs::create_directories(cam / "data");
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    const std::string file = fmt::format("{}.png", stamps[i]);
    csv += fmt::format("{},{}\n", stamps[i], file);
    const fs::path image = cam / "data" / file;
    if (static_cast<int>(i) == bad_row && bad == Bad::kEmptyFile) {
      WriteText(image, "");
    } else if (static_cast<int>(i) == bad_row && bad == Bad::kNotAnImage) {
      WriteText(image, "this is not a PNG file\n");
    } else if (static_cast<int>(i) == bad_row && bad == Bad::kWrongSize) {
      cv::imwrite(image.string(), NoiseImage(kWidth / 2, kHeight / 2, i + 1));
    } else {
      cv::imwrite(image.string(), NoiseImage(kWidth, kHeight, i + 1));
    }
  }
  WriteText(cam / "data.csv", csv);
  return root;
}

std::vector<std::int64_t> Stamps(int n) {
  std::vector<std::int64_t> t;
  for (int i = 0; i < n; ++i) t.push_back(1'000'000'000 + i * 50'000'000LL);
  return t;
}

SlamRunOptions Quiet() {
  SlamRunOptions options;
  options.slam.mapping_thread = false;
  return options;
}

template <typename F>
std::string InputErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

TEST(SlamInput, EmptyImageFileIsNamedWithItsCsvLine) {
  const fs::path d = WriteEuroc("empty_image", Stamps(4), /*bad_row=*/2, Bad::kEmptyFile);
  EXPECT_THAT(InputErrorOf([&] { RunSlamOnDataset(d, Quiet()); }),
              AllOf(HasSubstr("data.csv:4"), HasSubstr("1100000000.png"), HasSubstr("empty")));
}

TEST(SlamInput, UndecodableImageIsNamed) {
  const fs::path d = WriteEuroc("bad_png", Stamps(4), /*bad_row=*/1, Bad::kNotAnImage);
  EXPECT_THAT(
      InputErrorOf([&] { RunSlamOnDataset(d, Quiet()); }),
      AllOf(HasSubstr("data.csv:3"), HasSubstr("1050000000.png"), HasSubstr("cannot be decoded")));
}

TEST(SlamInput, ImageOfTheWrongSizeIsNamed) {
  const fs::path d = WriteEuroc("wrong_size", Stamps(4), /*bad_row=*/3, Bad::kWrongSize);
  EXPECT_THAT(InputErrorOf([&] { RunSlamOnDataset(d, Quiet()); }),
              AllOf(HasSubstr("data.csv:5"), HasSubstr("is 80x60, but camera cam0 is 160x120")));
}

TEST(SlamInput, FramesOutOfOrderAreRejectedWithTheLine) {
  std::vector<std::int64_t> t = Stamps(5);
  std::swap(t[2], t[3]);
  const fs::path d = WriteEuroc("out_of_order", t);
  EXPECT_THAT(InputErrorOf([&] { RunSlamOnDataset(d, Quiet()); }),
              AllOf(HasSubstr("data.csv:5"), HasSubstr("1100000000")));
}

TEST(SlamInput, RepeatedStampIsRejected) {
  std::vector<std::int64_t> t = Stamps(4);
  t[2] = t[1];
  const fs::path d = WriteEuroc("repeated", t);
  EXPECT_THAT(InputErrorOf([&] { RunSlamOnDataset(d, Quiet()); }), HasSubstr("data.csv:4"));
}

TEST(SlamInput, DatasetWithoutACameraIsRejected) {
  const fs::path root = testing::TestTempDir() / "no_camera";
  fs::remove_all(root);
  WriteText(root / "mav0" / "leica0" / "data.csv",
            "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m]\n1000,0,0,0\n2000,0,0,0\n");
  EXPECT_THAT(InputErrorOf([&] { RunSlamOnDataset(root, Quiet()); }),
              AllOf(HasSubstr("mav0"), HasSubstr("no camera")));
}

TEST(SlamInput, MissingNamedCameraListsTheOnesThereAre) {
  const fs::path d = WriteEuroc("named_camera", Stamps(3));
  SlamRunOptions options = Quiet();
  options.dataset.camera = "cam1";
  EXPECT_THAT(InputErrorOf([&] { RunSlamOnDataset(d, options); }),
              AllOf(HasSubstr("no camera 'cam1'"), HasSubstr("it has cam0")));
}

TEST(SlamInput, FolderThatIsNoDatasetIsRejected) {
  const fs::path root = testing::TestTempDir() / "not_a_dataset";
  fs::remove_all(root);
  fs::create_directories(root / "something");
  EXPECT_THAT(InputErrorOf([&] { OpenSlamDataset(root); }), HasSubstr("not an EuRoC dataset"));
  EXPECT_THAT(InputErrorOf([&] { OpenSlamDataset(root / "missing"); }), HasSubstr("no such"));
}

fs::path WriteKitti(const std::string& name, const std::string& times, int num_images) {
  const fs::path root = testing::TestTempDir() / name;
  fs::remove_all(root);
  const fs::path seq = root / "sequences" / "07";
  WriteText(seq / "calib.txt",
            "P0: 100 0 79.5 0 0 100 59.5 0 0 0 1 0\n"
            "P1: 100 0 79.5 -53.7 0 100 59.5 0 0 0 1 0\n");
  WriteText(seq / "times.txt", times);
  fs::create_directories(seq / "image_0");
  for (int i = 0; i < num_images; ++i) {
    cv::imwrite((seq / "image_0" / fmt::format("{:06d}.png", i)).string(),
                NoiseImage(kWidth, kHeight, 100 + i));
  }
  return root;
}

TEST(SlamInput, KittiLayoutIsRecognised) {
  const fs::path root = WriteKitti("kitti_ok", "0.0\n0.1\n0.2\n0.3\n", 3);
  const SlamDataset d = OpenSlamDataset(root);
  EXPECT_EQ(d.format, SlamDatasetFormat::kKitti);
  EXPECT_EQ(d.camera_name, "image_0");
  ASSERT_EQ(d.images.size(), 3u);
  EXPECT_EQ(d.images[1].t_ns, 100'000'000);
  EXPECT_EQ(d.camera->width(), kWidth);
  EXPECT_TRUE(d.ground_truth.empty());  // no poses/07.txt
  // The sequence folder itself works too.
  EXPECT_EQ(OpenSlamDataset(root / "sequences" / "07").images.size(), 3u);
  // image_1 is not there.
  EXPECT_THAT(InputErrorOf([&] { OpenSlamDataset(root, {.camera = "cam1", .mav_folder = ""}); }),
              HasSubstr("no camera cam1"));
}

TEST(SlamInput, KittiStampsOutOfOrderAreRejectedWithTheLine) {
  const fs::path root = WriteKitti("kitti_order", "0.0\n0.2\n0.1\n", 3);
  EXPECT_THAT(InputErrorOf([&] { OpenSlamDataset(root); }), HasSubstr("times.txt:3"));
}

TEST(SlamInput, BlackFramesOption) {
  const BlackFrames b = ParseBlackFrames("8.5:1");
  EXPECT_DOUBLE_EQ(b.start_s, 8.5);
  EXPECT_DOUBLE_EQ(b.duration_s, 1.0);
  EXPECT_TRUE(b.Contains(9.0));
  EXPECT_FALSE(b.Contains(9.5));
  for (const std::string bad : {"8", "8:", ":1", "8:0", "-1:1", "8:1x", "a:b"}) {
    EXPECT_THROW(ParseBlackFrames(bad), InvalidOptions) << bad;
  }
}

TEST(SlamInput, GroundTruthIsInterpolatedAtTheFrameStamps) {
  const Trajectory gt = {{0, SE3d(SO3d(), Eigen::Vector3d(0, 0, 0))},
                         {100, SE3d(SO3d::RotZ(0.2), Eigen::Vector3d(1, 0, 0))}};
  const Trajectory at = GroundTruthAtStamps(gt, {-10, 0, 25, 100, 130});
  ASSERT_EQ(at.size(), 3u);  // -10 and 130 are outside
  EXPECT_EQ(at[1].t_ns, 25);
  EXPECT_NEAR(at[1].T_world_x.rotation().angle(), 0.05, 1e-12);
  EXPECT_TRUE(GroundTruthAtStamps(gt, {50}, /*max_gap_ns=*/99).empty());
}

// The command: a bad dataset is a UserError (main.cc: exit code 2), and the binary says so.
TEST(SlamCommand, BadDatasetIsAUserError) {
  const fs::path d = WriteEuroc("cli_wrong_size", Stamps(3), /*bad_row=*/1, Bad::kWrongSize);
  CLI::App app;
  apps::RegisterSlamCommand(app);
  const std::string dataset = d.string();
  const char* argv[] = {"mavis", "slam", dataset.c_str(), "--no-progress", "--single-thread"};
  EXPECT_THROW(app.parse(5, const_cast<char**>(argv)), InputError);
}

#ifdef MAVIS_CLI
TEST(SlamCommand, ExitCodeTwoWithFileAndLine) {
  const fs::path d = WriteEuroc("cli_exit", Stamps(3), /*bad_row=*/2, Bad::kEmptyFile);
  const fs::path log = testing::TestTempDir() / "cli_exit.log";
  const std::string command =
      fmt::format("'{}' slam '{}' --no-progress > '{}' 2>&1", MAVIS_CLI, d.string(), log.string());
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text, AllOf(HasSubstr("data.csv:4"), HasSubstr("is empty")));
}
#endif

}  // namespace
}  // namespace mavis::pipelines
