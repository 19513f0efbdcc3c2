// `mavis sim` as the CLI runs it (apps/commands/sim_command.cc is compiled into this test).

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <CLI/CLI.hpp>

#include "commands/commands.h"
#include "mavis/base/errors.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/pipelines/sim_export.h"
#include "sim_export_test_util.h"
#include "test_support.h"

namespace mavis::apps {
namespace {

namespace fs = std::filesystem;
using ::mavis::testing::TestTempDir;
using ::mavis::testing::WriteTestFile;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

constexpr const char* kTinyScenario = R"(# a tiny scenario for the CLI tests
name: tiny_cli
duration_s: 1
seed: 3
scene: {generator: floor, seed: 1, texel_scale: 0.25}
vehicles:
  - name: mav0
    type: kinematic
    trajectory: {type: circle, center_world: [0, 0, 1.5], radius_m: 1.0, speed_mps: 0.5,
                 ramp_s: 0}
    sensors:
      cameras:
        - {name: cam0, preset: downward_160x120}
      imu: {rate_hz: 200}
      sonar: {rate_hz: 25}
      ground_truth: {rate_hz: 200}
)";

// Runs `mavis <args>` as main.cc does (without its error mapping) and returns stdout.
std::string RunMavis(const std::vector<std::string>& args) {
  CLI::App app{"mavis"};
  app.require_subcommand(1);
  RegisterSimCommand(app);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  ::testing::internal::CaptureStdout();
  try {
    app.parse(reversed);
  } catch (...) {
    ::testing::internal::GetCapturedStdout();
    throw;
  }
  return ::testing::internal::GetCapturedStdout();
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

fs::path FreshDir(const std::string& name) {
  const fs::path dir = TestTempDir() / name;
  fs::remove_all(dir);
  return dir;
}

TEST(SimCommand, MissingScenarioIsAnInputErrorNamingIt) {
  const fs::path out = FreshDir("missing");
  EXPECT_THAT(
      [&] {
        RunMavis({"sim", "no/such_scenario.yaml", "--out", out.string()});
      },
      ThrowsMessage<InputError>(HasSubstr("no/such_scenario.yaml")));
  EXPECT_FALSE(fs::exists(out));
}

TEST(SimCommand, BadScenarioNamesFileAndLine) {
  const fs::path scenario = WriteTestFile("bad.yaml", "name: bad\nduration_s: -1\n");
  EXPECT_THAT(
      [&] {
        RunMavis({"sim", scenario.string(), "--out", FreshDir("bad").string()});
      },
      ThrowsMessage<InputError>(HasSubstr("bad.yaml:")));
}

TEST(SimCommand, OutIsRequired) {
  EXPECT_THROW(RunMavis({"sim", "scenarios/room_circle.yaml"}), CLI::RequiredError);
}

TEST(SimCommand, ExportsAndPrintsTheSummary) {
  const fs::path scenario = WriteTestFile("tiny.yaml", kTinyScenario);
  const fs::path out = FreshDir("summary");
  const std::string printed =
      RunMavis({"sim", scenario.string(), "--out", out.string(), "--no-images", "--no-progress"});
  EXPECT_THAT(printed, HasSubstr("scenario 'tiny_cli'"));
  EXPECT_THAT(printed, HasSubstr("folders  " + (out / "mav0").string()));
  EXPECT_THAT(printed, HasSubstr("images   0 (--no-images)"));
  EXPECT_THAT(printed, HasSubstr("samples  "));
  EXPECT_THAT(printed, HasSubstr("MB/s"));
  EXPECT_THAT(printed, HasSubstr("simulated s per wall s"));
  const io::EurocDataset dataset = io::ReadEurocDataset(out / "mav0");
  ASSERT_EQ(dataset.imus.size(), 1u);
  EXPECT_NEAR(static_cast<double>(dataset.imus[0].samples.size()), 200.0, 1.0);
  ASSERT_EQ(dataset.ranges.size(), 1u);
  EXPECT_EQ(ReadText(out / "scenario.yaml"), kTinyScenario) << "copied unchanged";
}

TEST(SimCommand, RefusesAnExistingExportWithoutOverwrite) {
  const fs::path scenario = WriteTestFile("tiny.yaml", kTinyScenario);
  const fs::path out = FreshDir("again");
  const std::vector<std::string> args = {"sim",         scenario.string(), "--out", out.string(),
                                         "--no-images", "--duration-s",    "0.2"};
  RunMavis(args);
  EXPECT_THAT([&] { RunMavis(args); }, ThrowsMessage<UserError>(HasSubstr("use --overwrite")));
  std::vector<std::string> overwrite = args;
  overwrite.push_back("--overwrite");
  EXPECT_THAT(RunMavis(overwrite), HasSubstr("exported"));
}

TEST(SimCommand, SeedOverrideActsAsIfTheFileSaidSo) {
  const fs::path scenario = WriteTestFile("tiny.yaml", kTinyScenario);
  std::string edited = kTinyScenario;
  edited.replace(edited.find("seed: 3"), 7, "seed: 7");
  const fs::path scenario_edited = WriteTestFile("tiny_edited.yaml", edited);

  const fs::path a = FreshDir("override");
  const fs::path b = FreshDir("edited");
  const fs::path c = FreshDir("as_file");
  RunMavis({"sim", scenario.string(), "--out", a.string(), "--no-images", "--duration-s", "0.5",
            "--seed", "7"});
  RunMavis(
      {"sim", scenario_edited.string(), "--out", b.string(), "--no-images", "--duration-s", "0.5"});
  RunMavis({"sim", scenario.string(), "--out", c.string(), "--no-images", "--duration-s", "0.5"});

  const std::string imu_a = ReadText(a / "mav0/imu0/data.csv");
  EXPECT_EQ(imu_a, ReadText(b / "mav0/imu0/data.csv"));
  EXPECT_EQ(ReadText(a / "mav0/sonar0/data.csv"), ReadText(b / "mav0/sonar0/data.csv"));
  EXPECT_NE(imu_a, ReadText(c / "mav0/imu0/data.csv")) << "seed 7 and seed 3 give other noise";
  // The copy says what was run.
  EXPECT_EQ(ReadText(a / "scenario.yaml"),
            std::string("# exported the first 0.5 s (overrides duration_s below)\n"
                        "# exported with seed: 7 (overrides the value below)\n") +
                kTinyScenario);
  EXPECT_EQ(ReadText(b / "scenario.yaml"),
            "# exported the first 0.5 s (overrides duration_s below)\n" + edited);
}

TEST(SimCommand, DurationOverrideExportsTheStartOfTheSameFlight) {
  const fs::path scenario = WriteTestFile("tiny.yaml", kTinyScenario);
  const fs::path full = FreshDir("full");
  const fs::path part = FreshDir("part");
  RunMavis({"sim", scenario.string(), "--out", full.string(), "--no-images"});
  RunMavis(
      {"sim", scenario.string(), "--out", part.string(), "--no-images", "--duration-s", "0.5"});
  const std::vector<ImuSample> all = io::ReadEurocDataset(full / "mav0").imus[0].samples;
  const std::vector<ImuSample> first = io::ReadEurocDataset(part / "mav0").imus[0].samples;
  ASSERT_NEAR(static_cast<double>(first.size()), 100.0, 1.0);
  ASSERT_GT(all.size(), first.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(first[i].t_ns, all[i].t_ns);
    EXPECT_EQ(first[i].accel_body, all[i].accel_body) << i;
    EXPECT_EQ(first[i].omega_body, all[i].omega_body) << i;
  }
}

TEST(SimCommand, RejectsANonPositiveDuration) {
  const fs::path scenario = WriteTestFile("tiny.yaml", kTinyScenario);
  EXPECT_THROW(
      RunMavis({"sim", scenario.string(), "--out", FreshDir("zero").string(), "--duration-s", "0"}),
      CLI::ValidationError);
}

}  // namespace
}  // namespace mavis::apps
