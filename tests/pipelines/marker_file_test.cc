// The marker file of `mavis coslam --markers` (marker_file.h): both orientation forms, and bad
// files reported with their line.

#include "mavis/pipelines/marker_file.h"

#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

std::filesystem::path Write(const std::string& name, const std::string& text) {
  const std::filesystem::path path = testing::TestTempDir() / name;
  std::ofstream(path) << text;
  return path;
}

TEST(MarkerFile, ReadsFacingAndRollPitchYawForms) {
  const auto path = Write("markers.yaml", R"(markers:
  - {id: 20, size_m: 0.4, position_world: [-1.6, -5.995, 0.9], facing_world: [0, 1, 0]}
  - {id: 21, size_m: 0.5, position_world: [1.0, 2.0, 1.2], rotation_rpy_deg: [90, 0, 180]}
)");
  const std::vector<coslam::KnownMarker> m = LoadMarkerFile(path);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].id, 20);
  EXPECT_DOUBLE_EQ(m[0].size_m, 0.4);
  // Facing +y: the marker's z is world +y, its y world +z (upright), its x world -x.
  const Eigen::Matrix3d R0 = m[0].T_world_marker.rotation().matrix();
  EXPECT_LT((R0.col(2) - Eigen::Vector3d::UnitY()).norm(), 1e-9);
  EXPECT_LT((R0.col(1) - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  EXPECT_LT((R0.col(0) + Eigen::Vector3d::UnitX()).norm(), 1e-9);
  EXPECT_LT((m[0].T_world_marker.translation() - Eigen::Vector3d(-1.6, -5.995, 0.9)).norm(), 1e-12);
  // rpy (90, 0, 180): the same orientation as facing +y.
  const Eigen::Matrix3d R1 = m[1].T_world_marker.rotation().matrix();
  EXPECT_LT((R1 - R0).norm(), 1e-9);
  EXPECT_LT((R1.col(1) - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
}

TEST(MarkerFile, BadFilesNameTheirLine) {
  const auto expect_error = [](const std::string& text, int line, const std::string& words) {
    const auto path = Write("bad_markers.yaml", text);
    try {
      LoadMarkerFile(path);
      ADD_FAILURE() << "no error for:\n" << text;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(":" + std::to_string(line) + ":"), std::string::npos) << what;
      EXPECT_NE(what.find(words), std::string::npos) << what;
    }
  };
  expect_error("markers:\n  - {id: 1, size_m: 0.4, position_world: [0, 0, 1]}\n", 2,
               "one of facing_world or rotation_rpy_deg");
  expect_error(
      "markers:\n  - {id: 1, size_m: 0.4, position_world: [0, 0, 1], facing_world: [0, 1, 0]}\n"
      "  - {id: 1, size_m: 0.4, position_world: [0, 1, 1], facing_world: [0, 1, 0]}\n",
      3, "listed twice");
  expect_error(
      "markers:\n  - {id: 1, size_m: -1, position_world: [0, 0, 1], facing_world: [0, 1, 0]}\n", 2,
      "size_m");
  expect_error(
      "markers:\n  - {id: 1, size_m: 0.4, position_world: [0, 0], facing_world: [0, 1, 0]}\n", 2,
      "position_world");
  expect_error(
      "markers:\n  - {id: 1, size_m: 0.4, position_world: [0, 0, 1], facing_world: [0, 0, 1]}\n", 2,
      "horizontal");
  expect_error(
      "markers:\n  - {id: 900, size_m: 0.4, position_world: [0, 0, 1], facing_world: [0, 1, 0]}\n",
      2, "0..586");
  expect_error("markers:\n  - {id: 1, size: 0.4}\n", 2, "unknown key 'size'");
  expect_error("markers: [\n", 2, "not valid YAML");
  EXPECT_THROW(LoadMarkerFile(testing::TestTempDir() / "none.yaml"), InputError);
}

}  // namespace
}  // namespace mavis::pipelines
