#include "euroc_test_data.h"

#include <fstream>
#include <sstream>
#include <vector>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "mavis/cameras/camera_factory.h"
#include "mavis/io/euroc_writer.h"

namespace mavis::io::testing {

namespace fs = std::filesystem;

std::string CameraYamlText(const std::string& camera_model, const std::string& distortion_model,
                           int width, int height) {
  return fmt::format(
      "%YAML:1.0\n"
      "# General sensor definitions.\n"
      "sensor_type: camera\n"
      "comment: VI-Sensor cam0 (MT9M034)\n"
      "\n"
      "# Sensor extrinsics wrt. the body-frame.\n"
      "T_BS:\n"
      "  cols: 4\n"
      "  rows: 4\n"
      "  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,\n"
      "         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,\n"
      "        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,\n"
      "         0.0, 0.0, 0.0, 1.0]\n"
      "\n"
      "# Camera specific definitions.\n"
      "rate_hz: 20\n"
      "resolution: [{}, {}]\n"
      "camera_model: {}\n"
      "intrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv\n"
      "distortion_model: {}\n"
      "distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n",
      width, height, camera_model, distortion_model);
}

std::string ImuYamlText() {
  return "%YAML:1.0\n"
         "#Default imu sensor yaml file\n"
         "sensor_type: imu\n"
         "comment: VI-Sensor IMU (ADIS16448)\n"
         "\n"
         "# Sensor extrinsics wrt. the body-frame.\n"
         "T_BS:\n"
         "  cols: 4\n"
         "  rows: 4\n"
         "  data: [1.0, 0.0, 0.0, 0.0,\n"
         "         0.0, 1.0, 0.0, 0.0,\n"
         "         0.0, 0.0, 1.0, 0.0,\n"
         "         0.0, 0.0, 0.0, 1.0]\n"
         "rate_hz: 200\n"
         "\n"
         "# inertial sensor noise model parameters (static)\n"
         "gyroscope_noise_density: 1.6968e-04     # [ rad / s / sqrt(Hz) ]\n"
         "gyroscope_random_walk: 1.9393e-05       # [ rad / s^2 / sqrt(Hz) ]\n"
         "accelerometer_noise_density: 2.0000e-3  # [ m / s^2 / sqrt(Hz) ]\n"
         "accelerometer_random_walk: 3.0000e-3    # [ m / s^3 / sqrt(Hz) ]\n";
}

std::string GroundTruthYamlText() {
  return "%YAML:1.0\n"
         "sensor_type: visual-inertial\n"
         "comment: batch solution\n"
         "T_BS:\n"
         "  cols: 4\n"
         "  rows: 4\n"
         "  data: [1.0, 0.0, 0.0, 0.0,\n"
         "         0.0, 1.0, 0.0, 0.0,\n"
         "         0.0, 0.0, 1.0, 0.0,\n"
         "         0.0, 0.0, 0.0, 1.0]\n";
}

std::string CameraCsvText(int num_frames, Timestamp t0, Timestamp dt) {
  std::string text = "#timestamp [ns],filename\n";
  for (int i = 0; i < num_frames; ++i) {
    const Timestamp t = t0 + i * dt;
    text += fmt::format("{},{}.png\n", t, t);
  }
  return text;
}

std::string ImuCsvText(int num_samples, Timestamp t0, Timestamp dt) {
  std::string text =
      "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
      "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  for (int i = 0; i < num_samples; ++i) {
    text +=
        fmt::format("{},{},{},0.5,9.81,{},-0.1\n", t0 + i * dt, 0.001 * i, -0.002 * i, 0.01 * i);
  }
  return text;
}

std::string GroundTruthCsvText(int num_samples, Timestamp t0, Timestamp dt) {
  std::string text =
      "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
      "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], "
      "b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
      "b_a_RS_S_z [m s^-2]\n";
  for (int i = 0; i < num_samples; ++i) {
    text +=
        fmt::format("{},{},2.0,1.0,1.0,0.0,0.0,0.0,0.2,0.0,0.0,-0.002,0.02,0.07,-0.01,0.1,0.09\n",
                    t0 + i * dt, 0.01 * i);
  }
  return text;
}

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

