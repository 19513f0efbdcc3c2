#include "mavis/pipelines/slam_dataset.h"

#include <algorithm>
#include <system_error>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "mavis/base/errors.h"
#include "mavis/cameras/camera_factory.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/kitti_odometry.h"

namespace mavis::pipelines {
namespace fs = std::filesystem;

namespace {

bool IsDir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool IsFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

bool IsKittiSequence(const fs::path& dir) {
  return IsFile(dir / "calib.txt") && IsFile(dir / "times.txt");
}

// The KITTI image folder of a --camera value: "" / "cam0" / "image_0" / "0" -> image_0.
std::string KittiImageFolder(const std::string& camera, const fs::path& sequence) {
  if (camera.empty()) return "image_0";
  std::string digits;
  for (const std::string prefix : {"image_", "cam", ""}) {
    if (camera.rfind(prefix, 0) == 0) {
      digits = camera.substr(prefix.size());
      break;
    }
  }
  if (digits.empty() || !std::all_of(digits.begin(), digits.end(), ::isdigit)) {
    throw InputError(
        sequence, 0,
        fmt::format("camera '{}' is not a KITTI camera (cam0..cam3 or image_0..image_3)", camera));
  }
  return "image_" + digits;
}

SlamDataset OpenKitti(const fs::path& given, const fs::path& sequence, const fs::path& poses,
                      const SlamDatasetOptions& options) {
  const std::string folder = KittiImageFolder(options.camera, sequence);
  if (!IsDir(sequence / folder)) {
    throw InputError(sequence, 0,
                     fmt::format("dataset has no camera {} (no {}/ folder)",
                                 options.camera.empty() ? "cam0" : options.camera, folder));
  }
  const io::KittiSequence seq = io::ReadKittiSequence(sequence, poses, folder);
  const int index = std::stoi(folder.substr(6));
  const io::KittiCamera* kitti_camera = seq.calibration.camera(index);
  if (kitti_camera == nullptr) {
    throw InputError(sequence / "calib.txt", 0, fmt::format("no P{} for {}/", index, folder));
  }
  CameraParameters params = kitti_camera->parameters();
  params.width = seq.calibration.camera0.width;  // all KITTI cameras share the rectified size
  params.height = seq.calibration.camera0.height;
  SlamDataset d;
  d.path = given;
  d.format = SlamDatasetFormat::kKitti;
  d.camera_name = folder;
  d.camera = CreateCamera(params);
  for (const io::KittiFrame& f : seq.frames) {
    d.images.push_back({f.t_ns, f.image, sequence / "times.txt", f.index + 1});
  }
  if (!seq.ground_truth.empty()) {
    // The poses are camera 0's; a rectified camera i sits at t_cami_cam0 from it, unrotated.
    const SE3d T_cam0_cami(SO3d(), -kitti_camera->t_cami_cam0);
    for (const StampedPose& p : seq.ground_truth) {
      d.ground_truth.push_back({p.t_ns, p.T_world_x * T_cam0_cami});
    }
    d.ground_truth_source = (poses.parent_path().filename() / poses.filename()).string();
  }
  if (!seq.note.empty()) d.notes.push_back(seq.note);
  return d;
}

SlamDataset OpenEuroc(const fs::path& given, const SlamDatasetOptions& options) {
  io::EurocReaderOptions read;
  if (!options.mav_folder.empty()) read.mav_folder = options.mav_folder;
  const io::EurocDataset dataset = io::ReadEurocDataset(given, read);
  if (dataset.cameras.empty()) {
    throw InputError(dataset.mav0_dir, 0, "dataset has no camera (no cam*/ folder)");
  }
  const io::EurocCameraStream* camera =
      options.camera.empty() ? &dataset.cameras.front() : dataset.FindCamera(options.camera);
  if (camera == nullptr) {
    std::vector<std::string> names;
    for (const io::EurocCameraStream& c : dataset.cameras) names.push_back(c.name);
    throw InputError(dataset.mav0_dir, 0,
                     fmt::format("dataset has no camera '{}' (it has {})", options.camera,
                                 fmt::join(names, ", ")));
  }
  if (camera->calibration.camera == nullptr) {
    throw InputError(camera->csv.parent_path() / "sensor.yaml", 0, "camera has no intrinsics");
  }
  if (camera->frames.empty()) throw InputError(camera->csv, 0, "camera lists no images");
  SlamDataset d;
  d.path = given;
  d.format = SlamDatasetFormat::kEuroc;
  d.camera_name = camera->name;
  d.camera = camera->calibration.camera;
  d.T_body_cam = camera->calibration.T_body_cam;
  for (std::size_t i = 0; i < camera->frames.size(); ++i) {
    d.images.push_back({camera->frames[i].t_ns, camera->frames[i].image_path, camera->csv,
                        i < camera->csv_lines.size() ? camera->csv_lines[i] : 0});
  }
  if (!dataset.ground_truths.empty()) {
    const io::EurocGroundTruthStream& gt = dataset.ground_truths.front();
    for (const GroundTruthSample& s : gt.samples) {
      d.ground_truth.push_back({s.t_ns, s.T_world_body * d.T_body_cam});
    }
    d.ground_truth_source = gt.name;
  }
  for (const io::DatasetIssue& issue : dataset.warnings) d.notes.push_back(issue.ToString());
  return d;
}

}  // namespace

const char* ToString(SlamDatasetFormat format) {
  return format == SlamDatasetFormat::kKitti ? "kitti" : "euroc";
}

cv::Mat SlamDataset::LoadImage(std::size_t i) const {
  MAVIS_CHECK(i < images.size(), "image {} of {}", i, images.size());
  const SlamImageRef& ref = images[i];
  std::error_code ec;
  if (!fs::exists(ref.image, ec)) {
    throw InputError(ref.listed_in, ref.line,
                     fmt::format("image {} is missing", ref.image.string()));
  }
  if (fs::file_size(ref.image, ec) == 0) {
    throw InputError(ref.listed_in, ref.line, fmt::format("image {} is empty", ref.image.string()));
  }
  cv::Mat image;
  try {
    image = cv::imread(ref.image.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    throw InputError(ref.listed_in, ref.line,
                     fmt::format("image {} cannot be decoded: {}", ref.image.string(), e.what()));
  }
  if (image.empty()) {
    throw InputError(ref.listed_in, ref.line,
                     fmt::format("image {} cannot be decoded", ref.image.string()));
  }
  if (image.cols != camera->width() || image.rows != camera->height()) {
    throw InputError(
        ref.listed_in, ref.line,
        fmt::format("image {} is {}x{}, but camera {} is {}x{}", ref.image.string(), image.cols,
                    image.rows, camera_name, camera->width(), camera->height()));
  }
  return image;
}

SlamDataset OpenSlamDataset(const fs::path& path, const SlamDatasetOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, 0, "no such dataset folder");
  if (!IsDir(path)) throw InputError(path, 0, "is a file; expected a dataset folder");
  // KITTI: the root (sequences/NN + poses/NN.txt) or a sequence folder itself.
  if (IsKittiSequence(path)) {
    const fs::path canonical = fs::weakly_canonical(path, ec);
    const fs::path poses =
        canonical.parent_path().parent_path() / "poses" / (canonical.filename().string() + ".txt");
    return OpenKitti(path, path, IsFile(poses) ? poses : fs::path(), options);
  }
  if (IsDir(path / "sequences")) {
    std::vector<fs::path> sequences;
    for (const fs::directory_entry& e : fs::directory_iterator(path / "sequences", ec)) {
      if (e.is_directory() && IsKittiSequence(e.path())) sequences.push_back(e.path());
    }
    std::sort(sequences.begin(), sequences.end());
    if (sequences.empty()) {
      throw InputError(path / "sequences", 0,
                       "no KITTI sequence (a folder with calib.txt and times.txt)");
    }
    if (sequences.size() > 1) {
      throw InputError(path / "sequences", 0,
                       fmt::format("{} sequences; give one of them, e.g. {}", sequences.size(),
                                   sequences.front().string()));
    }
    const fs::path poses = path / "poses" / (sequences.front().filename().string() + ".txt");
    return OpenKitti(path, sequences.front(), IsFile(poses) ? poses : fs::path(), options);
  }
  return OpenEuroc(path, options);
}

Trajectory GroundTruthAtStamps(const Trajectory& gt, const std::vector<Timestamp>& t_ns,
                               Timestamp max_gap_ns) {
  Trajectory out;
  if (gt.empty()) return out;
  for (const Timestamp t : t_ns) {
    auto it = std::lower_bound(gt.begin(), gt.end(), t,
                               [](const StampedPose& p, Timestamp s) { return p.t_ns < s; });
    if (it == gt.end()) continue;
    if (it->t_ns == t) {
      out.push_back({t, it->T_world_x});
      continue;
    }
    if (it == gt.begin()) continue;
    const StampedPose& a = *(it - 1);
    const StampedPose& b = *it;
    if (b.t_ns - a.t_ns > max_gap_ns) continue;
    const double alpha = static_cast<double>(t - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
    out.push_back({t, SE3d::Interpolate(a.T_world_x, b.T_world_x, alpha)});
  }
  return out;
}

}  // namespace mavis::pipelines
