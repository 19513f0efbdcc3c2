// Writes the data behind docs/figures/sim_vehicles.png into the folder given as argument:
//   figure_eight.csv  t, reference xyz, simulated xyz of the AR.Drone 2 preset flying a
//                     figure-eight (a) with its onboard trajectory controller and (b) through its
//                     velocity interface, commanded off-board at 25 Hz over the 100 ms link
//   allan.csv         tau, Allan deviation of the simulated stationary IMU (gyro, accel; mean of
//                     the three axes) and of the configured model
// Then: /usr/bin/python3 tests/sim/plot_sim_vehicles.py <folder> docs/figures/sim_vehicles.png

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <vector>

#include <fmt/format.h>

#include "mavis/sim/flatness.h"
#include "mavis/sim/imu_model.h"
#include "mavis/sim/quadrotor.h"
#include "mavis/sim/sample_clock.h"
#include "mavis/sim/trajectory_generators.h"
#include "vehicle_test_util.h"

namespace {

using namespace mavis;
using namespace mavis::sim;

void WriteFigureEight(const std::filesystem::path& path) {
  FigureEightOptions f;
  f.center_world = Eigen::Vector3d(0.0, 0.0, 1.2);
  f.half_width_m = 2.0;
  f.half_depth_m = 1.5;
  f.speed_mps = 1.5;
  f.duration_s = 30.0;
  auto reference = std::make_shared<FigureEightTrajectory>(f);
  QuadrotorOptions o;
  o.start_on_ground = false;
  o.T_world_body_initial = SE3d(SO3d(), f.center_world);
  Quadrotor onboard(ArDrone2(), o);
  onboard.SendCommand(0, TrajectoryCommand{reference, 0});
  Quadrotor offboard(ArDrone2(), o);
  std::ofstream out(path);
  out << "t_s,ref_x,ref_y,ref_z,onboard_x,onboard_y,onboard_z,offboard_x,offboard_y,offboard_z\n";
  constexpr Timestamp kControlPeriod = 40'000'000;  // 25 Hz, as the thesis' ground station
  for (Timestamp t = 0; t <= FromSeconds(f.duration_s); t += 20'000'000) {
    onboard.AdvanceTo(t);
    offboard.AdvanceTo(t);
    const FlatOutput ref = reference->Evaluate(ToSeconds(t));
    if (t % kControlPeriod == 0) {
      // Velocity feed-forward taken 0.6 s ahead (the link latency plus the 0.5 s time constant
      // of the onboard velocity loop) plus a P term on position, in the heading frame.
      const double heading = HeadingOf(offboard.state().R_world_body);
      const FlatOutput ahead = reference->Evaluate(ToSeconds(t) + 0.6);
      const Eigen::Vector3d v_world =
          ahead.v_world + 1.0 * (ref.p_world - offboard.state().p_world);
      const double yaw_error = std::remainder(ref.yaw_rad - heading, 2.0 * std::numbers::pi);
      offboard.SendCommand(
          t, VelocityCommand{SO3d::RotZ(-heading) * v_world, ref.yaw_rate_rad_s + 1.0 * yaw_error});
    }
    const Eigen::Vector3d& a = onboard.state().p_world;
    const Eigen::Vector3d& b = offboard.state().p_world;
    out << fmt::format("{:.3f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}\n",
                       ToSeconds(t), ref.p_world.x(), ref.p_world.y(), ref.p_world.z(), a.x(),
                       a.y(), a.z(), b.x(), b.y(), b.z());
  }
}

void WriteAllan(const std::filesystem::path& path) {
  ImuModelOptions options;  // EuRoC ADIS16448 model at 200 Hz
  ImuModel imu(options);
  const double duration_s = 4000.0;
  std::vector<std::vector<double>> rates(6);
  SampleClock clock(options.rate_hz, 0);
  KinematicState rest;
  for (; clock.next_ns() < FromSeconds(duration_s); clock.Advance()) {
    rest.t_ns = clock.next_ns();
    const ImuSample s = imu.Sample(rest);
    for (int axis = 0; axis < 3; ++axis) {
      rates[axis].push_back(s.omega_body[axis]);
      rates[3 + axis].push_back(s.accel_body[axis] - (axis == 2 ? kStandardGravity : 0.0));
    }
  }
  std::vector<int> clusters;
  for (double m = 1.0; m < rates[0].size() / 10.0; m *= 1.5) {
    const int c = static_cast<int>(std::round(m));
    if (clusters.empty() || c != clusters.back()) clusters.push_back(c);
  }
  std::vector<std::vector<double>> adev;
  for (const auto& r : rates)
    adev.push_back(testing::AllanDeviation(r, 1.0 / options.rate_hz, clusters));
  const ImuNoise& n = options.noise;
  auto theory = [](double white, double walk, double tau) {
    return std::sqrt(white * white / tau + walk * walk * tau / 3.0);
  };
  std::ofstream out(path);
  out << "tau_s,gyro_sim,gyro_model,accel_sim,accel_model\n";
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    const double tau = clusters[i] / options.rate_hz;
    const double gyro = (adev[0][i] + adev[1][i] + adev[2][i]) / 3.0;
    const double accel = (adev[3][i] + adev[4][i] + adev[5][i]) / 3.0;
    out << fmt::format("{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", tau, gyro,
                       theory(n.gyro_noise_density, n.gyro_random_walk, tau), accel,
                       theory(n.accel_noise_density, n.accel_random_walk, tau));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: sim_vehicles_figure_data <output folder>\n";
    return 2;
  }
  const std::filesystem::path folder = argv[1];
  std::filesystem::create_directories(folder);
  WriteFigureEight(folder / "figure_eight.csv");
  WriteAllan(folder / "allan.csv");
  return 0;
}
