#include "mavis/io/euroc_writer.h"

#include <fstream>
#include <system_error>
#include <variant>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>
#include <opencv2/imgcodecs.hpp>

#include "mavis/base/errors.h"

namespace mavis::io {

namespace {

namespace fs = std::filesystem;

constexpr const char* kCameraHeader = "#timestamp [ns],filename";
constexpr const char* kImuHeader =
    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
    "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]";
constexpr const char* kPositionHeader = "#timestamp [ns], p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m]";
constexpr const char* kGroundTruthHeader =
    "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
    "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], "
    "b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], "
    "b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]";

void CreateFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, 0, fmt::format("cannot create folder: {}", ec.message()));
}

std::string Quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

std::string NumberList(const std::vector<double>& values) {
  return fmt::format("[{}]", fmt::join(values, ", "));
}

std::string YamlHeader(const std::string& sensor_type, const std::string& comment,
                       const SE3d& T_body_sensor) {
  const Eigen::Matrix4d T = T_body_sensor.matrix();
  std::string rows;
  for (int r = 0; r < 4; ++r) {
    rows += fmt::format("{}{}, {}, {}, {}{}", r == 0 ? "" : "         ", T(r, 0), T(r, 1), T(r, 2),
                        T(r, 3), r == 3 ? "]" : ",\n");
  }
  return fmt::format(
      "%YAML:1.0\n"
      "# General sensor definitions.\n"
      "sensor_type: {}\n"
      "comment: {}\n"
      "\n"
      "# Sensor extrinsics wrt. the body-frame.\n"
      "T_BS:\n"
      "  cols: 4\n"
      "  rows: 4\n"
      "  data: [{}\n",
      sensor_type, Quoted(comment), rows);
}

// Kalibr's "radtan" is EuRoC's "radial-tangential".
std::string EurocDistortionName(const std::string& name) {
  return name == "radtan" ? "radial-tangential" : name;
}

std::string CameraYaml(const CameraCalibration& calibration) {
  MAVIS_CHECK(calibration.camera != nullptr, "camera {} has no camera model", calibration.name);
  const CameraParameters p = calibration.camera->parameters();
  return YamlHeader("camera", "written by mavis", calibration.T_body_cam) +
         fmt::format(
             "\n# Camera specific definitions.\n"
             "rate_hz: {}\n"
             "resolution: [{}, {}]\n"
             "camera_model: {}\n"
             "intrinsics: {} #fu, fv, cu, cv\n"
             "distortion_model: {}\n"
             "distortion_coefficients: {}\n",
             calibration.rate_hz, p.width, p.height, p.camera_model, NumberList(p.intrinsics),
             EurocDistortionName(p.distortion_model), NumberList(p.distortion));
}

std::string ImuYaml(const ImuCalibration& calibration) {
  return YamlHeader("imu", "written by mavis", calibration.T_body_imu) +
         fmt::format(
             "rate_hz: {}\n"
             "\n"
             "# inertial sensor noise model parameters (static)\n"
             "gyroscope_noise_density: {}     # [ rad / s / sqrt(Hz) ]\n"
             "gyroscope_random_walk: {}       # [ rad / s^2 / sqrt(Hz) ]\n"
             "accelerometer_noise_density: {}  # [ m / s^2 / sqrt(Hz) ]\n"
             "accelerometer_random_walk: {}    # [ m / s^3 / sqrt(Hz) ]\n",
             calibration.rate_hz, calibration.noise.gyro_noise_density,
             calibration.noise.gyro_random_walk, calibration.noise.accel_noise_density,
             calibration.noise.accel_random_walk);
}

std::string OtherYaml(const std::string& sensor_type, const SE3d& T_body_sensor, double rate_hz) {
  std::string yaml = YamlHeader(sensor_type, "written by mavis", T_body_sensor);
  if (rate_hz > 0.0) yaml += fmt::format("rate_hz: {}\n", rate_hz);
  return yaml;
}

}  // namespace

struct EurocWriter::Sensor {
  std::string name;
  EurocSensorKind kind = EurocSensorKind::kOther;
  fs::path dir;
  fs::path csv_path;
  std::ofstream csv;
  int camera_index = -1;
  bool any = false;
  Timestamp last_t_ns = 0;
};

EurocWriter::EurocWriter(const fs::path& root, const EurocWriterOptions& options)
    : mav0_dir_(root / "mav0"), options_(options) {
  options_.Check();
  CreateFolder(mav0_dir_);
}

EurocWriter::~EurocWriter() {
  try {
    Close();
  } catch (const std::exception& e) {
    spdlog::error("EurocWriter: {}", e.what());
  }
}

