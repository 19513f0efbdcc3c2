// `mavis calib`: calibration of a dataset as other tools want it.
//   mavis calib export DATASET --out DIR    Kalibr camchain.yaml + imu.yaml from EuRoC sensor.yaml
//   mavis calib rectify DATASET --out DIR   rectified stereo pair with epipolar rows drawn

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands/commands.h"
#include "mavis/base/errors.h"
#include "mavis/cameras/stereo_rectification.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/kalibr_yaml.h"

namespace mavis::apps {
namespace {

struct CalibArgs {
  std::filesystem::path dataset;
  std::filesystem::path out;
  std::string cam0 = "cam0";
  std::string cam1 = "cam1";
  int frame = 0;
  double balance = 0.0;
};

void RunExport(const CalibArgs& args) {
  const io::EurocDataset dataset = io::ReadEurocDataset(args.dataset);
  std::filesystem::create_directories(args.out);
  std::vector<CameraCalibration> cameras;
  for (const io::EurocCameraStream& stream : dataset.cameras) cameras.push_back(stream.calibration);
  if (cameras.empty()) throw InputError(dataset.mav0_dir, 0, "no camera folder (cam0, ...)");
  io::WriteKalibrCamchain(args.out / "camchain.yaml", cameras);
  fmt::print("wrote {} ({} cameras)\n", (args.out / "camchain.yaml").string(), cameras.size());
  if (!dataset.imus.empty()) {
    io::WriteKalibrImu(args.out / "imu.yaml", dataset.imus.front().calibration);
    fmt::print("wrote {}\n", (args.out / "imu.yaml").string());
  }
}

void RunRectify(const CalibArgs& args) {
  const io::EurocDataset dataset = io::ReadEurocDataset(args.dataset);
  const io::EurocCameraStream* cam0 = dataset.FindCamera(args.cam0);
  const io::EurocCameraStream* cam1 = dataset.FindCamera(args.cam1);
  if (cam0 == nullptr || cam1 == nullptr) {
    throw InputError(dataset.mav0_dir, 0,
                     fmt::format("needs cameras '{}' and '{}'", args.cam0, args.cam1));
  }
  const std::size_t n = std::min(cam0->frames.size(), cam1->frames.size());
  if (args.frame < 0 || static_cast<std::size_t>(args.frame) >= n) {
    throw InvalidOptions(
        fmt::format("invalid option: --frame {}, the dataset has {} stereo frames", args.frame, n));
  }
  const auto i = static_cast<std::size_t>(args.frame);
  if (cam0->frames[i].t_ns != cam1->frames[i].t_ns) {
    throw InputError(cam1->csv, cam1->csv_lines[i],
                     fmt::format("frame {} is not synchronised with {} ({} vs {} ns)", i, args.cam0,
                                 cam1->frames[i].t_ns, cam0->frames[i].t_ns));
  }
  const SE3d T_cam0_cam1 = cam0->calibration.T_body_cam.inverse() * cam1->calibration.T_body_cam;
  PinholeFitOptions fit;
  fit.balance = args.balance;
  fit.Check();
  const StereoRectification rect = ComputeStereoRectification(
      *cam0->calibration.camera, *cam1->calibration.camera, T_cam0_cam1, fit);
  const StereoRectificationMaps maps =
      ComputeStereoRectificationMaps(*cam0->calibration.camera, *cam1->calibration.camera, rect);

  cv::Mat left;
  cv::Mat right;
  cv::remap(cam0->LoadImage(i), left, maps.cam0.map_x, maps.cam0.map_y, cv::INTER_LINEAR);
  cv::remap(cam1->LoadImage(i), right, maps.cam1.map_x, maps.cam1.map_y, cv::INTER_LINEAR);
  cv::Mat pair;
  cv::hconcat(left, right, pair);
  cv::cvtColor(pair, pair, cv::COLOR_GRAY2BGR);
  // Rectified epipolar lines are image rows: every match must lie on one of these lines.
  for (int v = 20; v < pair.rows; v += 40) {
    cv::line(pair, {0, v}, {pair.cols - 1, v}, cv::Scalar(0, 200, 0), 1, cv::LINE_AA);
  }
  std::filesystem::create_directories(args.out);
  const auto path = args.out / "rectified_pair.png";
  if (!cv::imwrite(path.string(), pair)) throw UserError("cannot write " + path.string());
  const auto& K = rect.camera.parameters().intrinsics;
  fmt::print(
      "rectified camera: {}x{}, fu {:.2f} fv {:.2f} cu {:.2f} cv {:.2f}, baseline {:.4f} m\n",
      rect.camera.width(), rect.camera.height(), K[0], K[1], K[2], K[3], rect.baseline_m);
  fmt::print("valid pixels: {} {:.1f} %, {} {:.1f} %\n", args.cam0,
             100.0 * maps.cam0.valid_fraction, args.cam1, 100.0 * maps.cam1.valid_fraction);
  fmt::print("wrote {}\n", path.string());
}

}  // namespace

void RegisterCalibCommand(CLI::App& app) {
  auto args = std::make_shared<CalibArgs>();
  CLI::App* cmd = app.add_subcommand("calib", "Export or apply a dataset's calibration");
  cmd->require_subcommand(1);

  CLI::App* exp = cmd->add_subcommand("export", "Write Kalibr camchain.yaml and imu.yaml");
  exp->add_option("DATASET", args->dataset, "EuRoC/ASL folder (holding mav0/)")
      ->required()
      ->check(CLI::ExistingDirectory);
  exp->add_option("--out", args->out, "output folder")->required();
  exp->callback([args] { RunExport(*args); });

  CLI::App* rect =
      cmd->add_subcommand("rectify", "Rectify one stereo frame and draw epipolar rows");
  rect->add_option("DATASET", args->dataset, "EuRoC/ASL folder (holding mav0/)")
      ->required()
      ->check(CLI::ExistingDirectory);
  rect->add_option("--out", args->out, "output folder for rectified_pair.png")->required();
  rect->add_option("--cam0", args->cam0, "left camera folder")->capture_default_str();
  rect->add_option("--cam1", args->cam1, "right camera folder")->capture_default_str();
  rect->add_option("--frame", args->frame, "stereo frame index")->capture_default_str();
  rect->add_option("--balance", args->balance,
                   "0: crop to pixels both cameras see, 1: keep every pixel")
      ->capture_default_str();
  rect->callback([args] { RunRectify(*args); });
}

}  // namespace mavis::apps
