#include "mavis/io/kalibr_yaml.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <string>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include "mavis/base/errors.h"
#include "mavis/cameras/camera_factory.h"
#include "mavis/io/internal/rotation_checks.h"
#include "mavis/io/internal/text_file.h"

namespace mavis::io {

namespace {

// yaml-cpp marks are 0-based; a node without a mark (-1) gives line 0, "the whole file".
std::int64_t LineOf(const YAML::Node& node) { return node.Mark().line + 1; }

// Typed access to the nodes of one file; every failure names the file, the line and the key path
// ("cam1.intrinsics").
class YamlFile {
 public:
  explicit YamlFile(const std::filesystem::path& path) : path_(path) {}

  const std::filesystem::path& path() const { return path_; }

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& what) const {
    throw InputError(path_, LineOf(node), what);
  }

  // map[key]; a missing key is reported at `where` (the line of the map's own key, "cam0:").
  YAML::Node Require(const YAML::Node& map, const std::string& key, const std::string& ctx,
                     const YAML::Node& where) const {
    const YAML::Node value = map[key];
    if (!value.IsDefined() || value.IsNull()) {
      Fail(where, fmt::format("{}: missing key '{}'", ctx, key));
    }
    return value;
  }

  double Double(const YAML::Node& node, const std::string& name) const {
    if (!node.IsScalar()) Fail(node, fmt::format("{} must be a number", name));
    double value = 0.0;
    if (!YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
      Fail(node, fmt::format("{}: '{}' is not a finite number", name, node.Scalar()));
    }
    return value;
  }

  int Int(const YAML::Node& node, const std::string& name) const {
    if (!node.IsScalar()) Fail(node, fmt::format("{} must be an integer", name));
    int value = 0;
    if (!YAML::convert<int>::decode(node, value)) {
      Fail(node, fmt::format("{}: '{}' is not an integer", name, node.Scalar()));
    }
    return value;
  }

  std::string String(const YAML::Node& node, const std::string& name) const {
    if (!node.IsScalar()) Fail(node, fmt::format("{} must be a string", name));
    return node.Scalar();
  }

  // A flat list of numbers; `sizes` lists the accepted lengths (empty: any).
  std::vector<double> Doubles(const YAML::Node& node, const std::string& name,
                              std::initializer_list<std::size_t> sizes) const {
    if (!node.IsSequence()) Fail(node, fmt::format("{} must be a list of numbers", name));
    if (sizes.size() > 0 && std::find(sizes.begin(), sizes.end(), node.size()) == sizes.end()) {
      Fail(node,
           fmt::format("{} needs {} values, got {}", name, fmt::join(sizes, " or "), node.size()));
    }
    std::vector<double> values;
    for (std::size_t i = 0; i < node.size(); ++i) {
      values.push_back(Double(node[i], fmt::format("{}[{}]", name, i)));
    }
    return values;
  }

  // A 4x4 rigid transform as 4 nested lists of 4 numbers, last row 0 0 0 1.
  SE3d Transform(const YAML::Node& node, const std::string& name) const {
    if (!node.IsSequence() || node.size() != 4) {
      Fail(node, fmt::format("{} must be a 4x4 matrix (4 lists of 4 numbers)", name));
    }
    Eigen::Matrix4d T;
    for (int r = 0; r < 4; ++r) {
      const YAML::Node row = node[static_cast<std::size_t>(r)];
      if (!row.IsSequence() || row.size() != 4) {
        Fail(row, fmt::format("{} row {} must be a list of 4 numbers", name, r));
      }
      for (int c = 0; c < 4; ++c) {
        T(r, c) = Double(row[static_cast<std::size_t>(c)], fmt::format("{}[{}][{}]", name, r, c));
      }
    }
    if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
      Fail(node, fmt::format("{} last row must be [0, 0, 0, 1]", name));
    }
    try {
      return {internal::RotationFromMatrix(T.topLeftCorner<3, 3>(), path_, LineOf(node)),
              T.topRightCorner<3, 1>()};
    } catch (const InputError& e) {
      Fail(node, fmt::format("{}: {}", name, e.message()));
    }
  }

