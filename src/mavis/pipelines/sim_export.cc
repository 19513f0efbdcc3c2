#include "mavis/pipelines/sim_export.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <system_error>
#include <utility>
#include <variant>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include "mavis/base/errors.h"
#include "mavis/geometry/triangle_mesh.h"
#include "mavis/io/euroc_writer.h"
#include "mavis/io/ply.h"
#include "mavis/io/tum_trajectory.h"
#include "mavis/sim/scene_generators.h"
#include "mavis/sim/world.h"

namespace mavis::pipelines {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kGroundTruthName = "state_groundtruth_estimate0";
constexpr const char* kStructurePrefix = "structure/";

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string DepthFolder(const std::string& camera) { return camera + "_depth"; }

std::int64_t FileSize(const fs::path& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  return ec ? 0 : static_cast<std::int64_t>(size);
}

void CreateFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw InputError(dir, 0, fmt::format("cannot create folder: {}", ec ? ec.message() : "exists"));
  }
}

void PrepareOutput(const sim::Scenario& scenario, const fs::path& out, bool overwrite) {
  std::error_code ec;
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec)) throw InputError(out, 0, "output exists and is not a folder");
    if (!fs::is_empty(out, ec)) {
      if (!overwrite) {
        throw UserError(fmt::format(
            "{}: output folder exists and is not empty (use --overwrite to replace an export)",
            out.string()));
      }
      RemovePreviousExport(scenario, out);
    }
  }
  CreateFolder(out);
}

// One vehicle's mav folder: its writer and the TUM ground truth, both streamed.
struct VehicleSink {
  std::string name;
  fs::path dir;
  std::unique_ptr<io::EurocWriter> writer;
  std::set<std::string> image_cameras;  // cameras with an image folder
  std::set<std::string> depth_cameras;  // cameras whose depth goes to <name>_depth
  std::optional<SE3d> T_frame_body;     // ground-truth frame -> body, when it has one
  fs::path tum_path;
  std::ofstream tum;
};

ImuCalibration ImuCalibrationOf(const sim::ImuModelOptions& imu) {
  ImuCalibration calibration;
  calibration.name = "imu0";
  calibration.T_body_imu = imu.T_body_imu;
  calibration.rate_hz = imu.rate_hz;
  // A noise-free IMU says so in its calibration, so estimators do not weight it as noisy.
  calibration.noise = imu.noise_enabled ? imu.noise : ImuNoise{0.0, 0.0, 0.0, 0.0};
  return calibration;
}

std::unique_ptr<VehicleSink> OpenVehicle(const sim::VehicleOptions& vehicle, const fs::path& out,
                                         const SimExportOptions& options) {
  auto sink = std::make_unique<VehicleSink>();
  sink->name = vehicle.name;
  sink->dir = out / vehicle.name;
  io::EurocWriterOptions writer_options;
  writer_options.overwrite = options.overwrite;
  writer_options.mav_folder = vehicle.name;
  sink->writer = std::make_unique<io::EurocWriter>(out, writer_options);
  io::EurocWriter& writer = *sink->writer;
  const sim::SensorSuite& sensors = vehicle.sensors;
  for (std::size_t k = 0; k < sensors.cameras.size(); ++k) {
    const sim::CameraMount& mount = sensors.cameras[k];
    const CameraCalibration calibration = mount.calibration();
    if (mount.outputs.grey && mount.outputs.colour) {
      spdlog::warn("{}/{} renders grey and colour images; the export writes the grey ones",
                   vehicle.name, mount.name);
    }
    if (mount.outputs.grey || mount.outputs.colour) {
      writer.AddCamera(calibration, static_cast<int>(k));
      sink->image_cameras.insert(mount.name);
    }
    if (mount.outputs.depth) {
      CameraCalibration depth = calibration;
      depth.name = DepthFolder(mount.name);
      writer.AddDepthCamera(depth);
      sink->depth_cameras.insert(mount.name);
    }
  }
  if (sensors.imu) writer.AddImu(ImuCalibrationOf(*sensors.imu));
  if (sensors.sonar) {
    writer.AddRangeSensor("sonar0", sensors.sonar->T_body_sensor, sensors.sonar->rate_hz);
  }
  if (sensors.altimeter) {
    writer.AddAltimeter("altimeter0", sensors.altimeter->T_body_sensor, sensors.altimeter->rate_hz);
  }
  if (sensors.navdata) writer.AddNavdata("navdata0", sensors.navdata->rate_hz);
  if (sensors.ground_truth) {
    writer.AddGroundTruth(kGroundTruthName, sensors.ground_truth->T_body_frame,
                          sensors.ground_truth->rate_hz);
    sink->T_frame_body = sensors.ground_truth->T_body_frame.inverse();
  }
  sink->tum_path = sink->dir / "groundtruth.tum";
  sink->tum.open(sink->tum_path, std::ios::binary | std::ios::trunc);
  if (!sink->tum) throw InputError(sink->tum_path, 0, "cannot open file for writing");
  return sink;
}

