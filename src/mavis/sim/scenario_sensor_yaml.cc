// The `sensors:` map of a scenario vehicle: cameras (explicit or from a named preset), IMU,
// sonar, altimeter, navdata and ground truth, each with the option names of its model.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mavis/cameras/camera_factory.h"
#include "mavis/sim/internal/scenario_yaml_parts.h"
#include "mavis/sim/scenario.h"
#include "mavis/sim/scene_builder.h"

namespace mavis::sim::internal {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct CameraPreset {
  CameraParameters parameters;
  SE3d T_body_cam;
  double rate_hz = 20.0;
};

// The VI-sensor IMU of EuRoC has x up, y right and z forward; the mavis body x forward, y left,
// z up. EuRoC's T_BS are re-expressed in the mavis body: T_body_cam = R_body_S T_BS.
SE3d FromEurocBody(const Eigen::Matrix4d& T_BS) {
  Eigen::Matrix3d R_body_S;
  R_body_S << 0, 0, 1, 0, -1, 0, 1, 0, 0;
  return SE3d(SO3d::FromMatrix(R_body_S), Eigen::Vector3d::Zero()) * SE3d::FromMatrix(T_BS);
}

// Pinhole of the given horizontal field of view, principal point at the image centre
// (pixel (0, 0) is centred at u = v = 0).
CameraParameters WidePinhole(int width, int height, double horizontal_fov_deg) {
  CameraParameters p;
  p.camera_model = "pinhole";
  p.distortion_model = "";
  const double f = 0.5 * width / std::tan(0.5 * horizontal_fov_deg * kDeg);
  p.intrinsics = {f, f, 0.5 * (width - 1), 0.5 * (height - 1)};
  p.width = width;
  p.height = height;
  return p;
}

std::optional<CameraPreset> FindCameraPreset(const std::string& name) {
  CameraPreset c;
  if (name == "euroc_cam0" || name == "euroc_cam1") {
    // EuRoC MAV dataset, VI-sensor cam0/cam1 (MT9M034), from its sensor.yaml files.
    c.parameters.camera_model = "pinhole-radtan";
    c.parameters.distortion_model = "";
    c.parameters.width = 752;
    c.parameters.height = 480;
    Eigen::Matrix4d T_BS;
    if (name == "euroc_cam0") {
      c.parameters.intrinsics = {458.654, 457.296, 367.215, 248.375};
      c.parameters.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
      T_BS << 0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975, 0.999557249008,
          0.0149672133247, 0.025715529948, -0.064676986768, -0.0257744366974, 0.00375618835797,
          0.999660727178, 0.00981073058949, 0, 0, 0, 1;
    } else {
      c.parameters.intrinsics = {457.587, 456.134, 379.999, 255.238};
      c.parameters.distortion = {-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05};
      T_BS << 0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556, 0.999598781151,
          0.0130119051815, 0.0251588363115, 0.0453689425024, -0.0253898008918, 0.0179005838253,
          0.999517347078, 0.00786212447038, 0, 0, 0, 1;
    }
    c.T_body_cam = FromEurocBody(T_BS);
    c.rate_hz = 20.0;
    return c;
  }
  if (name == "downward_160x120") {
    // The optical-flow camera of the 50 g quadrotor: 90 deg across, 1 cm under the body,
    // image x to the body's right and image y to its back (so image up is forward).
    c.parameters = WidePinhole(160, 120, 90.0);
    c.T_body_cam = PoseFromRpy(Eigen::Vector3d(0, 0, -0.01), 180.0 * kDeg, 0.0, -90.0 * kDeg);
    c.rate_hz = 60.0;
    return c;
  }
  if (name == "front_640x360") {
    // A forward camera of 90 deg across, 10 cm ahead of the body origin.
    c.parameters = WidePinhole(640, 360, 90.0);
    c.T_body_cam = PoseFromRpy(Eigen::Vector3d(0.1, 0, 0), -90.0 * kDeg, 0.0, -90.0 * kDeg);
    c.rate_hz = 20.0;
    return c;
  }
  return std::nullopt;
}

// clang-format off
const std::vector<std::string> kCameraKeys = {
    "name", "preset", "model", "distortion_model", "resolution", "intrinsics", "distortion",
    "T_body_sensor", "rate_hz", "latency_s", "exposure_time_s", "motion_blur_samples",
    "line_delay_s", "rolling_shutter_bands", "remap_oversample", "max_half_fov_deg",
    "max_virtual_size_px", "read_noise_sigma_dn", "shot_noise_gain_dn", "vignetting",
    "vignetting_strength", "vignetting_polynomial", "auto_exposure", "initial_gain",
    "target_mean_dn", "exposure_time_constant_s", "min_gain", "max_gain", "seed", "grey",
    "colour", "depth"};
// clang-format on

VignettingModel ParseVignetting(const YamlReader& r, const YAML::Node& map,
                                VignettingModel fallback) {
  if (!map["vignetting"]) return fallback;
  const std::string name = r.String(map, "vignetting", "");
  if (name == "none") return VignettingModel::kNone;
  if (name == "cos4") return VignettingModel::kCos4;
  if (name == "polynomial") return VignettingModel::kPolynomial;
  r.Fail(map["vignetting"],
         fmt::format("unknown vignetting '{}'; known: none, cos4, polynomial", name));
}

CameraMount ParseCamera(const YamlReader& r, const YAML::Node& node, int vehicle_index,
                        std::uint64_t scenario_seed) {
  r.CheckMap(node, "camera", kCameraKeys);
  CameraMount mount;
  mount.name = r.RequiredString(node, "name", "camera");
  const std::string what = fmt::format("camera '{}'", mount.name);

  CameraPreset preset;
  const bool has_preset = static_cast<bool>(node["preset"]);
  if (has_preset) {
    const std::string name = r.String(node, "preset", "");
    const std::optional<CameraPreset> found = FindCameraPreset(name);
    if (!found) {
      r.Fail(node["preset"], fmt::format("unknown camera preset '{}'; known: {}", name,
                                         fmt::join(CameraPresetNames(), ", ")));
    }
    preset = *found;
  } else {
    for (const char* key : {"model", "resolution", "intrinsics", "T_body_sensor"}) {
      r.Required(node, key, what + " without a preset");
    }
  }
  CameraParameters p = preset.parameters;
  p.camera_model = r.String(node, "model", p.camera_model);
  p.distortion_model = r.String(node, "distortion_model", p.distortion_model);
  if (node["resolution"]) {
    const Eigen::Vector2d size = r.Vector2(node, "resolution", Eigen::Vector2d::Zero());
    if (size.minCoeff() < 1 || size.maxCoeff() > 8192 || size.x() != std::round(size.x()) ||
        size.y() != std::round(size.y())) {
      r.Fail(node["resolution"], "'resolution' must be two whole numbers in [1, 8192]");
    }
    p.width = static_cast<int>(size.x());
    p.height = static_cast<int>(size.y());
  }
  if (node["intrinsics"]) {
    const Eigen::Vector4d k = r.Vector(node, "intrinsics", 4, Eigen::VectorXd());
    p.intrinsics.assign(k.data(), k.data() + 4);
  }
  if (node["distortion"]) p.distortion = r.Numbers(node["distortion"], "distortion");
  mount.camera = r.Checked(node, [&] { return CreateCamera(p); });
  mount.T_body_cam = r.Pose(node, "T_body_sensor", preset.T_body_cam);
  mount.rate_hz = r.PositiveDouble(node, "rate_hz", preset.rate_hz);

  CameraRenderOptions& o = mount.render;
  o.exposure_time_s = r.NonNegativeDouble(node, "exposure_time_s", o.exposure_time_s);
  o.motion_blur_samples = r.Int(node, "motion_blur_samples", o.motion_blur_samples);
  o.line_delay_s = r.NonNegativeDouble(node, "line_delay_s", o.line_delay_s);
  o.rolling_shutter_bands = r.Int(node, "rolling_shutter_bands", o.rolling_shutter_bands);
  o.remap_oversample = r.PositiveDouble(node, "remap_oversample", o.remap_oversample);
  o.max_half_fov_deg = r.PositiveDouble(node, "max_half_fov_deg", o.max_half_fov_deg);
  o.max_virtual_size_px = r.Int(node, "max_virtual_size_px", o.max_virtual_size_px);
  SensorEffectsOptions& s = o.sensor;
  s.read_noise_sigma_dn = r.NonNegativeDouble(node, "read_noise_sigma_dn", s.read_noise_sigma_dn);
  s.shot_noise_gain_dn = r.NonNegativeDouble(node, "shot_noise_gain_dn", s.shot_noise_gain_dn);
  s.vignetting = ParseVignetting(r, node, s.vignetting);
  s.vignetting_strength = r.Double(node, "vignetting_strength", s.vignetting_strength);
  if (node["vignetting_polynomial"]) {
    const Eigen::Vector3d a = r.Vector3(node, "vignetting_polynomial", Eigen::Vector3d::Zero());
    s.vignetting_polynomial = {a.x(), a.y(), a.z()};
  }
  s.auto_exposure = r.Bool(node, "auto_exposure", s.auto_exposure);
  s.initial_gain = r.PositiveDouble(node, "initial_gain", s.initial_gain);
  s.target_mean_dn = r.PositiveDouble(node, "target_mean_dn", s.target_mean_dn);
  s.exposure_time_constant_s =
      r.PositiveDouble(node, "exposure_time_constant_s", s.exposure_time_constant_s);
  s.min_gain = r.PositiveDouble(node, "min_gain", s.min_gain);
  s.max_gain = r.PositiveDouble(node, "max_gain", s.max_gain);
  s.seed = ScenarioSensorSeed(scenario_seed, vehicle_index, mount.name, r.Seed(node, "seed", 1));
  r.Checked(node, [&] { o.Check(); });

  // A frame cannot arrive before its exposure and readout end (world.h): the default latency is
  // that minimum (rounded up by a row), a smaller explicit one fails CameraMount::Check below.
  mount.latency_s = r.NonNegativeDouble(
      node, "latency_s", 0.5 * o.exposure_time_s + 0.5 * o.line_delay_s * mount.camera->height());
  mount.outputs.grey = r.Bool(node, "grey", mount.outputs.grey);
  mount.outputs.colour = r.Bool(node, "colour", mount.outputs.colour);
  mount.outputs.depth = r.Bool(node, "depth", mount.outputs.depth);
  if (!mount.outputs.grey && !mount.outputs.colour && !mount.outputs.depth) {
    r.Fail(node, fmt::format("{} produces nothing: set grey, colour or depth", what));
  }
  r.Checked(node, [&] { mount.Check(); });
  return mount;
}

ImuModelOptions ParseImu(const YamlReader& r, const YAML::Node& node, int vehicle_index,
                         std::uint64_t scenario_seed) {
  r.CheckMap(node, "imu",
             {"rate_hz", "latency_s", "seed", "T_body_sensor", "gyroscope_noise_density",
              "gyroscope_random_walk", "accelerometer_noise_density", "accelerometer_random_walk",
              "noise_enabled", "initial_gyro_bias", "initial_accel_bias", "gravity_mps2"});
  ImuModelOptions o;
  o.rate_hz = r.PositiveDouble(node, "rate_hz", o.rate_hz);
  o.latency_s = r.NonNegativeDouble(node, "latency_s", o.latency_s);
  o.seed = ScenarioSensorSeed(scenario_seed, vehicle_index, "imu0", r.Seed(node, "seed", o.seed));
  o.T_body_imu = r.Pose(node, "T_body_sensor", o.T_body_imu);
  ImuNoise& n = o.noise;
  n.gyro_noise_density = r.NonNegativeDouble(node, "gyroscope_noise_density", n.gyro_noise_density);
  n.gyro_random_walk = r.NonNegativeDouble(node, "gyroscope_random_walk", n.gyro_random_walk);
  n.accel_noise_density =
      r.NonNegativeDouble(node, "accelerometer_noise_density", n.accel_noise_density);
  n.accel_random_walk = r.NonNegativeDouble(node, "accelerometer_random_walk", n.accel_random_walk);
  o.noise_enabled = r.Bool(node, "noise_enabled", o.noise_enabled);
  o.initial_gyro_bias = r.Vector3(node, "initial_gyro_bias", o.initial_gyro_bias);
  o.initial_accel_bias = r.Vector3(node, "initial_accel_bias", o.initial_accel_bias);
  o.gravity_mps2 = r.PositiveDouble(node, "gravity_mps2", o.gravity_mps2);
  r.Checked(node, [&] { o.Check(); });
  return o;
}

RangeSensorOptions ParseSonar(const YamlReader& r, const YAML::Node& node, int vehicle_index,
                              std::uint64_t scenario_seed) {
  r.CheckMap(node, "sonar",
             {"rate_hz", "latency_s", "seed", "T_body_sensor", "min_range_m", "max_range_m",
              "noise_sigma_m", "noise_sigma_per_m", "dropout_probability"});
  RangeSensorOptions o;
  o.rate_hz = r.PositiveDouble(node, "rate_hz", o.rate_hz);
  o.latency_s = r.NonNegativeDouble(node, "latency_s", o.latency_s);
  o.seed = ScenarioSensorSeed(scenario_seed, vehicle_index, "sonar0", r.Seed(node, "seed", o.seed));
  o.T_body_sensor = r.Pose(node, "T_body_sensor", o.T_body_sensor);
  o.min_range_m = r.NonNegativeDouble(node, "min_range_m", o.min_range_m);
  o.max_range_m = r.PositiveDouble(node, "max_range_m", o.max_range_m);
  o.noise_sigma_m = r.NonNegativeDouble(node, "noise_sigma_m", o.noise_sigma_m);
  o.noise_sigma_per_m = r.NonNegativeDouble(node, "noise_sigma_per_m", o.noise_sigma_per_m);
  o.dropout_probability = r.NonNegativeDouble(node, "dropout_probability", o.dropout_probability);
  r.Checked(node, [&] { o.Check(); });
  return o;
}

AltimeterOptions ParseAltimeter(const YamlReader& r, const YAML::Node& node, int vehicle_index,
                                std::uint64_t scenario_seed) {
  r.CheckMap(node, "altimeter",
             {"rate_hz", "latency_s", "seed", "T_body_sensor", "reference_altitude_m",
              "noise_sigma_m", "drift_sigma_m", "drift_time_constant_s"});
  AltimeterOptions o;
  o.rate_hz = r.PositiveDouble(node, "rate_hz", o.rate_hz);
  o.latency_s = r.NonNegativeDouble(node, "latency_s", o.latency_s);
  o.seed =
      ScenarioSensorSeed(scenario_seed, vehicle_index, "altimeter0", r.Seed(node, "seed", o.seed));
  o.T_body_sensor = r.Pose(node, "T_body_sensor", o.T_body_sensor);
  o.reference_altitude_m = r.Double(node, "reference_altitude_m", o.reference_altitude_m);
  o.noise_sigma_m = r.NonNegativeDouble(node, "noise_sigma_m", o.noise_sigma_m);
  o.drift_sigma_m = r.NonNegativeDouble(node, "drift_sigma_m", o.drift_sigma_m);
  o.drift_time_constant_s =
      r.PositiveDouble(node, "drift_time_constant_s", o.drift_time_constant_s);
  r.Checked(node, [&] { o.Check(); });
  return o;
}

NavdataModelOptions ParseNavdata(const YamlReader& r, const YAML::Node& node, int vehicle_index,
                                 std::uint64_t scenario_seed) {
  r.CheckMap(node, "navdata",
             {"rate_hz", "latency_s", "seed", "velocity_delay_s", "velocity_time_constant_s",
              "velocity_scale", "velocity_noise_sigma_mps", "attitude_noise_sigma_deg",
              "yaw_drift_deg_per_sqrt_s", "altitude_noise_sigma_m", "reference_altitude_m",
              "max_altitude_m"});
  NavdataModelOptions o;
  o.rate_hz = r.PositiveDouble(node, "rate_hz", o.rate_hz);
  o.latency_s = r.NonNegativeDouble(node, "latency_s", o.latency_s);
  o.seed =
      ScenarioSensorSeed(scenario_seed, vehicle_index, "navdata0", r.Seed(node, "seed", o.seed));
  o.velocity_delay_s = r.NonNegativeDouble(node, "velocity_delay_s", o.velocity_delay_s);
  o.velocity_time_constant_s =
      r.NonNegativeDouble(node, "velocity_time_constant_s", o.velocity_time_constant_s);
  o.velocity_scale = r.Double(node, "velocity_scale", o.velocity_scale);
  o.velocity_noise_sigma_mps =
      r.NonNegativeDouble(node, "velocity_noise_sigma_mps", o.velocity_noise_sigma_mps);
  if (node["attitude_noise_sigma_deg"]) {
    o.attitude_noise_sigma_rad = r.NonNegativeDouble(node, "attitude_noise_sigma_deg", 0.0) * kDeg;
  }
  if (node["yaw_drift_deg_per_sqrt_s"]) {
    o.yaw_drift_rad_per_sqrt_s = r.NonNegativeDouble(node, "yaw_drift_deg_per_sqrt_s", 0.0) * kDeg;
  }
  o.altitude_noise_sigma_m =
      r.NonNegativeDouble(node, "altitude_noise_sigma_m", o.altitude_noise_sigma_m);
  o.reference_altitude_m = r.Double(node, "reference_altitude_m", o.reference_altitude_m);
  o.max_altitude_m = r.PositiveDouble(node, "max_altitude_m", o.max_altitude_m);
  r.Checked(node, [&] { o.Check(); });
  return o;
}

GroundTruthOptions ParseGroundTruth(const YamlReader& r, const YAML::Node& node) {
  r.CheckMap(node, "ground_truth", {"rate_hz", "T_body_frame"});
  GroundTruthOptions o;
  o.rate_hz = r.PositiveDouble(node, "rate_hz", o.rate_hz);
  o.T_body_frame = r.Pose(node, "T_body_frame", o.T_body_frame);
  r.Checked(node, [&] { o.Check(); });
  return o;
}

}  // namespace

