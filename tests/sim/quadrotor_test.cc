#include "mavis/sim/quadrotor.h"

#include <cmath>
#include <memory>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/sim/imu_model.h"
#include "mavis/sim/trajectory_generators.h"
#include "test_support.h"

namespace mavis::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kG = kStandardGravity;
constexpr Timestamp kMs = 1'000'000;
constexpr Timestamp kSecond = 1'000'000'000;

QuadrotorOptions Airborne(double z) {
  QuadrotorOptions o;
  o.start_on_ground = false;
  o.T_world_body_initial = SE3d(SO3d(), Eigen::Vector3d(0.0, 0.0, z));
  return o;
}

TEST(QuadrotorParams, PresetsAreValidWithPublishedMasses) {
  EXPECT_DOUBLE_EQ(QuadrotorPreset("ultralight_50g").mass_kg, 0.050);
  EXPECT_DOUBLE_EQ(QuadrotorPreset("ardrone2").mass_kg, 0.420);
  EXPECT_DOUBLE_EQ(QuadrotorPreset("bebop2").mass_kg, 0.500);
  for (const std::string& name : QuadrotorPresetNames()) {
    const QuadrotorParams p = QuadrotorPreset(name);
    EXPECT_NO_THROW(p.Check()) << name;
    // Hover at 55-80 % of full rotor speed: enough margin to manoeuvre, not a brick.
    const double hover_fraction = p.HoverRotorSpeed(kG) / p.max_rotor_speed_rad_s;
    EXPECT_GT(hover_fraction, 0.55) << name;
    EXPECT_LT(hover_fraction, 0.8) << name;
  }
}

TEST(QuadrotorParams, UnknownPresetNamesTheKnownOnes) {
  EXPECT_THAT([] { QuadrotorPreset("crazyflie"); },
              ThrowsMessage<InvalidOptions>(HasSubstr("'crazyflie', expected one of: "
                                                      "ultralight_50g, ardrone2, bebop2")));
}

TEST(QuadrotorParams, RejectsABandwidthTheMotorsCannotFollow) {
  QuadrotorParams p = Ultralight50g();
  p.gains.roll_pitch_bandwidth_rad_s = 40.0;  // 1 / (2 zeta tau) = 23.8 rad/s
  EXPECT_THAT([&] { p.Check(); },
              ThrowsMessage<InvalidOptions>(HasSubstr("gains.roll_pitch_bandwidth_rad_s = 40")));
  QuadrotorParams weak = ArDrone2();
  weak.thrust_coefficient *= 0.5;
  EXPECT_THAT([&] { weak.Check(); }, ThrowsMessage<InvalidOptions>(HasSubstr("can lift")));
}

TEST(RotorMixer, InvertsTheWrenchWithinLimits) {
  const QuadrotorParams p = ArDrone2();
  const RotorMixer mixer(p);
  const Wrench wanted{5.0, Eigen::Vector3d(0.05, -0.08, 0.01)};
  const Wrench got = mixer.WrenchFromSpeeds(mixer.SpeedsFromWrench(wanted));
  EXPECT_NEAR(got.thrust_n, wanted.thrust_n, 1e-9);
  EXPECT_THAT(got.torque_body, testing::MatrixNear(wanted.torque_body, 1e-12));
}

TEST(RotorMixer, GivesUpYawBeforeRollAndPitch) {
  const QuadrotorParams p = ArDrone2();
  const RotorMixer mixer(p);
  const Wrench wanted{p.HoverThrust(kG), Eigen::Vector3d(0.1, 0.0, 1.0)};  // huge yaw torque
  const Eigen::Vector4d speeds = mixer.SpeedsFromWrench(wanted);
  EXPECT_LE(speeds.maxCoeff(), p.max_rotor_speed_rad_s + 1e-9);
  EXPECT_GE(speeds.minCoeff(), p.min_rotor_speed_rad_s - 1e-9);
  const Wrench got = mixer.WrenchFromSpeeds(speeds);
  EXPECT_NEAR(got.torque_body.x(), 0.1, 1e-9);
  EXPECT_NEAR(got.thrust_n, wanted.thrust_n, 1e-9);
  EXPECT_GT(got.torque_body.z(), 0.0);
  EXPECT_LT(got.torque_body.z(), 1.0);
}

