// Kalman filter throughput: one axis predict + update, and the three-axis FlowKalmanFilter fed
// as on the ultralight (IMU 200 Hz, VO 30 Hz, sonar 20 Hz), in order and with the VO 60 ms late
// (each late measurement rolls back and replays ~12 IMU steps).

#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "mavis/fusion/axis_kalman_filter.h"
#include "mavis/fusion/drone_ekf.h"
#include "mavis/fusion/flow_kalman_filter.h"

namespace {

using namespace mavis;
using namespace mavis::fusion;

// One iteration = one prediction and one velocity update of one axis.
void BM_AxisPredictUpdate(benchmark::State& state) {
  AxisKalmanFilterOptions o;
  o.estimate_accel_bias = state.range(0) != 0;
  AxisKalmanFilter f(o);
  f.Reset(0.0, 0.0);
  double v = 0.0;
  for (auto _ : state) {
    f.Predict(0.005, 0.1);
    v += 0.0005;
    benchmark::DoNotOptimize(f.UpdateVelocity(v, 0.0025));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AxisPredictUpdate)->ArgName("bias")->Arg(0)->Arg(1);

// One iteration = one IMU sample of the three-axis filter, with the VO and sonar updates that
// fall on it; VO delivered state.range(0) ms late.
void BM_FlowFilterImuVoSonar(benchmark::State& state) {
  const Timestamp delay_ns = state.range(0) * 1'000'000;
  FlowKalmanFilter f;
  f.Initialise(0, Eigen::Vector3d(0.0, 0.0, 1.0));
  const SO3d R;
  ImuSample imu;
  imu.accel_body = Eigen::Vector3d(0.1, -0.1, 9.80665);
  RangeSample sonar;
  sonar.range_m = 1.0;
  VelocityMeasurement vo;
  vo.sigma_mps = Eigen::Vector3d::Constant(0.03);
  Timestamp t = 0;
  Timestamp next_vo = 35'000'000;
  for (auto _ : state) {
    t += 5'000'000;
    imu.t_ns = t;
    f.PredictImu(imu, R);
    if (next_vo + delay_ns <= t) {
      vo.t_ns = next_vo;
      vo.v_world = f.Estimate().v_world;
      benchmark::DoNotOptimize(f.UpdateVelocity(vo));
      next_vo += 35'000'000;
    }
    if (t % 50'000'000 == 0) {
      sonar.t_ns = t;
      benchmark::DoNotOptimize(f.UpdateSonar(sonar, R));
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FlowFilterImuVoSonar)->ArgName("vo_delay_ms")->Arg(0)->Arg(60);

// DroneEkf: one 5 ms prediction step of the command model (15x15 covariance), via Estimate().
void BM_DroneEkfPredict(benchmark::State& state) {
  DroneEkf ekf;
  ekf.Initialise(0, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  ekf.SetCommand(-100'000'000, {.roll = 0.1, .pitch = 0.2});
  for (auto _ : state) benchmark::DoNotOptimize(ekf.Estimate(5'000'000));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DroneEkfPredict);

// One navdata sample in order: prediction to its time + velocity, attitude and height updates.
void BM_DroneEkfNavdataUpdate(benchmark::State& state) {
  DroneEkf ekf;
  ekf.Initialise(0, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  NavdataSample n;
  n.altitude_m = 1.0;
  for (auto _ : state) {
    n.t_ns += 5'000'000;
    benchmark::DoNotOptimize(ekf.AddNavdata(n, n.t_ns));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DroneEkfNavdataUpdate);

// One SLAM frame at 30 Hz with navdata at 200 Hz in between, the frame arriving range(0) ms
// late; per plan (range(1): 0 A, 1 B, 2 C), plus one Estimate(now) per navdata sample as the
// controller asks. Time per frame (= 1/30 s of data).
void BM_DroneEkfFrameWithLatency(benchmark::State& state) {
  DroneEkfOptions o;
  o.plan = static_cast<DelayPlan>(state.range(1));
  DroneEkf ekf(o);
  ekf.Initialise(0, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  ekf.InitialiseScale(1.0, 0.1);
  const Timestamp latency = state.range(0) * 1'000'000;
  NavdataSample n;
  n.altitude_m = 1.0;
  std::vector<Timestamp> frames;
  Timestamp next_frame = 33'000'000;
  for (auto _ : state) {
    // 33 ms of navdata (7 samples), then the frames that have arrived.
    for (int i = 0; i < 7; ++i) {
      n.t_ns += 5'000'000;
      ekf.AddNavdata(n, n.t_ns);
      if (n.t_ns >= next_frame) {
        frames.push_back(next_frame);
        next_frame += 33'000'000;
      }
      while (!frames.empty() && frames.front() + latency <= n.t_ns) {
        SlamPoseMeasurement m;
        m.t_ns = frames.front();
        m.arrival_ns = n.t_ns;
        m.T_map_body = SE3d(SO3d(), Eigen::Vector3d(0, 0, 1));
        benchmark::DoNotOptimize(ekf.AddSlamPose(m));
        frames.erase(frames.begin());
      }
      benchmark::DoNotOptimize(ekf.Estimate(n.t_ns));
    }
  }
  state.counters["history"] = static_cast<double>(ekf.history_size());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DroneEkfFrameWithLatency)
    ->ArgNames({"latency_ms", "plan"})
    ->Args({75, 0})
    ->Args({75, 1})
    ->Args({75, 2})
    ->Args({200, 0})
    ->Args({200, 1})
    ->Args({200, 2});

}  // namespace
