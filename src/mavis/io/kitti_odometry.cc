#include "mavis/io/kitti_odometry.h"

#include <algorithm>
#include <cmath>
#include <iterator>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <opencv2/imgcodecs.hpp>

#include "mavis/base/errors.h"
#include "mavis/io/field_reader.h"
#include "mavis/io/internal/rotation_checks.h"
#include "mavis/io/internal/text_file.h"

namespace mavis::io {

namespace {

Eigen::Matrix<double, 3, 4> Read3x4(const FieldReader& f, std::size_t first) {
  Eigen::Matrix<double, 3, 4> m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = f.Double(first + static_cast<std::size_t>(4 * r + c));
  }
  return m;
}

SE3d PoseFrom3x4(const Eigen::Matrix<double, 3, 4>& m, const std::filesystem::path& path,
                 std::int64_t line_no) {
  const Eigen::Matrix3d R = m.leftCols<3>();
  return {internal::RotationFromMatrix(R, path, line_no), m.col(3)};
}

// P = K [I | t] for a rectified camera: the left 3x3 block is K itself.
KittiCamera CameraFromProjection(int index, const Eigen::Matrix<double, 3, 4>& P,
                                 const std::filesystem::path& path, std::int64_t line_no) {
  const Eigen::Matrix3d K = P.leftCols<3>();
  const double tolerance = 1e-9 * K.cwiseAbs().maxCoeff();
  if (!(K(0, 0) > 0.0 && K(1, 1) > 0.0) || std::abs(K(1, 0)) > tolerance ||
      std::abs(K(2, 0)) > tolerance || std::abs(K(2, 1)) > tolerance ||
      std::abs(K(2, 2) - 1.0) > 1e-9) {
    throw InputError(path, line_no,
                     fmt::format("P{} is not a rectified projection K [I | t] with fx, fy > 0 "
                                 "(left 3x3 must be [fx 0 cx; 0 fy cy; 0 0 1])",
                                 index));
  }
  if (std::abs(K(0, 1)) > tolerance) {
    throw InputError(
        path, line_no,
        fmt::format("P{} has skew {}, which the pinhole model cannot hold", index, K(0, 1)));
  }
  KittiCamera camera;
  camera.index = index;
  camera.P = P;
  camera.K = K;
  camera.t_cami_cam0 = K.inverse() * P.col(3);
  camera.baseline_m = -camera.t_cami_cam0.x();
  return camera;
}

}  // namespace

CameraParameters KittiCamera::parameters() const {
  CameraParameters p;
  p.camera_model = "pinhole";
  p.distortion_model = "none";
  p.intrinsics = {K(0, 0), K(1, 1), K(0, 2), K(1, 2)};
  return p;
}

const KittiCamera* KittiCalibration::camera(int index) const {
  for (const KittiCamera& c : cameras) {
    if (c.index == index) return &c;
  }
  return nullptr;
}

std::vector<SE3d> ReadKittiPoses(const std::filesystem::path& path) {
  const std::string text = internal::ReadWholeFile(path);
  std::vector<SE3d> poses;
  poses.reserve(text.size() / 100);
  internal::ForEachLine(text, [&](std::string_view line, std::int64_t line_no) {
    if (IsCommentOrBlank(line)) return;
    const FieldReader f(line, path, line_no, ' ');
    f.ExpectSize(12);
    poses.push_back(PoseFrom3x4(Read3x4(f, 0), path, line_no));
  });
  return poses;
}

std::vector<Timestamp> ReadKittiTimes(const std::filesystem::path& path) {
  const std::string text = internal::ReadWholeFile(path);
  std::vector<Timestamp> stamps;
  internal::ForEachLine(text, [&](std::string_view line, std::int64_t line_no) {
    if (IsCommentOrBlank(line)) return;
    const FieldReader f(line, path, line_no, ' ');
    f.ExpectSize(1);
    const Timestamp t_ns = f.SecondsAsNs(0);
    if (!stamps.empty() && t_ns <= stamps.back()) {
      throw InputError(path, line_no,
                       fmt::format("time {} s is not after the previous {} s", FormatSeconds(t_ns),
                                   FormatSeconds(stamps.back())));
    }
    stamps.push_back(t_ns);
  });
  return stamps;
}

KittiCalibration ReadKittiCalibration(const std::filesystem::path& path) {
  const std::string text = internal::ReadWholeFile(path);
  KittiCalibration calib;
  internal::ForEachLine(text, [&](std::string_view line, std::int64_t line_no) {
    if (IsCommentOrBlank(line)) return;
    const auto colon = line.find(':');
    if (colon == std::string_view::npos) {
      throw InputError(path, line_no, "expected 'KEY: values' (e.g. 'P0: 12 numbers')");
    }
    const std::string key(line.substr(0, colon));
    const std::string_view values = line.substr(colon + 1);
    const bool is_projection = key.size() == 2 && key[0] == 'P' && key[1] >= '0' && key[1] <= '9';
    if (!is_projection && key != "Tr") {
      spdlog::debug("{}:{}: ignoring calibration key '{}'", path.string(), line_no, key);
      return;
    }
    const FieldReader f(values, path, line_no, ' ');
    f.ExpectSize(12);
    const Eigen::Matrix<double, 3, 4> m = Read3x4(f, 0);
    if (key == "Tr") {
      if (calib.T_cam0_velo) throw InputError(path, line_no, "Tr appears twice");
      calib.T_cam0_velo = PoseFrom3x4(m, path, line_no);
      return;
    }
    const int index = key[1] - '0';
    if (calib.camera(index) != nullptr) throw InputError(path, line_no, key + " appears twice");
    calib.cameras.push_back(CameraFromProjection(index, m, path, line_no));
  });
  const KittiCamera* camera0 = calib.camera(0);
  if (camera0 == nullptr) throw InputError(path, 0, "no P0 line (camera 0 projection)");
  calib.camera0 = camera0->parameters();
  return calib;
}

