// AxisKalmanFilter against hand-computed 2x2 algebra, the exact discretisation of Q, the
// discrete Riccati equation, the gate and bad inputs.

#include "mavis/fusion/axis_kalman_filter.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "mavis/base/errors.h"
#include "test_support.h"

namespace mavis::fusion {
namespace {

using ::mavis::testing::MatrixNear;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

AxisKalmanFilter MakeFilter(double q, double p, double v, const Eigen::Matrix2d& P) {
  AxisKalmanFilterOptions o;
  o.accel_noise_psd = q;
  AxisKalmanFilter f(o);
  Eigen::Matrix3d P3 = Eigen::Matrix3d::Zero();
  P3.topLeftCorner<2, 2>() = P;
  f.SetState(Eigen::Vector3d(p, v, 0.0), P3);
  return f;
}

TEST(AxisKalmanFilter, PredictMatchesHandComputedSolution) {
  const double q = 0.3, dt = 0.05, u = 1.7;
  const double a = 0.04, b = 0.09, c = 0.01;  // P = [a c; c b]
  AxisKalmanFilter f = MakeFilter(q, 2.0, -0.5, (Eigen::Matrix2d() << a, c, c, b).finished());
  ASSERT_EQ(f.Predict(dt, u), FilterStatus::kAccepted);
  EXPECT_NEAR(f.position(), 2.0 - 0.5 * dt + 0.5 * u * dt * dt, 1e-15);
  EXPECT_NEAR(f.velocity(), -0.5 + u * dt, 1e-15);
  const double t2 = dt * dt, t3 = t2 * dt;
  Eigen::Matrix2d expected;
  expected << a + 2 * c * dt + b * t2 + q * t3 / 3, c + b * dt + q * t2 / 2,
      c + b * dt + q * t2 / 2, b + q * dt;
  EXPECT_THAT(Eigen::Matrix2d(f.covariance().topLeftCorner<2, 2>()), MatrixNear(expected, 1e-15));
  EXPECT_THAT(Eigen::Vector3d(f.covariance().col(2)), MatrixNear(Eigen::Vector3d::Zero(), 0.0));
}

TEST(AxisKalmanFilter, VelocityUpdateMatchesHandComputedSolution) {
  const double ppp = 0.2, ppv = 0.05, pvv = 0.1, r = 0.0025, z = 0.7;
  AxisKalmanFilter f =
      MakeFilter(0.1, 1.0, 0.4, (Eigen::Matrix2d() << ppp, ppv, ppv, pvv).finished());
  const AxisUpdateResult res = f.UpdateVelocity(z, r);
  ASSERT_EQ(res.status, FilterStatus::kAccepted);
  const double s = pvv + r, y = z - 0.4;
  EXPECT_NEAR(res.innovation, y, 1e-15);
  EXPECT_NEAR(res.innovation_variance, s, 1e-15);
  EXPECT_NEAR(res.nis, y * y / s, 1e-13);
  EXPECT_NEAR(f.position(), 1.0 + ppv / s * y, 1e-14);
  EXPECT_NEAR(f.velocity(), 0.4 + pvv / s * y, 1e-14);
  Eigen::Matrix2d expected;
  expected << ppp - ppv * ppv / s, ppv * r / s, ppv * r / s, pvv * r / s;
  EXPECT_THAT(Eigen::Matrix2d(f.covariance().topLeftCorner<2, 2>()), MatrixNear(expected, 1e-15));
}

TEST(AxisKalmanFilter, PositionUpdateMatchesHandComputedSolution) {
  const double ppp = 0.2, ppv = 0.05, pvv = 0.1, r = 0.01, z = 1.3;
  AxisKalmanFilter f =
      MakeFilter(0.1, 1.0, 0.4, (Eigen::Matrix2d() << ppp, ppv, ppv, pvv).finished());
  ASSERT_EQ(f.UpdatePosition(z, r).status, FilterStatus::kAccepted);
  const double s = ppp + r, y = z - 1.0;
  EXPECT_NEAR(f.position(), 1.0 + ppp / s * y, 1e-14);
  EXPECT_NEAR(f.velocity(), 0.4 + ppv / s * y, 1e-14);
  Eigen::Matrix2d expected;
  expected << ppp * r / s, ppv * r / s, ppv * r / s, pvv - ppv * ppv / s;
  EXPECT_THAT(Eigen::Matrix2d(f.covariance().topLeftCorner<2, 2>()), MatrixNear(expected, 1e-15));
}

TEST(AxisKalmanFilter, CoastingCovarianceGrowsAsTheIntegratedProcessNoise) {
  // k steps of dt without updates: P = F(T) P0 F(T)^T + q [T^3/3 T^2/2; T^2/2 T], T = k dt.
  const double q = 0.4, dt = 0.005;
  const int k = 400;
  const Eigen::Matrix2d P0 = (Eigen::Matrix2d() << 0.01, 0.002, 0.002, 0.003).finished();
  AxisKalmanFilter f = MakeFilter(q, 0.0, 0.0, P0);
  for (int i = 0; i < k; ++i) ASSERT_EQ(f.Predict(dt, 0.0), FilterStatus::kAccepted);
  const double T = k * dt;
  const Eigen::Matrix2d F = (Eigen::Matrix2d() << 1.0, T, 0.0, 1.0).finished();
  const Eigen::Matrix2d Q =
      q * (Eigen::Matrix2d() << T * T * T / 3, T * T / 2, T * T / 2, T).finished();
  const Eigen::Matrix2d expected = F * P0 * F.transpose() + Q;
  EXPECT_THAT(Eigen::Matrix2d(f.covariance().topLeftCorner<2, 2>()), MatrixNear(expected, 1e-12));
}

TEST(AxisKalmanFilter, ProcessNoiseWithBiasIsExactOverSubsteps) {
  // Exact discretisation: ten steps of dt give the same covariance as one step of 10 dt.
  AxisKalmanFilterOptions o;
  o.accel_noise_psd = 0.3;
  o.estimate_accel_bias = true;
  o.bias_random_walk_psd = 0.05;
  AxisKalmanFilter fine(o), coarse(o);
  fine.Reset(0.0, 0.0, 0.1);
  coarse.Reset(0.0, 0.0, 0.1);
  for (int i = 0; i < 10; ++i) fine.Predict(0.01, 0.5);
  coarse.Predict(0.1, 0.5);
  EXPECT_THAT(fine.covariance(), MatrixNear(coarse.covariance(), 1e-14));
  EXPECT_THAT(fine.state(), MatrixNear(coarse.state(), 1e-14));
  // Bias removed from the input: v = (0.5 - 0.1) * 0.1.
  EXPECT_NEAR(coarse.velocity(), 0.04, 1e-15);
}

TEST(AxisKalmanFilter, VelocityOnlySteadyStateMatchesScalarRiccati) {
  // Velocity alone is a random walk measured directly: P- = P+ + q dt, P+ = P- r / (P- + r),
  // so P-^2 - q dt P- - q dt r = 0.
  const double q = 0.5, dt = 0.02, r = 0.05 * 0.05;
  AxisKalmanFilter f = MakeFilter(q, 0.0, 0.0, Eigen::Matrix2d::Identity());
  for (int i = 0; i < 2000; ++i) {
    f.Predict(dt, 0.0);
    f.UpdateVelocity(0.0, r);
  }
  f.Predict(dt, 0.0);
  const double qd = q * dt;
  const double p_prior = 0.5 * (qd + std::sqrt(qd * qd + 4.0 * qd * r));
  EXPECT_NEAR(f.velocity_variance(), p_prior, 1e-12);
}

// Stabilising solution of the filter DARE P = F P F' + Q - F P H' (H P H' + R)^-1 H P F' from
// the stable invariant subspace of the symplectic matrix of the dual control problem.
Eigen::Matrix2d SolveDare(const Eigen::Matrix2d& F, const Eigen::Matrix2d& Q,
                          const Eigen::RowVector2d& H, double r) {
  const Eigen::Matrix2d A = F.transpose();
  const Eigen::Matrix2d G = H.transpose() * H / r;
  const Eigen::Matrix2d Ait = A.inverse().transpose();
  Eigen::Matrix4d Z;
  Z << A + G * Ait * Q, -G * Ait, -Ait * Q, Ait;
  Eigen::EigenSolver<Eigen::Matrix4d> es(Z);
  Eigen::Matrix<std::complex<double>, 4, 2> U;
  int n = 0;
  for (int i = 0; i < 4; ++i) {
    if (std::abs(es.eigenvalues()(i)) < 1.0) U.col(n++) = es.eigenvectors().col(i);
  }
  EXPECT_EQ(n, 2);
  const Eigen::Matrix2cd X = U.bottomRows<2>() * U.topRows<2>().inverse();
  return X.real();
}

TEST(AxisKalmanFilter, PositionMeasuredSteadyStateMatchesDiscreteRiccati) {
  const double q = 0.5, dt = 0.02, r = 0.1 * 0.1;
  AxisKalmanFilter f = MakeFilter(q, 0.0, 0.0, Eigen::Matrix2d::Identity());
  for (int i = 0; i < 5000; ++i) {
    f.Predict(dt, 0.0);
    f.UpdatePosition(0.0, r);
  }
  f.Predict(dt, 0.0);
  const Eigen::Matrix2d P = f.covariance().topLeftCorner<2, 2>();
  const Eigen::Matrix2d F = (Eigen::Matrix2d() << 1.0, dt, 0.0, 1.0).finished();
  const Eigen::Matrix2d Q =
      q * (Eigen::Matrix2d() << dt * dt * dt / 3, dt * dt / 2, dt * dt / 2, dt).finished();
  const Eigen::RowVector2d H(1.0, 0.0);
  const Eigen::Matrix2d X = SolveDare(F, Q, H, r);
  EXPECT_THAT(P, MatrixNear(X, 1e-10 * X.norm()));
  const Eigen::Matrix2d residual =
      F * X * F.transpose() + Q -
      F * X * H.transpose() * H * X * F.transpose() / (H * X * H.transpose() + r) - X;
  EXPECT_LT(residual.norm(), 1e-12);
}

TEST(AxisKalmanFilter, GateRejectsAnOutlierAndKeepsTheState) {
  AxisKalmanFilter f = MakeFilter(0.1, 0.0, 0.0, Eigen::Matrix2d::Identity() * 0.01);
  const Eigen::Vector3d x0 = f.state();
  const Eigen::Matrix3d P0 = f.covariance();
  // sigma of the innovation: sqrt(0.01 + 0.0025) = 0.11; 1.0 is 9 sigma.
  const AxisUpdateResult res = f.UpdateVelocity(1.0, 0.0025, /*gate_chi2=*/10.83);
  EXPECT_EQ(res.status, FilterStatus::kRejectedByGate);
  EXPECT_NEAR(res.nis, 1.0 / 0.0125, 1e-9);
  EXPECT_EQ(f.state(), x0);
  EXPECT_EQ(f.covariance(), P0);
  EXPECT_EQ(f.UpdateVelocity(0.2, 0.0025, 10.83).status, FilterStatus::kAccepted);
}

TEST(AxisKalmanFilter, BadInputsGiveStatusesAndLeaveTheStateUntouched) {
  AxisKalmanFilter f = MakeFilter(0.1, 1.0, 2.0, Eigen::Matrix2d::Identity());
  const Eigen::Vector3d x0 = f.state();
  EXPECT_EQ(f.Predict(0.0, 1.0), FilterStatus::kInvalidInput);
  EXPECT_EQ(f.Predict(-0.01, 1.0), FilterStatus::kInvalidInput);
  EXPECT_EQ(f.Predict(kNaN, 1.0), FilterStatus::kInvalidInput);
  EXPECT_EQ(f.Predict(0.01, kNaN), FilterStatus::kInvalidInput);
  EXPECT_EQ(f.Predict(std::numeric_limits<double>::infinity(), 1.0), FilterStatus::kInvalidInput);
  EXPECT_EQ(f.UpdateVelocity(kNaN, 0.01).status, FilterStatus::kInvalidInput);
  EXPECT_EQ(f.UpdateVelocity(1.0, 0.0).status, FilterStatus::kInvalidInput);
  EXPECT_EQ(f.UpdatePosition(1.0, -1.0).status, FilterStatus::kInvalidInput);
  EXPECT_EQ(f.UpdatePosition(1.0, kNaN).status, FilterStatus::kInvalidInput);
  EXPECT_EQ(f.state(), x0);
  EXPECT_TRUE(f.covariance().allFinite());
}

TEST(AxisKalmanFilter, OptionsCheckNamesTheField) {
  AxisKalmanFilterOptions o;
  o.accel_noise_psd = -1.0;
  EXPECT_THAT([&] { AxisKalmanFilter f(o); },
              ThrowsMessage<InvalidOptions>(HasSubstr("accel_noise_psd")));
  o = {};
  o.initial_velocity_sigma_mps = 0.0;
  EXPECT_THAT([&] { AxisKalmanFilter f(o); },
              ThrowsMessage<InvalidOptions>(HasSubstr("initial_velocity_sigma_mps")));
}

TEST(AxisKalmanFilter, BiasStateConvergesToAConstantAccelerometerBias) {
  AxisKalmanFilterOptions o;
  o.accel_noise_psd = 0.01;
  o.estimate_accel_bias = true;
  o.bias_random_walk_psd = 1e-6;
  AxisKalmanFilter f(o);
  f.Reset(0.0, 0.0);
  // Hovering still; the accelerometer reads 0.15 m/s^2 of bias. Velocity 0 measured at 50 Hz.
  for (int i = 0; i < 1500; ++i) {
    f.Predict(0.02, 0.15);
    f.UpdateVelocity(0.0, 0.01 * 0.01);
  }
  EXPECT_NEAR(f.accel_bias(), 0.15, 0.005);
  EXPECT_NEAR(f.velocity(), 0.0, 0.003);
  EXPECT_EQ(f.num_states(), 3);
}

}  // namespace
}  // namespace mavis::fusion
