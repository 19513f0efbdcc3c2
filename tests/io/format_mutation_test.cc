// Seeded random mutations of valid files: every reader must either succeed or throw InputError,
// never crash, hang or throw anything else (a YAML::Exception, std::out_of_range, a failed
// MAVIS_CHECK).

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <typeinfo>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/io/kalibr_yaml.h"
#include "mavis/io/kitti_odometry.h"
#include "mavis/io/ply.h"
#include "mavis/io/trajectory_file.h"
#include "mavis/io/tum_trajectory.h"
#include "test_support.h"

namespace mavis::io {
namespace {

using ::mavis::testing::RandomPose;
using ::mavis::testing::TestTempDir;

std::string FileBytes(const std::function<void(const std::filesystem::path&)>& write) {
  const auto path = TestTempDir() / "seed_file";
  write(path);
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Characters that make mutations land on the parsers' decisions rather than only on junk.
constexpr std::string_view kAlphabet = "0123456789.-+eE nN \t\n\r,:#[]{}'\"abcxyz\x00\xff";

std::string Mutate(std::string s, Rng& rng) {
  const int num_edits = static_cast<int>(rng.UniformInt(1, 3));
  for (int e = 0; e < num_edits; ++e) {
    const auto size = static_cast<std::int64_t>(s.size());
    const auto at =
        static_cast<std::size_t>(rng.UniformInt(0, std::max<std::int64_t>(size - 1, 0)));
    auto random_char = [&] {
      return rng.Uniform() < 0.8
                 ? kAlphabet[static_cast<std::size_t>(rng.UniformInt(0, kAlphabet.size() - 1))]
                 : static_cast<char>(rng.UniformInt(0, 255));
    };
    switch (rng.UniformInt(0, 5)) {
      case 0:
        if (!s.empty()) s[at] = random_char();
        break;
      case 1:
        if (!s.empty()) s.erase(at, static_cast<std::size_t>(rng.UniformInt(1, 8)));
        break;
      case 2:
        for (int i = static_cast<int>(rng.UniformInt(1, 6)); i > 0; --i)
          s.insert(s.begin() + at, random_char());
        break;
      case 3:
        if (!s.empty()) s.insert(at, s.substr(at, static_cast<std::size_t>(rng.UniformInt(1, 40))));
        break;
      case 4:
        s.resize(at);
        break;
      default:
        if (s.size() > 1)
          std::swap(s[at], s[static_cast<std::size_t>(rng.UniformInt(0, size - 1))]);
    }
  }
  return s;
}

// 500 mutations per format keep the test under half a second; set MAVIS_FORMAT_MUTATIONS for a
// longer run (50 000 per format took 38 s).
int NumIterations() {
  const char* env = std::getenv("MAVIS_FORMAT_MUTATIONS");
  return env != nullptr ? std::max(1, std::atoi(env)) : 500;
}

// Unlink, then create: ext4 flushes a file rewritten through O_TRUNC on close, which made this
// test wait 20 times longer on disk than it computes.
void Rewrite(const std::filesystem::path& path, const std::string& content) {
  std::filesystem::remove(path);
  std::ofstream out(path, std::ios::binary);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
}

struct Case {
  std::string name;
  std::string seed_content;
  std::function<void(const std::filesystem::path&)> read;
};

std::vector<Case> MakeCases() {
  Rng rng(/*seed=*/17);
  Trajectory trajectory;
  for (int i = 0; i < 6; ++i)
    trajectory.push_back({1403715273262142976 + i * 50'000'000, RandomPose(rng)});

  PointCloud cloud;
  for (int i = 0; i < 6; ++i) {
    cloud.points.push_back(rng.Gaussian3());
    cloud.normals.push_back(rng.Gaussian3().normalized());
    cloud.colors.push_back(Rgb8(10, 20, static_cast<std::uint8_t>(i)));
  }
  cloud.fields.push_back({"confidence", std::vector<float>(6, 0.5f)});
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};

  std::vector<Case> cases;
  cases.push_back({"tum", FileBytes([&](const auto& p) { WriteTumTrajectory(p, trajectory); }),
                   [](const auto& p) { ReadTumTrajectory(p); }});
  cases.push_back({"trajectory_auto", FileBytes([&](const auto& p) {
                     WriteTrajectory(p, trajectory, TrajectoryFormat::kEurocCsv);
                   }),
                   [](const auto& p) { ReadTrajectory(p); }});
  cases.push_back({"kitti_poses", FileBytes([&](const auto& p) { WriteKittiPoses(p, trajectory); }),
                   [](const auto& p) { ReadTrajectory(p, TrajectoryFormat::kAuto); }});
  cases.push_back({"kitti_times", "0.000000e+00\n1.038752e-01\n2.078941e-01\n3.117497e-01\n",
                   [](const auto& p) { ReadKittiTimes(p); }});
  cases.push_back(
      {"kitti_calib",
       "P0: 7.070912e+02 0 6.018873e+02 0 0 7.070912e+02 1.831104e+02 0 0 0 1 0\n"
       "P1: 7.070912e+02 0 6.018873e+02 -3.798145e+02 0 7.070912e+02 1.831104e+02 0 0 0 1 0\n"
       "Tr: 0 -1 0 0.1 0 0 -1 0.2 1 0 0 0.3\n",
       [](const auto& p) { ReadKittiCalibration(p); }});
  cases.push_back({"kalibr_camchain",
                   "cam0:\n  camera_model: pinhole\n  distortion_model: radtan\n"
                   "  intrinsics: [458.654, 457.296, 367.215, 248.375]\n"
                   "  distortion_coeffs: [-0.28, 0.07, 0.0002, 1.7e-05]\n  resolution: [752, 480]\n"
                   "  T_cam_imu:\n  - [0, 1, 0, 0.1]\n  - [-1, 0, 0, 0.2]\n  - [0, 0, 1, 0.3]\n"
                   "  - [0, 0, 0, 1]\n  timeshift_cam_imu: 0.005\n"
                   "cam1: {camera_model: pinhole, distortion_model: equidistant, intrinsics: [457, "
                   "456, 380, 255],"
                   " distortion_coeffs: [0.01, -0.02, 0.003, -0.0004], resolution: [752, 480],"
                   " T_cn_cnm1: [[1, 0, 0, -0.11], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}\n",
                   [](const auto& p) { ReadKalibrCamchain(p); }});
  cases.push_back({"kalibr_imu",
                   "imu0:\n  T_i_b: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n"
                   "  accelerometer_noise_density: 0.002\n  accelerometer_random_walk: 0.003\n"
                   "  gyroscope_noise_density: 0.00016968\n  gyroscope_random_walk: 1.9393e-05\n"
                   "  update_rate: 200.0\n",
                   [](const auto& p) { ReadKalibrImu(p); }});
  cases.push_back({"ply_ascii_cloud", FileBytes([&](const auto& p) {
                     WritePly(p, cloud, {.format = PlyFormat::kAscii});
                   }),
                   [](const auto& p) { ReadPlyPointCloud(p); }});
  cases.push_back({"ply_ascii_mesh", FileBytes([&](const auto& p) {
                     WritePly(p, mesh, {.format = PlyFormat::kAscii});
                   }),
                   [](const auto& p) { ReadPlyMesh(p); }});
  cases.push_back({"ply_binary_cloud", FileBytes([&](const auto& p) { WritePly(p, cloud); }),
                   [](const auto& p) { ReadPlyPointCloud(p); }});
  cases.push_back({"ply_binary_mesh", FileBytes([&](const auto& p) {
                     WritePly(p, mesh, {.format = PlyFormat::kBinaryBigEndian});
                   }),
                   [](const auto& p) { ReadPlyMesh(p); }});
  return cases;
}

TEST(FormatMutation, ReadersSucceedOrThrowInputError) {
  // Thousands of mutated files would log thousands of warnings (made-up KITTI stamps, ...).
  const spdlog::level::level_enum log_level = spdlog::get_level();
  spdlog::set_level(spdlog::level::err);
  const auto path = TestTempDir() / "mutated";
  const std::vector<Case> cases = MakeCases();
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    Rewrite(path, c.seed_content);
    ASSERT_NO_THROW(c.read(path)) << c.name << ": the unmutated file must read";
    Rng rng(/*seed=*/100 + k);
    int num_ok = 0;
    int num_rejected = 0;
    for (int iteration = 0; iteration < NumIterations(); ++iteration) {
      const std::string content = Mutate(c.seed_content, rng);
      Rewrite(path, content);
      try {
        c.read(path);
        ++num_ok;
      } catch (const InputError&) {
        ++num_rejected;
      } catch (const std::exception& e) {
        ADD_FAILURE() << c.name << " iteration " << iteration << ": " << typeid(e).name() << ": "
                      << e.what() << "\n--- content ---\n"
                      << content;
      }
    }
    // Both outcomes must occur, or the mutations are not reaching the parser.
    EXPECT_GT(num_ok, 0) << c.name;
    EXPECT_GT(num_rejected, 100) << c.name;
  }
  spdlog::set_level(log_level);
}

}  // namespace
}  // namespace mavis::io
