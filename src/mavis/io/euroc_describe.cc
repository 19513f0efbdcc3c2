#include "mavis/io/euroc_describe.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace mavis::io {

namespace {

template <typename Sample>
std::vector<Timestamp> StampsOf(const std::vector<Sample>& samples) {
  std::vector<Timestamp> t;
  t.reserve(samples.size());
  for (const auto& s : samples) t.push_back(s.t_ns);
  return t;
}

std::string PoseSummary(const SE3d& T_body_sensor) {
  const double angle_deg = T_body_sensor.rotation().angle() * 180.0 / std::numbers::pi;
  const Eigen::Vector3d& t = T_body_sensor.translation();
  if (angle_deg < 1e-9 && t.norm() < 1e-12) return "T_BS identity";
  return fmt::format("T_BS t [{:.4f}, {:.4f}, {:.4f}] m, rotation {:.3f} deg", t.x(), t.y(), t.z(),
                     angle_deg);
}

std::string CameraSummary(const CameraCalibration& c) {
  if (!c.camera) return "no camera model; " + PoseSummary(c.T_body_cam);
  const CameraParameters p = c.camera->parameters();
  return fmt::format("{} {}x{}, fu fv cu cv [{:.6g}], distortion [{:.6g}]; {}",
                     c.camera->model_name(), p.width, p.height, fmt::join(p.intrinsics, ", "),
                     fmt::join(p.distortion, ", "), PoseSummary(c.T_body_cam));
}

std::string ImuSummary(const ImuCalibration& c) {
  return fmt::format(
      "gyro noise {:.5g} rad/s/sqrt(Hz), gyro walk {:.5g} rad/s^2/sqrt(Hz), accel noise {:.5g} "
      "m/s^2/sqrt(Hz), accel walk {:.5g} m/s^3/sqrt(Hz); {}",
      c.noise.gyro_noise_density, c.noise.gyro_random_walk, c.noise.accel_noise_density,
      c.noise.accel_random_walk, PoseSummary(c.T_body_imu));
}

std::string RangeSummary(const EurocRangeStream& s) {
  std::size_t valid = 0;
  for (const RangeSample& r : s.samples) valid += r.valid ? 1 : 0;
  const double percent =
      s.samples.empty() ? 0.0 : 100.0 * static_cast<double>(valid) / s.samples.size();
  return fmt::format("{} of {} ranges valid ({:.1f} %); {}", valid, s.samples.size(), percent,
                     PoseSummary(s.T_body_sensor));
}

}  // namespace

StreamTiming ComputeStreamTiming(const std::vector<Timestamp>& stamps, double declared_rate_hz,
                                 double gap_periods) {
  StreamTiming timing;
  timing.count = stamps.size();
  timing.declared_rate_hz = declared_rate_hz;
  if (stamps.empty()) return timing;
  timing.start_ns = stamps.front();
  timing.end_ns = stamps.back();
  timing.duration_s = ToSeconds(timing.end_ns - timing.start_ns);
  if (stamps.size() < 2) return timing;
  timing.measured_rate_hz = static_cast<double>(stamps.size() - 1) / timing.duration_s;
  std::vector<Timestamp> intervals(stamps.size() - 1);
  for (std::size_t i = 1; i < stamps.size(); ++i) intervals[i - 1] = stamps[i] - stamps[i - 1];
  timing.max_interval_s = ToSeconds(*std::max_element(intervals.begin(), intervals.end()));
  if (declared_rate_hz > 0.0) {
    timing.period_s = 1.0 / declared_rate_hz;
  } else {
    std::vector<Timestamp> sorted = intervals;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    timing.period_s = ToSeconds(sorted[sorted.size() / 2]);
  }
  const double limit_s = gap_periods * timing.period_s;
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    if (ToSeconds(intervals[i]) > limit_s) timing.gap_indices.push_back(i + 1);
  }
  return timing;
}