TEST(Quadrotor, HoversAtTheHoverThrustWithZeroDrift) {
  for (const std::string& name : QuadrotorPresetNames()) {
    QuadrotorParams p = QuadrotorPreset(name);
    p.command_latency_s = 0.0;
    Quadrotor quad(p, Airborne(1.0));
    quad.SendCommand(0, AttitudeThrustCommand{.thrust_n = p.mass_kg * kG});
    quad.AdvanceTo(10 * kSecond);
    EXPECT_LT((quad.state().p_world - Eigen::Vector3d(0, 0, 1)).norm(), 1e-9) << name;
    EXPECT_LT(quad.state().v_world.norm(), 1e-10) << name;
    EXPECT_NEAR(quad.state().rotor_speed_rad_s.mean(), p.HoverRotorSpeed(kG),
                1e-9 * p.HoverRotorSpeed(kG))
        << name;
    EXPECT_NEAR(4.0 * p.thrust_coefficient * std::pow(p.HoverRotorSpeed(kG), 2), p.mass_kg * kG,
                1e-12);
  }
}

TEST(Quadrotor, FreeFallMatchesGravity) {
  QuadrotorParams p = Ultralight50g();
  p.linear_drag_n_per_mps.setZero();
  p.command_latency_s = 0.0;  // motors off from t = 0
  QuadrotorOptions o = Airborne(100.0);
  o.rotors_start_stopped = true;
  Quadrotor quad(p, o);
  quad.SendCommand(0, MotorsOffCommand{});
  const ImuModel imu({.noise_enabled = false});
  for (int i = 1; i <= 4; ++i) {
    const Timestamp t = i * 500 * kMs;
    quad.AdvanceTo(t);
    const double ts = ToSeconds(t);
    EXPECT_NEAR(quad.state().p_world.z(), 100.0 - 0.5 * kG * ts * ts, 1e-9);
    EXPECT_NEAR(quad.state().v_world.z(), -kG * ts, 1e-10);
    EXPECT_LT(imu.Ideal(quad.kinematics()).accel_body.norm(), 1e-12);  // weightless
  }
}

TEST(Quadrotor, FreeFallWithLinearDragMatchesTheAnalyticSolution) {
  QuadrotorParams p = ArDrone2();
  p.command_latency_s = 0.0;
  QuadrotorOptions o = Airborne(100.0);
  o.rotors_start_stopped = true;
  Quadrotor quad(p, o);
  quad.SendCommand(0, MotorsOffCommand{});
  quad.AdvanceTo(3 * kSecond);
  // m v' = -m g - D v  =>  v = -(g / k)(1 - exp(-k t)), k = D / m.
  const double k = p.linear_drag_n_per_mps.z() / p.mass_kg;
  const double t = 3.0;
  EXPECT_NEAR(quad.state().v_world.z(), -(kG / k) * (1.0 - std::exp(-k * t)), 1e-9);
  EXPECT_NEAR(quad.state().p_world.z(),
              100.0 - (kG / k) * t + (kG / (k * k)) * (1.0 - std::exp(-k * t)), 1e-9);
}

TEST(Quadrotor, RotorSpeedsFollowTheMotorTimeConstant) {
  const QuadrotorParams p = Bebop2();
  Quadrotor quad(p, Airborne(10.0));
  const double w0 = p.HoverRotorSpeed(kG);
  const double w1 = 1.2 * w0;
  quad.SendCommand(0, RotorSpeedCommand{Eigen::Vector4d::Constant(w1)});
  const double tau = p.motor_time_constant_s;
  for (const double n : {1.0, 3.0}) {
    quad.AdvanceTo(FromSeconds(n * tau) + FromSeconds(p.command_latency_s));
    const double expected = w1 + (w0 - w1) * std::exp(-n);
    EXPECT_NEAR(quad.state().rotor_speed_rad_s[0], expected, 1e-6 * w0) << n << " tau";
  }
}

