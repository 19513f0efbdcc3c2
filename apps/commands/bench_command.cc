// `mavis bench`: runs every Google Benchmark program built beside the mavis executable
// (bench_<group>) and gathers their figures into one JSON table and a printed summary.

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands/commands.h"
#include "mavis/base/errors.h"

namespace mavis::apps {
namespace {

struct BenchArgs {
  std::filesystem::path out = "runs/bench";
  std::string filter;       // substring of the program names to run
  double min_time_s = 0.2;  // per benchmark
};

std::filesystem::path ExecutableDir() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return std::filesystem::current_path();
  return self.parent_path();
}

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

void RunBench(const BenchArgs& args) {
  if (args.min_time_s <= 0.0) throw InvalidOptions("invalid option: --min-time must be > 0");
  std::vector<std::filesystem::path> programs;
  for (const auto& entry : std::filesystem::directory_iterator(ExecutableDir())) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("bench_", 0) == 0 && entry.is_regular_file() &&
        name.find(args.filter) != std::string::npos) {
      programs.push_back(entry.path());
    }
  }
  std::sort(programs.begin(), programs.end());
  if (programs.empty()) {
    throw UserError(
        fmt::format("no bench_* programs matching '{}' beside {} (build with "
                    "-DMAVIS_BUILD_BENCHMARKS=ON)",
                    args.filter, ExecutableDir().string()));
  }
  std::filesystem::create_directories(args.out);
  nlohmann::json table = nlohmann::json::array();
  for (const auto& program : programs) {
    const std::string name = program.filename().string();
    const auto json_path = args.out / (name + ".json");
    const std::string command = fmt::format(
        "{} --benchmark_min_time={} --benchmark_out={} --benchmark_out_format=json > /dev/null",
        ShellQuote(program.string()), args.min_time_s, ShellQuote(json_path.string()));
    spdlog::info("running {}", name);
    if (std::system(command.c_str()) != 0) {
      spdlog::error("{} failed", name);
      continue;
    }
    std::ifstream in(json_path);
    const nlohmann::json result = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (result.is_discarded() || !result.contains("benchmarks")) {
      spdlog::error("{} wrote no readable JSON", name);
      continue;
    }
    for (const auto& b : result["benchmarks"]) {
      nlohmann::json row = {{"program", name},
                            {"name", b.value("name", "")},
                            {"real_time", b.value("real_time", 0.0)},
                            {"cpu_time", b.value("cpu_time", 0.0)},
                            {"time_unit", b.value("time_unit", "ns")}};
      for (const char* key : {"items_per_second", "bytes_per_second"}) {
        if (b.contains(key)) row[key] = b[key];
      }
      fmt::print("{:<60} {:>12.1f} {} cpu", row["name"].get<std::string>(),
                 row["cpu_time"].get<double>(), row["time_unit"].get<std::string>());
      if (row.contains("items_per_second")) {
        fmt::print("  {:>12.4g} items/s", row["items_per_second"].get<double>());
      }
      if (row.contains("bytes_per_second")) {
        fmt::print("  {:>8.1f} MB/s", row["bytes_per_second"].get<double>() / 1e6);
      }
      fmt::print("\n");
      table.push_back(row);
    }
  }
  std::ofstream(args.out / "bench.json") << table.dump(2) << "\n";
  fmt::print("wrote {}\n", (args.out / "bench.json").string());
}

}  // namespace

void RegisterBenchCommand(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench", "Run the benchmark programs and gather a JSON table");
  cmd->add_option("--out", args->out, "output folder for the per-program and merged JSON")
      ->capture_default_str();
  cmd->add_option("--filter", args->filter, "run only programs whose name contains this")
      ->capture_default_str();
  cmd->add_option("--min-time", args->min_time_s, "minimum seconds per benchmark")
      ->capture_default_str();
  cmd->callback([args] { RunBench(*args); });
}

}  // namespace mavis::apps
