#include "mavis/io/euroc_check.h"

#include <cmath>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/euroc_describe.h"

namespace mavis::io {

namespace {

namespace fs = std::filesystem;

// A measured rate this far from the declared one means a wrong rate_hz or many lost samples.
constexpr double kRateTolerance = 0.1;

template <typename Sample>
std::vector<Timestamp> StampsOf(const std::vector<Sample>& samples) {
  std::vector<Timestamp> t;
  t.reserve(samples.size());
  for (const auto& s : samples) t.push_back(s.t_ns);
  return t;
}

void CheckTiming(const std::string& name, const fs::path& csv,
                 const std::vector<std::int64_t>& lines, const std::vector<Timestamp>& stamps,
                 double declared_rate_hz, const EurocCheckOptions& options, IssueLog& log) {
  const StreamTiming timing = ComputeStreamTiming(stamps, declared_rate_hz, options.gap_periods);
  for (const std::size_t i : timing.gap_indices) {
    const double gap_s = ToSeconds(stamps[i] - stamps[i - 1]);
    log.Warning(csv, i < lines.size() ? lines[i] : 0,
                fmt::format("gap of {:.4f} s before this row ({:.1f} periods of {:.4g} s)", gap_s,
                            gap_s / timing.period_s, timing.period_s));
  }
  if (declared_rate_hz > 0.0 && timing.count >= 10 &&
      std::abs(timing.measured_rate_hz - declared_rate_hz) > kRateTolerance * declared_rate_hz) {
    log.Warning(csv, 0,
                fmt::format("{}: measured rate {:.3f} Hz differs from rate_hz {:.6g} of "
                            "sensor.yaml by more than {:.0f} %",
                            name, timing.measured_rate_hz, declared_rate_hz, 100 * kRateTolerance));
  }
}

void CheckImages(const EurocCameraStream& camera, IssueLog& log) {
  const CameraModel* model = camera.calibration.camera.get();
  for (std::size_t i = 0; i < camera.frames.size(); ++i) {
    try {
      const cv::Mat image = camera.LoadImage(i, ImageReadMode::kUnchanged);
      if (model != nullptr && (image.cols != model->width() || image.rows != model->height())) {
        log.Error(camera.csv, camera.csv_lines[i],
                  fmt::format("image {} is {}x{}, sensor.yaml says {}x{}",
                              camera.frames[i].image_path.string(), image.cols, image.rows,
                              model->width(), model->height()));
      }
    } catch (const InputError& error) {
      log.Error(error);
    }
  }
}

void CheckDepthImages(const EurocDepthStream& depth, IssueLog& log) {
  const CameraModel* model = depth.calibration.camera.get();
  for (std::size_t i = 0; i < depth.frames.size(); ++i) {
    try {
      const cv::Mat raw = depth.LoadDepthRaw(i);
      if (model != nullptr && (raw.cols != model->width() || raw.rows != model->height())) {
        log.Error(depth.csv, depth.csv_lines[i],
                  fmt::format("depth image {} is {}x{}, sensor.yaml says {}x{}",
                              depth.frames[i].image_path.string(), raw.cols, raw.rows,
                              model->width(), model->height()));
      }
    } catch (const InputError& error) {
      log.Error(error);
    }
  }
}

void CheckDropoutRanges(const EurocRangeStream& sonar, IssueLog& log) {
  for (std::size_t i = 0; i < sonar.samples.size(); ++i) {
    const RangeSample& s = sonar.samples[i];
    if (!s.valid && s.range_m != 0.0) {
      log.Warning(
          sonar.csv, i < sonar.csv_lines.size() ? sonar.csv_lines[i] : 0,
          fmt::format("dropout (valid 0) with range {} m; the range of a dropout is 0", s.range_m));
    }
  }
}

}  // namespace

void EurocCheckOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(gap_periods, 1.0);
  MAVIS_CHECK_OPTION_GT(max_issues_per_file, 0);
  EurocReaderOptions{.mav_folder = mav_folder}.Check();
}

std::string EurocCheckReport::Summary() const {
  return fmt::format("{}: {} error{}, {} warning{}", usable() ? "usable" : "not usable", num_errors,
                     num_errors == 1 ? "" : "s", num_warnings, num_warnings == 1 ? "" : "s");
}

EurocCheckReport CheckEurocDataset(const fs::path& path, const EurocCheckOptions& options) {
  options.Check();
  IssueLog log(IssueLog::Mode::kCollect, options.max_issues_per_file);
  const EurocDataset dataset =
      ReadEurocDataset(path, EurocReaderOptions{.mav_folder = options.mav_folder}, log);
  for (const auto& c : dataset.cameras) {
    if (options.decode_images) CheckImages(c, log);
    CheckTiming(c.name, c.csv, c.csv_lines, StampsOf(c.frames), c.calibration.rate_hz, options,
                log);
  }
  for (const auto& s : dataset.imus) {
    CheckTiming(s.name, s.csv, s.csv_lines, StampsOf(s.samples), s.calibration.rate_hz, options,
                log);
  }
  for (const auto& s : dataset.positions) {
    CheckTiming(s.name, s.csv, s.csv_lines, StampsOf(s.samples), s.rate_hz, options, log);
  }
  for (const auto& s : dataset.ground_truths) {
    CheckTiming(s.name, s.csv, s.csv_lines, StampsOf(s.samples), s.rate_hz, options, log);
  }
  for (const auto& s : dataset.ranges) {
    CheckDropoutRanges(s, log);
    CheckTiming(s.name, s.csv, s.csv_lines, StampsOf(s.samples), s.rate_hz, options, log);
  }
  for (const auto& s : dataset.altitudes) {
    CheckTiming(s.name, s.csv, s.csv_lines, StampsOf(s.samples), s.rate_hz, options, log);
  }
  for (const auto& s : dataset.navdata) {
    CheckTiming(s.name, s.csv, s.csv_lines, StampsOf(s.samples), s.rate_hz, options, log);
  }
  for (const auto& d : dataset.depth_cameras) {
    if (options.decode_images) CheckDepthImages(d, log);
    CheckTiming(d.name, d.csv, d.csv_lines, StampsOf(d.frames), d.rate_hz, options, log);
  }
  log.AddSuppressedSummaries();
  return {.path = path,
          .issues = log.issues(),
          .num_errors = log.num_errors(),
          .num_warnings = log.num_warnings()};
}

std::vector<EurocCheckReport> CheckEurocMavFolders(const fs::path& root,
                                                   const EurocCheckOptions& options) {
  options.Check();
  std::vector<fs::path> folders;
  try {
    folders = ListEurocMavFolders(root);
  } catch (const InputError&) {
    // Not a folder: the single check below reports it as its one error.
  }
  if (folders.empty()) return {CheckEurocDataset(root, options)};
  std::vector<EurocCheckReport> reports;
  for (const fs::path& folder : folders) reports.push_back(CheckEurocDataset(folder, options));
  return reports;
}

}  // namespace mavis::io