TEST(Quadrotor, RestsOnTheFloorBeforeTakeOffWithGravityOnTheImu) {
  QuadrotorOptions o;
  o.T_world_body_initial = SE3d(SO3d::RotZ(0.5), Eigen::Vector3d(1.0, 2.0, 3.0));
  o.floor_height_m = 0.25;
  Quadrotor quad(ArDrone2(), o);
  EXPECT_TRUE(quad.on_ground());
  EXPECT_DOUBLE_EQ(quad.state().p_world.z(), 0.25);
  quad.AdvanceTo(2 * kSecond);
  EXPECT_TRUE(quad.on_ground());
  EXPECT_DOUBLE_EQ(quad.state().p_world.z(), 0.25);
  EXPECT_EQ(quad.state().v_world, Eigen::Vector3d::Zero());
  const ImuModel imu({.noise_enabled = false});
  EXPECT_THAT(imu.Ideal(quad.kinematics()).accel_body,
              testing::MatrixNear(Eigen::Vector3d(0, 0, kG), 1e-12));
  // Full climb command: the vertical loop lifts it off.
  quad.SendCommand(2 * kSecond, ToyDroneCommand{.vertical_speed = 1.0});
  quad.AdvanceTo(5 * kSecond);
  EXPECT_FALSE(quad.on_ground());
  EXPECT_GT(quad.state().p_world.z(), 0.25 + 1.0);
}

TEST(Quadrotor, GroundContactStopsAFallOnARaisedFloor) {
  QuadrotorOptions o = Airborne(2.0);
  o.T_world_body_initial.translation().x() = 0.8;
  o.rotors_start_stopped = true;
  o.v_world_initial = Eigen::Vector3d(1.0, 0.0, 0.0);
  Quadrotor quad(Ultralight50g(), o);
  quad.SetFloor([](double x, double) { return x > 1.0 ? 0.5 : 0.0; });
  quad.SendCommand(0, MotorsOffCommand{});
  double lowest = 10.0;
  for (Timestamp t = kMs; t <= 3 * kSecond; t += kMs) {
    quad.AdvanceTo(t);
    const Eigen::Vector3d& p = quad.state().p_world;
    const double floor = p.x() > 1.0 ? 0.5 : 0.0;
    ASSERT_GE(p.z(), floor) << "below the floor at t = " << ToSeconds(t);
    lowest = std::min(lowest, p.z() - floor);
  }
  EXPECT_EQ(lowest, 0.0);
  EXPECT_TRUE(quad.on_ground());
  EXPECT_EQ(quad.state().p_world.z(), 0.5);
  EXPECT_EQ(quad.state().v_world.norm(), 0.0);  // friction stopped the slide
}

TEST(Quadrotor, FrictionStopsASlideAtTheCoulombDistance) {
  QuadrotorParams p = Ultralight50g();
  p.linear_drag_n_per_mps.setZero();
  p.command_latency_s = 0.0;
  QuadrotorOptions o;
  o.v_world_initial = Eigen::Vector3d(1.0, 0.0, 0.0);
  o.start_on_ground = false;  // at floor height, sliding
  o.rotors_start_stopped = true;
  Quadrotor quad(p, o);
  quad.SendCommand(0, MotorsOffCommand{});
  quad.AdvanceTo(2 * kSecond);
  EXPECT_TRUE(quad.on_ground());
  EXPECT_EQ(quad.state().v_world.norm(), 0.0);
  // v^2 / (2 mu g), up to one step of travel.
  EXPECT_NEAR(quad.state().p_world.x(), 1.0 / (2.0 * p.ground_friction * kG), 2e-3);
}

