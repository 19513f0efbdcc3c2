#include "mavis/geometry/umeyama.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/rng.h"
#include "test_support.h"

namespace mavis {
namespace {

using ::testing::HasSubstr;
using testing::MatrixNear;
using testing::RandomSim3;

Eigen::Matrix3Xd RandomPoints(Rng& rng, int n, double range = 5.0) {
  Eigen::Matrix3Xd points(3, n);
  for (int i = 0; i < n; ++i) {
    points.col(i) = Eigen::Vector3d(rng.Uniform(-range, range), rng.Uniform(-range, range),
                                    rng.Uniform(-range, range));
  }
  return points;
}

Eigen::Matrix3Xd Transform(const Sim3d& S, const Eigen::Matrix3Xd& points) {
  Eigen::Matrix3Xd out(3, points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) out.col(i) = S * Eigen::Vector3d(points.col(i));
  return out;
}

TEST(Umeyama, RecoversExactSim3) {
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Sim3d S = RandomSim3(rng);
    const Eigen::Matrix3Xd source = RandomPoints(rng, 30);
    const UmeyamaResult result = AlignUmeyama(source, Transform(S, source), /*with_scale=*/true);
    ASSERT_TRUE(result.ok) << result.reason;
    EXPECT_NEAR(result.S_target_source.scale(), S.scale(), 1e-12 * S.scale());
    EXPECT_THAT(result.S_target_source.matrix(), MatrixNear(S.matrix(), 1e-10));
  }
}

TEST(Umeyama, RigidFitKeepsUnitScale) {
  Rng rng(12);
  const Sim3d S = RandomSim3(rng);
  const Sim3d rigid(1.0, S.rotation(), S.translation());
  const Eigen::Matrix3Xd source = RandomPoints(rng, 10);
  const UmeyamaResult result = AlignUmeyama(source, Transform(rigid, source), false);
  ASSERT_TRUE(result.ok);
  EXPECT_EQ(result.S_target_source.scale(), 1.0);
  EXPECT_THAT(result.S_target_source.matrix(), MatrixNear(rigid.matrix(), 1e-10));
}

TEST(Umeyama, RigidFitOfScaledPointsMatchesClosedForm) {
  // Centred points scaled by 2 and not rotated: the best rigid fit is the identity rotation with
  // the translation of the means, whatever the scale.
  Rng rng(13);
  Eigen::Matrix3Xd source = RandomPoints(rng, 50);
  source = source.colwise() - Eigen::Vector3d(source.rowwise().mean());
  const Eigen::Vector3d shift(1.0, -2.0, 3.0);
  const Eigen::Matrix3Xd target = (2.0 * source).colwise() + shift;
  const UmeyamaResult result = AlignUmeyama(source, target, false);
  ASSERT_TRUE(result.ok);
  EXPECT_THAT(result.S_target_source.rotation().matrix(),
              MatrixNear(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_THAT(result.S_target_source.translation(), MatrixNear(shift, 1e-12));
}

TEST(Umeyama, NoisyPointsGiveCloseSim3) {
  Rng rng(14);
  const Sim3d S(0.5, SO3d::RotZ(0.7) * SO3d::RotX(-0.3), Eigen::Vector3d(3, 2, 1));
  const Eigen::Matrix3Xd source = RandomPoints(rng, 2000);
  Eigen::Matrix3Xd target = Transform(S, source);
  for (Eigen::Index i = 0; i < target.cols(); ++i) target.col(i) += rng.Gaussian3(0.01);
  const UmeyamaResult result = AlignUmeyama(source, target, true);
  ASSERT_TRUE(result.ok);
  // Noise 0.01 over 2000 points spread over +-5 m: parameter errors ~1e-4.
  EXPECT_NEAR(result.S_target_source.scale(), 0.5, 1e-3);
  EXPECT_LT((result.S_target_source.rotation().inverse() * S.rotation()).angle(), 1e-3);
  EXPECT_THAT(result.S_target_source.translation(), MatrixNear(S.translation(), 2e-3));
}

TEST(Umeyama, AvoidsReflectionOnMirroredPlanarPoints) {
  // Planar points mirrored in x: the reflection fits exactly, but so does the proper rotation by
  // pi about y, which is what the determinant fix must find.
  Rng rng(15);
  Eigen::Matrix3Xd source = RandomPoints(rng, 20);
  source.row(2).setZero();
  Eigen::Matrix3Xd target = source;
  target.row(0) *= -1.0;
  const UmeyamaResult result = AlignUmeyama(source, target, true);
  ASSERT_TRUE(result.ok);
  EXPECT_NEAR(result.S_target_source.rotation().matrix().determinant(), 1.0, 1e-12);
  EXPECT_NEAR(result.S_target_source.scale(), 1.0, 1e-12);
  EXPECT_THAT(Transform(result.S_target_source, source), MatrixNear(target, 1e-10));
}

TEST(Umeyama, ReportsTooFewPoints) {
  Rng rng(17);
  const Eigen::Matrix3Xd two = RandomPoints(rng, 2);
  const UmeyamaResult result = AlignUmeyama(two, two, true);
  EXPECT_FALSE(result.ok);
  EXPECT_THAT(result.reason, HasSubstr("need at least 3"));
  EXPECT_THAT(result.S_target_source.matrix(), MatrixNear(Eigen::Matrix4d::Identity(), 0.0));
}

TEST(Umeyama, ReportsCollinearPoints) {
  Eigen::Matrix3Xd line(3, 10);
  for (int i = 0; i < 10; ++i)
    line.col(i) = Eigen::Vector3d(1, 2, 3) + i * Eigen::Vector3d(0.3, -0.1, 0.2);
  const UmeyamaResult result =
      AlignUmeyama(line, (2.0 * line).colwise() + Eigen::Vector3d(1, 1, 1), true);
  EXPECT_FALSE(result.ok);
  EXPECT_THAT(result.reason, HasSubstr("collinear"));
}

TEST(Umeyama, ReportsCoincidentPoints) {
  const Eigen::Matrix3Xd same = Eigen::Vector3d(1, 2, 3).replicate(1, 5);
  const UmeyamaResult result = AlignUmeyama(same, same, false);
  EXPECT_FALSE(result.ok);
  EXPECT_THAT(result.reason, HasSubstr("coincide"));
}

TEST(Umeyama, VectorOverloadAgreesWithMatrixOverload) {
  Rng rng(16);
  const Sim3d S = RandomSim3(rng);
  std::vector<Eigen::Vector3d> source;
  std::vector<Eigen::Vector3d> target;
  for (int i = 0; i < 8; ++i) {
    source.push_back(rng.Gaussian3(2.0));
    target.push_back(S * source.back() + rng.Gaussian3(0.01));
  }
  const UmeyamaResult a = AlignUmeyama(source, target, true);
  Eigen::Matrix3Xd s(3, 8);
  Eigen::Matrix3Xd t(3, 8);
  for (int i = 0; i < 8; ++i) {
    s.col(i) = source[i];
    t.col(i) = target[i];
  }
  const UmeyamaResult b = AlignUmeyama(s, t, true);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_THAT(a.S_target_source.matrix(), MatrixNear(b.S_target_source.matrix(), 0.0));
}

}  // namespace
}  // namespace mavis
