#include "mavis/io/euroc_writer.h"

#include <cmath>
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
constexpr const char* kRangeHeader = "#timestamp [ns],range [m],valid";
constexpr const char* kAltitudeHeader = "#timestamp [ns],altitude [m]";
constexpr const char* kNavdataHeader =
    "#timestamp [ns],v_x [m s^-1],v_y [m s^-1],v_z [m s^-1],roll [rad],pitch [rad],yaw [rad],"
    "altitude [m]";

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

// sensor_type "camera", or "depth" with the camera keys and `extra` (depth_scale).
std::string CameraYaml(const CameraCalibration& calibration, const std::string& sensor_type,
                       const std::string& extra) {
  MAVIS_CHECK(calibration.camera != nullptr, "camera {} has no camera model", calibration.name);
  const CameraParameters p = calibration.camera->parameters();
  return YamlHeader(sensor_type, "written by mavis", calibration.T_body_cam) +
         fmt::format(
             "\n# Camera specific definitions.\n"
             "rate_hz: {}\n"
             "resolution: [{}, {}]\n"
             "camera_model: {}\n"
             "intrinsics: {} #fu, fv, cu, cv\n"
             "distortion_model: {}\n"
             "distortion_coefficients: {}\n{}",
             calibration.rate_hz, p.width, p.height, p.camera_model, NumberList(p.intrinsics),
             EurocDistortionName(p.distortion_model), NumberList(p.distortion), extra);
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
  int width = 0;  // kDepth: the image size the calibration states
  int height = 0;
  double depth_scale = kEurocDefaultDepthScale;
  bool any = false;
  Timestamp last_t_ns = 0;
};

void EurocWriterOptions::Check() const {
  if (mav_folder.empty() || mav_folder == "." || mav_folder == ".." ||
      mav_folder.find_first_of("/\\") != std::string::npos) {
    throw InvalidOptions(
        fmt::format("invalid option: mav_folder = '{}', must be a folder name", mav_folder));
  }
}

EurocWriter::EurocWriter(const fs::path& root, const EurocWriterOptions& options)
    : options_(options) {
  options_.Check();
  mav0_dir_ = root / options_.mav_folder;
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
  if (kind == EurocSensorKind::kCamera || kind == EurocSensorKind::kDepth) {
    CreateFolder(sensor->dir / "data");
  }
  {
    const fs::path yaml_path = sensor->dir / "sensor.yaml";
    std::ofstream out(yaml_path, std::ios::binary | std::ios::trunc);
    out << yaml;
    out.close();
    if (!out) throw InputError(yaml_path, 0, "cannot write file");
    bytes_written_ += static_cast<std::int64_t>(yaml.size());
  }
  sensor->csv.open(sensor->csv_path, std::ios::binary | std::ios::trunc);
  if (!sensor->csv) throw InputError(sensor->csv_path, 0, "cannot write file");
  sensors_.push_back(std::move(sensor));
  AppendCsv(*sensors_.back(), csv_header + "\n");
  return *sensors_.back();
}

void EurocWriter::AppendCsv(Sensor& s, const std::string& row) {
  s.csv << row;
  bytes_written_ += static_cast<std::int64_t>(row.size());
}

void EurocWriter::AddCamera(const CameraCalibration& calibration, int camera_index) {
  MAVIS_CHECK(camera_index >= 0 && !cameras_by_index_.contains(camera_index),
              "camera index {} negative or used twice", camera_index);
  Sensor& s = AddSensor(calibration.name, EurocSensorKind::kCamera,
                        CameraYaml(calibration, "camera", ""), kCameraHeader);
  s.camera_index = camera_index;
  cameras_by_index_[camera_index] = &s;
}

void EurocWriter::AddDepthCamera(const CameraCalibration& calibration, double depth_scale) {
  MAVIS_CHECK(depth_scale > 0.0 && std::isfinite(depth_scale), "{}: depth_scale {} must be > 0",
              calibration.name, depth_scale);
  Sensor& s = AddSensor(calibration.name, EurocSensorKind::kDepth,
                        CameraYaml(calibration, "depth",
                                   fmt::format("\n# Depth images: 16-bit PNG, value = "
                                               "round(z [m] * depth_scale), 0 = no depth.\n"
                                               "depth_scale: {}\n",
                                               depth_scale)),
                        kCameraHeader);
  s.width = calibration.camera->width();
  s.height = calibration.camera->height();
  s.depth_scale = depth_scale;
}