EurocWriter::Sensor& EurocWriter::AddSensor(const std::string& name, EurocSensorKind kind,
                                            const std::string& yaml,
                                            const std::string& csv_header) {
  MAVIS_CHECK(!name.empty() && name.find('/') == std::string::npos, "bad sensor name '{}'", name);
  for (const auto& s : sensors_) MAVIS_CHECK(s->name != name, "sensor {} added twice", name);
  auto sensor = std::make_unique<Sensor>();
  sensor->name = name;
  sensor->kind = kind;
  sensor->dir = mav0_dir_ / name;
  sensor->csv_path = sensor->dir / "data.csv";
  std::error_code ec;
  if (!options_.overwrite && fs::exists(sensor->csv_path, ec)) {
    throw InputError(sensor->csv_path, 0, "already exists (the writer does not overwrite)");
  }
  CreateFolder(sensor->dir);
  if (kind == EurocSensorKind::kCamera) CreateFolder(sensor->dir / "data");
  {
    const fs::path yaml_path = sensor->dir / "sensor.yaml";
    std::ofstream out(yaml_path, std::ios::binary | std::ios::trunc);
    out << yaml;
    out.close();
    if (!out) throw InputError(yaml_path, 0, "cannot write file");
  }
  sensor->csv.open(sensor->csv_path, std::ios::binary | std::ios::trunc);
  if (!sensor->csv) throw InputError(sensor->csv_path, 0, "cannot write file");
  sensor->csv << csv_header << '\n';
  sensors_.push_back(std::move(sensor));
  return *sensors_.back();
}

void EurocWriter::AddCamera(const CameraCalibration& calibration, int camera_index) {
  MAVIS_CHECK(camera_index >= 0 && !cameras_by_index_.contains(camera_index),
              "camera index {} negative or used twice", camera_index);
  Sensor& s =
      AddSensor(calibration.name, EurocSensorKind::kCamera, CameraYaml(calibration), kCameraHeader);
  s.camera_index = camera_index;
  cameras_by_index_[camera_index] = &s;
}

void EurocWriter::AddImu(const ImuCalibration& calibration) {
  AddSensor(calibration.name, EurocSensorKind::kImu, ImuYaml(calibration), kImuHeader);
}

void EurocWriter::AddGroundTruth(const std::string& name, const SE3d& T_body_sensor,
                                 double rate_hz) {
  AddSensor(name, EurocSensorKind::kGroundTruth,
            OtherYaml("visual-inertial", T_body_sensor, rate_hz), kGroundTruthHeader);
}

void EurocWriter::AddPositionSensor(const std::string& name, const SE3d& T_body_sensor,
                                    double rate_hz) {
  AddSensor(name, EurocSensorKind::kPosition, OtherYaml("position", T_body_sensor, rate_hz),
            kPositionHeader);
}

EurocWriter::Sensor& EurocWriter::Find(const std::string& name) {
  for (const auto& s : sensors_) {
    if (s->name == name) return *s;
  }
  MAVIS_CHECK(false, "no sensor {} added to the writer", name);
  return *sensors_.front();  // unreachable
}

EurocWriter::Sensor& EurocWriter::FindSingle(EurocSensorKind kind) {
  Sensor* found = nullptr;
  for (const auto& s : sensors_) {
    if (s->kind != kind) continue;
    MAVIS_CHECK(found == nullptr, "several {} streams: name the stream", EurocSensorKindName(kind));
    found = s.get();
  }
  MAVIS_CHECK(found != nullptr, "no {} stream added to the writer", EurocSensorKindName(kind));
  return *found;
}

bool EurocWriter::Write(const Measurement& m) {
  if (const auto* frame = std::get_if<ImageFrame>(&m)) {
    const auto it = cameras_by_index_.find(frame->camera_index);
    MAVIS_CHECK(it != cameras_by_index_.end(), "no camera added with index {}",
                frame->camera_index);
    Append(*it->second, m);
    return true;
  }
  if (std::holds_alternative<ImuSample>(m)) {
    Append(FindSingle(EurocSensorKind::kImu), m);
    return true;
  }
  if (std::holds_alternative<GroundTruthSample>(m)) {
    Append(FindSingle(EurocSensorKind::kGroundTruth), m);
    return true;
  }
  if (std::holds_alternative<PositionSample>(m)) {
    Append(FindSingle(EurocSensorKind::kPosition), m);
    return true;
  }
  return false;
}

void EurocWriter::Write(const std::string& sensor, const Measurement& m) {
  Append(Find(sensor), m);
}

