// Robustness: seeded random mutations of valid EuRoC files (byte flips, truncations, inserted
// junk, deleted or repeated spans). Every reader must either succeed or throw InputError; the
// checker must never throw. Anything else (a crash, std::logic_error, a yaml-cpp or OpenCV
// exception leaking out) fails the test and prints the input.

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include "euroc_test_data.h"
#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/io/euroc_check.h"
#include "mavis/io/euroc_csv.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/euroc_sensor_yaml.h"
#include "test_support.h"

namespace mavis::io {
namespace {

namespace fs = std::filesystem;
using ::mavis::testing::TestTempDir;

std::string Mutate(std::string text, Rng& rng) {
  static const char* const kJunk[] = {
      ",",     "\n", "nan", "inf",       "1e999", "-",  "[",  "]",        "{",
      "}",     ":",  "#",   "%YAML:1.0", "\r",    "'",  "\"", "  ",       "99999999999999999999",
      "0x1p3", "..", "/",   "\t",        "*&a",   "- ", "? ", "!!binary", "1,2,3,4,5,6,7,8"};
  const int num_mutations = static_cast<int>(rng.UniformInt(1, 4));
  for (int m = 0; m < num_mutations; ++m) {
    const auto pos = [&] {
      return static_cast<std::size_t>(rng.UniformInt(0, static_cast<std::int64_t>(text.size())));
    };
    switch (rng.UniformInt(0, 5)) {
      case 0:  // flip one bit
        if (!text.empty()) {
          const std::size_t i = pos() % text.size();
          text[i] = static_cast<char>(text[i] ^ (1 << rng.UniformInt(0, 7)));
        }
        break;
      case 1:  // random byte
        if (!text.empty()) text[pos() % text.size()] = static_cast<char>(rng.UniformInt(0, 255));
        break;
      case 2:  // truncate
        text.resize(pos());
        break;
      case 3:  // insert junk
        text.insert(pos(), kJunk[rng.UniformInt(0, std::size(kJunk) - 1)]);
        break;
      case 4: {  // delete a span
        const std::size_t a = pos();
        text.erase(a, static_cast<std::size_t>(rng.UniformInt(0, 40)));
        break;
      }
      default: {  // repeat a span
        const std::size_t a = pos();
        text.insert(pos(), text.substr(a, static_cast<std::size_t>(rng.UniformInt(0, 60))));
        break;
      }
    }
  }
  return text;
}

// Runs read() on mutated copies of `valid` written to `path`; returns how many succeeded.
int Fuzz(const fs::path& path, const std::string& valid, int iterations, std::uint64_t seed,
         const std::function<void()>& read) {
  Rng rng(seed);
  int num_ok = 0;
  for (int i = 0; i < iterations; ++i) {
    const std::string text = Mutate(valid, rng);
    testing::WriteText(path, text);
    try {
      read();
      ++num_ok;
    } catch (const InputError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "iteration " << i << ": " << typeid(e).name() << ": " << e.what()
                    << "\ninput:\n"
                    << text;
    }
  }
  return num_ok;
}

TEST(EurocFuzz, CsvReadersSucceedOrThrowInputError) {
  const fs::path dir = TestTempDir();
  const fs::path csv = dir / "data.csv";
  const int imu_ok = Fuzz(csv, testing::ImuCsvText(30), 400, 1, [&] { ReadEurocImuCsv(csv); });
  const int cam_ok = Fuzz(csv, testing::CameraCsvText(30), 300, 2, [&] { ReadEurocImageCsv(csv); });
  const int gt_ok =
      Fuzz(csv, testing::GroundTruthCsvText(20), 300, 3, [&] { ReadEurocGroundTruthCsv(csv); });
  // The mutations must exercise both outcomes, or the test proves nothing.
  EXPECT_GT(imu_ok, 10);
  EXPECT_LT(imu_ok, 390);
  EXPECT_GT(cam_ok, 10);
  EXPECT_GT(gt_ok, 5);
}

TEST(EurocFuzz, YamlReaderSucceedsOrThrowsInputError) {
  const fs::path yaml = TestTempDir() / "sensor.yaml";
  const int cam_ok =
      Fuzz(yaml, testing::CameraYamlText(), 400, 4, [&] { ReadEurocSensorYaml(yaml, "cam0"); });
  const int imu_ok =
      Fuzz(yaml, testing::ImuYamlText(), 300, 5, [&] { ReadEurocSensorYaml(yaml, "imu0"); });
  EXPECT_GT(cam_ok, 10);
  EXPECT_LT(cam_ok, 390);
  EXPECT_GT(imu_ok, 10);
}

TEST(EurocFuzz, DatasetReaderAndCheckerSurviveMutatedFiles) {
  const auto begin = std::chrono::steady_clock::now();
  // The reader logs each tolerated problem; hundreds of them here would only be noise.
  const auto level = spdlog::get_level();
  spdlog::set_level(spdlog::level::err);
  const fs::path dir =
      testing::WriteSmallEuroc(TestTempDir() / "ds", {.num_frames = 3, .num_imu = 20});
  const fs::path mav0 = dir / "mav0";
  struct Target {
    fs::path path;
    std::string valid;
  };
  const Target targets[] = {{mav0 / "cam0/sensor.yaml", testing::CameraYamlText()},
                            {mav0 / "cam1/data.csv", testing::CameraCsvText(3)},
                            {mav0 / "imu0/sensor.yaml", testing::ImuYamlText()},
                            {mav0 / "imu0/data.csv", testing::ImuCsvText(20)},
                            {mav0 / "state_groundtruth_estimate0/data.csv",
                             testing::GroundTruthCsvText(50, testing::kT0 + 1'000'000)}};
  std::uint64_t seed = 100;
  for (const Target& target : targets) {
    Fuzz(target.path, target.valid, 40, seed++, [&] {
      try {
        CheckEurocDataset(dir);
      } catch (const std::exception& e) {
        ADD_FAILURE() << "CheckEurocDataset threw: " << e.what();
      }
      ReadEurocDataset(dir);
    });
    testing::WriteText(target.path, target.valid);
  }
  spdlog::set_level(level);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  EXPECT_LT(seconds, 2.0);
}

}  // namespace
}  // namespace mavis::io
