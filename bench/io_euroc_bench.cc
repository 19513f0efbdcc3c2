// EuRoC IMU csv parsing throughput (MB/s): a generated 29 120-row file shaped like EuRoC's
// imu0/data.csv (19-digit stamps, 17-digit values), and the real V1_01 file of the shared sample
// when present (run from the project root, or set MAVIS_SHARED_DATA). And what the simulator's
// export costs in io: 640x360 depth maps quantised and written as 16-bit PNG (and read back),
// and sonar + altimeter + navdata rows written through EurocWriter.

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <opencv2/core.hpp>

#include "mavis/base/rng.h"
#include "mavis/cameras/camera_factory.h"
#include "mavis/io/euroc_csv.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/euroc_writer.h"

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

fs::path ExportDir(const char* name) {
  const fs::path dir = fs::temp_directory_path() / "mavis_bench_io_euroc" / name;
  fs::remove_all(dir);
  return dir;
}

mavis::CameraCalibration DepthCamera(int width, int height) {
  mavis::CameraParameters p;
  p.camera_model = "pinhole";
  p.distortion_model = "radtan";
  p.intrinsics = {0.8 * width, 0.8 * width, 0.5 * width, 0.5 * height};
  p.distortion = {0.0, 0.0, 0.0, 0.0};
  p.width = width;
  p.height = height;
  mavis::CameraCalibration calibration;
  calibration.name = "cam0_depth";
  calibration.camera = mavis::CreateCamera(p);
  return calibration;
}

// A tilted floor 1.5 m below with 2 mm of noise: as compressible as a rendered depth map.
cv::Mat FloorDepth(int width, int height) {
  mavis::Rng rng(/*seed=*/2);
  cv::Mat depth(height, width, CV_32FC1);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      depth.at<float>(r, c) =
          static_cast<float>(1.5 + 0.002 * r + 0.001 * c + rng.Gaussian(0.0, 0.002));
    }
  }
  return depth;
}

void BM_WriteEurocDepth640x360(benchmark::State& state) {
  const cv::Mat depth = FloorDepth(640, 360);
  mavis::io::EurocWriter writer(ExportDir("depth"));
  writer.AddDepthCamera(DepthCamera(640, 360));
  mavis::Timestamp t_ns = 0;
  for (auto _ : state) writer.WriteDepth("cam0_depth", t_ns += 50'000'000, depth);
  writer.Close();
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["kB/frame"] =
      static_cast<double>(writer.bytes_written()) * 1e-3 / static_cast<double>(state.iterations());
}
BENCHMARK(BM_WriteEurocDepth640x360)->Unit(benchmark::kMillisecond);

void BM_LoadEurocDepth640x360(benchmark::State& state) {
  const fs::path dir = ExportDir("depth_read");
  {
    mavis::io::EurocWriter writer(dir);
    writer.AddDepthCamera(DepthCamera(640, 360));
    writer.WriteDepth("cam0_depth", 1, FloorDepth(640, 360));
  }
  const mavis::io::EurocDataset dataset = mavis::io::ReadEurocDataset(dir);
  for (auto _ : state) benchmark::DoNotOptimize(dataset.depth_cameras[0].LoadDepth(0).data);
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LoadEurocDepth640x360)->Unit(benchmark::kMillisecond);

// One iteration: a sonar, an altimeter and a navdata row with full-precision values.
void BM_WriteEurocSensorRows(benchmark::State& state) {
  mavis::io::EurocWriter writer(ExportDir("rows"));
  writer.AddRangeSensor("sonar0", {}, 25.0);
  writer.AddAltimeter("altimeter0", {}, 50.0);
  writer.AddNavdata("navdata0", 15.0);
  mavis::Rng rng(/*seed=*/3);
  mavis::Timestamp t_ns = 1403715273262142976;
  for (auto _ : state) {
    t_ns += 5'000'000;
    writer.Write(mavis::RangeSample{t_ns, rng.Uniform(0.2, 6.0), true});
    writer.Write(mavis::AltitudeSample{t_ns, rng.Gaussian(1.5, 0.1)});
    writer.Write(mavis::NavdataSample{.t_ns = t_ns,
                                      .v_body = rng.Gaussian3(),
                                      .rpy_rad = rng.Gaussian3(),
                                      .altitude_m = rng.Uniform(0.0, 3.0)});
  }
  writer.Close();
  state.counters["rows/s"] = benchmark::Counter(3.0 * static_cast<double>(state.iterations()),
                                                benchmark::Counter::kIsRate);
  state.SetBytesProcessed(writer.bytes_written());
}
BENCHMARK(BM_WriteEurocSensorRows);

}  // namespace
