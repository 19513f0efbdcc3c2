#include "mavis/geometry/manifolds.h"

#include <array>
#include <numbers>

#include <ceres/autodiff_cost_function.h>
#include <ceres/manifold_test_utils.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "lie_test_util.h"
#include "test_support.h"

namespace mavis {
namespace {

using ::mavis::testing::MatrixNear;
using ::mavis::testing::NumericJacobian;
using ::mavis::testing::PoseNear;
using ::mavis::testing::RandomPose;
using ::mavis::testing::RandomRotation;
using ::mavis::testing::RandomRotationVector;
using ::mavis::testing::UniformVector;
// EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD names these unqualified.
using ::ceres::HasCorrectMinusJacobianAt;
using ::ceres::HasCorrectPlusJacobianAt;
using ::ceres::HasCorrectRightMultiplyByPlusJacobianAt;
using ::ceres::MinusPlusIsIdentityAt;
using ::ceres::MinusPlusJacobianIsIdentityAt;
using ::ceres::PlusMinusIsIdentityAt;
using ::ceres::Vector;
using ::ceres::XMinusXIsZeroAt;
using ::ceres::XPlusZeroIsXAt;

Eigen::VectorXd Params(const SO3d& R) {
  Eigen::VectorXd x(kSO3ParameterSize);
  SO3ToParameters(R, x.data());
  return x;
}

Eigen::VectorXd Params(const SE3d& T) {
  Eigen::VectorXd x(kSE3ParameterSize);
  SE3ToParameters(T, x.data());
  return x;
}

// Flips the sign of y's quaternion so that x^-1 y has w >= 0: then Plus(x, Minus(y, x)) is y
// coefficient by coefficient, which is what Ceres' invariant checks compare.
Eigen::VectorXd SameHemisphere(const Eigen::VectorXd& x, Eigen::VectorXd y) {
  if (x.head<4>().dot(y.head<4>()) < 0.0) y.head<4>() *= -1.0;
  return y;
}

// Rotation angles of the tangent steps, small to nearly half a turn. (Ceres' checks are relative:
// a 1e-9 rad step comes back with the quaternion's 1e-16 rounding, 1e-7 of the step; see
// TinyStepsComeBackExactly.)
constexpr double kStepAngles[] = {1e-4, 0.3, 1.5, 3.0};

TEST(SO3Manifold, SatisfiesCeresInvariants) {
  Rng rng(/*seed=*/51);
  const SO3Manifold manifold;
  for (const double angle : kStepAngles) {
    for (int i = 0; i < 10; ++i) {
      const Eigen::VectorXd x = Params(RandomRotation(rng));
      const Eigen::VectorXd delta = RandomRotationVector(rng, angle);
      const Eigen::VectorXd y = SameHemisphere(x, Params(RandomRotation(rng)));
      constexpr double kTolerance = 1e-9;
      EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, kTolerance);
    }
  }
}

TEST(SE3Manifold, SatisfiesCeresInvariants) {
  Rng rng(/*seed=*/52);
  const SE3Manifold manifold;
  for (const double angle : kStepAngles) {
    for (int i = 0; i < 10; ++i) {
      const Eigen::VectorXd x = Params(RandomPose(rng));
      Eigen::VectorXd delta(6);
      delta << UniformVector<3>(rng, 2.0), RandomRotationVector(rng, angle);
      const Eigen::VectorXd y = SameHemisphere(x, Params(RandomPose(rng)));
      constexpr double kTolerance = 1e-9;
      EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, kTolerance);
    }
  }
}

TEST(SO3Manifold, TinyStepsComeBackExactly) {
  Rng rng(/*seed=*/60);
  const SO3Manifold manifold;
  for (int i = 0; i < 100; ++i) {
    const Eigen::VectorXd x = Params(RandomRotation(rng));
    const Eigen::Vector3d delta = RandomRotationVector(rng, 1e-9);
    Eigen::Vector4d x_plus_delta;
    Eigen::Vector3d back;
    ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), x_plus_delta.data()));
    ASSERT_TRUE(manifold.Minus(x_plus_delta.data(), x.data(), back.data()));
    EXPECT_THAT(back, MatrixNear(delta, 1e-15));
  }
}

TEST(SO3Manifold, PlusAndMinusAreRightPerturbations) {
  Rng rng(/*seed=*/53);
  const SO3Manifold manifold;
  for (int i = 0; i < 100; ++i) {
    const SO3d R = RandomRotation(rng);
    const Eigen::Vector3d delta = rng.Gaussian3(0.5);
    const Eigen::VectorXd x = Params(R);
    Eigen::Vector4d x_plus_delta;
    ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), x_plus_delta.data()));
    EXPECT_THAT(SO3FromParameters(x_plus_delta.data()), PoseNear(R * SO3d::Exp(delta), 1e-15));
    const SO3d Q = RandomRotation(rng);
    Eigen::Vector3d y_minus_x;
    ASSERT_TRUE(manifold.Minus(Params(Q).data(), x.data(), y_minus_x.data()));
    EXPECT_THAT(y_minus_x, MatrixNear((R.inverse() * Q).Log(), 1e-15));
  }
}