EurocDescription DescribeEurocDataset(const EurocDataset& dataset, double gap_periods) {
  EurocDescription d;
  d.mav0_dir = dataset.mav0_dir;
  d.other_sensors = dataset.other_sensors;
  d.warnings = dataset.warnings;
  for (const auto& c : dataset.cameras) {
    d.streams.push_back(
        {c.name, EurocSensorKind::kCamera,
         ComputeStreamTiming(StampsOf(c.frames), c.calibration.rate_hz, gap_periods),
         CameraSummary(c.calibration)});
  }
  for (const auto& s : dataset.imus) {
    d.streams.push_back(
        {s.name, EurocSensorKind::kImu,
         ComputeStreamTiming(StampsOf(s.samples), s.calibration.rate_hz, gap_periods),
         ImuSummary(s.calibration)});
  }
  for (const auto& s : dataset.positions) {
    d.streams.push_back({s.name, EurocSensorKind::kPosition,
                         ComputeStreamTiming(StampsOf(s.samples), s.rate_hz, gap_periods),
                         PoseSummary(s.T_body_sensor)});
  }
  for (const auto& s : dataset.ground_truths) {
    d.streams.push_back({s.name, EurocSensorKind::kGroundTruth,
                         ComputeStreamTiming(StampsOf(s.samples), s.rate_hz, gap_periods),
                         PoseSummary(s.T_body_sensor)});
  }
  for (const auto& s : dataset.ranges) {
    d.streams.push_back({s.name, EurocSensorKind::kRange,
                         ComputeStreamTiming(StampsOf(s.samples), s.rate_hz, gap_periods),
                         RangeSummary(s)});
  }
  for (const auto& s : dataset.altitudes) {
    d.streams.push_back({s.name, EurocSensorKind::kAltitude,
                         ComputeStreamTiming(StampsOf(s.samples), s.rate_hz, gap_periods),
                         PoseSummary(s.T_body_sensor)});
  }
  for (const auto& s : dataset.navdata) {
    d.streams.push_back(
        {s.name, EurocSensorKind::kNavdata,
         ComputeStreamTiming(StampsOf(s.samples), s.rate_hz, gap_periods),
         "heading-frame velocity, roll pitch yaw, altitude; " + PoseSummary(s.T_body_sensor)});
  }
  for (const auto& s : dataset.depth_cameras) {
    d.streams.push_back({s.name, EurocSensorKind::kDepth,
                         ComputeStreamTiming(StampsOf(s.frames), s.rate_hz, gap_periods),
                         fmt::format("16-bit depth, {:.6g} per m; {}", s.depth_scale,
                                     CameraSummary(s.calibration))});
  }
  bool any = false;
  for (const auto& s : d.streams) {
    if (s.timing.count == 0) continue;
    d.start_ns = any ? std::min(d.start_ns, s.timing.start_ns) : s.timing.start_ns;
    d.end_ns = any ? std::max(d.end_ns, s.timing.end_ns) : s.timing.end_ns;
    any = true;
  }
  return d;
}

EurocDescription DescribeEurocDataset(const std::filesystem::path& path, double gap_periods) {
  // Read through a log rather than ReadEurocDataset(path): the warnings are part of the
  // description, and logging them too would print them twice.
  IssueLog log(IssueLog::Mode::kThrowOnError);
  EurocDataset dataset = ReadEurocDataset(path, EurocReaderOptions{}, log);
  log.AddSuppressedSummaries();
  dataset.warnings = log.issues();
  return DescribeEurocDataset(dataset, gap_periods);
}

std::string EurocDescription::ToText() const {
  std::string text = fmt::format("EuRoC dataset {}\n", mav0_dir.string());
  text += fmt::format("span {} .. {} s ({:.3f} s)\n\n", FormatSeconds(start_ns),
                      FormatSeconds(end_ns), ToSeconds(end_ns - start_ns));
  text += fmt::format("{:<30} {:<12} {:>7} {:>22} {:>10} {:>9} {:>9} {:>5} {:>9}\n", "stream",
                      "kind", "count", "start [s]", "length [s]", "rate [Hz]", "declared", "gaps",
                      "max dt [s]");
  for (const auto& s : streams) {
    const StreamTiming& t = s.timing;
    const std::string declared =
        t.declared_rate_hz > 0.0 ? fmt::format("{:.6g}", t.declared_rate_hz) : "-";
    if (t.count == 0) {
      text += fmt::format("{:<30} {:<12} {:>7} {:>22} {:>10} {:>9} {:>9} {:>5} {:>9}\n", s.name,
                          EurocSensorKindName(s.kind), 0, "-", "-", "-", declared, "-", "-");
      continue;
    }
    text +=
        fmt::format("{:<30} {:<12} {:>7} {:>22} {:>10.3f} {:>9.3f} {:>9} {:>5} {:>9.4f}\n", s.name,
                    EurocSensorKindName(s.kind), t.count, FormatSeconds(t.start_ns), t.duration_s,
                    t.measured_rate_hz, declared, t.gap_indices.size(), t.max_interval_s);
  }
  text += "\ncalibration\n";
  for (const auto& s : streams) text += fmt::format("  {}: {}\n", s.name, s.calibration);
  if (!other_sensors.empty()) {
    text += fmt::format("\nnot read: {}\n", fmt::join(other_sensors, ", "));
  }
  if (!warnings.empty()) {
    text += fmt::format("\nwarnings ({})\n", warnings.size());
    for (const auto& w : warnings) text += fmt::format("  {}\n", w.ToString());
  }
  return text;
}

}  // namespace mavis::io
