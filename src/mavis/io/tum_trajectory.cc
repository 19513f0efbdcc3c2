#include "mavis/io/tum_trajectory.h"

#include <iterator>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/io/field_reader.h"
#include "mavis/io/internal/rotation_checks.h"
#include "mavis/io/internal/text_file.h"

namespace mavis::io {

void TumWriteOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(time_decimals, 0);
  MAVIS_CHECK_OPTION_LE(time_decimals, 9);
}

Trajectory ReadTumTrajectory(const std::filesystem::path& path, const TumReadOptions& options) {
  const std::string text = internal::ReadWholeFile(path);
  Trajectory trajectory;
  trajectory.reserve(text.size() / 64);
  std::int64_t num_dropped = 0;
  internal::ForEachLine(text, [&](std::string_view line, std::int64_t line_no) {
    if (IsCommentOrBlank(line)) return;
    const FieldReader f(line, path, line_no, ' ');
    f.ExpectSize(8);
    const Timestamp t_ns = f.SecondsAsNs(0);
    if (!trajectory.empty() && t_ns <= trajectory.back().t_ns) {
      if (t_ns == trajectory.back().t_ns && options.drop_duplicate_stamps) {
        ++num_dropped;
        return;
      }
      throw InputError(path, line_no,
                       fmt::format("timestamp {} is {} the previous one", FormatSeconds(t_ns),
                                   t_ns == trajectory.back().t_ns ? "a repeat of" : "before"));
    }
    const Eigen::Vector3d t = f.Vector3(1);
    const Eigen::Quaterniond q(f.Double(7), f.Double(4), f.Double(5), f.Double(6));
    trajectory.push_back({t_ns, SE3d(internal::RotationFromQuaternion(q, path, line_no), t)});
  });
  if (num_dropped > 0) {
    spdlog::warn("{}: dropped {} poses with a repeated timestamp", path.string(), num_dropped);
  }
  return trajectory;
}

namespace {

void AppendSeconds(Timestamp t_ns, int decimals, std::string* out) {
  if (decimals == 9) {
    out->append(FormatSeconds(t_ns));
    return;
  }
  Timestamp unit = 1;
  for (int i = decimals; i < 9; ++i) unit *= 10;
  // Round half away from zero in integers: a double would lose the last digits at 1e9 s.
  const Timestamp rounded = (t_ns >= 0 ? (t_ns + unit / 2) / unit : -((-t_ns + unit / 2) / unit));
  const std::string s = FormatSeconds(rounded * unit);  // "s.nnnnnnnnn"
  out->append(s, 0, s.size() - static_cast<std::size_t>(9 - decimals) - (decimals == 0 ? 1 : 0));
}

}  // namespace

std::string FormatTumTrajectory(const Trajectory& trajectory, const TumWriteOptions& options) {
  options.Check();
  std::string out;
  out.reserve(trajectory.size() * 160);
  if (!options.comment.empty()) {
    internal::ForEachLine(options.comment, [&](std::string_view line, std::int64_t) {
      out.append("# ").append(line).append("\n");
    });
  }
  auto it = std::back_inserter(out);
  for (const StampedPose& pose : trajectory) {
    AppendSeconds(pose.t_ns, options.time_decimals, &out);
    const Eigen::Vector3d& t = pose.T_world_x.translation();
    const Eigen::Quaterniond& q = pose.T_world_x.rotation().quaternion();
    fmt::format_to(it, " {} {} {} {} {} {} {}\n", t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  }
  return out;
}

void WriteTumTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                        const TumWriteOptions& options) {
  internal::WriteWholeFile(path, FormatTumTrajectory(trajectory, options));
}

}  // namespace mavis::io
