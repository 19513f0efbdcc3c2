#include "mavis/io/euroc_sensor_yaml.h"

#include <charconv>
#include <cmath>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "mavis/base/errors.h"
#include "mavis/cameras/camera_factory.h"
#include "mavis/io/euroc_csv.h"

namespace mavis::io {

namespace {

namespace fs = std::filesystem;

// Kalibr writes T_BS with ~12 digits, so |R^T R - I| is ~1e-11 on real files; 1e-6 still
// tolerates 7-digit hand-edited matrices and rejects anything that is not a rotation.
constexpr double kOrthonormalTolerance = 1e-6;

std::int64_t LineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

// Blanks the leading directives ("%YAML:1.0") that yaml-cpp rejects, keeping every line break.
std::string StripDirectives(std::string text) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::size_t first = text.find_first_not_of(" \t\r", pos);
    if (first < end && text[first] == '%') {
      text.replace(pos, end - pos, "");
      end = pos;
    } else if (first < end && text[first] != '#') {
      break;  // directives come before the content
    }
    pos = end + 1;
  }
  return text;
}

// Reports an InputError (or a yaml-cpp error) thrown by f to the log; false when f failed.
template <typename F>
bool Try(const fs::path& path, IssueLog& log, F&& f) {
  try {
    f();
    return true;
  } catch (const InputError& error) {
    log.Error(error);
  } catch (const YAML::Exception& error) {
    log.Error(path, error.mark.line >= 0 ? error.mark.line + 1 : 0, error.msg);
  }
  return false;
}

YAML::Node Require(const YAML::Node& map, const char* key, const fs::path& path) {
  const YAML::Node node = map[key];
  if (!node) throw InputError(path, 0, fmt::format("missing key '{}'", key));
  return node;
}

std::string ScalarOf(const YAML::Node& node, const std::string& what, const fs::path& path) {
  if (!node.IsScalar()) {
    throw InputError(path, LineOf(node), fmt::format("{}: expected a single value", what));
  }
  return node.Scalar();
}

double NumberOf(const YAML::Node& node, const std::string& what, const fs::path& path) {
  const std::string s = ScalarOf(node, what, path);
  const char* begin = s.data();
  const char* end = s.data() + s.size();
  if (begin != end && *begin == '+') ++begin;
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (s.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) {
    throw InputError(path, LineOf(node), fmt::format("{}: '{}' is not a finite number", what, s));
  }
  return value;
}

std::vector<double> NumbersOf(const YAML::Node& node, const std::string& what, std::size_t expected,
                              const fs::path& path) {
  if (!node.IsSequence()) {
    throw InputError(path, LineOf(node), fmt::format("{}: expected a list [a, b, ...]", what));
  }
  if (expected > 0 && node.size() != expected) {
    throw InputError(path, LineOf(node),
                     fmt::format("{}: expected {} values, got {}", what, expected, node.size()));
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    values.push_back(NumberOf(node[i], fmt::format("{}[{}]", what, i), path));
  }
  return values;
}

double PositiveOf(const YAML::Node& node, const std::string& what, const fs::path& path) {
  const double value = NumberOf(node, what, path);
  if (value <= 0.0) {
    throw InputError(path, LineOf(node), fmt::format("{}: {} must be > 0", what, value));
  }
  return value;
}

