#include "mavis/io/trajectory_file.h"

#include <cctype>
#include <iterator>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/io/field_reader.h"
#include "mavis/io/internal/rotation_checks.h"
#include "mavis/io/internal/text_file.h"
#include "mavis/io/kitti_odometry.h"
#include "mavis/io/tum_trajectory.h"

namespace mavis::io {

namespace {

constexpr Timestamp kKittiDefaultPeriodNs = 100'000'000;  // KITTI's nominal 10 Hz

// EuRoC/ASL csv: t_ns, p xyz, q wxyz, then anything (velocities, biases) which is ignored. A
// first line that is a header without '#' (some exporters write one) is skipped.
Trajectory ReadEurocCsvTrajectory(const std::filesystem::path& path) {
  const std::string text = internal::ReadWholeFile(path);
  Trajectory trajectory;
  trajectory.reserve(text.size() / 128);
  bool first_data_line = true;
  internal::ForEachLine(text, [&](std::string_view line, std::int64_t line_no) {
    if (IsCommentOrBlank(line)) return;
    const FieldReader f(line, path, line_no, ',');
    if (first_data_line) {
      first_data_line = false;
      const std::string& first = f.String(0);
      if (!first.empty() && (std::isalpha(static_cast<unsigned char>(first[0])) != 0)) return;
    }
    if (f.size() < 8)
      f.Fail(fmt::format("expected at least 8 fields (t_ns, p xyz, q wxyz), got {}", f.size()));
    const Timestamp t_ns = f.TimestampNs(0);
    if (!trajectory.empty() && t_ns <= trajectory.back().t_ns) {
      throw InputError(
          path, line_no,
          fmt::format("timestamp {} is not after the previous {}", t_ns, trajectory.back().t_ns));
    }
    const Eigen::Vector3d p = f.Vector3(1);
    const Eigen::Quaterniond q(f.Double(4), f.Double(5), f.Double(6), f.Double(7));
    trajectory.push_back({t_ns, SE3d(internal::RotationFromQuaternion(q, path, line_no), p)});
  });
  return trajectory;
}

TrajectoryFormat DetectFormat(const std::filesystem::path& path) {
  const std::string text = internal::ReadWholeFile(path);
  TrajectoryFormat format = TrajectoryFormat::kAuto;
  std::int64_t first_line = 0;
  std::size_t num_fields = 0;
  internal::ForEachLine(text, [&](std::string_view line, std::int64_t line_no) {
    if (first_line != 0 || IsCommentOrBlank(line)) return;
    first_line = line_no;
    if (line.find(',') != std::string_view::npos) {
      num_fields = FieldReader(line, path, line_no, ',').size();
      if (num_fields >= 8) format = TrajectoryFormat::kEurocCsv;
      return;
    }
    num_fields = FieldReader(line, path, line_no, ' ').size();
    if (num_fields == 8) format = TrajectoryFormat::kTum;
    if (num_fields == 12) format = TrajectoryFormat::kKitti;
  });
  if (first_line == 0)
    throw InputError(path, 0, "no data lines: cannot tell the trajectory format");
  if (format == TrajectoryFormat::kAuto) {
    throw InputError(path, first_line,
                     fmt::format("{} fields: not a trajectory format mavis knows (TUM: 8 "
                                 "space-separated, KITTI: 12, EuRoC csv: >= 8 comma-separated)",
                                 num_fields));
  }
  return format;
}

}  // namespace

const char* TrajectoryFormatName(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kAuto:
      return "auto";
    case TrajectoryFormat::kTum:
      return "tum";
    case TrajectoryFormat::kEurocCsv:
      return "euroc";
    case TrajectoryFormat::kKitti:
      return "kitti";
  }
  return "unknown";
}

