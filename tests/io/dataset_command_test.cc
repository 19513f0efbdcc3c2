#include <filesystem>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <CLI/CLI.hpp>

#include "commands/commands.h"
#include "euroc_test_data.h"
#include "mavis/base/errors.h"
#include "test_support.h"

namespace mavis::apps {
namespace {

namespace fs = std::filesystem;
using ::mavis::testing::SharedDataDir;
using ::mavis::testing::TestTempDir;
using ::testing::HasSubstr;

// Runs `mavis <args>` as main.cc does (without its error mapping) and returns stdout.
std::string RunMavis(const std::vector<std::string>& args) {
  CLI::App app{"mavis"};
  app.require_subcommand(1);
  RegisterDatasetCommand(app);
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

TEST(DatasetCommand, InfoPrintsTheDescription) {
  const fs::path dir = io::testing::WriteSmallEuroc(TestTempDir() / "info");
  const std::string out = RunMavis({"dataset", "info", dir.string()});
  EXPECT_THAT(out, HasSubstr("EuRoC dataset"));
  EXPECT_THAT(out, HasSubstr("cam0"));
  EXPECT_THAT(out, HasSubstr("imu0"));
  EXPECT_THAT(out, HasSubstr("pinhole-radtan 16x12"));
}

TEST(DatasetCommand, CheckPassesAGoodDataset) {
  const fs::path dir = io::testing::WriteSmallEuroc(TestTempDir() / "good");
  const std::string out = RunMavis({"dataset", "check", dir.string()});
  EXPECT_THAT(out, HasSubstr(": usable: 0 errors, 0 warnings"));
}

TEST(DatasetCommand, CheckFailsABadDatasetWithAUserError) {
  const fs::path dir = io::testing::WriteSmallEuroc(TestTempDir() / "bad");
  io::testing::WriteText(dir / "mav0/imu0/data.csv", "#h\n1,0,0,0,0,0,9.8\n1,0,0,0,0,0,9.8\n");
  ::testing::internal::CaptureStdout();
  CLI::App app{"mavis"};
  RegisterDatasetCommand(app);
  EXPECT_THROW(app.parse(std::vector<std::string>{dir.string(), "check", "dataset"}), UserError);
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_THAT(out, HasSubstr("imu0/data.csv:3: column 1: duplicated timestamp 1"));
  EXPECT_THAT(out, HasSubstr("not usable: 1 error"));
}

TEST(DatasetCommand, CheckOfAMissingFolderIsAUserError) {
  EXPECT_THROW(RunMavis({"dataset", "check", (TestTempDir() / "absent").string()}), UserError);
  EXPECT_THROW(RunMavis({"dataset", "info", (TestTempDir() / "absent").string()}), UserError);
}

TEST(DatasetCommand, CheckOfTheSharedSampleListsTheMissingImages) {
  const fs::path dir = SharedDataDir() / "euroc_v1_01_micro";
  if (!fs::exists(dir / "mav0")) GTEST_SKIP() << "no EuRoC sample at " << dir;
  const std::string out = RunMavis({"dataset", "check", "--quick", dir.string()});
  EXPECT_THAT(out, HasSubstr("cam1/data.csv:100: warning: image data/1403715278162142976.png "
                             "does not exist; row dropped"));
  EXPECT_THAT(out, HasSubstr("usable: 0 errors, 5 warnings"));
}

TEST(DatasetCommand, ChecksEveryVehicleFolderOfARoot) {
  const fs::path root = TestTempDir() / "two_vehicles";
  fs::remove_all(root);
  io::testing::WriteExtendedEuroc(root, "mav0");
  io::testing::WriteExtendedEuroc(root, "mav1", 0.5);
  const std::string out = RunMavis({"dataset", "check", root.string()});
  EXPECT_THAT(out, HasSubstr((root / "mav0").string() + ": usable: 0 errors, 0 warnings\n"));
  EXPECT_THAT(out, HasSubstr((root / "mav1").string() + ": usable: 0 errors, 0 warnings\n"));
  EXPECT_THAT(out,
              HasSubstr(root.string() + ": usable: 0 errors, 0 warnings in 2 vehicle folders\n"));

  // A bad row in mav1 fails the root; mav0 stays usable.
  io::testing::ReplaceLine(root / "mav1/sonar0/data.csv", 3, "1403715273302142976,1.1,2");
  ::testing::internal::CaptureStdout();
  CLI::App app{"mavis"};
  RegisterDatasetCommand(app);
  EXPECT_THROW(app.parse(std::vector<std::string>{root.string(), "check", "dataset"}), UserError);
  const std::string bad_out = ::testing::internal::GetCapturedStdout();
  EXPECT_THAT(bad_out, HasSubstr("mav1/sonar0/data.csv:3: column 3: valid must be 0 or 1, got 2"));
  EXPECT_THAT(bad_out, HasSubstr((root / "mav0").string() + ": usable: 0 errors"));
  EXPECT_THAT(bad_out, HasSubstr((root / "mav1").string() + ": not usable: 1 error"));
  EXPECT_THAT(bad_out, HasSubstr(root.string() + ": not usable: 1 error"));
  // One vehicle folder checked alone.
  EXPECT_THAT(RunMavis({"dataset", "check", (root / "mav0").string()}),
              HasSubstr((root / "mav0").string() + ": usable: 0 errors, 0 warnings\n"));
}

TEST(DatasetCommand, InfoDescribesEveryVehicleAndTheNewStreams) {
  const fs::path root = TestTempDir() / "info_vehicles";
  fs::remove_all(root);
  io::testing::WriteExtendedEuroc(root, "mav0");
  io::testing::WriteExtendedEuroc(root, "mav1", 0.5);
  const std::string out = RunMavis({"dataset", "info", root.string()});
  EXPECT_THAT(out, HasSubstr("EuRoC dataset " + (root / "mav0").string()));
  EXPECT_THAT(out, HasSubstr("EuRoC dataset " + (root / "mav1").string()));
  EXPECT_THAT(out, ::testing::ContainsRegex("sonar0 +range +10 "));
  EXPECT_THAT(out, ::testing::ContainsRegex("altimeter0 +altitude +20 "));
  EXPECT_THAT(out, ::testing::ContainsRegex("navdata0 +navdata +4 "));
  EXPECT_THAT(out, ::testing::ContainsRegex("cam0_depth +depth +8 "));
  EXPECT_THAT(out, HasSubstr("8 of 10 ranges valid"));
}

TEST(DatasetCommand, OptionsHaveHelpAndDefaults) {
  CLI::App app{"mavis"};
  RegisterDatasetCommand(app);
  const std::string help = app.get_subcommand("dataset")->get_subcommand("check")->help();
  EXPECT_THAT(help, HasSubstr("--gap-periods"));
  EXPECT_THAT(help, HasSubstr("1.5"));
  EXPECT_THAT(help, HasSubstr("--max-issues-per-file"));
  EXPECT_THAT(help, HasSubstr("20"));
}

}  // namespace
}  // namespace mavis::apps
