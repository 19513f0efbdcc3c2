// Cross-check of ATE/RPE against an independent numpy implementation (crosscheck_eval.py, which
// parses the files itself and follows evo's definitions) on the published trajectory pairs of
// ../shared/data. Both must agree to 1e-6 relative on every statistic.

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mavis/eval/ate.h"
#include "mavis/eval/rpe.h"
#include "mavis/io/trajectory_file.h"
#include "mavis/io/tum_trajectory.h"
#include "test_support.h"

namespace mavis::eval {
namespace {

namespace fs = std::filesystem;
using testing::SharedDataDir;

constexpr char kPython[] = "/usr/bin/python3";
constexpr char kScript[] = "tests/eval/crosscheck_eval.py";
constexpr double kRelativeTolerance = 1e-6;

struct CrossCheckCase {
  const char* name;
  const char* ref;  // relative to ../shared/data
  const char* ref_format;
  const char* est;
  const char* est_format;
  const char* align;
  int n_align = -1;
  double rpe_delta = 1.0;
  const char* rpe_unit = "frames";
  const char* rpe_align = "none";
  const char* kitti_times = "";
};

constexpr char kEvo[] = "evo_reference_trajectories/";

const CrossCheckCase kCases[] = {
    {"Fr1XyzRgbdslamSe3", "freiburg1_xyz-groundtruth.txt", "tum", "freiburg1_xyz-rgbdslam.txt",
     "tum", "se3"},
    {"Fr1XyzRgbdslamSim3Metres", "freiburg1_xyz-groundtruth.txt", "tum",
     "freiburg1_xyz-rgbdslam.txt", "tum", "sim3", -1, 0.2, "m", "sim3"},
    {"Fr1XyzOrbKfMonoSim3", "freiburg1_xyz-groundtruth.txt", "tum", "freiburg1_xyz-ORB_kf_mono.txt",
     "tum", "sim3", -1, 1.0, "frames", "sim3"},
    {"Fr2DeskOrbSim3", "fr2_desk_groundtruth.txt", "tum", "fr2_desk_ORB.txt", "tum", "sim3", -1,
     1.0, "m", "sim3"},
    {"Kitti00OrbSe3", "KITTI_00_gt.txt", "kitti", "KITTI_00_ORB.txt", "kitti", "se3", -1, 100.0,
     "m", "none", "KITTI_00_gt_times.txt"},
    {"Kitti00OrbSim3Frames", "KITTI_00_gt.txt", "kitti", "KITTI_00_ORB.txt", "kitti", "sim3", -1,
     10.0, "frames", "sim3", "KITTI_00_gt_times.txt"},
    {"EurocV102CsvSe3", "V102_groundtruth.csv", "euroc", "V102.txt", "tum", "se3", -1, 1.0, "m"},
    {"EurocV101OpenvinsSe3", "../euroc_v1_01_micro/groundtruth_openvins/V1_01_easy.txt", "tum",
     "../euroc_v1_01_micro/reference_estimates/V101_openvins.txt", "tum", "se3"},
    {"EurocV101OpenvinsOrigin", "../euroc_v1_01_micro/groundtruth_openvins/V1_01_easy.txt", "tum",
     "../euroc_v1_01_micro/reference_estimates/V101_openvins.txt", "tum", "origin", -1, 2.0, "m"},
    {"EurocV101OpenvinsSim3First200", "../euroc_v1_01_micro/groundtruth_openvins/V1_01_easy.txt",
     "tum", "../euroc_v1_01_micro/reference_estimates/V101_openvins.txt", "tum", "sim3", 200},
    {"EurocV101OpenvinsTranslation", "../euroc_v1_01_micro/groundtruth_openvins/V1_01_easy.txt",
     "tum", "../euroc_v1_01_micro/reference_estimates/V101_openvins.txt", "tum", "translation"},
};

fs::path DataPath(const char* relative) { return SharedDataDir() / kEvo / relative; }

// Why the numpy side cannot run, or "" when it can.
std::string PythonProblem() {
  if (!fs::exists(kPython)) return fmt::format("{} not found", kPython);
  const std::string probe = fmt::format("{} -c 'import numpy' 2>/dev/null", kPython);
  if (std::system(probe.c_str()) != 0) return fmt::format("{} has no numpy", kPython);
  return "";
}

nlohmann::json RunPython(const CrossCheckCase& c) {
  std::string command = fmt::format(
      "{} {} --ref '{}' --ref-format {} --est '{}' --est-format {} --align {} --n-align {} "
      "--rpe-delta {} --rpe-unit {} --rpe-align {}",
      kPython, kScript, DataPath(c.ref).string(), c.ref_format, DataPath(c.est).string(),
      c.est_format, c.align, c.n_align, c.rpe_delta, c.rpe_unit, c.rpe_align);
  if (*c.kitti_times != '\0') {
    command += fmt::format(" --kitti-times '{}'", DataPath(c.kitti_times).string());
  }
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) return {};
  std::string output;
  std::array<char, 4096> buffer{};
  while (const std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe.get())) {
    output.append(buffer.data(), n);
  }
  return nlohmann::json::parse(output, nullptr, /*allow_exceptions=*/false);
}