 private:
  const std::filesystem::path& path_;
};

// Parses the whole file; yaml-cpp's own errors (syntax, conversions) become InputError at their
// mark, so a reader never lets a YAML::Exception escape.
template <typename F>
auto WithYaml(const std::filesystem::path& path, F&& f) {
  const std::string text = internal::ReadWholeFile(path);
  try {
    const YAML::Node root = YAML::Load(text);
    return f(root, YamlFile(path));
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, e.msg.empty() ? "invalid YAML" : e.msg);
  }
}

struct CamchainEntry {
  int index = 0;
  YAML::Node key;
  YAML::Node node;
};

std::vector<CamchainEntry> CamchainEntries(const YAML::Node& root, const YamlFile& file) {
  if (!root.IsMap()) file.Fail(root, "expected a map with keys cam0, cam1, ...");
  std::map<int, CamchainEntry> by_index;
  for (const auto& kv : root) {
    const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
    const bool is_cam =
        name.size() > 3 && name.size() < 6 && name.compare(0, 3, "cam") == 0 &&
        std::all_of(name.begin() + 3, name.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (!is_cam) file.Fail(kv.first, fmt::format("unexpected key '{}' (expected camN)", name));
    const int index = std::stoi(name.substr(3));
    if (by_index.count(index) > 0) file.Fail(kv.first, fmt::format("{} appears twice", name));
    if (!kv.second.IsMap()) file.Fail(kv.first, fmt::format("{} must be a map", name));
    by_index.emplace(index, CamchainEntry{index, kv.first, kv.second});
  }
  if (by_index.empty()) file.Fail(root, "no cameras (expected keys cam0, cam1, ...)");
  std::vector<CamchainEntry> entries;
  for (auto& [index, entry] : by_index) {
    if (index != static_cast<int>(entries.size())) {
      file.Fail(entry.key, fmt::format("cam{} without cam{}: cameras must be numbered from 0",
                                       index, entries.size()));
    }
    entries.push_back(entry);
  }
  return entries;
}

CameraParameters ReadCameraParameters(const YAML::Node& cam, const YAML::Node& key,
                                      const std::string& name, const YamlFile& file) {
  CameraParameters p;
  p.camera_model =
      file.String(file.Require(cam, "camera_model", name, key), name + ".camera_model");
  p.distortion_model =
      file.String(file.Require(cam, "distortion_model", name, key), name + ".distortion_model");
  const bool pinhole = p.camera_model == "pinhole";
  p.intrinsics =
      pinhole ? file.Doubles(file.Require(cam, "intrinsics", name, key), name + ".intrinsics", {4})
              : file.Doubles(file.Require(cam, "intrinsics", name, key), name + ".intrinsics", {});
  const YAML::Node coeffs = file.Require(cam, "distortion_coeffs", name, key);
  const std::string coeffs_name = name + ".distortion_coeffs";
  if (p.distortion_model == "radtan" || p.distortion_model == "equidistant") {
    p.distortion = file.Doubles(coeffs, coeffs_name, {4});
  } else if (p.distortion_model == "none") {
    p.distortion = file.Doubles(coeffs, coeffs_name, {0, 4});
  } else {
    p.distortion = file.Doubles(coeffs, coeffs_name, {});
  }
  const YAML::Node resolution = file.Require(cam, "resolution", name, key);
  if (!resolution.IsSequence() || resolution.size() != 2) {
    file.Fail(resolution, fmt::format("{}.resolution must be [width, height]", name));
  }
  p.width = file.Int(resolution[0], name + ".resolution[0]");
  p.height = file.Int(resolution[1], name + ".resolution[1]");
  if (p.width <= 0 || p.height <= 0) {
    file.Fail(resolution,
              fmt::format("{}.resolution must be positive, got [{}, {}]", name, p.width, p.height));
  }
  return p;
}

}  // namespace

