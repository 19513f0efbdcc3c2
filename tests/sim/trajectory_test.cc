#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/sim/flatness.h"
#include "mavis/sim/min_snap.h"
#include "mavis/sim/trajectory_generators.h"
#include "test_support.h"

namespace mavis::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(MinSnap, TwoWaypointsGiveTheSmootherstep) {
  Eigen::MatrixXd w(1, 2);
  w << 0.0, 1.0;
  const PiecewisePolynomial poly = SolveMinSnap(w, {2.0});
  for (const double t : {0.0, 0.3, 1.0, 1.7, 2.0}) {
    const double u = t / 2.0;
    const double expected = u * u * u * u * (35.0 - 84.0 * u + 70.0 * u * u - 20.0 * u * u * u);
    EXPECT_NEAR(poly.Evaluate(t)[0], expected, 1e-12) << t;
  }
}

TEST(MinSnap, PassesItsWaypointsWithContinuousDerivatives) {
  Rng rng(3);
  Eigen::MatrixXd w(3, 7);
  for (int i = 0; i < w.cols(); ++i)
    w.col(i) = Eigen::Vector3d(rng.Uniform(-2, 2), rng.Uniform(-2, 2), rng.Uniform(0, 2));
  const std::vector<double> durations = {1.5, 0.7, 2.0, 1.1, 0.9, 1.8};
  const PiecewisePolynomial poly = SolveMinSnap(w, durations);
  ASSERT_EQ(poly.num_segments(), 6);
  const std::vector<double>& knots = poly.knot_times_s();
  for (int i = 0; i < w.cols(); ++i) {
    EXPECT_THAT(poly.Evaluate(knots[i]), testing::MatrixNear(Eigen::VectorXd(w.col(i)), 1e-10));
  }
  // At rest at both ends (velocity, acceleration, jerk).
  for (int order = 1; order <= 3; ++order) {
    EXPECT_LT(poly.Evaluate(0.0, order).norm(), 1e-9) << order;
    EXPECT_LT(poly.Evaluate(poly.duration_s(), order).norm(), 1e-9) << order;
  }
  // Derivatives 1..6 continuous at the interior waypoints (the optimality conditions of
  // minimum snap); the 7th jumps.
  constexpr double kEps = 1e-9;
  for (int i = 1; i + 1 < w.cols(); ++i) {
    double max_jump_7 = 0.0;
    for (int order = 0; order <= 7; ++order) {
      const Eigen::VectorXd before = poly.Evaluate(knots[i] - kEps, order);
      const Eigen::VectorXd after = poly.Evaluate(knots[i] + kEps, order);
      const double scale = 1.0 + before.norm();
      if (order <= 6) {
        EXPECT_LT((after - before).norm(), 1e-5 * scale) << "order " << order << " knot " << i;
      } else {
        max_jump_7 = (after - before).norm();
      }
    }
    EXPECT_GT(max_jump_7, 1e-3) << "knot " << i;
  }
}

// Adding eps * phi, with phi = t^4 (2 - t)^4 (t - 1) (zero at the waypoint, at rest at both
// ends), keeps every constraint; the snap integral must grow with eps^2 and have no linear term.
TEST(MinSnap, IsAMinimumOfTheSnapIntegral) {
  Eigen::MatrixXd w(1, 3);
  w << 0.0, 1.0, 0.3;
  const PiecewisePolynomial best = SolveMinSnap(w, {1.0, 1.0});
  // phi's coefficients (lowest order first), then its 4th derivative.
  std::vector<double> phi = {1.0};
  auto multiply = [&](const std::vector<double>& factor) {
    std::vector<double> out(phi.size() + factor.size() - 1, 0.0);
    for (std::size_t i = 0; i < phi.size(); ++i)
      for (std::size_t j = 0; j < factor.size(); ++j) out[i + j] += phi[i] * factor[j];
    phi = out;
  };
  for (int k = 0; k < 4; ++k) multiply({0.0, 1.0});   // t
  for (int k = 0; k < 4; ++k) multiply({2.0, -1.0});  // 2 - t
  multiply({-1.0, 1.0});                              // t - 1
  auto phi4 = [&](double t) {
    double value = 0.0;
    for (std::size_t k = 4; k < phi.size(); ++k) {
      value += phi[k] * static_cast<double>(k * (k - 1) * (k - 2) * (k - 3)) * std::pow(t, k - 4);
    }
    return value;
  };
  auto cost = [&](double eps) {
    double sum = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const double t = (i + 0.5) * 2.0 / n;
      const double snap = best.Evaluate(t, 4)[0] + eps * phi4(t);
      sum += snap * snap * 2.0 / n;
    }
    return sum;
  };
  const double j0 = cost(0.0);
  const double eps = 1e-2;
  EXPECT_GT(cost(eps), j0);
  EXPECT_GT(cost(-eps), j0);
  EXPECT_LT(std::abs(cost(eps) - cost(-eps)), 1e-6 * j0);  // no first-order term
}

