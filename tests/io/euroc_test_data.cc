#include "euroc_test_data.h"

#include <fstream>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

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

}  // namespace mavis::io::testing