namespace {

// Indices of the files named NNNNNN.png in `folder`, sorted.
std::vector<int> ListFrameIndices(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) throw InputError(folder, 0, "no image folder");
  std::vector<int> indices;
  std::filesystem::directory_iterator it(folder, ec);
  if (ec) throw InputError(folder, 0, fmt::format("cannot list the folder: {}", ec.message()));
  for (const auto& entry : it) {
    const std::string name = entry.path().filename().string();
    if (name.size() != 10 || name.substr(6) != ".png") continue;
    if (!std::all_of(name.begin(), name.begin() + 6, [](char c) { return c >= '0' && c <= '9'; })) {
      continue;
    }
    indices.push_back(std::stoi(name.substr(0, 6)));
  }
  std::sort(indices.begin(), indices.end());
  return indices;
}

std::string FrameName(int index) { return fmt::format("{:06d}.png", index); }

}  // namespace

KittiSequence ReadKittiSequence(const std::filesystem::path& sequence_dir,
                                const std::filesystem::path& poses,
                                const std::string& image_folder) {
  KittiSequence seq;
  seq.dir = sequence_dir;
  seq.calibration = ReadKittiCalibration(sequence_dir / "calib.txt");
  const std::filesystem::path times_path = sequence_dir / "times.txt";
  const std::vector<Timestamp> stamps = ReadKittiTimes(times_path);

  const std::filesystem::path folder = sequence_dir / image_folder;
  const std::vector<int> indices = ListFrameIndices(folder);
  if (indices.empty()) throw InputError(folder, 0, "no NNNNNN.png images");
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] != static_cast<int>(i)) {
      throw InputError(folder / FrameName(static_cast<int>(i)), 0,
                       fmt::format("missing, but {} exists: frames must run from 000000 without "
                                   "gaps",
                                   FrameName(indices.back())));
    }
  }
  const std::size_t num_frames = indices.size();
  if (stamps.size() < num_frames) {
    throw InputError(times_path, 0,
                     fmt::format("has {} stamps, but {} has {} images", stamps.size(), image_folder,
                                 num_frames));
  }
  std::vector<std::string> notes;
  if (stamps.size() > num_frames) {
    notes.push_back(fmt::format("times.txt has {} stamps; using the first {} ({} images present)",
                                stamps.size(), num_frames, image_folder));
  }
  seq.frames.reserve(num_frames);
  for (std::size_t i = 0; i < num_frames; ++i) {
    seq.frames.push_back({static_cast<int>(i), stamps[i], folder / FrameName(static_cast<int>(i))});
  }

  const cv::Mat first = cv::imread(seq.frames.front().image.string(), cv::IMREAD_UNCHANGED);
  if (first.empty()) throw InputError(seq.frames.front().image, 0, "cannot decode image");
  seq.calibration.camera0.width = first.cols;
  seq.calibration.camera0.height = first.rows;

  if (!poses.empty()) {
    const std::vector<SE3d> T_world_cam0 = ReadKittiPoses(poses);
    if (T_world_cam0.size() < num_frames) {
      throw InputError(poses, 0,
                       fmt::format("has {} poses, but {} has {} images", T_world_cam0.size(),
                                   image_folder, num_frames));
    }
    if (T_world_cam0.size() > num_frames) {
      notes.push_back(fmt::format("{} has {} poses; using the first {}", poses.filename().string(),
                                  T_world_cam0.size(), num_frames));
    }
    seq.ground_truth.reserve(num_frames);
    for (std::size_t i = 0; i < num_frames; ++i) {
      seq.ground_truth.push_back({stamps[i], T_world_cam0[i]});
    }
  }
  seq.note = fmt::format("{}", fmt::join(notes, "; "));
  if (!seq.note.empty()) spdlog::info("{}: {}", sequence_dir.string(), seq.note);
  return seq;
}

void WriteKittiPoses(const std::filesystem::path& path, const std::vector<SE3d>& poses) {
  std::string out;
  out.reserve(poses.size() * 200);
  auto it = std::back_inserter(out);
  for (const SE3d& T : poses) {
    const Eigen::Matrix<double, 3, 4> m = T.matrix3x4();
    fmt::format_to(it, "{} {} {} {} {} {} {} {} {} {} {} {}\n", m(0, 0), m(0, 1), m(0, 2), m(0, 3),
                   m(1, 0), m(1, 1), m(1, 2), m(1, 3), m(2, 0), m(2, 1), m(2, 2), m(2, 3));
  }
  internal::WriteWholeFile(path, out);
}

void WriteKittiPoses(const std::filesystem::path& path, const Trajectory& trajectory) {
  std::vector<SE3d> poses;
  poses.reserve(trajectory.size());
  for (const StampedPose& p : trajectory) poses.push_back(p.T_world_x);
  WriteKittiPoses(path, poses);
}

void WriteKittiTimes(const std::filesystem::path& path, const std::vector<Timestamp>& stamps) {
  std::string out;
  out.reserve(stamps.size() * 16);
  for (const Timestamp t_ns : stamps) out.append(FormatSeconds(t_ns)).append("\n");
  internal::WriteWholeFile(path, out);
}

}  // namespace mavis::io
