#include "mavis/control/path_pid.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/control/path_follower.h"

namespace mavis::control {
namespace {

// The thesis' discrete-time formula, written out independently (thesis-notes 2.2).
struct ThesisPid {
  double kp, ki, kd, n, t, limit;
  bool velocity_error;
  double i = 0.0, d = 0.0, e_prev = 0.0;
  bool first = true;
  double Step(double e, double de) {
    i += e * t;
    const double inc = velocity_error ? kd * n * de * t : (first ? 0.0 : kd * n * (e - e_prev));
    d = (d + inc) / (1.0 + n * t);
    e_prev = e;
    first = false;
    return std::clamp(kp * e + ki * i + d, -limit, limit);
  }
};

TEST(PathPid, StepResponseMatchesTheDiscreteFormula) {
  for (const bool velocity_error : {false, true}) {
    const PathPidOptions o{.kp = 0.6,
                           .ki = 0.05,
                           .kd = 0.1,
                           .n = 138.86,
                           .output_limit = 10.0,
                           .derivative_on_velocity_error = velocity_error};
    PathPid pid(o);
    ThesisPid ref{o.kp, o.ki, o.kd, o.n, 0.04, o.output_limit, velocity_error};
    // A unit step of the error at k = 5, with the error rate of a first-order approach after.
    for (int k = 0; k < 200; ++k) {
      const double e = k < 5 ? 0.0 : std::exp(-0.02 * (k - 5));
      const double de = k < 5 ? 0.0 : -0.5 * e;
      const double expected = ref.Step(e, de);
      EXPECT_NEAR(pid.Update(e, de, 0.04).output, expected, 1e-12) << "k " << k;
    }
  }
}

TEST(PathPid, UnitStepOfTheErrorGivesTheFilteredDerivativeKick) {
  // Differenced-error variant: a unit step at k = 1 gives D_1 = Kd N / (1 + N T), decaying by
  // 1 / (1 + N T) per step, on top of Kp + Ki k T.
  const PathPidOptions o{.kp = 1.0,
                         .ki = 0.5,
                         .kd = 0.2,
                         .n = 50.0,
                         .output_limit = 100.0,
                         .derivative_on_velocity_error = false};
  PathPid pid(o);
  const double T = 0.02;
  pid.Update(0.0, 0.0, T);
  for (int k = 1; k < 20; ++k) {
    const double d = o.kd * o.n / (1.0 + o.n * T) * std::pow(1.0 / (1.0 + o.n * T), k - 1);
    const double expected = o.kp + o.ki * k * T + d;
    EXPECT_NEAR(pid.Update(1.0, 0.0, T).output, expected, 1e-12) << k;
  }
}

TEST(PathPid, SaturatesAndDoesNotWindUp) {
  PathPid pid({.kp = 1.0, .ki = 1.0, .kd = 0.0, .n = 100.0, .output_limit = 0.4});
  for (int k = 0; k < 500; ++k) EXPECT_LE(pid.Update(5.0, 0.0, 0.04).output, 0.4);
  // After a long saturation the integral has not grown: the output leaves saturation as soon
  // as the error changes sign.
  EXPECT_LT(pid.Update(-0.5, 0.0, 0.04).output, 0.0);
}

TEST(PathPid, BadInputRepeatsTheLastOutput) {
  PathPid pid({.kp = 0.5, .ki = 0.0, .kd = 0.0, .n = 100.0, .output_limit = 0.4});
  const double u = pid.Update(0.3, 0.0, 0.04).output;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const PathPidStep s = pid.Update(nan, 0.0, 0.04);
  EXPECT_EQ(s.status, PidStatus::kInvalidInput);
  EXPECT_DOUBLE_EQ(s.output, u);
  EXPECT_EQ(pid.Update(0.3, 0.0, -1.0).status, PidStatus::kInvalidDt);
  EXPECT_THROW(PathPid({.n = 0.0}), InvalidOptions);
}

TEST(ArDrone2Gains, AreTheTableGainsInSiUnits) {
  const PathFollowerOptions o = ArDrone2PathFollowerOptions();
  // Table 4.1: per mm -> per m.
  EXPECT_NEAR(std::abs(o.roll.kp), 2.47e-4 * 1000.0, 1e-12);
  EXPECT_NEAR(std::abs(o.roll.ki), 1.595655e-5 * 1000.0, 1e-12);
  EXPECT_NEAR(std::abs(o.roll.kd), 2.41e-4 * 1000.0, 1e-12);
  EXPECT_NEAR(std::abs(o.pitch.kp), 1.44e-4 * 1000.0, 1e-12);
  EXPECT_NEAR(std::abs(o.pitch.kd), 2.67e-4 * 1000.0, 1e-12);
  EXPECT_NEAR(o.gaz.kp, 6.0e-4 * 1000.0, 1e-12);
  EXPECT_NEAR(o.yaw_kp, 6.56418083379724, 1e-12);
  EXPECT_DOUBLE_EQ(o.roll.output_limit, 0.4);
  EXPECT_NEAR(o.pitch.n, 203.644790484222, 1e-9);
}

}  // namespace
}  // namespace mavis::control