std::vector<CameraCalibration> ReadKalibrCamchain(const std::filesystem::path& path) {
  return WithYaml(path, [&](const YAML::Node& root, const YamlFile& file) {
    const std::vector<CamchainEntry> entries = CamchainEntries(root, file);
    const bool body_is_imu = entries.front().node["T_cam_imu"].IsDefined();
    if (!body_is_imu) {
      spdlog::info("{}: cam0 has no T_cam_imu; taking body = cam0", path.string());
    }
    std::vector<CameraCalibration> cameras;
    for (const CamchainEntry& entry : entries) {
      const std::string name = entry.key.Scalar();
      const YAML::Node& cam = entry.node;
      CameraCalibration calib;
      calib.name = name;
      const CameraParameters parameters = ReadCameraParameters(cam, entry.key, name, file);
      try {
        calib.camera = CreateCamera(parameters);
      } catch (const InvalidOptions& e) {
        file.Fail(entry.key, fmt::format("{}: {}", name, e.what()));
      }
      const YAML::Node T_cam_imu = cam["T_cam_imu"];
      const YAML::Node T_cn_cnm1 = cam["T_cn_cnm1"];
      if (T_cam_imu.IsDefined() && !body_is_imu) {
        file.Fail(T_cam_imu, fmt::format("{} has T_cam_imu but cam0 has none", name));
      }
      if (T_cam_imu.IsDefined()) {
        calib.T_body_cam = file.Transform(T_cam_imu, name + ".T_cam_imu").inverse();
      } else if (entry.index > 0 && T_cn_cnm1.IsDefined()) {
        calib.T_body_cam =
            cameras.back().T_body_cam * file.Transform(T_cn_cnm1, name + ".T_cn_cnm1").inverse();
      } else if (entry.index > 0) {
        file.Fail(entry.key, fmt::format("{}: missing key 'T_cam_imu' or 'T_cn_cnm1'", name));
      }
      if (const YAML::Node shift = cam["timeshift_cam_imu"]; shift.IsDefined()) {
        calib.time_offset_s = file.Double(shift, name + ".timeshift_cam_imu");
      } else {
        calib.time_offset_s = 0.0;
      }
      cameras.push_back(std::move(calib));
    }
    return cameras;
  });
}

ImuCalibration ReadKalibrImu(const std::filesystem::path& path) {
  return WithYaml(path, [&](const YAML::Node& root, const YamlFile& file) {
    if (!root.IsMap()) file.Fail(root, "expected a map with key imu0 (or the IMU keys)");
    ImuCalibration imu;
    // YAML::Node's operator= writes through to the node it refers to (it would overwrite the
    // root here), so the IMU map is picked by construction, never by assignment.
    const bool flat = root["accelerometer_noise_density"].IsDefined();
    if (!flat && (root.size() != 1 || !root.begin()->first.IsScalar() ||
                  root.begin()->first.Scalar().compare(0, 3, "imu") != 0)) {
      file.Fail(root, "expected one key imu0 (or the IMU keys at top level)");
    }
    const YAML::Node where = flat ? root : root.begin()->first;
    const YAML::Node node = flat ? root : root.begin()->second;
    const std::string name = flat ? "imu0" : where.Scalar();
    if (!node.IsMap()) file.Fail(where, fmt::format("{} must be a map", name));
    imu.name = name;
    auto positive = [&](const char* key) {
      const YAML::Node value = file.Require(node, key, name, where);
      const double v = file.Double(value, name + "." + key);
      if (!(v > 0.0)) file.Fail(value, fmt::format("{}.{} must be > 0, got {}", name, key, v));
      return v;
    };
    imu.noise.accel_noise_density = positive("accelerometer_noise_density");
    imu.noise.accel_random_walk = positive("accelerometer_random_walk");
    imu.noise.gyro_noise_density = positive("gyroscope_noise_density");
    imu.noise.gyro_random_walk = positive("gyroscope_random_walk");
    imu.rate_hz = positive("update_rate");
    if (const YAML::Node T_i_b = node["T_i_b"]; T_i_b.IsDefined()) {
      imu.T_body_imu = file.Transform(T_i_b, name + ".T_i_b").inverse();
    }
    return imu;
  });
}

