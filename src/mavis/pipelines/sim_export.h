#pragma once

// ExportScenario: runs a Scenario open-loop in the World and writes what its sensors saw as a
// dataset that the io module (and EuRoC/ASL tools) read back:
//
//   out/mav0/cam0/data/<t_ns>.png + data.csv + sensor.yaml     one mav<k> folder per vehicle,
//   out/mav0/imu0, state_groundtruth_estimate0 (p, q, v, bw, ba) named by VehicleOptions::name
//   out/mav0/sonar0, altimeter0, navdata0    (same CSV style, see docs/io.md)
//   out/mav0/cam0_depth/data/<t_ns>.png      16-bit depth in mm, for cameras with depth output
//   out/mav0/groundtruth.tum                 the body ground truth for evo
//   out/scene_mesh.ply                       every mesh of the scene at its start pose
//   out/structure_gt.ply                     the ground-truth structure (scenes that have one)
//   out/scenario.yaml                        a copy of the scenario file (when it has one)
//
// Each vehicle has its own EurocWriter (EurocWriterOptions::mav_folder = its name). The World is
// advanced in step_ns chunks and every measurement is written as it is delivered, so memory
// stays flat however long the run. Measurements are those delivered in [start, start +
// duration] (a stream of rate f has f * duration + 1 rows with zero latency); images are PNG,
// grey or colour as the camera gives them (grey when a camera renders both).
//
// groundtruth.tum holds T_world_body (TUM: seconds, x y z qx qy qz qw) of every sample of the
// vehicle's ground-truth sensor (its frame mapped back to the body through
// GroundTruthOptions::T_body_frame); a vehicle without one gets the World's true state at the
// start and at the end of every step instead.
//
// The run is deterministic: the same scenario gives byte-identical files.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mavis/base/timestamp.h"
#include "mavis/sim/scenario.h"

namespace mavis::pipelines {

struct SimExportOptions {
  bool overwrite = false;  // false: an existing non-empty output folder is an error
  // false: nothing is rendered (WorldOptions::render_images = false); camera folders keep
  // data.csv (no rows) and sensor.yaml only.
  bool write_images = true;
  bool write_scene_mesh = true;    // scene_mesh.ply (and structure_gt.ply where there is one)
  Timestamp step_ns = 10'000'000;  // World::StepTo granularity (progress, memory)
  void Check() const;
};

// Called after every step with the simulated time done and the total.
using ProgressCallback = std::function<void(Timestamp done_ns, Timestamp total_ns)>;

struct SimExportSummary {
  std::vector<std::filesystem::path> vehicle_dirs;  // out/mav0, ...
  std::int64_t num_images = 0;                      // camera frames (PNG files)
  std::int64_t num_depth_maps = 0;                  // depth PNG files
  std::int64_t num_samples = 0;                     // all other measurements
  std::int64_t bytes_written = 0;                   // every file of the export
  double simulated_s = 0.0;
  double setup_time_s = 0.0;  // scene generation and World creation (part of wall_time_s)
  double wall_time_s = 0.0;   // the whole export

  double megabytes() const { return static_cast<double>(bytes_written) * 1e-6; }
  double megabytes_per_s() const;         // bytes_written / wall_time_s
  double simulated_s_per_wall_s() const;  // simulated_s / wall_time_s
};

// Changes to a scenario file's run (the CLI's --duration-s and --seed).
struct ScenarioOverrides {
  // Replaces the run's duration after loading: trajectories keep the length the file gives
  // them, so the export is the first duration_s of the very same flight (a trajectory built
  // for a shorter duration would fly another path, or fail on its ramps). > 0.
  std::optional<double> duration_s;
  // Replaces the top-level `seed` before the scenario is built, as if the file said so: the
  // scenario seed is mixed into every sensor's seed when it is read (ScenarioSensorSeed).
  std::optional<std::uint64_t> seed;
};

// Reads a scenario file with the overrides applied. Throws InputError naming the file (and
// line) for a missing or bad file, InvalidOptions for a duration that is not positive.
sim::Scenario LoadScenarioWithOverrides(const std::filesystem::path& path,
                                        const ScenarioOverrides& overrides = {});

// Removes what an export into `out` writes (the vehicles' folders, scene_mesh.ply,
// structure_gt.ply, scenario.yaml) and nothing else, so that --overwrite on a folder leaves
// the user's other files alone.
void RemovePreviousExport(const sim::Scenario& scenario, const std::filesystem::path& out);

// Throws InputError when the output cannot be written, UserError when it exists and is not
// empty (without overwrite) or the scenario needs OpenGL that is missing.
SimExportSummary ExportScenario(const sim::Scenario& scenario, const std::filesystem::path& out,
                                const SimExportOptions& options = {},
                                const ProgressCallback& progress = nullptr);

}  // namespace mavis::pipelines
