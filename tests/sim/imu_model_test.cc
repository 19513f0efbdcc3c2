#include "mavis/sim/imu_model.h"

#include <cmath>
#include <memory>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/sim/flatness.h"
#include "mavis/sim/ground_truth_sampler.h"
#include "mavis/sim/quadrotor.h"
#include "mavis/sim/sample_clock.h"
#include "mavis/sim/trajectory_generators.h"
#include "test_support.h"
#include "vehicle_test_util.h"

namespace mavis::sim {
namespace {

using mavis::testing::MatrixNear;

constexpr Timestamp kSecond = 1'000'000'000;

FigureEightOptions LivelyFigureEight() {
  FigureEightOptions o;
  o.center_world = Eigen::Vector3d(0.0, 0.0, 1.5);
  o.speed_mps = 1.5;
  o.duration_s = 12.0;
  o.ramp_s = 1.0;
  o.excitation = {.amplitude_m = 0.1, .yaw_amplitude_rad = 0.3, .frequency_hz = 0.8};
  return o;
}

// Noise-free IMU samples of a flatness-generated flight, integrated with RK4, come back to the
// reference trajectory: position within 1 mm over 10 s.
TEST(ImuModel, IntegratingExactSamplesReproducesAFlatnessTrajectory) {
  const FigureEightTrajectory traj(LivelyFigureEight());
  ImuModel imu({.rate_hz = 200.0, .noise_enabled = false});
  std::vector<ImuSample> samples;
  SampleClock clock(200.0, 0);
  for (; clock.next_ns() <= 10 * kSecond; clock.Advance()) {
    const Timestamp t = clock.next_ns();
    samples.push_back(imu.Sample(StateFromTrajectory(traj, ToSeconds(t), t)));
  }
  const KinematicState start = StateFromTrajectory(traj, 0.0, 0);
  const std::vector<testing::NavState> nav = testing::IntegrateImuRk4(
      samples, {start.T_world_body.translation(), start.v_world, start.T_world_body.rotation()},
      kStandardGravity);
  double worst_m = 0.0;
  double worst_rad = 0.0;
  for (std::size_t i = 0; i < nav.size(); ++i) {
    const double t = ToSeconds(samples[2 * i].t_ns);
    const KinematicState truth = StateFromTrajectory(traj, t, 0);
    worst_m = std::max(worst_m, (nav[i].p_world - truth.T_world_body.translation()).norm());
    worst_rad = std::max(worst_rad,
                         (nav[i].R_world_body.inverse() * truth.T_world_body.rotation()).angle());
  }
  EXPECT_NEAR(ToSeconds(samples[2 * (nav.size() - 1)].t_ns), 10.0, 1e-9);
  EXPECT_LT(worst_m, 1e-3);
  EXPECT_LT(worst_rad, 1e-5);
  RecordProperty("max_position_error_m", std::to_string(worst_m));
}

// The same with the simulated quadrotor flying the figure-eight with its own controller and the
// IMU mounted off the centre of mass, tilted: the sensor model and the dynamics agree. Sampled
// at 2 kHz (twice per physics step) so that each RK4 step of the integrator lies within one
// physics step, where the rotor set points (and so the forces) are smooth.
TEST(ImuModel, IntegratingExactSamplesReproducesASimulatedFlight) {
  QuadrotorParams params = Ultralight50g();
  params.command_latency_s = 0.0;
  auto traj = std::make_shared<FigureEightTrajectory>(LivelyFigureEight());
  QuadrotorOptions o;
  o.start_on_ground = false;
  o.T_world_body_initial = SE3d(SO3d(), Eigen::Vector3d(0.0, 0.0, 1.5));
  Quadrotor quad(params, o);
  quad.SendCommand(0, TrajectoryCommand{traj, 0});
  const SE3d T_body_imu(SO3d::RotY(0.2) * SO3d::RotX(-0.1), Eigen::Vector3d(0.02, -0.01, 0.005));
  ImuModel imu({.rate_hz = 2000.0, .T_body_imu = T_body_imu, .noise_enabled = false});
  const GroundTruthSampler truth({.T_body_frame = T_body_imu});
  std::vector<ImuSample> samples;
  std::vector<GroundTruthSample> truths;
  for (Timestamp t = 0; t <= 10 * kSecond; t += 500'000) {
    quad.AdvanceTo(t);
    samples.push_back(imu.Sample(quad.kinematics()));
    truths.push_back(truth.Sample(quad.kinematics()));
  }
  const std::vector<testing::NavState> nav =
      testing::IntegrateImuRk4(samples,
                               {truths[0].T_world_body.translation(), truths[0].v_world_body,
                                truths[0].T_world_body.rotation()},
                               kStandardGravity);
  double worst_m = 0.0;
  for (std::size_t i = 0; i < nav.size(); ++i) {
    worst_m = std::max(worst_m, (nav[i].p_world - truths[2 * i].T_world_body.translation()).norm());
  }
  EXPECT_LT(worst_m, 1e-3);
  RecordProperty("max_position_error_m", std::to_string(worst_m));
}

TEST(ImuModel, LeverArmAddsCentripetalAcceleration) {
  // A body spinning at w about z: an IMU at r = 0.1 m along x feels -w^2 r along x.
  KinematicState body;
  body.omega_body = Eigen::Vector3d(0.0, 0.0, 2.0);
  ImuModel imu({.T_body_imu = SE3d(SO3d::RotZ(0.5), Eigen::Vector3d(0.1, 0.0, 0.0)),
                .noise_enabled = false});
  const ImuSample s = imu.Ideal(body);
  const Eigen::Vector3d f_body(-0.4, 0.0, kStandardGravity);
  EXPECT_THAT(s.accel_body, MatrixNear(Eigen::Vector3d(SO3d::RotZ(-0.5) * f_body), 1e-12));
  EXPECT_THAT(s.omega_body, MatrixNear(body.omega_body, 1e-12));
}

std::vector<ImuSample> StationarySamples(const ImuModelOptions& options, double duration_s) {
  ImuModel imu(options);
  std::vector<ImuSample> samples;
  SampleClock clock(options.rate_hz, 0);
  KinematicState rest;
  for (; clock.next_ns() < FromSeconds(duration_s); clock.Advance()) {
    rest.t_ns = clock.next_ns();
    samples.push_back(imu.Sample(rest));
  }
  return samples;
}

// Allan deviation of every axis at the given cluster size, gyro first, then accelerometer.
std::vector<double> AllanOfAxes(const std::vector<ImuSample>& samples, double tau0, int m) {
  std::vector<double> out;
  for (int sensor = 0; sensor < 2; ++sensor) {
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<double> rate;
      rate.reserve(samples.size());
      for (const ImuSample& s : samples) {
        rate.push_back(sensor == 0 ? s.omega_body[axis] : s.accel_body[axis]);
      }
      out.push_back(testing::AllanDeviation(rate, tau0, {m})[0]);
    }
  }
  return out;
}

TEST(ImuModel, WhiteNoiseHasTheConfiguredDensity) {
  ImuModelOptions o;
  o.noise.gyro_random_walk = 0.0;
  o.noise.accel_random_walk = 0.0;
  const std::vector<ImuSample> samples = StationarySamples(o, 1000.0);
  const std::vector<double> adev = AllanOfAxes(samples, 1.0 / o.rate_hz, 200);  // tau = 1 s
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(adev[axis] / o.noise.gyro_noise_density, 1.0, 0.1) << "gyro " << axis;
    EXPECT_NEAR(adev[3 + axis] / o.noise.accel_noise_density, 1.0, 0.1) << "accel " << axis;
  }
}

