#include "synthetic_room.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "mavis/base/rng.h"

namespace mavis::slam::testing {
namespace {

constexpr int kTextureSize = 1024;
constexpr double kTexelsPerMetre = 100.0;
const Eigen::Vector3d kRoomMin(-4.0, -4.0, 0.0);
const Eigen::Vector3d kRoomMax(4.0, 4.0, 3.0);

// Smoothed uniform noise stretched to [0, 1]: blobs of about `sigma` texels. Coarse layers are
// blurred at a lower resolution and upsampled, which costs far less than a wide kernel.
cv::Mat NoiseLayer(Rng& rng, int downsample, double sigma) {
  const int n = kTextureSize / downsample;
  cv::Mat noise(n, n, CV_32F);
  for (int y = 0; y < n; ++y) {
    float* row = noise.ptr<float>(y);
    for (int x = 0; x < n; ++x) row[x] = static_cast<float>(rng.Uniform());
  }
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), sigma / downsample);
  if (downsample > 1) {
    cv::resize(noise, noise, cv::Size(kTextureSize, kTextureSize), 0, 0, cv::INTER_CUBIC);
  }
  cv::normalize(noise, noise, 0.0, 1.0, cv::NORM_MINMAX);
  return noise;
}

}  // namespace

SyntheticRoom::SyntheticRoom(std::uint64_t seed) {
  Rng rng(seed);
  for (int face = 0; face < 6; ++face) {
    const cv::Mat fine = NoiseLayer(rng, 1, 2.5);
    const cv::Mat coarse = NoiseLayer(rng, 8, 10.0);
    cv::Mat texture = 0.6 * fine + 0.4 * coarse;
    cv::normalize(texture, texture, 10.0, 245.0, cv::NORM_MINMAX);
    textures_.push_back(texture);
  }
}

float SyntheticRoom::Sample(int face, double s, double t) const {
  const cv::Mat& tex = textures_[face];
  double x = s * kTexelsPerMetre + kTextureSize / 2.0;
  double y = t * kTexelsPerMetre + kTextureSize / 2.0;
  x = std::clamp(x, 0.0, kTextureSize - 1.001);
  y = std::clamp(y, 0.0, kTextureSize - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const float* r0 = tex.ptr<float>(y0);
  const float* r1 = tex.ptr<float>(y0 + 1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) +
         fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

cv::Mat SyntheticRoom::Render(const PinholeCamera& camera, const SE3d& T_world_cam) const {
  const Eigen::Vector4d k = camera.intrinsics();
  const Eigen::Matrix3d R = T_world_cam.rotation().matrix();
  const Eigen::Vector3d c = T_world_cam.translation();
  cv::Mat image(camera.height(), camera.width(), CV_8UC1);
  for (int v = 0; v < camera.height(); ++v) {
    std::uint8_t* row = image.ptr<std::uint8_t>(v);
    for (int u = 0; u < camera.width(); ++u) {
      const Eigen::Vector3d d = R * Eigen::Vector3d((u - k[2]) / k[0], (v - k[3]) / k[1], 1.0);
      double t_best = 1e30;
      int axis_best = 0;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) continue;
        const double bound = d[a] > 0 ? kRoomMax[a] : kRoomMin[a];
        const double t = (bound - c[a]) / d[a];
        if (t > 0 && t < t_best) {
          t_best = t;
          axis_best = a;
        }
      }
      const Eigen::Vector3d p = c + t_best * d;
      const int face = 2 * axis_best + (d[axis_best] > 0 ? 1 : 0);
      const int a1 = (axis_best + 1) % 3, a2 = (axis_best + 2) % 3;
      const float value = Sample(face, p[a1], p[a2]);
      row[u] = static_cast<std::uint8_t>(std::clamp(value + 0.5f, 0.0f, 255.0f));
    }
  }
  return image;
}

SE3d ForwardCamera(const Eigen::Vector3d& p_world, double yaw_rad) {
  Eigen::Matrix3d R_body_cam;  // optical z forward (body x), x right (body -y), y down (-z)
  R_body_cam << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d R_world_body =
      Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return SE3d(SO3d::FromMatrix(R_world_body * R_body_cam), p_world);
}

std::vector<PoseSample> SweepTrajectory(double duration_s, double speed_scale) {
  std::vector<PoseSample> out;
  const int n = static_cast<int>(duration_s * 20.0);
  for (int i = 0; i < n; ++i) {
    const double t = i / 20.0;
    const double w = speed_scale;
    const Eigen::Vector3d p(-1.0 + 0.8 * std::sin(0.35 * w * t), 1.2 * std::sin(0.6 * w * t),
                            1.4 + 0.25 * std::sin(0.45 * w * t));
    const double yaw = 0.35 * std::sin(0.3 * w * t);
    out.push_back(
        {static_cast<std::int64_t>(i) * 50'000'000 + 1'000'000'000, ForwardCamera(p, yaw)});
  }
  return out;
}

}  // namespace mavis::slam::testing