// A drone hovering until t0 and then commanded is a time-shifted copy of the same drone with a
// longer link latency: the latency delays the response by exactly the configured time.
TEST(Quadrotor, ToyDroneLatencyDelaysTheResponseByExactlyTheLatency) {
  QuadrotorParams fast = ArDrone2();
  fast.command_latency_s = 0.0;
  const QuadrotorParams slow = ArDrone2();  // 100 ms
  const Timestamp latency = FromSeconds(slow.command_latency_s);
  ASSERT_EQ(latency, 100 * kMs);
  Quadrotor a(fast, Airborne(1.0));
  Quadrotor b(slow, Airborne(1.0));
  const Timestamp t0 = kSecond;
  const ToyDroneCommand cmd{.roll = -0.2, .pitch = 0.3, .yaw_rate = 0.5, .vertical_speed = 0.4};
  a.AdvanceTo(t0);
  a.SendCommand(t0, cmd);
  b.AdvanceTo(t0);
  b.SendCommand(t0, cmd);
  b.AdvanceTo(t0 + latency);
  EXPECT_LT((b.state().p_world - Eigen::Vector3d(0, 0, 1)).norm(), 1e-9);
  EXPECT_LT(b.state().omega_body.norm(), 1e-9);
  for (const Timestamp dt : {1 * kMs, 50 * kMs, 500 * kMs, 2 * kSecond}) {
    a.AdvanceTo(t0 + dt);
    b.AdvanceTo(t0 + latency + dt);
    EXPECT_LT((a.state().p_world - b.state().p_world).norm(), 1e-9) << ToSeconds(dt);
    EXPECT_LT((a.state().R_world_body.inverse() * b.state().R_world_body).angle(), 1e-9);
  }
  EXPECT_GT((a.state().p_world - Eigen::Vector3d(0, 0, 1)).norm(), 0.5);  // it did move
}

// The AR.Drone preset reproduces the identified command model of the thesis (tum_ardrone's
// Drone_Param.h): tilt = c4 u with ~1/c3 = 0.1 s lag, v_x -> g tan(tilt) / c1, climb rate c8 u
// reached with rate c7.
TEST(Quadrotor, ArDrone2FollowsTheIdentifiedCommandModel) {
  QuadrotorParams p = ArDrone2();
  p.command_latency_s = 0.0;
  Quadrotor quad(p, Airborne(1.0));
  quad.SendCommand(0, ToyDroneCommand{.pitch = 0.2, .vertical_speed = 0.5});
  const double tilt = 0.2 * 35.0 * std::numbers::pi / 180.0;
  quad.AdvanceTo(FromSeconds(0.1));
  const double pitch_at_lag = RollPitchYaw(quad.state().R_world_body).y();
  EXPECT_GT(pitch_at_lag, 0.55 * tilt);  // a first-order lag of 0.1 s is at 0.63
  EXPECT_LT(pitch_at_lag, 0.72 * tilt);
  quad.AdvanceTo(3 * kSecond);
  EXPECT_NEAR(RollPitchYaw(quad.state().R_world_body).y(), tilt, 1e-3);
  EXPECT_NEAR(quad.state().v_world.z(), 0.5 * (1.0 - std::exp(-1.4 * 3.0)), 0.02);
  quad.AdvanceTo(12 * kSecond);
  const double v_model = kG * std::tan(tilt) / 0.58;
  EXPECT_NEAR(quad.state().v_world.x(), v_model, 0.03 * v_model);

  // psi'' = c5 (c6 u - psi'), c5 = 10 1/s, c6 = 25 deg/s.
  Quadrotor turning(p, Airborne(1.0));
  turning.SendCommand(0, ToyDroneCommand{.yaw_rate = 0.8});
  const double yaw_rate = 0.8 * 25.0 * std::numbers::pi / 180.0;
  turning.AdvanceTo(FromSeconds(0.1));
  EXPECT_GT(turning.kinematics().omega_body.z(), 0.55 * yaw_rate);
  EXPECT_LT(turning.kinematics().omega_body.z(), 0.72 * yaw_rate);
  turning.AdvanceTo(FromSeconds(1.5));
  EXPECT_NEAR(turning.kinematics().omega_body.z(), yaw_rate, 0.01 * yaw_rate);
}