TEST(ImuModel, BiasRandomWalkShowsAtLongTimes) {
  ImuModelOptions o;  // EuRoC ADIS16448 densities and random walks
  o.rate_hz = 100.0;
  const std::vector<ImuSample> samples = StationarySamples(o, 6000.0);
  const ImuNoise& n = o.noise;
  auto theory = [](double white, double walk, double tau) {
    return std::sqrt(white * white / tau + walk * walk * tau / 3.0);
  };
  const std::vector<double> at_1s = AllanOfAxes(samples, 0.01, 100);
  const std::vector<double> at_100s = AllanOfAxes(samples, 0.01, 10000);
  double gyro_ratio = 0.0, accel_ratio = 0.0;
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(at_1s[axis] / theory(n.gyro_noise_density, n.gyro_random_walk, 1.0), 1.0, 0.1);
    EXPECT_NEAR(at_1s[3 + axis] / theory(n.accel_noise_density, n.accel_random_walk, 1.0), 1.0,
                0.1);
    gyro_ratio += at_100s[axis] / theory(n.gyro_noise_density, n.gyro_random_walk, 100.0) / 3.0;
    accel_ratio +=
        at_100s[3 + axis] / theory(n.accel_noise_density, n.accel_random_walk, 100.0) / 3.0;
    // White noise alone would fall to sigma / 10 at 100 s; the random walk keeps it far above.
    EXPECT_GT(at_100s[axis], 3.0 * n.gyro_noise_density / 10.0);
  }
  // Few independent 100 s clusters: a looser band.
  EXPECT_NEAR(gyro_ratio, 1.0, 0.3);
  EXPECT_NEAR(accel_ratio, 1.0, 0.3);
}

TEST(ImuModel, SameSeedGivesIdenticalSamples) {
  ImuModelOptions o;
  const std::vector<ImuSample> a = StationarySamples(o, 5.0);
  const std::vector<ImuSample> b = StationarySamples(o, 5.0);
  o.seed = 2;
  const std::vector<ImuSample> c = StationarySamples(o, 5.0);
  ASSERT_EQ(a.size(), 1000u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].omega_body, b[i].omega_body);
    ASSERT_EQ(a[i].accel_body, b[i].accel_body);
  }
  EXPECT_NE(a[10].omega_body, c[10].omega_body);
}

TEST(GroundTruthSampler, ReportsTheImuBiases) {
  ImuModel imu({.initial_gyro_bias = Eigen::Vector3d(0.01, 0, 0)});
  KinematicState rest;
  rest.t_ns = 5;
  imu.Sample(rest);
  const GroundTruthSample gt = GroundTruthSampler().Sample(rest, &imu);
  EXPECT_EQ(gt.gyro_bias, imu.gyro_bias());
  EXPECT_EQ(gt.accel_bias, imu.accel_bias());
  EXPECT_NE(gt.gyro_bias, Eigen::Vector3d(0.01, 0, 0));  // it walked
  EXPECT_EQ(gt.t_ns, 5);
}

}  // namespace
}  // namespace mavis::sim
