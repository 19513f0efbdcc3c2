// Pid on a first-order plant tau y' = -y + K u, discretised exactly (zero-order hold).

#include "mavis/control/pid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"

namespace mavis::control {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct FirstOrderPlant {
  double tau = 0.5;
  double gain = 2.0;
  double y = 0.0;
  void Step(double u, double dt) {
    const double a = std::exp(-dt / tau);
    y = a * y + gain * (1.0 - a) * u;
  }
};

TEST(Pid, ProportionalStepResponseMatchesAnalyticSolution) {
  PidOptions o;
  o.kp = 3.0;
  Pid pid(o);
  FirstOrderPlant plant;
  const double dt = 0.001, r = 1.0;
  const double a = std::exp(-dt / plant.tau);
  const double b = plant.gain * (1.0 - a);
  const double kk = plant.gain * o.kp;
  const double y_ss = kk / (1.0 + kk) * r;  // P leaves a steady-state error r / (1 + K kp)
  for (int k = 1; k <= 2000; ++k) {
    plant.Step(pid.Update(r, plant.y, dt).output, dt);
    // Exact solution of the sampled loop y_k = (a - b kp) y_{k-1} + b kp r ...
    const double discrete = y_ss * (1.0 - std::pow(a - b * o.kp, k));
    ASSERT_NEAR(plant.y, discrete, 1e-12) << k;
    // ... and of the continuous loop, time constant tau / (1 + K kp).
    const double continuous = y_ss * (1.0 - std::exp(-(1.0 + kk) * k * dt / plant.tau));
    ASSERT_NEAR(plant.y, continuous, 0.005) << k;
  }
  EXPECT_NEAR(plant.y, y_ss, 1e-9);
  EXPECT_NEAR(r - plant.y, 1.0 / 7.0, 1e-9);
}

TEST(Pid, IntegralRemovesTheSteadyStateError) {
  PidOptions o;
  o.kp = 1.0;
  o.ki = 2.0;
  Pid pid(o);
  FirstOrderPlant plant;
  for (int k = 0; k < 10000; ++k) plant.Step(pid.Update(1.0, plant.y, 0.001).output, 0.001);
  EXPECT_NEAR(plant.y, 1.0, 1e-4);
  // At rest the integral alone holds the input that gives y = 1: u = 1 / K.
  EXPECT_NEAR(pid.integral(), 0.5, 1e-3);
}

double Overshoot(AntiWindup anti_windup) {
  PidOptions o;
  o.kp = 2.0;
  o.ki = 4.0;
  o.output_min = -0.6;
  o.output_max = 0.6;  // the plant can reach at most 1.2, the step asks for 1.0
  o.anti_windup = anti_windup;
  o.tracking_time_s = 0.05;
  Pid pid(o);
  FirstOrderPlant plant;
  double peak = 0.0;
  for (int k = 0; k < 20000; ++k) {
    plant.Step(pid.Update(1.0, plant.y, 0.001).output, 0.001);
    peak = std::max(peak, plant.y);
  }
  EXPECT_NEAR(plant.y, 1.0, 1e-3);
  return peak - 1.0;
}

TEST(Pid, AntiWindupLimitsOvershootUnderSaturation) {
  const double none = Overshoot(AntiWindup::kNone);
  const double conditional = Overshoot(AntiWindup::kConditionalIntegration);
  const double back_calculation = Overshoot(AntiWindup::kBackCalculation);
  EXPECT_GT(none, 0.08);  // wound-up integral: the output stays saturated past the target
  EXPECT_LT(conditional, 0.5 * none);
  EXPECT_LT(back_calculation, 0.5 * none);
}

TEST(Pid, FilteredDerivativeIsBoundedOnAMeasurementStep) {
  PidOptions o;
  o.kp = 0.0;
  o.kd = 0.5;
  o.derivative_filter_time_s = 0.02;
  Pid pid(o);
  const double dt = 0.001;
  EXPECT_EQ(pid.Update(0.0, 0.0, dt).d, 0.0);  // no previous measurement: no kick
  const double first = pid.Update(0.0, 1.0, dt).d;
  // Backward Euler of -kd s / (1 + Tf s): -kd dy / (Tf + dt), not -kd dy / dt = -500.
  EXPECT_NEAR(first, -0.5 / 0.021, 1e-12);
  double previous = first;
  for (int k = 0; k < 100; ++k) {
    const double d = pid.Update(0.0, 1.0, dt).d;
    EXPECT_NEAR(d, previous * 0.02 / 0.021, 1e-12);  // decays with the filter pole
    EXPECT_LE(std::abs(d), std::abs(first));
    previous = d;
  }
  // A set-point step does not go through the derivative (derivative on measurement).
  EXPECT_NEAR(pid.Update(5.0, 1.0, dt).d, previous * 0.02 / 0.021, 1e-12);
}

TEST(Pid, OutputIsSaturated) {
  PidOptions o;
  o.kp = 10.0;
  o.output_min = -1.0;
  o.output_max = 2.0;
  Pid pid(o);
  PidStep s = pid.Update(1.0, 0.0, 0.01);
  EXPECT_EQ(s.output, 2.0);
  EXPECT_TRUE(s.saturated);
  s = pid.Update(-1.0, 0.0, 0.01);
  EXPECT_EQ(s.output, -1.0);
  s = pid.Update(0.05, 0.0, 0.01, /*feed_forward=*/0.3);
  EXPECT_NEAR(s.output, 0.8, 1e-12);
  EXPECT_FALSE(s.saturated);
}

TEST(Pid, BadDtOrInputHoldsTheLastOutputAndState) {
  PidOptions o;
  o.kp = 1.0;
  o.ki = 1.0;
  o.kd = 0.1;
  Pid pid(o), reference(o);
  pid.Update(1.0, 0.2, 0.01);
  reference.Update(1.0, 0.2, 0.01);
  const double held = pid.last_output();
  for (double dt : {0.0, -0.01, kNaN, std::numeric_limits<double>::infinity()}) {
    const PidStep s = pid.Update(1.0, 0.3, dt);
    EXPECT_EQ(s.status, PidStatus::kInvalidDt);
    EXPECT_EQ(s.output, held);
  }
  EXPECT_EQ(pid.Update(kNaN, 0.3, 0.01).status, PidStatus::kInvalidInput);
  EXPECT_EQ(pid.Update(1.0, kNaN, 0.01).status, PidStatus::kInvalidInput);
  EXPECT_EQ(pid.Update(1.0, 0.3, 0.01, kNaN).output, held);
  // Nothing of the rejected calls leaked into the state.
  EXPECT_EQ(pid.Update(1.0, 0.3, 0.01).output, reference.Update(1.0, 0.3, 0.01).output);
  pid.Reset();
  EXPECT_EQ(pid.integral(), 0.0);
}

TEST(Pid, OptionsCheckNamesTheField) {
  PidOptions o;
  o.output_min = 1.0;
  o.output_max = 1.0;
  EXPECT_THAT([&] { Pid pid(o); }, ThrowsMessage<InvalidOptions>(HasSubstr("output_min")));
  o = {};
  o.derivative_filter_time_s = -0.1;
  EXPECT_THAT([&] { Pid pid(o); },
              ThrowsMessage<InvalidOptions>(HasSubstr("derivative_filter_time_s")));
  o = {};
  o.kp = kNaN;
  EXPECT_THROW(Pid pid(o), InvalidOptions);
  o = {};
  o.anti_windup = AntiWindup::kBackCalculation;
  o.tracking_time_s = 0.0;
  EXPECT_THAT([&] { Pid pid(o); }, ThrowsMessage<InvalidOptions>(HasSubstr("tracking_time_s")));
}

}  // namespace
}  // namespace mavis::control