void EurocWriter::AddRangeSensor(const std::string& name, const SE3d& T_body_sensor,
                                 double rate_hz) {
  AddSensor(name, EurocSensorKind::kRange, OtherYaml("range", T_body_sensor, rate_hz),
            kRangeHeader);
}

void EurocWriter::AddAltimeter(const std::string& name, const SE3d& T_body_sensor, double rate_hz) {
  AddSensor(name, EurocSensorKind::kAltitude, OtherYaml("altimeter", T_body_sensor, rate_hz),
            kAltitudeHeader);
}

void EurocWriter::AddNavdata(const std::string& name, double rate_hz) {
  AddSensor(name, EurocSensorKind::kNavdata, OtherYaml("navdata", SE3d(), rate_hz), kNavdataHeader);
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

EurocWriter::Sensor* EurocWriter::FindSingleOrNull(EurocSensorKind kind) {
  Sensor* found = nullptr;
  for (const auto& s : sensors_) {
    if (s->kind != kind) continue;
    MAVIS_CHECK(found == nullptr, "several {} streams: name the stream", EurocSensorKindName(kind));
    found = s.get();
  }
  return found;
}

EurocWriter::Sensor& EurocWriter::FindSingle(EurocSensorKind kind) {
  Sensor* found = FindSingleOrNull(kind);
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
  EurocSensorKind kind = EurocSensorKind::kOther;
  if (std::holds_alternative<RangeSample>(m)) kind = EurocSensorKind::kRange;
  if (std::holds_alternative<AltitudeSample>(m)) kind = EurocSensorKind::kAltitude;
  if (std::holds_alternative<NavdataSample>(m)) kind = EurocSensorKind::kNavdata;
  if (kind == EurocSensorKind::kOther) return false;
  Sensor* sensor = FindSingleOrNull(kind);
  if (sensor == nullptr) return false;
  Append(*sensor, m);
  return true;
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
    MAVIS_CHECK(s.kind == EurocSensorKind::kCamera || s.kind == EurocSensorKind::kDepth,
                "{} is not a camera", s.name);
    MAVIS_CHECK(
        !frame->image.empty() && (frame->image.depth() == CV_8U || frame->image.depth() == CV_16U),
        "{}: PNG needs a non-empty 8- or 16-bit image", s.name);
    if (s.kind == EurocSensorKind::kDepth) {
      MAVIS_CHECK(frame->image.type() == CV_16UC1, "{}: a depth PNG is CV_16UC1", s.name);
      MAVIS_CHECK(frame->image.cols == s.width && frame->image.rows == s.height,
                  "{}: depth image {}x{}, the calibration says {}x{}", s.name, frame->image.cols,
                  frame->image.rows, s.width, s.height);
    }
    WritePng(s, t_ns, frame->image);
  } else if (const auto* imu = std::get_if<ImuSample>(&m)) {
    MAVIS_CHECK(s.kind == EurocSensorKind::kImu, "{} is not an IMU", s.name);
    AppendCsv(s, fmt::format("{},{},{},{},{},{},{}\n", t_ns, imu->omega_body.x(),
                             imu->omega_body.y(), imu->omega_body.z(), imu->accel_body.x(),
                             imu->accel_body.y(), imu->accel_body.z()));
  } else if (const auto* gt = std::get_if<GroundTruthSample>(&m)) {
    MAVIS_CHECK(s.kind == EurocSensorKind::kGroundTruth, "{} is not a ground-truth stream", s.name);
    const Eigen::Vector3d& p = gt->T_world_body.translation();
    const Eigen::Quaterniond& q = gt->T_world_body.rotation().quaternion();
    AppendCsv(s, fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", t_ns, p.x(),
                             p.y(), p.z(), q.w(), q.x(), q.y(), q.z(), gt->v_world_body.x(),
                             gt->v_world_body.y(), gt->v_world_body.z(), gt->gyro_bias.x(),
                             gt->gyro_bias.y(), gt->gyro_bias.z(), gt->accel_bias.x(),
                             gt->accel_bias.y(), gt->accel_bias.z()));
  } else if (const auto* position = std::get_if<PositionSample>(&m)) {
    MAVIS_CHECK(s.kind == EurocSensorKind::kPosition, "{} is not a position sensor", s.name);
    AppendCsv(s, fmt::format("{},{},{},{}\n", t_ns, position->p_world_sensor.x(),
                             position->p_world_sensor.y(), position->p_world_sensor.z()));
  } else if (const auto* range = std::get_if<RangeSample>(&m)) {
    MAVIS_CHECK(s.kind == EurocSensorKind::kRange, "{} is not a range sensor", s.name);
    // A dropout has no range: 0 keeps the file free of whatever the producer left there.
    const double range_m = range->valid ? range->range_m : 0.0;
    MAVIS_CHECK(std::isfinite(range_m) && range_m >= 0.0, "{}: range {} at {}", s.name, range_m,
                t_ns);
    AppendCsv(s, fmt::format("{},{},{}\n", t_ns, range_m, range->valid ? 1 : 0));
  } else if (const auto* altitude = std::get_if<AltitudeSample>(&m)) {
    MAVIS_CHECK(s.kind == EurocSensorKind::kAltitude, "{} is not an altimeter", s.name);
    MAVIS_CHECK(std::isfinite(altitude->altitude_m), "{}: altitude {} at {}", s.name,
                altitude->altitude_m, t_ns);
    AppendCsv(s, fmt::format("{},{}\n", t_ns, altitude->altitude_m));
  } else if (const auto* nav = std::get_if<NavdataSample>(&m)) {
    MAVIS_CHECK(s.kind == EurocSensorKind::kNavdata, "{} is not a navdata stream", s.name);
    MAVIS_CHECK(
        nav->v_body.allFinite() && nav->rpy_rad.allFinite() && std::isfinite(nav->altitude_m),
        "{}: navdata with a non-finite value at {}", s.name, t_ns);
    AppendCsv(s, fmt::format("{},{},{},{},{},{},{},{}\n", t_ns, nav->v_body.x(), nav->v_body.y(),
                             nav->v_body.z(), nav->rpy_rad.x(), nav->rpy_rad.y(), nav->rpy_rad.z(),
                             nav->altitude_m));
  } else {
    MAVIS_CHECK(false, "{}: EuRoC has no column layout for this measurement type", s.name);
  }
  s.any = true;
  s.last_t_ns = t_ns;
}