std::vector<std::string> CameraPresetNames() {
  return {"euroc_cam0", "euroc_cam1", "downward_160x120", "front_640x360"};
}

SensorSuite ParseSensors(const YamlReader& r, const YAML::Node& node, int vehicle_index,
                         std::uint64_t scenario_seed) {
  r.CheckMap(node, "sensors", {"cameras", "imu", "sonar", "altimeter", "navdata", "ground_truth"});
  SensorSuite suite;
  if (const YAML::Node cameras = node["cameras"]) {
    if (!cameras.IsSequence()) r.Fail(cameras, "'cameras' must be a list");
    const std::vector<std::string> reserved = {"imu0", "sonar0", "altimeter0", "navdata0",
                                               "state_groundtruth_estimate0"};
    for (const YAML::Node& c : cameras) {
      CameraMount mount = ParseCamera(r, c, vehicle_index, scenario_seed);
      const bool taken = std::any_of(suite.cameras.begin(), suite.cameras.end(),
                                     [&](const CameraMount& m) { return m.name == mount.name; }) ||
                         std::find(reserved.begin(), reserved.end(), mount.name) != reserved.end();
      if (taken || mount.name.empty()) {
        r.Fail(c["name"], fmt::format("camera name '{}' is empty or already used on this vehicle",
                                      mount.name));
      }
      suite.cameras.push_back(std::move(mount));
    }
  }
  if (node["imu"]) suite.imu = ParseImu(r, node["imu"], vehicle_index, scenario_seed);
  if (node["sonar"]) suite.sonar = ParseSonar(r, node["sonar"], vehicle_index, scenario_seed);
  if (node["altimeter"]) {
    suite.altimeter = ParseAltimeter(r, node["altimeter"], vehicle_index, scenario_seed);
  }
  if (node["navdata"]) {
    suite.navdata = ParseNavdata(r, node["navdata"], vehicle_index, scenario_seed);
  }
  if (node["ground_truth"]) suite.ground_truth = ParseGroundTruth(r, node["ground_truth"]);
  return suite;
}

}  // namespace mavis::sim::internal
