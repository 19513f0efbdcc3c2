// Simulator vehicle throughput: quadrotor physics steps per second (RK4 + onboard controller +
// mixer) for each command interface, IMU samples per second, flatness states and min-snap solves.

#include <memory>

#include <benchmark/benchmark.h>

#include "mavis/base/rng.h"
#include "mavis/sim/flatness.h"
#include "mavis/sim/imu_model.h"
#include "mavis/sim/min_snap.h"
#include "mavis/sim/quadrotor.h"
#include "mavis/sim/trajectory_generators.h"

namespace {

using namespace mavis;
using namespace mavis::sim;

QuadrotorCommand CommandOfKind(int kind) {
  switch (kind) {
    case 0:
      return ToyDroneCommand{.roll = 0.2, .pitch = 0.1, .yaw_rate = 0.3, .vertical_speed = 0.1};
    case 1:
      return VelocityCommand{.v_heading = Eigen::Vector3d(0.5, 0.2, 0.0), .yaw_rate_rad_s = 0.1};
    case 2:
      return AttitudeThrustCommand{.roll_rad = 0.05, .pitch_rad = 0.05, .thrust_n = 4.2};
    default: {
      FigureEightOptions f;
      f.duration_s = 1e6;  // never ends within the benchmark
      return TrajectoryCommand{std::make_shared<FigureEightTrajectory>(f), 0};
    }
  }
}

// One iteration = one physics step of 1 ms.
void BM_QuadrotorStep(benchmark::State& state) {
  QuadrotorOptions o;
  o.start_on_ground = false;
  o.T_world_body_initial = SE3d(SO3d(), Eigen::Vector3d(0.0, 0.0, 1.5));
  Quadrotor quad(ArDrone2(), o);
  quad.SendCommand(0, CommandOfKind(static_cast<int>(state.range(0))));
  Timestamp t = 0;
  for (auto _ : state) {
    t += o.step_ns;
    quad.AdvanceTo(t);
    benchmark::DoNotOptimize(quad.state());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(state.range(0) == 0   ? "toy drone"
                 : state.range(0) == 1 ? "velocity"
                 : state.range(0) == 2 ? "attitude+thrust"
                                       : "trajectory");
}
BENCHMARK(BM_QuadrotorStep)->DenseRange(0, 3);

void BM_ImuSample(benchmark::State& state) {
  ImuModel imu;
  KinematicState body;
  body.omega_body = Eigen::Vector3d(0.1, -0.2, 0.3);
  body.a_world = Eigen::Vector3d(0.5, 0.1, -0.2);
  for (auto _ : state) {
    body.t_ns += 5'000'000;
    benchmark::DoNotOptimize(imu.Sample(body));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ImuSample);

// IMU samples of a flatness-generated flight, including evaluating the trajectory.
void BM_FlatnessImuSample(benchmark::State& state) {
  const FigureEightTrajectory traj({});
  ImuModel imu;
  Timestamp t = 0;
  for (auto _ : state) {
    t += 5'000'000;
    benchmark::DoNotOptimize(
        imu.Sample(StateFromTrajectory(traj, ToSeconds(t % 30'000'000'000), t)));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FlatnessImuSample);

void BM_MinSnap(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Rng rng(1);
  Eigen::MatrixXd w(4, n);
  for (int i = 0; i < n; ++i)
    w.col(i) << rng.Uniform(), rng.Uniform(), rng.Uniform(), rng.Uniform();
  const std::vector<double> durations(n - 1, 1.0);
  for (auto _ : state) benchmark::DoNotOptimize(SolveMinSnap(w, durations));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MinSnap)->Arg(10)->Arg(100)->Arg(1000);

}  // namespace
