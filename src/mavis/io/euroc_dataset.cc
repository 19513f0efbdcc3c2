#include "mavis/io/euroc_dataset.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <system_error>
#include <type_traits>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>
#include <opencv2/imgcodecs.hpp>

#include "mavis/base/errors.h"
#include "mavis/io/euroc_depth.h"
#include "mavis/io/euroc_sensor_yaml.h"

namespace mavis::io {

namespace {

namespace fs = std::filesystem;

// Splits "cam10" into ("cam", 10); -1 when the name has no trailing number.
std::pair<std::string, long long> SplitTrailingNumber(const std::string& name) {
  std::size_t digits = name.size();
  while (digits > 0 && std::isdigit(static_cast<unsigned char>(name[digits - 1]))) --digits;
  long long number = -1;
  if (digits < name.size() && name.size() - digits <= 9) {
    std::from_chars(name.data() + digits, name.data() + name.size(), number);
  }
  return {name.substr(0, digits), number};
}

// cam2 before cam10.
bool NaturalLess(const std::string& a, const std::string& b) {
  const auto sa = SplitTrailingNumber(a);
  const auto sb = SplitTrailingNumber(b);
  if (sa.first != sb.first) return sa.first < sb.first;
  if (sa.second != sb.second) return sa.second < sb.second;
  return a < b;
}

bool Exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

bool IsDirectory(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool HasSensorFolders(const fs::path& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (IsDirectory(it->path()) &&
        (Exists(it->path() / "sensor.yaml") || Exists(it->path() / "data.csv"))) {
      return true;
    }
  }
  return false;
}

std::vector<std::string> ListSubfolders(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  for (const fs::directory_iterator end; !ec && it != end; it.increment(ec)) {
    if (IsDirectory(it->path())) names.push_back(it->path().filename().string());
  }
  if (ec) throw InputError(dir, 0, fmt::format("cannot list folder: {}", ec.message()));
  std::sort(names.begin(), names.end(), NaturalLess);
  return names;
}

void ReadCameraStream(const EurocSensorYaml& sensor, const fs::path& dir,
                      const EurocReaderOptions& options, int position, IssueLog& log,
                      EurocDataset& dataset) {
  EurocCameraStream stream;
  stream.name = sensor.name;
  const long long number = SplitTrailingNumber(sensor.name).second;
  stream.camera_index = number >= 0 ? static_cast<int>(number) : position;
  stream.calibration = sensor.camera;
  stream.csv = dir / "data.csv";
  if (!Exists(stream.csv)) {
    log.Error(stream.csv, 0, "missing: a camera folder lists its images in data.csv");
    dataset.cameras.push_back(std::move(stream));
    return;
  }
  std::vector<std::int64_t> lines;
  const std::vector<EurocImageRow> rows = ReadEurocImageCsv(stream.csv, log, &lines);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    fs::path image = dir / "data" / rows[i].filename;
    std::error_code ec;
    if (fs::is_regular_file(image, ec)) {
      stream.frames.push_back({rows[i].t_ns, std::move(image)});
      stream.csv_lines.push_back(lines[i]);
      continue;
    }
    const std::string what = fmt::format("image data/{} does not exist", rows[i].filename);
    if (options.drop_missing_images) {
      log.Warning(stream.csv, lines[i], what + "; row dropped");
    } else {
      log.Error(stream.csv, lines[i], what);
    }
  }
  if (!rows.empty() && stream.frames.empty()) {
    log.Error(stream.csv, 0,
              fmt::format("none of the {} images listed exists in {}", rows.size(),
                          (dir / "data").string()));
  }
  dataset.cameras.push_back(std::move(stream));
}

void ReadDepthStream(const EurocSensorYaml& sensor, const fs::path& dir, IssueLog& log,
                     EurocDataset& dataset) {
  EurocDepthStream stream;
  stream.name = sensor.name;
  stream.calibration = sensor.camera;
  stream.calibration.name = sensor.name;
  stream.T_body_sensor = sensor.camera.T_body_cam;
  stream.rate_hz = sensor.camera.rate_hz;
  // In collecting mode a bad depth_scale is already an error; the default keeps LoadDepth usable.
  stream.depth_scale = sensor.depth_scale > 0.0 ? sensor.depth_scale : kEurocDefaultDepthScale;
  stream.csv = dir / "data.csv";
  if (!Exists(stream.csv)) {
    log.Error(stream.csv, 0, "missing: a depth folder lists its images in data.csv");
    dataset.depth_cameras.push_back(std::move(stream));
    return;
  }
  std::vector<std::int64_t> lines;
  const std::vector<EurocImageRow> rows = ReadEurocImageCsv(stream.csv, log, &lines);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    fs::path image = dir / "data" / rows[i].filename;
    std::error_code ec;
    if (!fs::is_regular_file(image, ec)) {
      log.Error(stream.csv, lines[i],
                fmt::format("depth image data/{} does not exist", rows[i].filename));
      continue;
    }
    stream.frames.push_back({rows[i].t_ns, std::move(image)});
    stream.csv_lines.push_back(lines[i]);
  }
  dataset.depth_cameras.push_back(std::move(stream));
}

