#pragma once

// Scenario: everything a simulated run needs, as shipped under scenarios/*.yaml: the scene, the
// vehicles with their sensors and trajectories (or none, for closed-loop control by a pipeline),
// the moving targets, the duration and the seeds. LoadScenarioYaml checks every key: unknown
// keys, missing keys, wrong types, bad values and unknown names throw InputError naming
// file:line. The format (docs/sim_scenarios.md has the full reference with every default):
//
//   name: room_circle           # default: the file name without extension
//   duration_s: 20              # required, > 0
//   seed: 1                     # combined with every sensor's own seed (ScenarioSensorSeed)
//   scene: {generator: room, seed: 1, texel_scale: 1.0}     # or {file: my_scene.yaml}
//   render_images: true
//   renderer: {max_anisotropy: 1, mipmaps: true, shadow_map_px: 2048, near_m: 0.03}
//   flight: {...}               # accepted and ignored: read by the flight pipelines
//   vehicles:                   # required, at least one
//     - name: mav0
//       type: quadrotor         # quadrotor | ground_robot | kinematic
//       preset: ardrone2        # quadrotor_params.h presets; ground robots: irobot_create
//       params: {command_latency_s: 0.1, mass_kg: 0.45, limits: {max_tilt_deg: 20}}
//       start: {position: [0, 0, 0], yaw_deg: 0, on_ground: true}
//       trajectory: {type: circle, center_world: [0, 0, 1.5], radius_m: 1.5, speed_mps: 1.0,
//                    yaw: tangent, ramp_s: 2, excitation: {amplitude_m: 0.1, frequency_hz: 0.5}}
//       mesh: ""                # a moving mesh of the scene that rides with the vehicle
//       T_body_mesh: {position: [0, 0, 0], rotation_rpy_deg: [0, 0, 0]}
//       sensors:
//         cameras:
//           - {name: cam0, preset: euroc_cam0}     # or every key explicitly:
//           - {name: cam1, model: pinhole-radtan, resolution: [752, 480],
//              intrinsics: [458.654, 457.296, 367.215, 248.375],
//              distortion: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05],
//              T_body_sensor: {position: [0.1, 0, 0], rotation_rpy_deg: [-90, 0, -90]},
//              rate_hz: 20, latency_s: 0.0, exposure_time_s: 0.0, motion_blur_samples: 1,
//              line_delay_s: 0, read_noise_sigma_dn: 1.0, shot_noise_gain_dn: 0.0,
//              vignetting: none, auto_exposure: false, grey: true, colour: false, depth: false}
//         imu: {rate_hz: 200, gyroscope_noise_density: 1.6968e-04, ...}   # Kalibr names
//         sonar: {rate_hz: 25, noise_sigma_m: 0.01, max_range_m: 6, dropout_probability: 0}
//         altimeter: {rate_hz: 50, noise_sigma_m: 0.1}
//         navdata: {rate_hz: 200}
//         ground_truth: {rate_hz: 200}
//   targets:
//     - {name: target, mesh: target, path: circle, center: [0, 0], radius_m: 2, speed_mps: 0.5}
//
// Trajectory types: hover, circle, figure_eight, lawnmower, smooth_random (the generators of
// trajectory_generators.h; keys are their option names, with _rad replaced by _deg and angles in
// degrees), or none (absent = none). Generators that take a duration default to the scenario's.
// A quadrotor with a trajectory starts in the air at the trajectory's start pose (position and
// heading at t = 0, at rest) unless `start` says otherwise; without one it starts on the ground
// at start.position (unless start.on_ground is false) and waits for commands. A kinematic
// vehicle needs a trajectory; a ground robot takes none (it is driven by commands).

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "mavis/base/timestamp.h"
#include "mavis/sim/scene.h"
#include "mavis/sim/scene_generators.h"
#include "mavis/sim/scene_markers.h"
#include "mavis/sim/world.h"

namespace mavis::sim {

// Where the scene comes from: a built-in generator or a scene YAML file (scene_yaml.h).
struct SceneSource {
  std::string generator = "room";  // BuiltinSceneNames(); empty when `file` is used
  SceneGeneratorOptions generator_options;
  // Used as is; the loader resolves a relative path of the file against the scenario's folder.
  std::filesystem::path file;
  // AprilTag plates added to the scene (scene_markers.h), e.g. on walls:
  //   markers: [{id: 20, size_m: 0.4, position_world: [x, y, z], facing_world: [0, 1, 0]}]
  std::vector<MarkerPlacement> markers;
  void Check() const;  // exactly one of generator and file, a known generator
};

struct Scenario {
  std::string name = "scenario";
  std::filesystem::path path;  // the file it was read from (empty when built in code)
  SceneSource scene;
  WorldOptions world;
  Timestamp duration_ns = 10'000'000'000;
  std::uint64_t seed = 1;
  void Check() const;  // duration > 0, the scene source, the options of every part
};

// The seed a sensor's noise stream runs on: its own seed (the `seed` key of the sensor, else
// the model's default) mixed with the scenario seed, the vehicle's index and the sensor's name
// ("cam0", "imu0", "sonar0", "altimeter0", "navdata0"), so that changing the scenario seed
// changes every stream and no two sensors share one:
//   h = fnv1a64(sensor_name)
//   seed = mix(mix(mix(mix(scenario_seed) ^ vehicle_index) ^ h) ^ own_seed)
// with mix the SplitMix64 finaliser of x + 0x9e3779b97f4a7c15 (Steele et al. 2014).
std::uint64_t ScenarioSensorSeed(std::uint64_t scenario_seed, int vehicle_index,
                                 std::string_view sensor_name, std::uint64_t own_seed);

// Reads and checks a scenario file; throws InputError(path, line, ...) on any problem.
Scenario LoadScenarioYaml(const std::filesystem::path& path);
// The same from text; `path` names the text in messages and anchors relative file paths.
Scenario ParseScenarioYaml(const std::string& text, const std::filesystem::path& path);

// The scene of a scenario (built-in generator or scene file).
Scene BuildScenarioScene(const Scenario& scenario);

}  // namespace mavis::sim