void AppendTum(VehicleSink& sink, Timestamp t_ns, const SE3d& T_world_body) {
  sink.tum << io::FormatTumTrajectory(Trajectory{StampedPose{t_ns, T_world_body}});
}

TriangleMesh ToTriangleMesh(const sim::WorldMesh& mesh) {
  TriangleMesh out;
  out.vertices = mesh.vertices;
  out.triangles = mesh.triangles;
  return out;
}

// The scenario file as it was read, with a note when the run's duration or seed differ from it
// (the CLI's --duration-s / --seed), so the copy never misstates what was exported.
std::int64_t CopyScenarioFile(const sim::Scenario& scenario, const fs::path& to) {
  std::ifstream in(scenario.path, std::ios::binary);
  if (!in) throw InputError(scenario.path, 0, "cannot open scenario file to copy it");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string note;
  const sim::Scenario as_read = sim::ParseScenarioYaml(text, scenario.path);
  if (as_read.duration_ns != scenario.duration_ns) {
    note += fmt::format("# exported the first {} s (overrides duration_s below)\n",
                        ToSeconds(scenario.duration_ns));
  }
  if (as_read.seed != scenario.seed) {
    note += fmt::format("# exported with seed: {} (overrides the value below)\n", scenario.seed);
  }
  std::ofstream file(to, std::ios::binary | std::ios::trunc);
  file << note << text;
  file.close();
  if (!file) throw InputError(to, 0, "cannot write file");
  return static_cast<std::int64_t>(note.size() + text.size());
}

std::int64_t WriteSceneMeshes(const sim::Scene& scene, const fs::path& out) {
  std::int64_t bytes = 0;
  const fs::path mesh_path = out / "scene_mesh.ply";
  io::WritePly(
      mesh_path, ToTriangleMesh(sim::ExtractWorldMesh(scene, "")),
      {.comments = {fmt::format("mavis scene '{}' in world coordinates, metres", scene.name)}});
  bytes += FileSize(mesh_path);
  const sim::WorldMesh structure = sim::ExtractWorldMesh(scene, kStructurePrefix);
  if (!structure.triangles.empty()) {
    const fs::path structure_path = out / "structure_gt.ply";
    io::WritePly(structure_path, ToTriangleMesh(structure),
                 {.comments = {"ground-truth structure (meshes structure/...), world, metres"}});
    bytes += FileSize(structure_path);
  }
  return bytes;
}

}  // namespace

void SimExportOptions::Check() const { MAVIS_CHECK_OPTION_GT(step_ns, 0); }

double SimExportSummary::megabytes_per_s() const {
  return wall_time_s > 0.0 ? megabytes() / wall_time_s : 0.0;
}

double SimExportSummary::simulated_s_per_wall_s() const {
  return wall_time_s > 0.0 ? simulated_s / wall_time_s : 0.0;
}

sim::Scenario LoadScenarioWithOverrides(const fs::path& path, const ScenarioOverrides& overrides) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw InputError(path, 0,
                     fs::exists(path, ec) ? "scenario is not a file" : "scenario file not found");
  }
  if (overrides.duration_s && !(*overrides.duration_s > 0.0)) {
    throw InvalidOptions(
        fmt::format("invalid option: duration_s = {}, must be > 0", *overrides.duration_s));
  }
  // Read as written first, so that problems of the file itself are reported at their lines.
  sim::Scenario scenario = sim::LoadScenarioYaml(path);
  if (overrides.seed && *overrides.seed != scenario.seed) {
    YAML::Node root;
    try {
      root = YAML::LoadFile(path.string());
    } catch (const YAML::Exception& e) {
      throw InputError(path, e.mark.line + 1, e.msg);
    }
    root["seed"] = *overrides.seed;
    YAML::Emitter text;
    text << root;
    scenario = sim::ParseScenarioYaml(text.c_str(), path);
  }
  if (overrides.duration_s) scenario.duration_ns = FromSeconds(*overrides.duration_s);
  return scenario;
}

void RemovePreviousExport(const sim::Scenario& scenario, const fs::path& out) {
  std::vector<fs::path> doomed = {out / "scene_mesh.ply", out / "structure_gt.ply",
                                  out / "scenario.yaml", out / "markers.yaml"};
  for (const sim::VehicleOptions& vehicle : scenario.world.vehicles) {
    doomed.push_back(out / vehicle.name);
  }
  for (const fs::path& path : doomed) {
    std::error_code ec;
    fs::remove_all(path, ec);
    if (ec) throw InputError(path, 0, fmt::format("cannot remove: {}", ec.message()));
  }
}

