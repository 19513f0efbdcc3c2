// bench_eval: the cost of evaluating long trajectories. BM_Ate is the whole ATE of `mavis eval
// ate --align sim3` once the files are read: association, Sim3 Umeyama, errors, statistics.

#include <benchmark/benchmark.h>

#include "mavis/eval/ate.h"
#include "mavis/eval/rpe.h"
#include "mavis/eval/synthetic_trajectory.h"
#include "mavis/geometry/umeyama.h"

namespace mavis::eval {
namespace {

// `num_poses` reference poses at 200 Hz and an estimate of all of them, with stamps 1 ms late.
struct Pair {
  Trajectory reference;
  Trajectory estimate;
};

Pair MakePair(int num_poses) {
  SyntheticFlightOptions flight;
  flight.rate_hz = 200.0;
  flight.duration_s = (num_poses - 1) / flight.rate_hz;
  Pair pair;
  pair.reference = MakeFigureEightFlight(flight);
  pair.estimate = PerturbTrajectory(
      pair.reference, {.S_est_ref = Sim3d(0.5, SO3d::RotZ(1.0), Eigen::Vector3d(1, 2, 3)),
                       .position_noise_sigma_m = 0.01,
                       .seed = 1});
  for (StampedPose& pose : pair.estimate) pose.t_ns += 1'000'000;
  return pair;
}

void BM_Ate(benchmark::State& state) {
  const Pair pair = MakePair(static_cast<int>(state.range(0)));
  const AteOptions options{.alignment = {.mode = AlignmentMode::kSim3}};
  for (auto _ : state) {
    const AteResult result = ComputeAte(pair.reference, pair.estimate, options);
    benchmark::DoNotOptimize(result.translation_m.rmse);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.SetLabel("association + sim3 Umeyama + statistics");
}
BENCHMARK(BM_Ate)->Arg(10'000)->Arg(100'000)->Unit(benchmark::kMillisecond);

void BM_Association(benchmark::State& state) {
  const Pair pair = MakePair(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(AssociateTrajectories(pair.reference, pair.estimate, {}).size());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Association)->Arg(100'000)->Unit(benchmark::kMillisecond);

void BM_Umeyama(benchmark::State& state) {
  const Pair pair = MakePair(static_cast<int>(state.range(0)));
  Eigen::Matrix3Xd source(3, state.range(0));
  Eigen::Matrix3Xd target(3, state.range(0));
  for (Eigen::Index i = 0; i < source.cols(); ++i) {
    source.col(i) = pair.estimate[static_cast<std::size_t>(i)].T_world_x.translation();
    target.col(i) = pair.reference[static_cast<std::size_t>(i)].T_world_x.translation();
  }
  for (auto _ : state) benchmark::DoNotOptimize(AlignUmeyama(source, target, true).ok);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Umeyama)->Arg(100'000)->Unit(benchmark::kMillisecond);

void BM_RpeMetres(benchmark::State& state) {
  const Pair pair = MakePair(static_cast<int>(state.range(0)));
  RpeOptions options;
  options.alignment.mode = AlignmentMode::kSim3;
  options.delta = 1.0;
  options.delta_unit = DeltaUnit::kMeters;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ComputeRpe(pair.reference, pair.estimate, options).translation_m.rmse);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_RpeMetres)->Arg(100'000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mavis::eval
