#include "mavis/pipelines/recon_input.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "mavis/io/tum_trajectory.h"

namespace mavis::pipelines {

namespace fs = std::filesystem;

namespace {

bool IsImageFile(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".ppm" || ext == ".pgm" ||
         ext == ".tif" || ext == ".tiff" || ext == ".bmp";
}

std::vector<std::string> ListImages(const fs::path& folder) {
  std::vector<std::string> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    if (entry.is_regular_file() && IsImageFile(entry.path())) {
      names.push_back(entry.path().filename().string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

// Numbers of a whitespace-separated text file, each with its line.
struct Number {
  double value;
  std::int64_t line;
};
std::vector<Number> ReadNumbers(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  std::vector<Number> numbers;
  std::string line;
  for (std::int64_t no = 1; std::getline(in, line); ++no) {
    std::istringstream words(line);
    std::string word;
    while (words >> word) {
      double v = 0.0;
      const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
      if (ec != std::errc() || end != word.data() + word.size() || !std::isfinite(v)) {
        throw InputError(path, no, fmt::format("'{}' is not a number", word));
      }
      numbers.push_back({v, no});
    }
  }
  return numbers;
}

Eigen::Matrix3d ReadKFile(const fs::path& path) {
  const std::vector<Number> n = ReadNumbers(path);
  if (n.size() != 9) {
    throw InputError(path, n.empty() ? 0 : n.back().line,
                     fmt::format("expected a 3x3 intrinsic matrix (9 numbers), got {}", n.size()));
  }
  Eigen::Matrix3d K;
  for (int k = 0; k < 9; ++k) K(k / 3, k % 3) = n[k].value;
  if (K(0, 0) <= 0.0 || K(1, 1) <= 0.0 || std::abs(K(2, 2) - 1.0) > 1e-9) {
    throw InputError(path, n[0].line, "not an intrinsic matrix (fx, fy > 0, K(2,2) = 1)");
  }
  return K;
}

// Strecha's NAME.camera: K, distortion (3), R_world_cam (rows as written), C, width height.
recon::GroundTruthCamera ReadStrechaCamera(const fs::path& path, const std::string& name) {
  const std::vector<Number> n = ReadNumbers(path);
  if (n.size() != 26) {
    throw InputError(path, 0,
                     fmt::format("expected 26 numbers (K, 3 distortion terms, R, C, "
                                 "width height), got {}",
                                 n.size()));
  }
  recon::GroundTruthCamera camera;
  camera.name = name;
  for (int k = 0; k < 9; ++k) camera.K(k / 3, k % 3) = n[k].value;
  Eigen::Matrix3d R_world_cam;
  for (int k = 0; k < 9; ++k) R_world_cam(k / 3, k % 3) = n[12 + k].value;
  const Eigen::Vector3d C(n[21].value, n[22].value, n[23].value);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R_world_cam,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if ((R - R_world_cam).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0.0) {
    throw InputError(path, n[12].line, "R is not a rotation");
  }
  const SO3d R_cam_world = SO3d::FromMatrix(R.transpose());
  camera.T_cam_world = SE3d(R_cam_world, -(R_cam_world * C));
  return camera;
}

// Middlebury NAME_par.txt.
std::vector<recon::GroundTruthCamera> ReadMiddleburyPar(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  std::string line;
  std::vector<recon::GroundTruthCamera> cameras;
  std::int64_t count = -1;
  for (std::int64_t no = 1; std::getline(in, line); ++no) {
    std::istringstream words(line);
    std::vector<std::string> fields;
    std::string w;
    while (words >> w) fields.push_back(w);
    if (fields.empty()) continue;
    if (count < 0) {
      if (fields.size() != 1) throw InputError(path, no, "expected the number of images");
      count = std::stoll(fields[0]);
      continue;
    }
    if (fields.size() != 22) {
      throw InputError(
          path, no,
          fmt::format("expected name and 21 numbers (K R t), got {} fields", fields.size()));
    }
    double v[21];
    for (int k = 0; k < 21; ++k) {
      const std::string& f = fields[k + 1];
      const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v[k]);
      if (ec != std::errc() || end != f.data() + f.size() || !std::isfinite(v[k])) {
        throw InputError(path, no, fmt::format("field {}: '{}' is not a number", k + 2, f));
      }
    }
    recon::GroundTruthCamera camera;
    camera.name = fields[0];
    Eigen::Matrix3d R;
    for (int k = 0; k < 9; ++k) {
      camera.K(k / 3, k % 3) = v[k];
      R(k / 3, k % 3) = v[9 + k];
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix3d Rn = svd.matrixU() * svd.matrixV().transpose();
    if ((Rn - R).cwiseAbs().maxCoeff() > 1e-3 || Rn.determinant() < 0.0) {
      throw InputError(path, no, "R is not a rotation");
    }
    camera.T_cam_world = SE3d(SO3d::FromMatrix(Rn), Eigen::Vector3d(v[18], v[19], v[20]));
    cameras.push_back(camera);
  }
  if (count >= 0 && count != static_cast<std::int64_t>(cameras.size())) {
    throw InputError(path, 1, fmt::format("says {} images, lists {}", count, cameras.size()));
  }
  return cameras;
}

// Descends into a dataset root that holds one folder and no images, and into `images`.
fs::path FindImageFolder(fs::path folder) {
  for (int depth = 0; depth < 3; ++depth) {
    if (!ListImages(folder).empty()) return folder;
    if (fs::is_directory(folder / "images")) {
      folder = folder / "images";
      continue;
    }
    std::vector<fs::path> subfolders;
    for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
      if (entry.is_directory()) subfolders.push_back(entry.path());
    }
    if (subfolders.size() != 1) break;
    folder = subfolders[0];
  }
  return folder;
}

SparseCamera CameraFromK(const Eigen::Matrix3d& K, int width, int height) {
  SparseCamera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = K(0, 0);
  camera.fy = K(1, 1);
  camera.cx = K(0, 2);
  camera.cy = K(1, 2);
  return camera;
}

// Pixel-centre convention: a pixel centre u maps to (u + 0.5) s - 0.5.
Eigen::Matrix3d ScaleK(Eigen::Matrix3d K, double s) {
  K(0, 0) *= s;
  K(1, 1) *= s;
  K(0, 1) *= s;
  K(0, 2) = (K(0, 2) + 0.5) * s - 0.5;
  K(1, 2) = (K(1, 2) + 0.5) * s - 0.5;
  return K;
}

std::optional<Timestamp> StampFromName(const std::string& name) {
  const std::string stem = fs::path(name).stem().string();
  if (stem.empty()) return std::nullopt;
  const bool digits_only =
      std::all_of(stem.begin(), stem.end(), [](char c) { return std::isdigit(c); });
  if (digits_only && stem.size() >= 10) return static_cast<Timestamp>(std::stoll(stem));
  const std::size_t dot = stem.find('.');
  if (dot != std::string::npos && dot > 0) {
    std::string whole = stem.substr(0, dot), frac = stem.substr(dot + 1);
    const auto all_digits = [](const std::string& s) {
      return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(c); });
    };
    if (all_digits(whole) && all_digits(frac)) {
      frac = (frac + "000000000").substr(0, 9);
      return static_cast<Timestamp>(std::stoll(whole) * 1000000000LL + std::stoll(frac));
    }
  }
  return std::nullopt;
}

std::vector<std::optional<SE3d>> MatchKnownPoses(const fs::path& tum,
                                                 const std::vector<std::string>& names) {
  const Trajectory trajectory = io::ReadTumTrajectory(tum);
  std::vector<std::optional<SE3d>> poses(names.size());
  bool all_stamped = true;
  for (const std::string& name : names)
    all_stamped = all_stamped && StampFromName(name).has_value();
  if (all_stamped) {
    constexpr Timestamp kMaxGapNs = 5'000'000;  // 5 ms
    int matched = 0;
    for (std::size_t i = 0; i < names.size(); ++i) {
      const Timestamp t = *StampFromName(names[i]);
      const auto it =
          std::lower_bound(trajectory.begin(), trajectory.end(), t,
                           [](const StampedPose& p, Timestamp s) { return p.t_ns < s; });
      const StampedPose* best = nullptr;
      if (it != trajectory.end()) best = &*it;
      if (it != trajectory.begin() &&
          (best == nullptr || t - std::prev(it)->t_ns < best->t_ns - t)) {
        best = &*std::prev(it);
      }
      if (best != nullptr && std::llabs(best->t_ns - t) <= kMaxGapNs) {
        poses[i] = best->T_world_x.inverse();
        ++matched;
      }
    }
    if (matched < 2) {
      throw InputError(tum, 0,
                       fmt::format("only {} of {} images have a pose within 5 ms of their "
                                   "time stamp",
                                   matched, names.size()));
    }
    return poses;
  }
  if (trajectory.size() != names.size()) {
    throw InputError(tum, 0,
                     fmt::format("{} poses for {} images whose names are not time stamps: "
                                 "cannot match them",
                                 trajectory.size(), names.size()));
  }
  for (std::size_t i = 0; i < names.size(); ++i) poses[i] = trajectory[i].T_world_x.inverse();
  return poses;
}

}  // namespace

void ReconInputOptions::Check() const { MAVIS_CHECK_OPTION_GE(max_size_px, 0); }

ReconInput LoadReconInput(const fs::path& images_or_dataset, const ReconInputOptions& options,
                          const std::function<void(int done, int total)>& progress) {
  options.Check();
  if (!fs::is_directory(images_or_dataset)) {
    throw InputError(images_or_dataset, 0, "not a folder of images");
  }
  ReconInput input;
  input.image_root = FindImageFolder(images_or_dataset);
  input.names = ListImages(input.image_root);
  if (input.names.size() < 2) {
    throw InputError(input.image_root, 0,
                     fmt::format("found {} image{}; structure from motion needs at least 2",
                                 input.names.size(), input.names.size() == 1 ? "" : "s"));
  }
  const int n = static_cast<int>(input.names.size());
  input.images.resize(n);
  input.scales.assign(n, 1.0);
  std::vector<cv::Size> original_size(n);
  for (int i = 0; i < n; ++i) {
    const fs::path path = input.image_root / input.names[i];
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (image.empty()) throw InputError(path, 0, "cannot read the image (corrupt or not an image)");
    original_size[i] = image.size();
    const int longest = std::max(image.cols, image.rows);
    if (options.max_size_px > 0 && longest > options.max_size_px) {
      const double s = static_cast<double>(options.max_size_px) / longest;
      cv::Mat small;
      cv::resize(image, small,
                 cv::Size(static_cast<int>(std::lround(image.cols * s)),
                          static_cast<int>(std::lround(image.rows * s))),
                 0, 0, cv::INTER_AREA);
      input.scales[i] = static_cast<double>(small.cols) / image.cols;
      image = small;
    }
    input.images[i] = image;
    if (progress) progress(i + 1, n);
  }

  // Intrinsics: Middlebury par file, K.txt, or a guess.
  std::vector<fs::path> par_files;
  for (const fs::directory_entry& entry : fs::directory_iterator(input.image_root)) {
    const std::string file = entry.path().filename().string();
    if (file.size() > 8 && file.ends_with("_par.txt")) par_files.push_back(entry.path());
  }
  std::sort(par_files.begin(), par_files.end());
  std::vector<std::optional<Eigen::Matrix3d>> K_original(n);
  if (!par_files.empty()) {
    const std::vector<recon::GroundTruthCamera> par = ReadMiddleburyPar(par_files[0]);
    std::map<std::string, recon::GroundTruthCamera> by_name;
    for (const auto& c : par) by_name[c.name] = c;
    for (int i = 0; i < n; ++i) {
      const auto it = by_name.find(input.names[i]);
      if (it == by_name.end()) continue;
      K_original[i] = it->second.K;
      recon::GroundTruthCamera truth = it->second;
      truth.K = ScaleK(truth.K, input.scales[i]);
      input.ground_truth.push_back(truth);
    }
    input.calibration_source = par_files[0].filename().string();
    input.ground_truth_source = par_files[0].filename().string();
  } else if (fs::is_regular_file(input.image_root / "K.txt")) {
    const Eigen::Matrix3d K = ReadKFile(input.image_root / "K.txt");
    for (int i = 0; i < n; ++i) K_original[i] = K;
    input.calibration_source = "K.txt";
  }
  const fs::path strecha = input.image_root.parent_path() / "gt_dense_cameras";
  if (input.ground_truth.empty() && fs::is_directory(strecha)) {
    for (int i = 0; i < n; ++i) {
      const fs::path file = strecha / (input.names[i] + ".camera");
      if (!fs::is_regular_file(file)) continue;
      recon::GroundTruthCamera truth = ReadStrechaCamera(file, input.names[i]);
      if (!K_original[i]) K_original[i] = truth.K;
      truth.K = ScaleK(truth.K, input.scales[i]);
      input.ground_truth.push_back(truth);
    }
    input.ground_truth_source = "gt_dense_cameras/*.camera";
    if (input.calibration_source.empty()) input.calibration_source = input.ground_truth_source;
  }
  const bool all_calibrated = std::all_of(K_original.begin(), K_original.end(),
                                          [](const auto& K) { return K.has_value(); });
  input.calibrated = all_calibrated;
  if (!all_calibrated) {
    if (!input.calibration_source.empty()) {
      spdlog::warn("recon: {} does not calibrate every image; guessing all focal lengths",
                   input.calibration_source);
    }
    input.calibration_source = "guessed (focal 1.2 x the longer side, centred)";
  }
  // One camera per distinct (intrinsics, size).
  std::map<std::vector<double>, int> camera_of;
  input.image_camera.resize(n);
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix3d K;
    if (all_calibrated) {
      K = *K_original[i];
    } else {
      const double f = 1.2 * std::max(original_size[i].width, original_size[i].height);
      K << f, 0, 0.5 * original_size[i].width - 0.5, 0, f, 0.5 * original_size[i].height - 0.5, 0,
          0, 1;
    }
    const SparseCamera camera =
        CameraFromK(ScaleK(K, input.scales[i]), input.images[i].cols, input.images[i].rows);
    const std::vector<double> key = {camera.fx,
                                     camera.fy,
                                     camera.cx,
                                     camera.cy,
                                     static_cast<double>(camera.width),
                                     static_cast<double>(camera.height)};
    const auto [it, inserted] = camera_of.try_emplace(key, static_cast<int>(input.cameras.size()));
    if (inserted) {
      input.cameras.push_back(camera);
      input.cameras.back().id = static_cast<std::uint32_t>(input.cameras.size());
    }
    input.image_camera[i] = it->second;
  }
  if (!options.known_poses_tum.empty()) {
    input.known_T_cam_world = MatchKnownPoses(options.known_poses_tum, input.names);
  }
  return input;
}

}  // namespace mavis::pipelines