SE3d ReadTbs(const YAML::Node& root, const fs::path& path) {
  const YAML::Node tbs = Require(root, "T_BS", path);
  if (!tbs.IsMap()) {
    throw InputError(path, LineOf(tbs), "T_BS: expected a map with rows, cols and data");
  }
  for (const char* key : {"rows", "cols"}) {
    const YAML::Node n = Require(tbs, key, path);
    if (NumberOf(n, fmt::format("T_BS.{}", key), path) != 4.0) {
      throw InputError(path, LineOf(n), fmt::format("T_BS.{} must be 4", key));
    }
  }
  const YAML::Node data = Require(tbs, "data", path);
  const std::vector<double> v = NumbersOf(data, "T_BS.data", 16, path);
  const Eigen::Matrix4d T =
      Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
  const std::int64_t line = LineOf(data);
  if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    throw InputError(path, line, "T_BS: the last row must be 0 0 0 1");
  }
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (error > kOrthonormalTolerance) {
    throw InputError(path, line,
                     fmt::format("T_BS: the rotation part is not orthonormal (max |R^T R - I| = "
                                 "{:.3g}, tolerance {:g})",
                                 error, kOrthonormalTolerance));
  }
  if (R.determinant() < 0.0) {
    throw InputError(path, line, "T_BS: the rotation part has determinant -1 (a reflection)");
  }
  return SE3d(SO3d::FromMatrix(R), T.topRightCorner<3, 1>());
}

// EuRoC spells Kalibr's "radtan" as "radial-tangential".
std::string KalibrDistortionName(const std::string& euroc_name) {
  if (euroc_name == "radial-tangential") return "radtan";
  if (euroc_name == "equi") return "equidistant";
  return euroc_name;
}

void ReadCamera(const YAML::Node& root, const fs::path& path, IssueLog& log, EurocSensorYaml& out) {
  CameraParameters params;
  std::int64_t model_line = 0;
  std::int64_t distortion_line = 0;
  std::int64_t intrinsics_line = 0;
  std::int64_t resolution_line = 0;
  bool ok = true;
  ok &= Try(path, log, [&] {
    const YAML::Node n = Require(root, "resolution", path);
    resolution_line = LineOf(n);
    const std::vector<double> wh = NumbersOf(n, "resolution", 2, path);
    for (const double x : wh) {
      if (x < 1.0 || x > 1e5 || x != std::floor(x)) {
        throw InputError(path, resolution_line,
                         fmt::format("resolution: {} is not a width or height in pixels", x));
      }
    }
    params.width = static_cast<int>(wh[0]);
    params.height = static_cast<int>(wh[1]);
  });
  ok &= Try(path, log, [&] {
    const YAML::Node n = Require(root, "camera_model", path);
    model_line = LineOf(n);
    params.camera_model = ScalarOf(n, "camera_model", path);
  });
  ok &= Try(path, log, [&] {
    const YAML::Node n = Require(root, "intrinsics", path);
    intrinsics_line = LineOf(n);
    params.intrinsics = NumbersOf(n, "intrinsics (fu fv cu cv)", 4, path);
    if (params.intrinsics[0] <= 0.0 || params.intrinsics[1] <= 0.0) {
      throw InputError(path, intrinsics_line, "intrinsics: focal lengths fu, fv must be > 0");
    }
  });
  ok &= Try(path, log, [&] {
    const YAML::Node n = Require(root, "distortion_model", path);
    distortion_line = LineOf(n);
    params.distortion_model = KalibrDistortionName(ScalarOf(n, "distortion_model", path));
  });
  ok &= Try(path, log, [&] {
    const YAML::Node n = Require(root, "distortion_coefficients", path);
    params.distortion = NumbersOf(n, "distortion_coefficients", 0, path);
  });
  ok &= Try(path, log,
            [&] { out.rate_hz = PositiveOf(Require(root, "rate_hz", path), "rate_hz", path); });
  out.camera.name = out.name;
  out.camera.T_body_cam = out.T_body_sensor;
  out.camera.rate_hz = out.rate_hz;
  if (!ok) return;
  try {
    out.camera.camera = CreateCamera(params);
  } catch (const UserError& error) {
    // Point at the key the factory complains about; the model names are the usual culprit.
    const std::string what = error.what();
    std::int64_t line = model_line;
    if (what.find("distortion") != std::string::npos) line = distortion_line;
    if (what.find("intrinsic") != std::string::npos) line = intrinsics_line;
    if (what.find("width") != std::string::npos || what.find("height") != std::string::npos) {
      line = resolution_line;
    }
    log.Error(path, line,
              fmt::format("cannot make a camera of camera_model '{}', distortion_model '{}': {}",
                          params.camera_model, params.distortion_model, what));
  }
}