TEST(Quadrotor, VelocityCommandReachesItsSetPointInTheHeadingFrame) {
  QuadrotorParams p = Bebop2();
  p.command_latency_s = 0.0;
  QuadrotorOptions o = Airborne(2.0);
  o.T_world_body_initial.rotation() = SO3d::RotZ(std::numbers::pi / 2);
  Quadrotor quad(p, o);
  quad.SendCommand(0, VelocityCommand{.v_heading = Eigen::Vector3d(1.0, 0.5, 0.2)});
  quad.AdvanceTo(8 * kSecond);
  // Heading +y: forward 1 m/s is world +y, left 0.5 m/s is world -x.
  EXPECT_THAT(quad.state().v_world, testing::MatrixNear(Eigen::Vector3d(-0.5, 1.0, 0.2), 0.01));
  quad.SendCommand(8 * kSecond, VelocityCommand{.yaw_rate_rad_s = 0.3});
  quad.AdvanceTo(12 * kSecond);
  EXPECT_NEAR(quad.kinematics().omega_body.z(), 0.3, 0.01);
  EXPECT_LT(quad.state().v_world.norm(), 0.02);
}

TEST(Quadrotor, TrajectoryModeTracksAFigureEight) {
  QuadrotorParams p = Ultralight50g();
  p.command_latency_s = 0.0;
  FigureEightOptions f;
  f.center_world = Eigen::Vector3d(0.0, 0.0, 1.0);
  f.duration_s = 16.0;
  auto reference = std::make_shared<FigureEightTrajectory>(f);
  Quadrotor quad(p, Airborne(1.0));
  quad.SendCommand(0, TrajectoryCommand{reference, 0});
  double sum_sq = 0.0;
  int n = 0;
  for (Timestamp t = 10 * kMs; t <= 16 * kSecond; t += 10 * kMs) {
    quad.AdvanceTo(t);
    sum_sq += (quad.state().p_world - reference->Evaluate(ToSeconds(t)).p_world).squaredNorm();
    ++n;
  }
  EXPECT_LT(std::sqrt(sum_sq / n), 0.01);  // rms, m
}

TEST(Quadrotor, QueriesBetweenGridPointsDoNotChangeTheFlight) {
  QuadrotorParams p = ArDrone2();
  Quadrotor a(p, Airborne(1.0));
  Quadrotor b(p, Airborne(1.0));
  const ToyDroneCommand cmd{.roll = 0.3, .pitch = -0.2, .yaw_rate = 1.0, .vertical_speed = -0.3};
  a.SendCommand(0, cmd);
  b.SendCommand(0, cmd);
  for (Timestamp t = 0; t < 2 * kSecond; t += 370'001) b.AdvanceTo(t);  // off-grid queries
  a.AdvanceTo(2 * kSecond);
  b.AdvanceTo(2 * kSecond);
  EXPECT_EQ(a.state().p_world, b.state().p_world);
  EXPECT_EQ(a.state().v_world, b.state().v_world);
  EXPECT_EQ(a.state().rotor_speed_rad_s, b.state().rotor_speed_rad_s);
}

TEST(Quadrotor, RejectsCommandsFromThePast) {
  Quadrotor quad(Ultralight50g());
  quad.AdvanceTo(kSecond);
  EXPECT_THROW(quad.SendCommand(kSecond - 1, MotorsOffCommand{}), std::logic_error);
  EXPECT_THROW(quad.AdvanceTo(kSecond - 1), std::logic_error);
}

}  // namespace
}  // namespace mavis::sim
