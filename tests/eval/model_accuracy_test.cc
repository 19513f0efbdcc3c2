#include "mavis/eval/model_accuracy.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "mavis/base/errors.h"
#include "mavis/io/ply.h"

namespace mavis::eval {
namespace {

// A closed axis-aligned box of 12 triangles.
TriangleMesh Box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                            i & 4 ? hi.z() : lo.z());
  }
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    m.triangles.emplace_back(f[0], f[1], f[2]);
    m.triangles.emplace_back(f[0], f[2], f[3]);
  }
  return m;
}

TEST(ModelAccuracyTest, MeshAgainstItselfIsExactAndComplete) {
  const TriangleMesh box = Box({0, 0, 0}, {1, 2, 0.5});
  const ModelAccuracy a = EvaluateModelAccuracy(box, box, {.tau_m = 0.02});
  EXPECT_LT(a.mean_m, 1e-12);
  EXPECT_LT(a.rms_m, 1e-12);
  EXPECT_DOUBLE_EQ(a.completeness_tau, 1.0);
  EXPECT_DOUBLE_EQ(a.completeness_2tau, 1.0);
  // 7 m^2 at 1 cm spacing (tau / 2): about 70k samples on each side.
  EXPECT_NEAR(static_cast<double>(a.num_gt_samples), 7.0 / (0.01 * 0.01), 1000.0);
}

TEST(ModelAccuracyTest, ShiftedPlaneGivesTheShift) {
  // Two parallel unit squares 3 cm apart: every distance is the shift except near the rims.
  TriangleMesh gt;
  gt.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  gt.triangles = {{0, 1, 2}, {0, 2, 3}};
  TriangleMesh model = gt;
  for (Eigen::Vector3d& v : model.vertices) v.z() += 0.03;
  const ModelAccuracy a = EvaluateModelAccuracy(model, gt, {.tau_m = 0.02});
  EXPECT_NEAR(a.mean_m, 0.03, 1e-9);
  EXPECT_NEAR(a.rms_m, 0.03, 1e-9);
  EXPECT_DOUBLE_EQ(a.completeness_tau, 0.0);   // 3 cm > tau
  EXPECT_DOUBLE_EQ(a.completeness_2tau, 1.0);  // 3 cm <= 2 tau
}

TEST(ModelAccuracyTest, PartialModelIsPartiallyComplete) {
  // The model covers the left half of the ground-truth square.
  TriangleMesh gt;
  gt.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  gt.triangles = {{0, 1, 2}, {0, 2, 3}};
  TriangleMesh model;
  model.vertices = {{0, 0, 0}, {0.5, 0, 0}, {0.5, 1, 0}, {0, 1, 0}};
  model.triangles = {{0, 1, 2}, {0, 2, 3}};
  const ModelAccuracy a = EvaluateModelAccuracy(model, gt, {.tau_m = 0.01});
  EXPECT_LT(a.mean_m, 1e-12);
  EXPECT_NEAR(a.completeness_tau, 0.51, 0.01);  // the half plus a tau-wide strip
}

TEST(ModelAccuracyTest, PointCloudModelAndCrop) {
  const TriangleMesh gt = Box({0, 0, 0}, {1, 1, 1});
  TriangleMesh cloud;
  cloud.vertices = {{0.5, 0.5, 1.01}, {0.5, 0.5, -0.02}, {5, 5, 5}};
  ModelAccuracyOptions options{.tau_m = 0.05, .crop_margin_m = 0.1};
  const ModelAccuracy a = EvaluateModelAccuracy(cloud, gt, options);
  EXPECT_EQ(a.num_model_samples, 2);
  EXPECT_EQ(a.num_cropped_samples, 1);
  EXPECT_NEAR(a.mean_m, 0.015, 1e-12);
  EXPECT_LT(a.completeness_tau, 0.01);
}

TEST(ModelAccuracyTest, RejectsBadOptions) {
  const TriangleMesh box = Box({0, 0, 0}, {1, 1, 1});
  EXPECT_THROW(EvaluateModelAccuracy(box, box, {.tau_m = 0.0}), InvalidOptions);
}

TEST(ModelAccuracyTest, UnreadableModelFileNamesTheFile) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "mavis_bad_model.ply";
  std::ofstream(path) << "this is not a PLY file\n";
  try {
    io::ReadPlyMesh(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mavis_bad_model.ply"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace mavis::eval
