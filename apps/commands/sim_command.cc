// mavis sim [SCENARIO] --out DIR: runs a scenario (scenarios/*.yaml) in the simulator and
// exports what its sensors saw as an EuRoC/ASL dataset, one mav folder per vehicle, with the
// ground truth as TUM files and the scene as PLY (pipelines/sim_export.h lists the files).
// --duration-s and --seed act as if the file said so (pipelines::LoadScenarioWithOverrides).
// Prints a summary: folders, images, samples, megabytes written and the rates.

#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "commands/commands.h"
#include "mavis/base/errors.h"
#include "mavis/pipelines/progress_bar.h"
#include "mavis/pipelines/sim_export.h"
#include "mavis/sim/scenario.h"

namespace mavis::apps {

namespace {

namespace fs = std::filesystem;

constexpr const char* kDefaultScenario = "scenarios/room_circle.yaml";

struct SimArgs {
  std::string scenario = kDefaultScenario;
  std::string out;
  bool overwrite = false;
  double duration_s = 0.0;  // used when duration_option was given
  std::uint64_t seed = 1;   // used when seed_option was given
  bool no_images = false;
  bool no_progress = false;
  CLI::Option* duration_option = nullptr;
  CLI::Option* seed_option = nullptr;
};

// The default scenario is found from the project root; from a build tree, in the sources.
fs::path ResolveScenario(const std::string& scenario) {
  const fs::path path = scenario;
#ifdef MAVIS_SOURCE_DIR
  if (scenario == kDefaultScenario && !fs::exists(path)) {
    const fs::path in_sources = fs::path(MAVIS_SOURCE_DIR) / scenario;
    if (fs::exists(in_sources)) return in_sources;
  }
#endif
  return path;
}

void RunSim(const SimArgs& args) {
  pipelines::ScenarioOverrides overrides;
  if (args.duration_option != nullptr && args.duration_option->count() > 0) {
    overrides.duration_s = args.duration_s;
  }
  if (args.seed_option != nullptr && args.seed_option->count() > 0) overrides.seed = args.seed;
  const sim::Scenario scenario =
      pipelines::LoadScenarioWithOverrides(ResolveScenario(args.scenario), overrides);

  pipelines::SimExportOptions options;
  options.overwrite = args.overwrite;
  options.write_images = !args.no_images;
  pipelines::ProgressBar bar({.enabled = !args.no_progress, .label = scenario.name});
  const pipelines::SimExportSummary summary = pipelines::ExportScenario(
      scenario, args.out, options,
      [&bar](Timestamp done_ns, Timestamp total_ns) { bar.Update(done_ns, total_ns); });
  bar.Finish();

  std::cout << fmt::format("exported {:.3g} s of scenario '{}' to {}\n", summary.simulated_s,
                           scenario.name, args.out);
  std::cout << "  folders  ";
  for (std::size_t i = 0; i < summary.vehicle_dirs.size(); ++i) {
    std::cout << (i > 0 ? ", " : "") << summary.vehicle_dirs[i].string();
  }
  std::cout << '\n';
  std::cout << fmt::format("  images   {}", summary.num_images);
  if (summary.num_depth_maps > 0)
    std::cout << fmt::format(" + {} depth maps", summary.num_depth_maps);
  std::cout << (args.no_images ? " (--no-images)\n" : "\n");
  std::cout << fmt::format("  samples  {}\n", summary.num_samples);
  std::cout << fmt::format("  written  {:.1f} MB, {:.1f} MB/s\n", summary.megabytes(),
                           summary.megabytes_per_s());
  std::cout << fmt::format("  wall     {:.2f} s ({:.2f} s setup), {:.2f} simulated s per wall s\n",
                           summary.wall_time_s, summary.setup_time_s,
                           summary.simulated_s_per_wall_s())
            << std::flush;
}

}  // namespace

void RegisterSimCommand(CLI::App& app) {
  auto args = std::make_shared<SimArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sim", "Run a scenario in the simulator and export it as an EuRoC/ASL dataset");
  // Not CLI11-checked: a missing file is an InputError (exit code 2) naming it.
  cmd->add_option("scenario", args->scenario, "scenario YAML file")->capture_default_str();
  cmd->add_option("--out", args->out, "output folder (one mav folder per vehicle)")->required();
  cmd->add_flag("--overwrite", args->overwrite, "replace a previous export in --out");
  args->duration_option =
      cmd->add_option("--duration-s", args->duration_s, "simulated seconds (overrides the file)")
          ->check(CLI::PositiveNumber);
  args->seed_option = cmd->add_option("--seed", args->seed, "scenario seed (overrides the file)");
  cmd->add_flag("--no-images", args->no_images,
                "render nothing: camera folders get sensor.yaml and an empty data.csv");
  cmd->add_flag("--no-progress", args->no_progress, "no progress bar on stderr");
  cmd->callback([args] { RunSim(*args); });
}

}  // namespace mavis::apps