void EurocWriter::Append(Sensor& s, const Measurement& m) {
  const Timestamp t_ns = TimestampOf(m);
  MAVIS_CHECK(!s.any || t_ns > s.last_t_ns, "{}: stamp {} is not after {}", s.name, t_ns,
              s.last_t_ns);
  MAVIS_CHECK(t_ns >= 0, "{}: negative stamp {}", s.name, t_ns);
  if (const auto* frame = std::get_if<ImageFrame>(&m)) {
    MAVIS_CHECK(s.kind == EurocSensorKind::kCamera, "{} is not a camera", s.name);
    MAVIS_CHECK(
        !frame->image.empty() && (frame->image.depth() == CV_8U || frame->image.depth() == CV_16U),
        "{}: PNG needs a non-empty 8- or 16-bit image", s.name);
    const std::string filename = fmt::format("{}.png", t_ns);
    const fs::path image_path = s.dir / "data" / filename;
    bool written = false;
    try {
      written = cv::imwrite(image_path.string(), frame->image);
    } catch (const cv::Exception& e) {
      throw InputError(image_path, 0, fmt::format("cannot write image: {}", e.what()));
    }
    if (!written) throw InputError(image_path, 0, "cannot write image");
    s.csv << t_ns << ',' << filename << '\n';
  } else if (const auto* imu = std::get_if<ImuSample>(&m)) {
    MAVIS_CHECK(s.kind == EurocSensorKind::kImu, "{} is not an IMU", s.name);
    s.csv << fmt::format("{},{},{},{},{},{},{}\n", t_ns, imu->omega_body.x(), imu->omega_body.y(),
                         imu->omega_body.z(), imu->accel_body.x(), imu->accel_body.y(),
                         imu->accel_body.z());
  } else if (const auto* gt = std::get_if<GroundTruthSample>(&m)) {
    MAVIS_CHECK(s.kind == EurocSensorKind::kGroundTruth, "{} is not a ground-truth stream", s.name);
    const Eigen::Vector3d& p = gt->T_world_body.translation();
    const Eigen::Quaterniond& q = gt->T_world_body.rotation().quaternion();
    s.csv << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", t_ns, p.x(), p.y(),
                         p.z(), q.w(), q.x(), q.y(), q.z(), gt->v_world_body.x(),
                         gt->v_world_body.y(), gt->v_world_body.z(), gt->gyro_bias.x(),
                         gt->gyro_bias.y(), gt->gyro_bias.z(), gt->accel_bias.x(),
                         gt->accel_bias.y(), gt->accel_bias.z());
  } else if (const auto* position = std::get_if<PositionSample>(&m)) {
    MAVIS_CHECK(s.kind == EurocSensorKind::kPosition, "{} is not a position sensor", s.name);
    s.csv << fmt::format("{},{},{},{}\n", t_ns, position->p_world_sensor.x(),
                         position->p_world_sensor.y(), position->p_world_sensor.z());
  } else {
    MAVIS_CHECK(false, "{}: EuRoC has no column layout for this measurement type", s.name);
  }
  s.any = true;
  s.last_t_ns = t_ns;
}

void EurocWriter::WritePosition(const std::string& sensor, const PositionSample& sample) {
  Append(Find(sensor), sample);
}

void EurocWriter::Close() {
  for (const auto& s : sensors_) {
    if (!s->csv.is_open()) continue;
    s->csv.close();
    if (!s->csv) throw InputError(s->csv_path, 0, "cannot write file");
  }
}

void WriteEurocDataset(const fs::path& root, const EurocDataset& dataset,
                       const EurocWriterOptions& options) {
  EurocWriter writer(root, options);
  for (const EurocCameraStream& camera : dataset.cameras) {
    CameraCalibration calibration = camera.calibration;
    calibration.name = camera.name;
    writer.AddCamera(calibration, camera.camera_index);
    for (std::size_t i = 0; i < camera.frames.size(); ++i) {
      writer.Write(camera.LoadFrame(i, ImageReadMode::kUnchanged));
    }
  }
  for (const EurocImuStream& imu : dataset.imus) {
    ImuCalibration calibration = imu.calibration;
    calibration.name = imu.name;
    writer.AddImu(calibration);
    for (const ImuSample& s : imu.samples) writer.Write(imu.name, s);
  }
  for (const EurocGroundTruthStream& gt : dataset.ground_truths) {
    writer.AddGroundTruth(gt.name, gt.T_body_sensor, gt.rate_hz);
    for (const GroundTruthSample& s : gt.samples) writer.Write(gt.name, s);
  }
  for (const EurocPositionStream& p : dataset.positions) {
    writer.AddPositionSensor(p.name, p.T_body_sensor, p.rate_hz);
    for (const PositionSample& s : p.samples) writer.WritePosition(p.name, s);
  }
  writer.Close();
}

}  // namespace mavis::io