// A reader of one sample stream's data.csv (the overloads of euroc_csv.h that take the log).
template <typename Stream>
using CsvReader = std::vector<typename decltype(Stream::samples)::value_type> (*)(
    const fs::path& csv, IssueLog& log, std::vector<std::int64_t>* lines);

template <typename Stream>
void ReadStream(const EurocSensorYaml& sensor, const fs::path& dir, IssueLog& log,
                CsvReader<Stream> read, std::vector<Stream>& streams) {
  Stream stream;
  stream.name = sensor.name;
  stream.csv = dir / "data.csv";
  if constexpr (std::is_same_v<Stream, EurocImuStream>) {
    stream.calibration = sensor.imu;
  } else {
    stream.T_body_sensor = sensor.T_body_sensor;
    stream.rate_hz = sensor.rate_hz;
  }
  if (Exists(stream.csv)) {
    stream.samples = read(stream.csv, log, &stream.csv_lines);
  } else {
    log.Warning(stream.csv, 0, "missing: the stream is empty");
  }
  streams.push_back(std::move(stream));
}

}  // namespace

void EurocReaderOptions::Check() const {
  for (const std::string& name : skip_sensors) {
    if (name.empty()) throw InvalidOptions("invalid option: skip_sensors holds an empty name");
  }
  if (mav_folder.empty() || mav_folder == "." || mav_folder == ".." ||
      mav_folder.find_first_of("/\\") != std::string::npos) {
    throw InvalidOptions(
        fmt::format("invalid option: mav_folder = '{}', must be a folder name", mav_folder));
  }
}

fs::path FindEurocMavFolder(const fs::path& path, const std::string& mav_folder) {
  if (!Exists(path)) throw InputError(path, 0, "no such folder");
  if (!IsDirectory(path)) throw InputError(path, 0, "is a file; expected an EuRoC dataset folder");
  if (IsDirectory(path / mav_folder)) return path / mav_folder;
  if (HasSensorFolders(path)) return path;
  std::vector<std::string> mavs;
  for (const fs::path& p : ListEurocMavFolders(path)) mavs.push_back(p.filename().string());
  if (!mavs.empty()) {
    throw InputError(
        path, 0,
        fmt::format("no {}/ folder (the dataset has {})", mav_folder, fmt::join(mavs, ", ")));
  }
  throw InputError(path, 0,
                   fmt::format("not an EuRoC dataset: no {}/ folder and no sensor folders (cam0/, "
                               "imu0/, ... with sensor.yaml or data.csv)",
                               mav_folder));
}

fs::path FindEurocMav0(const fs::path& path) { return FindEurocMavFolder(path, "mav0"); }

std::vector<fs::path> ListEurocMavFolders(const fs::path& root) {
  if (!Exists(root)) throw InputError(root, 0, "no such folder");
  if (!IsDirectory(root)) throw InputError(root, 0, "is a file; expected an EuRoC dataset folder");
  std::vector<std::pair<long long, fs::path>> found;
  for (const std::string& name : ListSubfolders(root)) {
    const auto [prefix, number] = SplitTrailingNumber(name);
    if (prefix == "mav" && number >= 0) found.emplace_back(number, root / name);
  }
  // ListSubfolders' natural order already sorts mav2 before mav10; the stable sort keeps "mav01"
  // and "mav1" (same number) in name order.
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<fs::path> folders;
  for (auto& [number, path] : found) folders.push_back(std::move(path));
  return folders;
}