TrajectoryFormat ParseTrajectoryFormat(const std::string& name) {
  if (name == "auto") return TrajectoryFormat::kAuto;
  if (name == "tum") return TrajectoryFormat::kTum;
  if (name == "euroc" || name == "csv") return TrajectoryFormat::kEurocCsv;
  if (name == "kitti") return TrajectoryFormat::kKitti;
  throw UserError(fmt::format("unknown trajectory format '{}' (auto, tum, euroc, kitti)", name));
}

TrajectoryFileInfo ReadTrajectoryFile(const std::filesystem::path& path, TrajectoryFormat format,
                                      const std::filesystem::path& kitti_times) {
  TrajectoryFileInfo info;
  info.format = format == TrajectoryFormat::kAuto ? DetectFormat(path) : format;
  switch (info.format) {
    case TrajectoryFormat::kTum:
      info.trajectory = ReadTumTrajectory(path);
      break;
    case TrajectoryFormat::kEurocCsv:
      info.trajectory = ReadEurocCsvTrajectory(path);
      break;
    case TrajectoryFormat::kKitti: {
      const std::vector<SE3d> poses = ReadKittiPoses(path);
      std::vector<Timestamp> stamps;
      if (!kitti_times.empty()) {
        stamps = ReadKittiTimes(kitti_times);
        if (stamps.size() < poses.size()) {
          throw InputError(kitti_times, 0,
                           fmt::format("has {} stamps for the {} poses of {}", stamps.size(),
                                       poses.size(), path.string()));
        }
        if (stamps.size() > poses.size()) {
          info.note = fmt::format("{} has {} stamps for {} poses; using the first {}",
                                  kitti_times.string(), stamps.size(), poses.size(), poses.size());
        }
      } else {
        for (std::size_t i = 0; i < poses.size(); ++i) {
          stamps.push_back(static_cast<Timestamp>(i) * kKittiDefaultPeriodNs);
        }
        info.note = fmt::format(
            "{}: KITTI poses carry no stamps and no times file was given; using index * 0.1 s",
            path.string());
      }
      info.trajectory.reserve(poses.size());
      for (std::size_t i = 0; i < poses.size(); ++i)
        info.trajectory.push_back({stamps[i], poses[i]});
      break;
    }
    case TrajectoryFormat::kAuto:
      MAVIS_CHECK(false, "DetectFormat returned kAuto");
  }
  if (!info.note.empty()) spdlog::warn("{}", info.note);
  return info;
}

Trajectory ReadTrajectory(const std::filesystem::path& path, TrajectoryFormat format,
                          const std::filesystem::path& kitti_times) {
  return ReadTrajectoryFile(path, format, kitti_times).trajectory;
}

void WriteTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                     TrajectoryFormat format) {
  if (format == TrajectoryFormat::kAuto) {
    format = path.extension() == ".csv" ? TrajectoryFormat::kEurocCsv : TrajectoryFormat::kTum;
  }
  switch (format) {
    case TrajectoryFormat::kTum:
      WriteTumTrajectory(path, trajectory);
      return;
    case TrajectoryFormat::kKitti:
      WriteKittiPoses(path, trajectory);
      return;
    case TrajectoryFormat::kEurocCsv: {
      std::string out = "#timestamp [ns],p_x [m],p_y [m],p_z [m],q_w [],q_x [],q_y [],q_z []\n";
      out.reserve(out.size() + trajectory.size() * 150);
      auto it = std::back_inserter(out);
      for (const StampedPose& pose : trajectory) {
        const Eigen::Vector3d& p = pose.T_world_x.translation();
        const Eigen::Quaterniond& q = pose.T_world_x.rotation().quaternion();
        fmt::format_to(it, "{},{},{},{},{},{},{},{}\n", pose.t_ns, p.x(), p.y(), p.z(), q.w(),
                       q.x(), q.y(), q.z());
      }
      internal::WriteWholeFile(path, out);
      return;
    }
    case TrajectoryFormat::kAuto:
      break;
  }
  MAVIS_CHECK(false, "unreachable trajectory format");
}

}  // namespace mavis::io
