#include "mavis/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mavis/base/errors.h"
#include "mavis/sim/internal/scenario_yaml_parts.h"
#include "mavis/sim/scene_builder.h"
#include "mavis/sim/scene_yaml.h"

namespace mavis::sim {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

std::uint64_t Mix(std::uint64_t x) {
  std::uint64_t z = x + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t Fnv1a64(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace

std::uint64_t ScenarioSensorSeed(std::uint64_t scenario_seed, int vehicle_index,
                                 std::string_view sensor_name, std::uint64_t own_seed) {
  MAVIS_CHECK(vehicle_index >= 0, "vehicle index {}", vehicle_index);
  const std::uint64_t h = Fnv1a64(sensor_name);
  return Mix(Mix(Mix(Mix(scenario_seed) ^ static_cast<std::uint64_t>(vehicle_index)) ^ h) ^
             own_seed);
}

void SceneSource::Check() const {
  if (generator.empty() == file.empty()) {
    throw InvalidOptions("invalid option: a scene needs exactly one of generator and file");
  }
  if (!generator.empty()) {
    const std::vector<std::string> names = BuiltinSceneNames();
    if (std::find(names.begin(), names.end(), generator) == names.end()) {
      throw InvalidOptions(fmt::format("invalid option: unknown scene generator '{}'; known: {}",
                                       generator, fmt::join(names, ", ")));
    }
    generator_options.Check();
  }
}

void Scenario::Check() const {
  MAVIS_CHECK_OPTION_GT(duration_ns, 0);
  scene.Check();
  world.Check();
}

Scene BuildScenarioScene(const Scenario& scenario) {
  scenario.scene.Check();
  Scene scene = !scenario.scene.file.empty()
                    ? LoadSceneYaml(scenario.scene.file)
                    : MakeBuiltinScene(scenario.scene.generator, scenario.scene.generator_options);
  if (scenario.scene.markers.empty()) return scene;
  SceneBuilder b(std::move(scene));
  for (const MarkerPlacement& m : scenario.scene.markers) AddAprilTagPlate(&b, m);
  return std::move(b).Build();
}

namespace internal {

void YamlReader::Fail(const YAML::Node& node, const std::string& message) const {
  throw InputError(path_, node.IsDefined() ? node.Mark().line + 1 : 0, message);
}

void YamlReader::CheckMap(const YAML::Node& node, const std::string& what,
                          const std::vector<std::string>& known) const {
  if (!node.IsMap()) Fail(node, fmt::format("{} must be a map", what));
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      Fail(entry.first,
           fmt::format("unknown key '{}' in {}; known: {}", key, what, fmt::join(known, ", ")));
    }
  }
}

YAML::Node YamlReader::Required(const YAML::Node& map, const std::string& key,
                                const std::string& what) const {
  const YAML::Node node = map[key];
  if (!node) Fail(map, fmt::format("{} needs '{}'", what, key));
  return node;
}

template <typename T>
T YamlReader::As(const YAML::Node& node, const std::string& key, const char* type) const {
  if (!node.IsScalar()) Fail(node, fmt::format("'{}' must be {}", key, type));
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    Fail(node, fmt::format("'{}' must be {}, got '{}'", key, type, node.Scalar()));
  }
}

std::string YamlReader::String(const YAML::Node& map, const std::string& key,
                               const std::string& fallback) const {
  return map[key] ? As<std::string>(map[key], key, "a string") : fallback;
}

std::string YamlReader::RequiredString(const YAML::Node& map, const std::string& key,
                                       const std::string& what) const {
  return As<std::string>(Required(map, key, what), key, "a string");
}

double YamlReader::Double(const YAML::Node& map, const std::string& key, double fallback) const {
  if (!map[key]) return fallback;
  const double v = As<double>(map[key], key, "a number");
  if (!std::isfinite(v)) Fail(map[key], fmt::format("'{}' must be finite", key));
  return v;
}

double YamlReader::PositiveDouble(const YAML::Node& map, const std::string& key,
                                  double fallback) const {
  const double v = Double(map, key, fallback);
  if (!(v > 0.0)) Fail(map[key] ? map[key] : map, fmt::format("'{}' must be > 0, got {}", key, v));
  return v;
}

double YamlReader::NonNegativeDouble(const YAML::Node& map, const std::string& key,
                                     double fallback) const {
  const double v = Double(map, key, fallback);
  if (!(v >= 0.0)) {
    Fail(map[key] ? map[key] : map, fmt::format("'{}' must be >= 0, got {}", key, v));
  }
  return v;
}

double YamlReader::Radians(const YAML::Node& map, const std::string& key,
                           double fallback_rad) const {
  return map[key] ? Double(map, key, 0.0) * kRadPerDeg : fallback_rad;
}

int YamlReader::Int(const YAML::Node& map, const std::string& key, int fallback) const {
  return map[key] ? As<int>(map[key], key, "an integer") : fallback;
}

std::uint64_t YamlReader::Seed(const YAML::Node& map, const std::string& key,
                               std::uint64_t fallback) const {
  if (!map[key]) return fallback;
  // yaml-cpp reads "-1" as a huge unsigned number; a seed is written as a plain non-negative one.
  const YAML::Node node = map[key];
  if (node.IsScalar() && !node.Scalar().empty() && node.Scalar().front() == '-') {
    Fail(node, fmt::format("'{}' must be a non-negative integer, got '{}'", key, node.Scalar()));
  }
  return As<std::uint64_t>(node, key, "a non-negative integer");
}

bool YamlReader::Bool(const YAML::Node& map, const std::string& key, bool fallback) const {
  return map[key] ? As<bool>(map[key], key, "true or false") : fallback;
}

std::vector<double> YamlReader::Numbers(const YAML::Node& node, const std::string& key) const {
  if (!node.IsSequence()) Fail(node, fmt::format("'{}' must be a list of numbers", key));
  std::vector<double> v;
  for (const YAML::Node& x : node) {
    v.push_back(As<double>(x, key, "a list of numbers"));
    if (!std::isfinite(v.back())) Fail(x, fmt::format("'{}' must hold finite numbers", key));
  }
  return v;
}

Eigen::VectorXd YamlReader::Vector(const YAML::Node& map, const std::string& key, int size,
                                   const Eigen::VectorXd& fallback) const {
  const YAML::Node node = map[key];
  if (!node) return fallback;
  if (!node.IsSequence() || static_cast<int>(node.size()) != size) {
    Fail(node, fmt::format("'{}' must be a list of {} numbers", key, size));
  }
  const std::vector<double> v = Numbers(node, key);
  return Eigen::Map<const Eigen::VectorXd>(v.data(), size);
}

SE3d YamlReader::Pose(const YAML::Node& map, const std::string& key, const SE3d& fallback) const {
  const YAML::Node node = map[key];
  if (!node) return fallback;
  CheckMap(node, fmt::format("'{}'", key), {"position", "rotation_rpy_deg", "matrix"});
  if (node["matrix"]) {
    if (node["position"] || node["rotation_rpy_deg"]) {
      Fail(node,
           fmt::format("'{}' takes either 'matrix' or 'position' and 'rotation_rpy_deg'", key));
    }
    const Eigen::VectorXd m = Vector(node, "matrix", 16, Eigen::VectorXd());
    Eigen::Matrix4d T;
    for (int i = 0; i < 4; ++i) T.row(i) = m.segment<4>(4 * i).transpose();
    if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
      Fail(node["matrix"], fmt::format("'{}.matrix' must end in the row 0 0 0 1", key));
    }
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
    if (orthogonality > 1e-4 || R.determinant() < 0.0) {
      Fail(node["matrix"],
           fmt::format("'{}.matrix' is not a rigid transform (|R^T R - I| = {:.2g}, det {:.4f})",
                       key, orthogonality, R.determinant()));
    }
    // Calibration files print about 12 digits; FromMatrix re-orthonormalises.
    return SE3d::FromMatrix(T);
  }
  const Eigen::Vector3d p = Vector3(node, "position", Eigen::Vector3d::Zero());
  const Eigen::Vector3d rpy =
      Vector3(node, "rotation_rpy_deg", Eigen::Vector3d::Zero()) * kRadPerDeg;
  return PoseFromRpy(p, rpy.x(), rpy.y(), rpy.z());
}

std::filesystem::path YamlReader::File(const YAML::Node& map, const std::string& key,
                                       const std::string& what) const {
  const std::filesystem::path file = RequiredString(map, key, what);
  return file.is_absolute() ? file : path_.parent_path() / file;
}

}  // namespace internal
}  // namespace mavis::sim
