// Robustness: seeded random mutations of valid EuRoC files (byte flips, truncations, inserted
// junk, deleted or repeated spans). Every reader must either succeed or throw InputError; the
// checker must never throw. Anything else (a crash, std::logic_error, a yaml-cpp or OpenCV
// exception leaking out) fails the test and prints the input.

#include <ctime>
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

// Process CPU time: the machine may be shared, and the budget is about this code's work.
double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// Runs read(text) on mutated copies of `valid`; returns how many succeeded.
int Fuzz(const std::string& valid, int iterations, std::uint64_t seed,
         const std::function<void(const std::string&)>& read) {
  Rng rng(seed);
  int num_ok = 0;
  for (int i = 0; i < iterations; ++i) {
    const std::string text = Mutate(valid, rng);
    try {
      read(text);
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

TEST(EurocFuzz, CsvParsersSucceedOrThrowInputError) {
  const double cpu0 = CpuSeconds();
  const fs::path csv = "imu0/data.csv";
  IssueLog log;
  const int imu_ok = Fuzz(testing::ImuCsvText(30), 1000, 1,
                          [&](const std::string& t) { ParseEurocImuCsv(t, csv, log); });
  const int cam_ok = Fuzz(testing::CameraCsvText(30), 600, 2,
                          [&](const std::string& t) { ParseEurocImageCsv(t, csv, log); });
  const int gt_ok = Fuzz(testing::GroundTruthCsvText(20), 600, 3,
                         [&](const std::string& t) { ParseEurocGroundTruthCsv(t, csv, log); });
  const int leica_ok = Fuzz("#t,x,y,z\n1,2,3,4\n5,6,7,8\n9,1.5e-3,-2,0\n", 300, 4,
                            [&](const std::string& t) { ParseEurocPositionCsv(t, csv, log); });
  const int range_ok = Fuzz("#t,r,v\n10,1.25,1\n20,0,0\n30,2.5e-1,1\n40,3,1\n", 300, 9,
                            [&](const std::string& t) { ParseEurocRangeCsv(t, csv, log); });
  const int altitude_ok = Fuzz("#t,a\n10,1.25\n20,-0.5\n30,2.5e-1\n", 200, 10,
                               [&](const std::string& t) { ParseEurocAltitudeCsv(t, csv, log); });
  const int navdata_ok =
      Fuzz("#h\n7,0.5,-0.25,0,0.01,-0.02,3.1,1.75\n8,0.5,-0.25,0,0.01,-0.02,3.1,1.5\n", 300, 11,
           [&](const std::string& t) { ParseEurocNavdataCsv(t, csv, log); });
  // The mutations must exercise both outcomes, or the test proves nothing.
  EXPECT_GT(range_ok, 10);
  EXPECT_GT(altitude_ok, 10);
  EXPECT_GT(navdata_ok, 10);
  EXPECT_GT(imu_ok, 20);
  EXPECT_LT(imu_ok, 900);
  EXPECT_GT(cam_ok, 20);
  EXPECT_GT(gt_ok, 10);
  EXPECT_GT(leica_ok, 10);
  // Collecting mode must not throw at all.
  IssueLog collect(IssueLog::Mode::kCollect);
  Fuzz(testing::ImuCsvText(30), 300, 5, [&](const std::string& t) {
    try {
      ParseEurocImuCsv(t, csv, collect);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "collecting mode threw: " << e.what();
    }
  });
  EXPECT_LT(CpuSeconds() - cpu0, 0.6);
}

TEST(EurocFuzz, YamlParserSucceedsOrThrowsInputError) {
  const double cpu0 = CpuSeconds();
  const fs::path yaml = "cam0/sensor.yaml";
  IssueLog log;
  const int cam_ok = Fuzz(testing::CameraYamlText(), 600, 6, [&](const std::string& t) {
    ParseEurocSensorYaml(t, yaml, "cam0", log);
  });
  const int imu_ok = Fuzz(testing::ImuYamlText(), 400, 7, [&](const std::string& t) {
    ParseEurocSensorYaml(t, yaml, "imu0", log);
  });
  EXPECT_GT(cam_ok, 20);
  EXPECT_LT(cam_ok, 590);
  EXPECT_GT(imu_ok, 20);
  IssueLog collect(IssueLog::Mode::kCollect);
  Fuzz(testing::CameraYamlText(), 300, 8, [&](const std::string& t) {
    try {
      ParseEurocSensorYaml(t, yaml, "cam0", collect);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "collecting mode threw: " << e.what();
    }
  });
  EXPECT_LT(CpuSeconds() - cpu0, 0.6);
}

TEST(EurocFuzz, DatasetReaderAndCheckerSurviveMutatedFiles) {
  const double cpu0 = CpuSeconds();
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
  int num_ok = 0;
  for (const Target& target : targets) {
    num_ok += Fuzz(target.valid, 25, seed++, [&](const std::string& text) {
      testing::WriteText(target.path, text);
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
  EXPECT_GT(num_ok, 5);
  EXPECT_LT(num_ok, 120);
  EXPECT_LT(CpuSeconds() - cpu0, 0.8);
}

TEST(EurocFuzz, ExtendedStreamsSurviveMutatedFiles) {
  const double cpu0 = CpuSeconds();
  const auto level = spdlog::get_level();
  spdlog::set_level(spdlog::level::err);
  const fs::path dir = testing::WriteExtendedEuroc(TestTempDir() / "extended");
  const fs::path mav0 = dir / "mav0";
  std::uint64_t seed = 200;
  int num_ok = 0;
  for (const char* file : {"sonar0/data.csv", "navdata0/data.csv", "cam0_depth/sensor.yaml",
                           "cam0_depth/data.csv", "altimeter0/sensor.yaml"}) {
    const fs::path path = mav0 / file;
    const std::string valid = ReadEurocTextFile(path);
    num_ok += Fuzz(valid, 20, seed++, [&](const std::string& text) {
      testing::WriteText(path, text);
      try {
        CheckEurocMavFolders(dir);
      } catch (const std::exception& e) {
        ADD_FAILURE() << "CheckEurocMavFolders threw: " << e.what();
      }
      ReadEurocDataset(dir);
    });
    testing::WriteText(path, valid);
  }
  spdlog::set_level(level);
  EXPECT_GT(num_ok, 5);
  EXPECT_LT(num_ok, 95);
  EXPECT_LT(CpuSeconds() - cpu0, 0.8);
}

}  // namespace
}  // namespace mavis::io