cv::Mat LoadEurocImage(const fs::path& image, ImageReadMode mode, const fs::path& csv,
                       std::int64_t csv_line) {
  cv::Mat m;
  try {
    m = cv::imread(image.string(),
                   mode == ImageReadMode::kGrayscale ? cv::IMREAD_GRAYSCALE : cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(csv, csv_line,
                     fmt::format("image {} cannot be decoded: {}", image.string(), e.what()));
  }
  if (m.empty()) {
    throw InputError(csv, csv_line,
                     fmt::format("image {} is missing or cannot be decoded", image.string()));
  }
  return m;
}

cv::Mat EurocDepthStream::LoadDepthRaw(std::size_t i) const {
  MAVIS_CHECK(i < frames.size(), "depth frame {} of {}", i, frames.size());
  const std::int64_t line = i < csv_lines.size() ? csv_lines[i] : 0;
  cv::Mat raw = LoadEurocImage(frames[i].image_path, ImageReadMode::kUnchanged, csv, line);
  if (raw.type() != CV_16UC1) {
    throw InputError(
        csv, line,
        fmt::format("depth image {} is {}-bit with {} channel(s), expected 16-bit "
                    "single-channel",
                    frames[i].image_path.string(),
                    raw.depth() == CV_16U ? 16 : (raw.depth() == CV_8U ? 8 : 32), raw.channels()));
  }
  return raw;
}

cv::Mat EurocDepthStream::LoadDepth(std::size_t i) const {
  return DequantizeEurocDepth(LoadDepthRaw(i), depth_scale);
}

cv::Mat EurocCameraStream::LoadImage(std::size_t i, ImageReadMode mode) const {
  MAVIS_CHECK(i < frames.size(), "frame {} of {}", i, frames.size());
  return LoadEurocImage(frames[i].image_path, mode, csv, i < csv_lines.size() ? csv_lines[i] : 0);
}

ImageFrame EurocCameraStream::LoadFrame(std::size_t i, ImageReadMode mode) const {
  return {.t_ns = frames.at(i).t_ns, .camera_index = camera_index, .image = LoadImage(i, mode)};
}

namespace {

template <typename Stream>
const Stream* FindByName(const std::vector<Stream>& streams, std::string_view name) {
  for (const auto& s : streams) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

}  // namespace

const EurocCameraStream* EurocDataset::FindCamera(std::string_view name) const {
  return FindByName(cameras, name);
}

const EurocImuStream* EurocDataset::FindImu(std::string_view name) const {
  return FindByName(imus, name);
}

const EurocGroundTruthStream* EurocDataset::FindGroundTruth(std::string_view name) const {
  return FindByName(ground_truths, name);
}

const EurocRangeStream* EurocDataset::FindRange(std::string_view name) const {
  return FindByName(ranges, name);
}

const EurocAltitudeStream* EurocDataset::FindAltitude(std::string_view name) const {
  return FindByName(altitudes, name);
}

const EurocNavdataStream* EurocDataset::FindNavdata(std::string_view name) const {
  return FindByName(navdata, name);
}

const EurocDepthStream* EurocDataset::FindDepthCamera(std::string_view name) const {
  return FindByName(depth_cameras, name);
}

std::vector<std::string> EurocDataset::StreamNames() const {
  std::vector<std::string> names;
  for (const auto& s : cameras) names.push_back(s.name);
  for (const auto& s : imus) names.push_back(s.name);
  for (const auto& s : positions) names.push_back(s.name);
  for (const auto& s : ground_truths) names.push_back(s.name);
  for (const auto& s : ranges) names.push_back(s.name);
  for (const auto& s : altitudes) names.push_back(s.name);
  for (const auto& s : navdata) names.push_back(s.name);
  for (const auto& s : depth_cameras) names.push_back(s.name);
  return names;
}

RigCalibration EurocDataset::Rig() const {
  if (imus.empty()) throw InputError(mav0_dir, 0, "no IMU sensor folder (imu0/)");
  RigCalibration rig;
  for (const auto& c : cameras) {
    if (c.calibration.camera) rig.cameras.push_back(c.calibration);
  }
  rig.imu = imus.front().calibration;
  return rig;
}

EurocDataset ReadEurocDataset(const fs::path& path, const EurocReaderOptions& options,
                              IssueLog& log) {
  options.Check();
  EurocDataset dataset;
  try {
    dataset.mav0_dir = FindEurocMavFolder(path, options.mav_folder);
  } catch (const InputError& error) {
    log.Error(error);
    return dataset;
  }
  std::vector<std::string> folders;
  try {
    folders = ListSubfolders(dataset.mav0_dir);
  } catch (const InputError& error) {
    log.Error(error);
  }
  int position = 0;
  for (const std::string& name : folders) {
    if (std::find(options.skip_sensors.begin(), options.skip_sensors.end(), name) !=
        options.skip_sensors.end()) {
      continue;
    }
    const fs::path dir = dataset.mav0_dir / name;
    const fs::path yaml = dir / "sensor.yaml";
    EurocSensorYaml sensor;
    if (Exists(yaml)) {
      sensor = ReadEurocSensorYaml(yaml, name, log);
    } else {
      if (!Exists(dir / "data.csv")) continue;  // not a sensor folder
      sensor.name = name;
      sensor.kind = EurocSensorKindFromName(name);
      if (sensor.kind == EurocSensorKind::kCamera) {
        log.Error(yaml, 0, "missing: a camera needs its calibration");
      } else if (sensor.kind == EurocSensorKind::kImu) {
        log.Error(yaml, 0, "missing: an IMU needs its rate and noise figures");
      } else if (sensor.kind == EurocSensorKind::kDepth) {
        log.Error(yaml, 0, "missing: a depth camera needs its calibration and depth_scale");
      } else if (sensor.kind != EurocSensorKind::kOther) {
        log.Warning(yaml, 0, "missing: T_BS taken as identity");
      }
    }
    switch (sensor.kind) {
      case EurocSensorKind::kCamera:
        ReadCameraStream(sensor, dir, options, position++, log, dataset);
        break;
      case EurocSensorKind::kImu:
        ReadStream(sensor, dir, log, &ReadEurocImuCsv, dataset.imus);
        break;
      case EurocSensorKind::kPosition:
        ReadStream(sensor, dir, log, &ReadEurocPositionCsv, dataset.positions);
        break;
      case EurocSensorKind::kGroundTruth:
        ReadStream(sensor, dir, log, &ReadEurocGroundTruthCsv, dataset.ground_truths);
        break;
      case EurocSensorKind::kRange:
        ReadStream(sensor, dir, log, &ReadEurocRangeCsv, dataset.ranges);
        break;
      case EurocSensorKind::kAltitude:
        ReadStream(sensor, dir, log, &ReadEurocAltitudeCsv, dataset.altitudes);
        break;
      case EurocSensorKind::kNavdata:
        ReadStream(sensor, dir, log, &ReadEurocNavdataCsv, dataset.navdata);
        break;
      case EurocSensorKind::kDepth:
        ReadDepthStream(sensor, dir, log, dataset);
        break;
      case EurocSensorKind::kOther:
        dataset.other_sensors.push_back(name);
        log.Warning(Exists(yaml) ? yaml : dir, 0,
                    fmt::format("sensor_type '{}' is not read by mavis; folder skipped",
                                sensor.sensor_type));
        break;
    }
  }
  if (dataset.StreamNames().empty()) {
    log.Error(dataset.mav0_dir, 0,
              "no camera, IMU, position, ground-truth, sonar, altimeter, navdata or depth sensor "
              "folder");
  }
  return dataset;
}

EurocDataset ReadEurocDataset(const fs::path& path, const EurocReaderOptions& options) {
  IssueLog log(IssueLog::Mode::kThrowOnError);
  EurocDataset dataset = ReadEurocDataset(path, options, log);
  log.AddSuppressedSummaries();
  dataset.warnings = log.issues();
  for (const DatasetIssue& w : dataset.warnings) spdlog::warn("{}", w.ToString());
  return dataset;
}

}  // namespace mavis::io