RigCalibration ReadKalibrRig(const std::filesystem::path& camchain,
                             const std::filesystem::path& imu_yaml) {
  RigCalibration rig;
  rig.cameras = ReadKalibrCamchain(camchain);
  if (!imu_yaml.empty()) rig.imu = ReadKalibrImu(imu_yaml);
  return rig;
}

namespace {

void AppendMatrix(const std::string& key, const Eigen::Matrix4d& T, std::string* out) {
  auto it = std::back_inserter(*out);
  fmt::format_to(it, "  {}:\n", key);
  for (int r = 0; r < 4; ++r) {
    fmt::format_to(it, "  - [{}, {}, {}, {}]\n", T(r, 0), T(r, 1), T(r, 2), T(r, 3));
  }
}

const char* KalibrDistortionName(const std::string& model_name) {
  if (model_name == "pinhole-radtan") return "radtan";
  if (model_name == "pinhole-equi") return "equidistant";
  return "none";
}

}  // namespace

void WriteKalibrCamchain(const std::filesystem::path& path,
                         const std::vector<CameraCalibration>& cameras) {
  std::string out;
  auto it = std::back_inserter(out);
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const CameraCalibration& cam = cameras[i];
    MAVIS_CHECK(cam.camera != nullptr, "camera {} has no model", cam.name);
    const CameraParameters p = cam.camera->parameters();
    fmt::format_to(it, "cam{}:\n", i);
    AppendMatrix("T_cam_imu", cam.T_body_cam.inverse().matrix(), &out);
    if (i > 0) {
      AppendMatrix("T_cn_cnm1", (cam.T_body_cam.inverse() * cameras[i - 1].T_body_cam).matrix(),
                   &out);
    }
    fmt::format_to(it, "  camera_model: pinhole\n");
    fmt::format_to(it, "  distortion_coeffs: [{}]\n", fmt::join(p.distortion, ", "));
    fmt::format_to(it, "  distortion_model: {}\n", KalibrDistortionName(cam.camera->model_name()));
    fmt::format_to(it, "  intrinsics: [{}]\n", fmt::join(p.intrinsics, ", "));
    fmt::format_to(it, "  resolution: [{}, {}]\n", p.width, p.height);
    fmt::format_to(it, "  rostopic: /{}/image_raw\n", cam.name);
    fmt::format_to(it, "  timeshift_cam_imu: {}\n", cam.time_offset_s);
  }
  internal::WriteWholeFile(path, out);
}

void WriteKalibrImu(const std::filesystem::path& path, const ImuCalibration& imu) {
  std::string out;
  auto it = std::back_inserter(out);
  fmt::format_to(it, "imu0:\n");
  AppendMatrix("T_i_b", imu.T_body_imu.inverse().matrix(), &out);
  fmt::format_to(it, "  accelerometer_noise_density: {}\n", imu.noise.accel_noise_density);
  fmt::format_to(it, "  accelerometer_random_walk: {}\n", imu.noise.accel_random_walk);
  fmt::format_to(it, "  gyroscope_noise_density: {}\n", imu.noise.gyro_noise_density);
  fmt::format_to(it, "  gyroscope_random_walk: {}\n", imu.noise.gyro_random_walk);
  fmt::format_to(it, "  model: calibrated\n");
  fmt::format_to(it, "  rostopic: /{}\n", imu.name);
  fmt::format_to(it, "  time_offset: 0.0\n");
  fmt::format_to(it, "  update_rate: {}\n", imu.rate_hz);
  internal::WriteWholeFile(path, out);
}

}  // namespace mavis::io