// Central differences of a generator's outputs against its analytic derivatives.
void ExpectConsistentDerivatives(const ReferenceTrajectory& traj, const std::string& name) {
  constexpr double h = 1e-4;
  for (int i = 1; i < 40; ++i) {
    const double t = traj.duration_s() * i / 40.0;
    const FlatOutput a = traj.Evaluate(t - h);
    const FlatOutput b = traj.Evaluate(t + h);
    const FlatOutput m = traj.Evaluate(t);
    const double tol = 1e-5;
    EXPECT_LT(((b.p_world - a.p_world) / (2 * h) - m.v_world).norm(), tol) << name << " t " << t;
    EXPECT_LT(((b.v_world - a.v_world) / (2 * h) - m.a_world).norm(), tol) << name << " t " << t;
    EXPECT_LT(((b.a_world - a.a_world) / (2 * h) - m.jerk_world).norm(), 1e-4)
        << name << " t " << t;
    EXPECT_LT(((b.jerk_world - a.jerk_world) / (2 * h) - m.snap_world).norm(), 1e-3)
        << name << " t " << t;
    const double dyaw = std::remainder(b.yaw_rad - a.yaw_rad, 2.0 * std::numbers::pi);
    EXPECT_NEAR(dyaw / (2 * h), m.yaw_rate_rad_s, tol) << name << " t " << t;
    EXPECT_NEAR((b.yaw_rate_rad_s - a.yaw_rate_rad_s) / (2 * h), m.yaw_acc_rad_s2, 1e-4)
        << name << " t " << t;
  }
}

TEST(TrajectoryGenerators, AnalyticDerivativesMatchNumericOnes) {
  const Excitation excitation{.amplitude_m = 0.05, .yaw_amplitude_rad = 0.1, .frequency_hz = 0.7};
  HoverOptions hover;
  hover.excitation = excitation;
  ExpectConsistentDerivatives(HoverTrajectory(hover), "hover");
  CircleOptions circle;
  circle.excitation = excitation;
  ExpectConsistentDerivatives(CircleTrajectory(circle), "circle tangent");
  circle.yaw.mode = YawMode::kFaceCenter;
  circle.clockwise = true;
  ExpectConsistentDerivatives(CircleTrajectory(circle), "circle face-centre");
  FigureEightOptions eight;
  eight.excitation = excitation;
  ExpectConsistentDerivatives(FigureEightTrajectory(eight), "figure-eight");
  eight.yaw = {.mode = YawMode::kConstantRate, .yaw_rad = 0.2, .yaw_rate_rad_s = 0.3};
  ExpectConsistentDerivatives(FigureEightTrajectory(eight), "figure-eight yaw rate");
  ExpectConsistentDerivatives(MakeLawnmower({}), "lawnmower");
  ExpectConsistentDerivatives(MakeSmoothRandom({}), "smooth random");
}

TEST(TrajectoryGenerators, CurvesStartAndEndAtRestAndCruiseAtTheirSpeed) {
  CircleOptions circle;
  circle.speed_mps = 1.2;
  const CircleTrajectory c(circle);
  EXPECT_LT(c.Evaluate(0.0).v_world.norm(), 1e-12);
  EXPECT_LT(c.Evaluate(circle.duration_s).v_world.norm(), 1e-12);
  EXPECT_LT(c.Evaluate(0.0).a_world.norm(), 1e-12);
  EXPECT_NEAR(c.Evaluate(10.0).v_world.norm(), 1.2, 1e-12);
  EXPECT_NEAR((c.Evaluate(10.0).p_world - circle.center_world).norm(), circle.radius_m, 1e-12);
  // Tangent yaw: body x along the velocity.
  const FlatOutput s = c.Evaluate(7.0);
  EXPECT_NEAR(std::atan2(s.v_world.y(), s.v_world.x()), s.yaw_rad, 1e-12);

  FigureEightOptions eight;
  const FigureEightTrajectory f(eight);
  // Mean speed over whole loops at cruise equals speed_mps.
  const double loop_s = 2.0 * std::numbers::pi / f.angular_rate_rad_s();
  double length = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double t0 = eight.ramp_s + loop_s * i / n;
    length += (f.Evaluate(t0 + loop_s / n).p_world - f.Evaluate(t0).p_world).norm();
  }
  EXPECT_NEAR(length / loop_s, eight.speed_mps, 1e-4);
}