// The scene's AprilTag markers as a marker file (marker_file.h) for `mavis coslam --markers`.
std::int64_t WriteMarkerFile(const std::vector<sim::MarkerPlacement>& markers,
                             const fs::path& path) {
  std::string text =
      "# AprilTag tag36h11 markers of the scene, world frame (pipelines/marker_file.h);\n"
      "# rotation of T_world_marker, R = Rz(yaw) Ry(pitch) Rx(roll)\nmarkers:\n";
  for (const sim::MarkerPlacement& m : markers) {
    const Eigen::Matrix3d R = m.T_world_marker.rotation().matrix();
    const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
    const double roll = std::atan2(R(2, 1), R(2, 2));
    const double yaw = std::atan2(R(1, 0), R(0, 0));
    const Eigen::Vector3d& p = m.T_world_marker.translation();
    text += fmt::format(
        "  - {{id: {}, size_m: {:.6g}, position_world: [{:.6f}, {:.6f}, {:.6f}], "
        "rotation_rpy_deg: [{:.6f}, {:.6f}, {:.6f}]}}\n",
        m.id, m.size_m, p.x(), p.y(), p.z(), roll * 180.0 / M_PI, pitch * 180.0 / M_PI,
        yaw * 180.0 / M_PI);
  }
  std::ofstream file(path);
  file << text;
  if (!file) throw InputError(path, 0, "cannot write the marker file");
  return static_cast<std::int64_t>(text.size());
}

SimExportSummary ExportScenario(const sim::Scenario& scenario, const fs::path& out,
                                const SimExportOptions& options, const ProgressCallback& progress) {
  options.Check();
  scenario.Check();
  const Clock::time_point start = Clock::now();
  PrepareOutput(scenario, out, options.overwrite);

  sim::WorldOptions world_options = scenario.world;
  if (!options.write_images) world_options.render_images = false;
  sim::World world(sim::BuildScenarioScene(scenario), world_options);

  SimExportSummary summary;
  std::int64_t extra_bytes = 0;
  // Before the first step: moving meshes are at their start poses.
  if (options.write_scene_mesh) extra_bytes += WriteSceneMeshes(world.scene(), out);
  if (!scenario.path.empty()) extra_bytes += CopyScenarioFile(scenario, out / "scenario.yaml");
  if (!scenario.scene.markers.empty())
    extra_bytes += WriteMarkerFile(scenario.scene.markers, out / "markers.yaml");

  std::vector<std::unique_ptr<VehicleSink>> sinks;
  for (int v = 0; v < world.num_vehicles(); ++v) {
    sinks.push_back(OpenVehicle(world.vehicle_options(v), out, options));
    summary.vehicle_dirs.push_back(sinks.back()->dir);
  }
  summary.setup_time_s = SecondsSince(start);

  const Timestamp start_ns = world.time_ns();
  const Timestamp end_ns = start_ns + scenario.duration_ns;
  auto append_true_states = [&] {
    for (int v = 0; v < world.num_vehicles(); ++v) {
      VehicleSink& sink = *sinks[v];
      if (!sink.T_frame_body) AppendTum(sink, world.time_ns(), world.VehicleState(v).T_world_body);
    }
  };
  append_true_states();
  while (world.time_ns() < end_ns) {
    const Timestamp t_ns = std::min(end_ns, world.time_ns() + options.step_ns);
    for (const sim::WorldMeasurement& m : world.StepTo(t_ns)) {
      MAVIS_CHECK(m.vehicle >= 0 && m.vehicle < static_cast<int>(sinks.size()),
                  "measurement of vehicle {}", m.vehicle);
      VehicleSink& sink = *sinks[m.vehicle];
      if (const auto* frame = std::get_if<ImageFrame>(&m.measurement)) {
        if (sink.image_cameras.contains(m.sensor) && !frame->image.empty()) {
          sink.writer->Write(m.sensor, m.measurement);
          ++summary.num_images;
        }
        if (sink.depth_cameras.contains(m.sensor) && !m.depth.empty()) {
          sink.writer->WriteDepth(DepthFolder(m.sensor), frame->t_ns, m.depth);
          ++summary.num_depth_maps;
        }
        continue;
      }
      sink.writer->Write(m.sensor, m.measurement);
      ++summary.num_samples;
      if (const auto* gt = std::get_if<GroundTruthSample>(&m.measurement)) {
        AppendTum(sink, gt->t_ns, gt->T_world_body * sink.T_frame_body.value_or(SE3d()));
      }
    }
    append_true_states();
    if (progress) progress(world.time_ns() - start_ns, scenario.duration_ns);
  }

  summary.bytes_written = extra_bytes;
  for (const auto& sink : sinks) {
    sink->writer->Close();
    sink->tum.close();
    if (!sink->tum) throw InputError(sink->tum_path, 0, "cannot write file");
    summary.bytes_written += sink->writer->bytes_written() + FileSize(sink->tum_path);
  }
  summary.simulated_s = ToSeconds(world.time_ns() - start_ns);
  summary.wall_time_s = SecondsSince(start);
  spdlog::debug("exported {} s of '{}' to {}: {} images, {} samples, {:.1f} MB in {:.2f} s",
                summary.simulated_s, scenario.name, out.string(), summary.num_images,
                summary.num_samples, summary.megabytes(), summary.wall_time_s);
  return summary;
}

}  // namespace mavis::pipelines