TEST(SE3Manifold, PlusAndMinusAreRightPerturbations) {
  Rng rng(/*seed=*/54);
  const SE3Manifold manifold;
  for (int i = 0; i < 100; ++i) {
    const SE3d T = RandomPose(rng);
    SE3d::Tangent delta;
    delta << rng.Gaussian3(), rng.Gaussian3(0.5);
    const Eigen::VectorXd x = Params(T);
    Eigen::Matrix<double, 7, 1> x_plus_delta;
    ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), x_plus_delta.data()));
    EXPECT_THAT(SE3FromParameters(x_plus_delta.data()), PoseNear(T * SE3d::Exp(delta), 1e-14));
    const SE3d U = RandomPose(rng);
    SE3d::Tangent y_minus_x;
    ASSERT_TRUE(manifold.Minus(Params(U).data(), x.data(), y_minus_x.data()));
    EXPECT_THAT(y_minus_x, MatrixNear((T.inverse() * U).Log(), 1e-13));
  }
}

TEST(SO3Manifold, PlusOfMinusIsTheSameRotationAcrossHemispheres) {
  Rng rng(/*seed=*/55);
  const SO3Manifold manifold;
  for (int i = 0; i < 50; ++i) {
    const Eigen::VectorXd x = Params(RandomRotation(rng));
    Eigen::VectorXd y = SameHemisphere(x, Params(RandomRotation(rng)));
    y *= -1.0;  // the same rotation, stored in the other hemisphere
    Eigen::Vector3d y_minus_x;
    ASSERT_TRUE(manifold.Minus(y.data(), x.data(), y_minus_x.data()));
    EXPECT_LE(y_minus_x.norm(), std::numbers::pi + 1e-15);
    Eigen::Vector4d back;
    ASSERT_TRUE(manifold.Plus(x.data(), y_minus_x.data(), back.data()));
    EXPECT_THAT(SO3FromParameters(back.data()), PoseNear(SO3FromParameters(y.data()), 1e-14));
  }
}

// An independent numeric check with the project's own central differences.
TEST(SE3Manifold, JacobiansMatchCentralDifferences) {
  Rng rng(/*seed=*/56);
  const SE3Manifold manifold;
  for (int i = 0; i < 50; ++i) {
    const Eigen::VectorXd x = Params(RandomPose(rng));
    const Eigen::MatrixXd numeric_plus = NumericJacobian(
        [&](const Eigen::VectorXd& d) {
          Eigen::VectorXd out(7);
          manifold.Plus(x.data(), d.data(), out.data());
          return out;
        },
        Eigen::VectorXd::Zero(6));
    Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus;
    ASSERT_TRUE(manifold.PlusJacobian(x.data(), plus.data()));
    EXPECT_THAT(Eigen::MatrixXd(plus), MatrixNear(numeric_plus, 1e-9));

    const Eigen::MatrixXd numeric_minus = NumericJacobian(
        [&](const Eigen::VectorXd& y) {
          Eigen::VectorXd out(6);
          manifold.Minus(y.data(), x.data(), out.data());
          return out;
        },
        x);
    Eigen::Matrix<double, 6, 7, Eigen::RowMajor> minus;
    ASSERT_TRUE(manifold.MinusJacobian(x.data(), minus.data()));
    EXPECT_THAT(Eigen::MatrixXd(minus), MatrixNear(numeric_minus, 1e-8));
  }
}

TEST(ManifoldParameters, RoundTripAndLayout) {
  const SE3d T(SO3d::RotZ(0.5), Eigen::Vector3d(1, 2, 3));
  const std::array<double, 7> p = SE3ToParameters(T);
  const Eigen::Quaterniond& q = T.rotation().quaternion();
  EXPECT_EQ(p[0], q.x());
  EXPECT_EQ(p[1], q.y());
  EXPECT_EQ(p[2], q.z());
  EXPECT_EQ(p[3], q.w());
  EXPECT_EQ(p[4], 1.0);
  EXPECT_EQ(p[5], 2.0);
  EXPECT_EQ(p[6], 3.0);
  EXPECT_THAT(SE3FromParameters(p.data()), PoseNear(T, 0.0));
}

TEST(ManifoldParameters, FromParametersNormalisesTheQuaternion) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(1.2, Eigen::Vector3d(0, 0.6, 0.8)));
  std::array<double, 7> p = {3 * q.x(), 3 * q.y(), 3 * q.z(), 3 * q.w(), 0, 0, 0};
  const SE3d T = SE3FromParameters(p.data());
  EXPECT_NEAR(T.rotation().quaternion().norm(), 1.0, 1e-15);
  EXPECT_THAT(T.rotation().matrix(), MatrixNear(q.toRotationMatrix(), 1e-15));
  EXPECT_THAT(SO3FromParameters(p.data()), PoseNear(SO3d(q), 1e-15));
}