void ReadImu(const YAML::Node& root, const fs::path& path, IssueLog& log, EurocSensorYaml& out) {
  out.imu.name = out.name;
  out.imu.T_body_imu = out.T_body_sensor;
  Try(path, log,
      [&] { out.rate_hz = PositiveOf(Require(root, "rate_hz", path), "rate_hz", path); });
  out.imu.rate_hz = out.rate_hz;
  const std::pair<const char*, double*> noise[] = {
      {"gyroscope_noise_density", &out.imu.noise.gyro_noise_density},
      {"gyroscope_random_walk", &out.imu.noise.gyro_random_walk},
      {"accelerometer_noise_density", &out.imu.noise.accel_noise_density},
      {"accelerometer_random_walk", &out.imu.noise.accel_random_walk}};
  for (const auto& [key, value] : noise) {
    Try(path, log, [&] {
      const YAML::Node n = Require(root, key, path);
      const double x = NumberOf(n, key, path);
      if (x < 0.0) throw InputError(path, LineOf(n), fmt::format("{}: {} must be >= 0", key, x));
      *value = x;
    });
  }
}

void ReadDepthScale(const YAML::Node& root, const fs::path& path, IssueLog& log,
                    EurocSensorYaml& out) {
  // Required: a depth PNG without its scale could be millimetres or anything else.
  Try(path, log, [&] {
    out.depth_scale = PositiveOf(Require(root, "depth_scale", path), "depth_scale", path);
  });
}

EurocSensorKind KindFromSensorType(const std::string& sensor_type, const std::string& name) {
  if (sensor_type == "camera") return EurocSensorKind::kCamera;
  if (sensor_type == "imu") return EurocSensorKind::kImu;
  if (sensor_type == "position") return EurocSensorKind::kPosition;
  if (sensor_type == "visual-inertial") return EurocSensorKind::kGroundTruth;
  if (sensor_type == "range") return EurocSensorKind::kRange;
  if (sensor_type == "altimeter") return EurocSensorKind::kAltitude;
  if (sensor_type == "navdata") return EurocSensorKind::kNavdata;
  if (sensor_type == "depth") return EurocSensorKind::kDepth;
  return EurocSensorKindFromName(name);
}

}  // namespace

const char* EurocSensorKindName(EurocSensorKind kind) {
  switch (kind) {
    case EurocSensorKind::kCamera:
      return "camera";
    case EurocSensorKind::kImu:
      return "imu";
    case EurocSensorKind::kPosition:
      return "position";
    case EurocSensorKind::kGroundTruth:
      return "ground truth";
    case EurocSensorKind::kRange:
      return "range";
    case EurocSensorKind::kAltitude:
      return "altitude";
    case EurocSensorKind::kNavdata:
      return "navdata";
    case EurocSensorKind::kDepth:
      return "depth";
    case EurocSensorKind::kOther:
      break;
  }
  return "other";
}

EurocSensorKind EurocSensorKindFromName(const std::string& folder_name) {
  auto starts_with = [&](const char* prefix) { return folder_name.rfind(prefix, 0) == 0; };
  constexpr std::string_view kDepthSuffix = "_depth";
  if (folder_name.size() > kDepthSuffix.size() &&
      std::string_view(folder_name).substr(folder_name.size() - kDepthSuffix.size()) ==
          kDepthSuffix) {
    return EurocSensorKind::kDepth;
  }
  if (starts_with("cam")) return EurocSensorKind::kCamera;
  if (starts_with("imu")) return EurocSensorKind::kImu;
  if (starts_with("leica")) return EurocSensorKind::kPosition;
  if (starts_with("state_groundtruth_estimate")) return EurocSensorKind::kGroundTruth;
  if (starts_with("sonar")) return EurocSensorKind::kRange;
  if (starts_with("altimeter")) return EurocSensorKind::kAltitude;
  if (starts_with("navdata")) return EurocSensorKind::kNavdata;
  return EurocSensorKind::kOther;
}