TEST(TrajectoryGenerators, LawnmowerRowsAreStraight) {
  LawnmowerOptions o;
  const PolynomialTrajectory traj = MakeLawnmower(o);
  double worst = 0.0;
  for (double t = 0.0; t <= traj.duration_s(); t += 0.01) {
    const Eigen::Vector3d p = traj.Evaluate(t).p_world;
    EXPECT_NEAR(p.z(), o.start_world.z(), 1e-9);
    // Inside the row span in x, the path is on a row (y a multiple of the spacing).
    if (p.x() > 0.5 && p.x() < o.row_length_m - 0.5) {
      const double row = std::round(p.y() / o.row_spacing_m);
      worst = std::max(worst, std::abs(p.y() - row * o.row_spacing_m));
    }
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_THAT(traj.Evaluate(traj.duration_s()).p_world,
              testing::MatrixNear(Eigen::Vector3d(0.0, 3.0, 1.5), 1e-9));
}

TEST(TrajectoryGenerators, SmoothRandomIsSeededBoundedAndGentle) {
  SmoothRandomOptions o;
  o.num_waypoints = 12;
  const PolynomialTrajectory a = MakeSmoothRandom(o);
  const PolynomialTrajectory b = MakeSmoothRandom(o);
  o.seed = 2;
  const PolynomialTrajectory c = MakeSmoothRandom(o);
  double peak_a = 0.0;
  for (double t = 0.0; t <= a.duration_s(); t += 0.01) {
    const FlatOutput fa = a.Evaluate(t);
    EXPECT_EQ(fa.p_world, b.Evaluate(t).p_world);
    peak_a = std::max(peak_a, fa.a_world.norm());
  }
  EXPECT_LE(peak_a, o.max_acceleration_mps2 * 1.01);
  EXPECT_GT((a.Evaluate(3.0).p_world - c.Evaluate(3.0).p_world).norm(), 1e-3);
  // The waypoints (polynomial knots) are inside the box.
  for (const double t : a.polynomial().knot_times_s()) {
    const Eigen::Vector3d p = a.Evaluate(t).p_world;
    EXPECT_TRUE((p.array() >= o.box_min_world.array()).all() &&
                (p.array() <= o.box_max_world.array()).all());
  }
}

TEST(TrajectoryGenerators, OptionsAreChecked) {
  CircleOptions circle;
  circle.ramp_s = 20.0;
  EXPECT_THAT([&] { CircleTrajectory{circle}; },
              ThrowsMessage<InvalidOptions>(HasSubstr("2.0 * ramp_s = 40")));
  FigureEightOptions eight;
  eight.yaw.mode = YawMode::kFaceCenter;
  EXPECT_THAT([&] { FigureEightTrajectory{eight}; },
              ThrowsMessage<InvalidOptions>(HasSubstr("crosses its centre")));
  SmoothRandomOptions random;
  random.box_max_world.x() = -3.0;
  EXPECT_THAT([&] { MakeSmoothRandom(random); },
              ThrowsMessage<InvalidOptions>(HasSubstr("box_min_world[0]")));
}

// Flatness: the attitude's z axis is the thrust direction, and omega_body is the rotation rate
// of that attitude (checked against finite differences of R).
TEST(Flatness, RatesAreTheDerivativeOfTheAttitude) {
  FigureEightOptions o;
  o.excitation = {.amplitude_m = 0.02, .yaw_amplitude_rad = 0.2, .frequency_hz = 0.9};
  o.yaw = {.mode = YawMode::kConstantRate, .yaw_rate_rad_s = 0.4};
  const FigureEightTrajectory traj(o);
  constexpr double h = 1e-5;
  for (double t = 0.5; t < o.duration_s; t += 1.37) {
    const KinematicState s = StateFromTrajectory(traj, t, 0);
    const FlatOutput ref = traj.Evaluate(t);
    const Eigen::Vector3d z_body = s.T_world_body.rotation() * Eigen::Vector3d::UnitZ();
    EXPECT_THAT(z_body,
                testing::MatrixNear(
                    (ref.a_world + Eigen::Vector3d(0, 0, kStandardGravity)).normalized(), 1e-12));
    const SO3d R0 = StateFromFlatOutput(traj.Evaluate(t - h), 0).T_world_body.rotation();
    const SO3d R1 = StateFromFlatOutput(traj.Evaluate(t + h), 0).T_world_body.rotation();
    const Eigen::Vector3d omega_numeric = (R0.inverse() * R1).Log() / (2 * h);
    EXPECT_THAT(s.omega_body, testing::MatrixNear(omega_numeric, 1e-5)) << t;
    // The specific force of a flatness state is pure thrust along body z.
    const Eigen::Vector3d f = SpecificForceBody(s);
    EXPECT_NEAR(f.head<2>().norm(), 0.0, 1e-12);
    const KinematicState s1 = StateFromTrajectory(traj, t + h, 0);
    const KinematicState s0 = StateFromTrajectory(traj, t - h, 0);
    const Eigen::Vector3d alpha_numeric = (s1.omega_body - s0.omega_body) / (2 * h);
    EXPECT_THAT(s.alpha_body,
                testing::MatrixNear(alpha_numeric, 1e-4 * (1.0 + alpha_numeric.norm())));
  }
}

}  // namespace
}  // namespace mavis::sim