Trajectory Read(const char* relative, const char* format, const char* kitti_times) {
  const fs::path path = DataPath(relative);
  // Repeated stamps (V102.txt has four): keep the first pose, as `mavis eval` does.
  if (std::string(format) == "tum")
    return io::ReadTumTrajectory(path, {.drop_duplicate_stamps = true});
  return io::ReadTrajectory(path, io::ParseTrajectoryFormat(format),
                            *kitti_times == '\0' ? fs::path() : DataPath(kitti_times));
}

void ExpectRelativelyNear(double cpp, double python, const std::string& what) {
  // An absolute floor for values that are zero up to rounding (the first pose after origin
  // alignment), in m or deg.
  const double tolerance = std::max(kRelativeTolerance * std::abs(python), 1e-12);
  EXPECT_NEAR(cpp, python, tolerance) << what;
}

void ExpectStatisticsMatch(const ErrorStatistics& s, const nlohmann::json& py,
                           const std::string& what) {
  EXPECT_EQ(s.count, py["count"].get<std::size_t>()) << what;
  ExpectRelativelyNear(s.rmse, py["rmse"], what + " rmse");
  ExpectRelativelyNear(s.mean, py["mean"], what + " mean");
  ExpectRelativelyNear(s.median, py["median"], what + " median");
  ExpectRelativelyNear(s.std, py["std"], what + " std");
  ExpectRelativelyNear(s.min, py["min"], what + " min");
  ExpectRelativelyNear(s.max, py["max"], what + " max");
  ExpectRelativelyNear(s.sse, py["sse"], what + " sse");
}

class EvalCrossCheck : public ::testing::TestWithParam<CrossCheckCase> {};

TEST_P(EvalCrossCheck, MatchesNumpy) {
  const CrossCheckCase& c = GetParam();
  if (!fs::exists(DataPath(c.ref)) || !fs::exists(DataPath(c.est))) {
    GTEST_SKIP() << "no reference trajectories at " << DataPath(c.ref) << " / " << DataPath(c.est);
  }
  static const std::string python_problem = PythonProblem();
  if (!python_problem.empty()) GTEST_SKIP() << python_problem << ": cannot run " << kScript;

  const nlohmann::json py = RunPython(c);
  ASSERT_TRUE(py.is_object()) << kScript << " gave no JSON";

  const Trajectory reference = Read(c.ref, c.ref_format, c.kitti_times);
  const Trajectory estimate = Read(c.est, c.est_format, c.kitti_times);
  AteOptions ate_options;
  ate_options.alignment = {.mode = ParseAlignmentMode(c.align), .num_poses = c.n_align};
  const AteResult ate = ComputeAte(reference, estimate, ate_options);
  ASSERT_TRUE(ate.ok()) << ate.match.reason;

  EXPECT_EQ(ate.match.association.size(), py["num_matches"].get<std::size_t>());
  EXPECT_EQ(ate.match.association.reference_indices[0], py["first_match"][0].get<std::size_t>());
  EXPECT_EQ(ate.match.association.estimate_indices[0], py["first_match"][1].get<std::size_t>());
  ExpectRelativelyNear(ate.match.alignment.S_ref_est.scale(), py["scale"], "scale");
  ExpectStatisticsMatch(ate.translation_m, py["ate"]["translation_m"], "ATE translation");
  ExpectStatisticsMatch(ate.rotation_deg, py["ate"]["rotation_deg"], "APE rotation");

  RpeOptions rpe_options;
  rpe_options.alignment = {.mode = ParseAlignmentMode(c.rpe_align), .num_poses = c.n_align};
  rpe_options.delta = c.rpe_delta;
  rpe_options.delta_unit = ParseDeltaUnit(c.rpe_unit);
  const RpeResult rpe = ComputeRpe(reference, estimate, rpe_options);
  ASSERT_TRUE(rpe.ok()) << rpe.match.reason;
  EXPECT_EQ(rpe.pairs.front().first, py["rpe"]["first_pair"][0].get<std::size_t>());
  EXPECT_EQ(rpe.pairs.front().second, py["rpe"]["first_pair"][1].get<std::size_t>());
  ExpectStatisticsMatch(rpe.translation_m, py["rpe"]["translation_m"], "RPE translation");
  ExpectStatisticsMatch(rpe.rotation_deg, py["rpe"]["rotation_deg"], "RPE rotation");
}

INSTANTIATE_TEST_SUITE_P(SharedData, EvalCrossCheck, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<CrossCheckCase>& info) {
                           return std::string(info.param.name);
                         });

}  // namespace
}  // namespace mavis::eval
