// Format throughput: TUM trajectories (read and write, poses/s and MB/s, 100 000 random poses
// written with 9 decimals as mavis writes them, plus the real fr2/desk ground truth when present)
// and binary PLY point clouds of 1M points (read and write, points/s and MB/s).

#include <cstdlib>
#include <filesystem>

#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/rng.h"
#include "mavis/io/ply.h"
#include "mavis/io/tum_trajectory.h"

namespace {

namespace fs = std::filesystem;
using mavis::Rng;
using mavis::SE3d;
using mavis::SO3d;
using mavis::Trajectory;

Trajectory RandomTrajectory(int n) {
  Rng rng(/*seed=*/1);
  Trajectory trajectory;
  trajectory.reserve(static_cast<std::size_t>(n));
  mavis::Timestamp t_ns = 1403715273262142976;
  for (int i = 0; i < n; ++i) {
    const Eigen::Quaterniond q(rng.Gaussian(), rng.Gaussian(), rng.Gaussian(), rng.Gaussian());
    trajectory.push_back({t_ns, SE3d(SO3d(q), rng.Gaussian3(10.0))});
    t_ns += 5'000'000 + rng.UniformInt(-100, 100);
  }
  return trajectory;
}

mavis::PointCloud RandomCloud(int n) {
  Rng rng(/*seed=*/2);
  mavis::PointCloud cloud;
  cloud.points.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) cloud.points.push_back(rng.Gaussian3(10.0));
  return cloud;
}

fs::path TempFile(const std::string& name) {
  return fs::temp_directory_path() / ("mavis_bench_io_formats_" + name);
}

void SetRates(benchmark::State& state, std::int64_t items, const fs::path& file) {
  state.SetItemsProcessed(state.iterations() * items);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(fs::file_size(file)));
}

void BM_TumWrite(benchmark::State& state) {
  const Trajectory trajectory = RandomTrajectory(static_cast<int>(state.range(0)));
  const fs::path path = TempFile("write.txt");
  for (auto _ : state) mavis::io::WriteTumTrajectory(path, trajectory);
  SetRates(state, state.range(0), path);
}
BENCHMARK(BM_TumWrite)->Arg(100'000)->Unit(benchmark::kMillisecond);

void BM_TumRead(benchmark::State& state) {
  const fs::path path = TempFile("read.txt");
  mavis::io::WriteTumTrajectory(path, RandomTrajectory(static_cast<int>(state.range(0))));
  for (auto _ : state) benchmark::DoNotOptimize(mavis::io::ReadTumTrajectory(path));
  SetRates(state, state.range(0), path);
}
BENCHMARK(BM_TumRead)->Arg(100'000)->Unit(benchmark::kMillisecond);

void BM_TumReadEvoFr2DeskGroundTruth(benchmark::State& state) {
  const char* env = std::getenv("MAVIS_SHARED_DATA");
  const fs::path data = env != nullptr ? fs::path(env) : fs::path("..") / "shared" / "data";
  const fs::path path = data / "evo_reference_trajectories" / "fr2_desk_groundtruth.txt";
  if (!fs::exists(path)) {
    state.SkipWithError(fmt::format("no file {}", path.string()).c_str());
    return;
  }
  spdlog::set_level(spdlog::level::err);  // the file repeats one stamp, logged on every read
  std::size_t poses = 0;
  for (auto _ : state) {
    poses = mavis::io::ReadTumTrajectory(path, {.drop_duplicate_stamps = true}).size();
  }
  SetRates(state, static_cast<std::int64_t>(poses), path);
}
BENCHMARK(BM_TumReadEvoFr2DeskGroundTruth)->Unit(benchmark::kMillisecond);

void BM_PlyBinaryWrite(benchmark::State& state) {
  const mavis::PointCloud cloud = RandomCloud(static_cast<int>(state.range(0)));
  const fs::path path = TempFile("write.ply");
  for (auto _ : state) mavis::io::WritePly(path, cloud);
  SetRates(state, state.range(0), path);
}
BENCHMARK(BM_PlyBinaryWrite)->Arg(1'000'000)->Unit(benchmark::kMillisecond);

void BM_PlyBinaryRead(benchmark::State& state) {
  const fs::path path = TempFile("read.ply");
  mavis::io::WritePly(path, RandomCloud(static_cast<int>(state.range(0))));
  for (auto _ : state) benchmark::DoNotOptimize(mavis::io::ReadPlyPointCloud(path));
  SetRates(state, state.range(0), path);
}
BENCHMARK(BM_PlyBinaryRead)->Arg(1'000'000)->Unit(benchmark::kMillisecond);

}  // namespace