void EurocWriter::WritePng(Sensor& s, Timestamp t_ns, const cv::Mat& image) {
  const std::string filename = fmt::format("{}.png", t_ns);
  const fs::path image_path = s.dir / "data" / filename;
  bool written = false;
  try {
    written = cv::imwrite(image_path.string(), image);
  } catch (const cv::Exception& e) {
    throw InputError(image_path, 0, fmt::format("cannot write image: {}", e.what()));
  }
  if (!written) throw InputError(image_path, 0, "cannot write image");
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(image_path, ec);
  if (!ec) bytes_written_ += static_cast<std::int64_t>(size);
  AppendCsv(s, fmt::format("{},{}\n", t_ns, filename));
}

void EurocWriter::WritePosition(const std::string& sensor, const PositionSample& sample) {
  Append(Find(sensor), sample);
}

void EurocWriter::WriteDepth(const std::string& name, Timestamp t_ns, const cv::Mat& depth_m) {
  Sensor& s = Find(name);
  MAVIS_CHECK(s.kind == EurocSensorKind::kDepth, "{} is not a depth stream", name);
  MAVIS_CHECK(depth_m.type() == CV_32FC1, "{}: depth must be CV_32FC1 metres, got type {}", name,
              depth_m.type());
  Append(s, ImageFrame{.t_ns = t_ns,
                       .camera_index = -1,
                       .image = QuantizeEurocDepth(depth_m, s.depth_scale)});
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
  for (const EurocRangeStream& r : dataset.ranges) {
    writer.AddRangeSensor(r.name, r.T_body_sensor, r.rate_hz);
    for (const RangeSample& s : r.samples) writer.Write(r.name, s);
  }
  for (const EurocAltitudeStream& a : dataset.altitudes) {
    writer.AddAltimeter(a.name, a.T_body_sensor, a.rate_hz);
    for (const AltitudeSample& s : a.samples) writer.Write(a.name, s);
  }
  for (const EurocNavdataStream& n : dataset.navdata) {
    writer.AddNavdata(n.name, n.rate_hz);
    for (const NavdataSample& s : n.samples) writer.Write(n.name, s);
  }
  for (const EurocDepthStream& d : dataset.depth_cameras) {
    CameraCalibration calibration = d.calibration;
    calibration.name = d.name;
    writer.AddDepthCamera(calibration, d.depth_scale);
    for (std::size_t i = 0; i < d.frames.size(); ++i) {
      writer.Write(
          d.name,
          ImageFrame{.t_ns = d.frames[i].t_ns, .camera_index = -1, .image = d.LoadDepthRaw(i)});
    }
  }
  writer.Close();
}

}  // namespace mavis::io
