// EuRoC IMU csv parsing throughput (MB/s): a generated 29 120-row file shaped like EuRoC's
// imu0/data.csv (19-digit stamps, 17-digit values), and the real V1_01 file of the shared sample
// when present (run from the project root, or set MAVIS_SHARED_DATA).

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "mavis/base/rng.h"
#include "mavis/io/euroc_csv.h"

namespace {

namespace fs = std::filesystem;

fs::path SyntheticImuCsv() {
  const fs::path path = fs::temp_directory_path() / "mavis_bench_io_euroc_imu.csv";
  if (fs::exists(path)) return path;
  mavis::Rng rng(/*seed=*/1);
  // Written aside and renamed, so an interrupted run never leaves a short file to be reused.
  const fs::path partial = fs::path(path).concat(".partial");
  std::ofstream out(partial, std::ios::binary);
  out << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
         "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  std::int64_t t_ns = 1403715273262142976;
  for (int i = 0; i < 29120; ++i) {
    out << fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", t_ns,
                       rng.Gaussian(0.0, 0.3), rng.Gaussian(0.0, 0.3), rng.Gaussian(0.0, 0.3),
                       9.81 + rng.Gaussian(0.0, 1.0), rng.Gaussian(0.0, 1.0),
                       rng.Gaussian(0.0, 1.0));
    t_ns += 5'000'000 + rng.UniformInt(-100, 100);
  }
  out.close();
  fs::rename(partial, path);
  return path;
}

fs::path RealImuCsv() {
  const char* env = std::getenv("MAVIS_SHARED_DATA");
  const fs::path data = env != nullptr ? fs::path(env) : fs::path("..") / "shared" / "data";
  return data / "euroc_v1_01_micro" / "mav0" / "imu0" / "data.csv";
}

void ParseImu(benchmark::State& state, const fs::path& csv) {
  if (!fs::exists(csv)) {
    state.SkipWithError(fmt::format("no file {}", csv.string()).c_str());
    return;
  }
  const auto bytes = static_cast<std::int64_t>(fs::file_size(csv));
  std::size_t rows = 0;
  for (auto _ : state) {
    const auto samples = mavis::io::ReadEurocImuCsv(csv);
    rows = samples.size();
    benchmark::DoNotOptimize(samples.data());
  }
  state.SetBytesProcessed(state.iterations() * bytes);
  state.counters["rows"] = static_cast<double>(rows);
  state.counters["MB"] = benchmark::Counter(static_cast<double>(bytes) * 1e-6,
                                            benchmark::Counter::kIsIterationInvariantRate);
}

void BM_ReadEurocImuCsvSynthetic(benchmark::State& state) { ParseImu(state, SyntheticImuCsv()); }
BENCHMARK(BM_ReadEurocImuCsvSynthetic)->Unit(benchmark::kMillisecond);

void BM_ReadEurocImuCsvReal(benchmark::State& state) { ParseImu(state, RealImuCsv()); }
BENCHMARK(BM_ReadEurocImuCsvReal)->Unit(benchmark::kMillisecond);

}  // namespace