// Residual p_a - T_a_b * p_b on a 7-double SE3 block.
struct PointAlignmentResidual {
  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(pose + 4);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = p_a.cast<T>() - (q * p_b.cast<T>() + t);
    return true;
  }
  Eigen::Vector3d p_a;
  Eigen::Vector3d p_b;
};

// Residual v_a - R_a_b * v_b on a 4-double SO3 block.
struct DirectionAlignmentResidual {
  template <typename T>
  bool operator()(const T* rotation, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(rotation);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = v_a.cast<T>() - q * v_b.cast<T>();
    return true;
  }
  Eigen::Vector3d v_a;
  Eigen::Vector3d v_b;
};

ceres::Solver::Options QuietOptions() {
  ceres::Solver::Options options;
  options.logging_type = ceres::SILENT;
  options.max_num_iterations = 50;
  return options;
}

struct PoseEstimate {
  SE3d T;
  std::array<double, 7> params{};  // the raw block after solving
  ceres::Solver::Summary summary;
};

PoseEstimate EstimatePose(const SE3d& T_truth, const SE3d& T_init, double noise_sigma,
                          std::uint64_t seed) {
  Rng rng(seed);
  std::array<double, 7> pose = SE3ToParameters(T_init);
  ceres::Problem problem;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d p_b = UniformVector<3>(rng, 4.0);
    const Eigen::Vector3d p_a = T_truth * p_b + rng.Gaussian3(noise_sigma);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PointAlignmentResidual, 3, 7>(
                                 new PointAlignmentResidual{p_a, p_b}),
                             nullptr, pose.data());
  }
  problem.SetManifold(pose.data(), new SE3Manifold);
  PoseEstimate result;
  ceres::Solve(QuietOptions(), &problem, &result.summary);
  result.T = SE3FromParameters(pose.data());
  result.params = pose;
  return result;
}

TEST(SE3Manifold, CeresRecoversPoseFromExactCorrespondences) {
  Rng rng(/*seed=*/57);
  for (int trial = 0; trial < 5; ++trial) {
    const SE3d T_truth = RandomPose(rng);
    // Start far away: a 2.5 rad rotation error and metres of translation error.
    SE3d::Tangent offset;
    offset << UniformVector<3>(rng, 3.0), RandomRotationVector(rng, 2.5);
    const PoseEstimate est = EstimatePose(T_truth, T_truth * SE3d::Exp(offset), 0.0, 100 + trial);
    EXPECT_TRUE(est.summary.IsSolutionUsable()) << est.summary.BriefReport();
    EXPECT_THAT(est.T, PoseNear(T_truth, 1e-9)) << est.summary.BriefReport();
  }
}

TEST(SE3Manifold, CeresRecoversPoseFromNoisyCorrespondences) {
  Rng rng(/*seed=*/58);
  for (int trial = 0; trial < 5; ++trial) {
    const SE3d T_truth = RandomPose(rng);
    SE3d::Tangent offset;
    offset << UniformVector<3>(rng, 1.0), RandomRotationVector(rng, 1.0);
    const PoseEstimate est = EstimatePose(T_truth, T_truth * SE3d::Exp(offset), 0.01, 200 + trial);
    EXPECT_TRUE(est.summary.IsSolutionUsable()) << est.summary.BriefReport();
    // 40 points spread over 8 m with 1 cm noise: measured errors 1-3.5 mm and ~1 mrad.
    const SE3d::Tangent error = (est.T.inverse() * T_truth).Log();
    EXPECT_LT(error.head<3>().norm(), 0.01) << est.summary.BriefReport();
    EXPECT_LT(error.tail<3>().norm(), 0.003) << est.summary.BriefReport();
    // The block stays on the manifold.
    EXPECT_NEAR(Eigen::Map<const Eigen::Vector4d>(est.params.data()).norm(), 1.0, 1e-12);
  }
}

TEST(SO3Manifold, CeresRecoversRotationFromDirections) {
  Rng rng(/*seed=*/59);
  const SO3d R_truth = RandomRotation(rng);
  std::array<double, 4> rotation{};
  SO3ToParameters(R_truth * SO3d::Exp(RandomRotationVector(rng, 2.0)), rotation.data());
  ceres::Problem problem;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d v_b = rng.Gaussian3();
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DirectionAlignmentResidual, 3, 4>(
                                 new DirectionAlignmentResidual{R_truth * v_b, v_b}),
                             nullptr, rotation.data());
  }
  problem.SetManifold(rotation.data(), new SO3Manifold);
  ceres::Solver::Summary summary;
  ceres::Solve(QuietOptions(), &problem, &summary);
  EXPECT_THAT(SO3FromParameters(rotation.data()), PoseNear(R_truth, 1e-9)) << summary.BriefReport();
  EXPECT_NEAR(Eigen::Map<const Eigen::Vector4d>(rotation.data()).norm(), 1.0, 1e-12);
}

}  // namespace
}  // namespace mavis
