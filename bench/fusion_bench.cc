// Kalman filter throughput: one axis predict + update, and the three-axis FlowKalmanFilter fed
// as on the ultralight (IMU 200 Hz, VO 30 Hz, sonar 20 Hz), in order and with the VO 60 ms late
// (each late measurement rolls back and replays ~12 IMU steps).

#include <cmath>

#include <benchmark/benchmark.h>

#include "mavis/fusion/axis_kalman_filter.h"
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

}  // namespace