EurocSensorYaml ReadEurocSensorYaml(const fs::path& yaml, const std::string& name, IssueLog& log) {
  std::string text;
  try {
    text = ReadEurocTextFile(yaml);
  } catch (const InputError& error) {
    log.Error(error);
    EurocSensorYaml out;
    out.name = name;
    out.kind = EurocSensorKindFromName(name);
    return out;
  }
  return ParseEurocSensorYaml(text, yaml, name, log);
}

EurocSensorYaml ParseEurocSensorYaml(const std::string& text, const fs::path& yaml,
                                     const std::string& name, IssueLog& log) {
  EurocSensorYaml out;
  out.name = name;
  out.kind = EurocSensorKindFromName(name);
  YAML::Node loaded;
  const bool parsed = Try(yaml, log, [&] {
    loaded = YAML::Load(StripDirectives(text));
    if (!loaded.IsMap()) throw InputError(yaml, 1, "expected a map of keys (sensor_type: ...)");
  });
  if (!parsed) return out;
  // Const access: yaml-cpp's non-const operator[] would add the keys it looks up.
  const YAML::Node& root = loaded;
  Try(yaml, log, [&] {
    if (const YAML::Node n = root["sensor_type"])
      out.sensor_type = ScalarOf(n, "sensor_type", yaml);
    if (const YAML::Node n = root["comment"]) out.comment = ScalarOf(n, "comment", yaml);
  });
  out.kind = KindFromSensorType(out.sensor_type, name);
  const bool has_tbs = static_cast<bool>(root["T_BS"]);
  if (has_tbs || out.kind != EurocSensorKind::kOther) {
    Try(yaml, log, [&] { out.T_body_sensor = ReadTbs(root, yaml); });
  }
  switch (out.kind) {
    case EurocSensorKind::kCamera:
      ReadCamera(root, yaml, log, out);
      break;
    case EurocSensorKind::kImu:
      ReadImu(root, yaml, log, out);
      break;
    case EurocSensorKind::kDepth:
      ReadCamera(root, yaml, log, out);
      ReadDepthScale(root, yaml, log, out);
      break;
    case EurocSensorKind::kPosition:
    case EurocSensorKind::kGroundTruth:
    case EurocSensorKind::kRange:
    case EurocSensorKind::kAltitude:
    case EurocSensorKind::kNavdata:
    case EurocSensorKind::kOther:
      if (root["rate_hz"]) {
        Try(yaml, log, [&] { out.rate_hz = PositiveOf(root["rate_hz"], "rate_hz", yaml); });
      }
      break;
  }
  return out;
}

EurocSensorYaml ReadEurocSensorYaml(const fs::path& yaml, const std::string& name) {
  IssueLog log;
  return ReadEurocSensorYaml(yaml, name, log);
}

CameraCalibration ReadEurocCameraYaml(const fs::path& yaml, const std::string& name) {
  EurocSensorYaml sensor = ReadEurocSensorYaml(yaml, name);
  if (sensor.kind != EurocSensorKind::kCamera) {
    throw InputError(yaml, 0, fmt::format("sensor_type '{}' is not a camera", sensor.sensor_type));
  }
  return sensor.camera;
}

ImuCalibration ReadEurocImuYaml(const fs::path& yaml, const std::string& name) {
  EurocSensorYaml sensor = ReadEurocSensorYaml(yaml, name);
  if (sensor.kind != EurocSensorKind::kImu) {
    throw InputError(yaml, 0, fmt::format("sensor_type '{}' is not an imu", sensor.sensor_type));
  }
  return sensor.imu;
}

}  // namespace mavis::io