fs::path WriteSmallEuroc(const fs::path& dir, const SmallEurocSpec& spec) {
  fs::remove_all(dir);
  const fs::path mav0 = dir / "mav0";
  for (int c = 0; c < (spec.stereo ? 2 : 1); ++c) {
    const fs::path cam = mav0 / fmt::format("cam{}", c);
    WriteText(cam / "sensor.yaml",
              CameraYamlText("pinhole", "radial-tangential", spec.width, spec.height));
    WriteText(cam / "data.csv", CameraCsvText(spec.num_frames));
    fs::create_directories(cam / "data");
    for (int k = 0; k < spec.num_frames; ++k) {
      const cv::Mat image(spec.height, spec.width, CV_8UC1, cv::Scalar(10 * c + k));
      cv::imwrite((cam / "data" / fmt::format("{}.png", kT0 + k * kCameraPeriodNs)).string(),
                  image);
    }
  }
  WriteText(mav0 / "imu0" / "sensor.yaml", ImuYamlText());
  WriteText(mav0 / "imu0" / "data.csv", ImuCsvText(spec.num_imu));
  const fs::path gt = mav0 / "state_groundtruth_estimate0";
  WriteText(gt / "sensor.yaml", GroundTruthYamlText());
  WriteText(gt / "data.csv", GroundTruthCsvText(spec.num_ground_truth, kT0 + 1'000'000));
  return dir;
}

void ReplaceLine(const fs::path& path, int line_no, const std::string& text) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  in.close();
  if (line_no < 1 || line_no > static_cast<int>(lines.size())) {
    throw std::runtime_error(fmt::format("{} has no line {}", path.string(), line_no));
  }
  lines[line_no - 1] = text;
  std::string out;
  for (const std::string& line : lines) out += line + "\n";
  WriteText(path, out);
}

CameraCalibration SmallCamera(const std::string& name) {
  CameraParameters p;
  p.camera_model = "pinhole";
  p.distortion_model = "radtan";
  p.intrinsics = {20.5, 20.25, 7.5, 5.5};
  p.distortion = {-0.01, 0.002, 1e-4, -2e-4};
  p.width = 16;
  p.height = 12;
  return {.name = name,
          .camera = CreateCamera(p),
          .T_body_cam = SE3d(SO3d::RotX(3.0), Eigen::Vector3d(0.01, -0.02, -0.05)),
          .rate_hz = 20.0,
          .time_offset_s = 0.0};
}

fs::path WriteExtendedEuroc(const fs::path& root, const std::string& mav_folder, double offset) {
  fs::remove_all(root / mav_folder);
  EurocWriter writer(root, {.mav_folder = mav_folder});
  writer.AddCamera(SmallCamera("cam0"), 0);
  writer.AddDepthCamera(SmallCamera("cam0_depth"));
  writer.AddImu(ImuCalibration{});
  writer.AddRangeSensor("sonar0", SE3d(SO3d::RotX(3.141592653589793), Eigen::Vector3d::Zero()),
                        25.0);
  writer.AddAltimeter("altimeter0", SE3d(), 50.0);
  writer.AddNavdata("navdata0", 10.0);
  for (int i = 0; i < 80; ++i) {
    writer.Write(ImuSample{.t_ns = kT0 + i * kImuPeriodNs,
                           .omega_body = Eigen::Vector3d(0.001 * i, -0.002 * i, 0.5),
                           .accel_body = Eigen::Vector3d(0.0, 0.01 * i, 9.81)});
  }
  for (int k = 0; k < 8; ++k) {
    const Timestamp t = kT0 + k * kCameraPeriodNs;
    writer.Write(ImageFrame{.t_ns = t,
                            .camera_index = 0,
                            .image = cv::Mat(12, 16, CV_8UC1, cv::Scalar(10 * k + offset))});
    cv::Mat depth(12, 16, CV_32FC1);
    for (int r = 0; r < 12; ++r) {
      for (int c = 0; c < 16; ++c) {
        depth.at<float>(r, c) = static_cast<float>(1.0 + 0.01 * (16 * r + c) + 0.1 * k + offset);
      }
    }
    writer.WriteDepth("cam0_depth", t, depth);
  }
  for (int i = 0; i < 10; ++i) {
    const bool valid = i != 3 && i != 7;
    writer.Write(RangeSample{.t_ns = kT0 + i * kRangePeriodNs,
                             .range_m = valid ? 1.0 + 0.1 * i + offset : 0.0,
                             .valid = valid});
  }
  for (int i = 0; i < 20; ++i) {
    writer.Write(
        AltitudeSample{.t_ns = kT0 + i * kAltitudePeriodNs, .altitude_m = 2.0 + 0.05 * i + offset});
  }
  for (int i = 0; i < 4; ++i) {
    writer.Write(NavdataSample{.t_ns = kT0 + i * kNavdataPeriodNs,
                               .v_body = Eigen::Vector3d(0.1 * i, -0.2, 0.0),
                               .rpy_rad = Eigen::Vector3d(0.01, 0.02, 0.3 * i),
                               .altitude_m = 2.0 + offset});
  }
  writer.Close();
  return root;
}

}  // namespace mavis::io::testing
