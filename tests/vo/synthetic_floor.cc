#include "synthetic_floor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "mavis/base/rng.h"
#include "mavis/cameras/pinhole_camera.h"

namespace mavis::vo::testing {

SyntheticFloor::SyntheticFloor(const SyntheticFloorOptions& options) : options_(options) {
  const int size = static_cast<int>(std::lround(options.extent_m / options.resolution_m));
  Rng rng(options.seed);
  cv::Mat sum(size, size, CV_32F, cv::Scalar(0.0f));
  // Octaves of value noise: random values on a coarse grid, smoothly upsampled.
  const double cells_m[] = {0.008, 0.016, 0.032};
  const double weights[] = {0.6, 0.8, 1.0};
  for (int k = 0; k < 3; ++k) {
    const int n = static_cast<int>(std::lround(options.extent_m / cells_m[k])) + 1;
    cv::Mat coarse(n, n, CV_32F);
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) coarse.at<float>(r, c) = static_cast<float>(rng.Uniform(-1, 1));
    }
    cv::Mat fine;
    cv::resize(coarse, fine, cv::Size(size, size), 0, 0, cv::INTER_CUBIC);
    sum += weights[k] * fine;
  }
  cv::GaussianBlur(sum, sum, cv::Size(0, 0), 0.8);
  cv::Mat normalised;
  cv::normalize(sum, normalised, 20.0, 235.0, cv::NORM_MINMAX);
  normalised.convertTo(texture_, CV_8U);
}

bool FloorProfile::Intersect(const Eigen::Vector3d& c, const Eigen::Vector3d& d,
                             Eigen::Vector3d* p) const {
  if (d.z() >= -1e-12) return false;
  // The raised part is hit first when the ray reaches it there.
  const double top = z_m + step_height_m;
  const double lambda_top = (top - c.z()) / d.z();
  if (step_height_m > 0.0 && lambda_top > 0.0 && c.x() + lambda_top * d.x() >= step_x_m) {
    *p = c + lambda_top * d;
    return true;
  }
  const double lambda = (z_m - c.z()) / d.z();
  if (lambda <= 0.0) return false;
  *p = c + lambda * d;
  if (step_height_m < 0.0 && p->x() >= step_x_m) {  // a lowered part
    const double lambda_low = (top - c.z()) / d.z();
    *p = c + lambda_low * d;
  }
  return true;
}

CameraRays CameraRays::Of(const CameraModel& camera, int sub) {
  CameraRays out;
  out.width = camera.width();
  out.height = camera.height();
  out.sub = sub > 0 ? sub : 2;
  const int kSub = out.sub;
  out.rays.reserve(static_cast<size_t>(out.width) * out.height * kSub * kSub);
  for (int v = 0; v < out.height; ++v) {
    for (int u = 0; u < out.width; ++u) {
      for (int j = 0; j < kSub; ++j) {
        for (int i = 0; i < kSub; ++i) {
          const Eigen::Vector2d uv(u - 0.5 + (i + 0.5) / kSub, v - 0.5 + (j + 0.5) / kSub);
          Eigen::Vector3d ray;
          if (!camera.Unproject(uv, &ray))
            ray.setConstant(std::numeric_limits<double>::quiet_NaN());
          out.rays.push_back(ray);
        }
      }
    }
  }
  return out;
}

cv::Mat SyntheticFloor::Render(const CameraModel& camera, const SE3d& T_world_cam,
                               const FloorProfile& floor) const {
  return Render(CameraRays::Of(camera), T_world_cam, floor);
}

cv::Mat SyntheticFloor::Render(const CameraRays& rays, const SE3d& T_world_cam,
                               const FloorProfile& floor) const {
  // Each ray samples the texture bilinearly with exact weights (cv::remap would quantise the
  // sub-texel position to 1/32, a bias coherent over the whole image under pure translation).
  const int n = rays.sub * rays.sub;
  const double half = 0.5 * options_.extent_m;
  const Eigen::Matrix3d R = T_world_cam.rotation().matrix();
  const Eigen::Vector3d c = T_world_cam.translation();
  const int tw = texture_.cols, th = texture_.rows;
  cv::Mat image(rays.height, rays.width, CV_8UC1);
  const Eigen::Vector3d* ray = rays.rays.data();
  for (int v = 0; v < rays.height; ++v) {
    for (int u = 0; u < rays.width; ++u) {
      double sum = 0.0;
      for (int k = 0; k < n; ++k, ++ray) {
        Eigen::Vector3d p;
        if (!ray->allFinite() || !floor.Intersect(c, R * *ray, &p)) continue;
        const double tx = (p.x() + half) / options_.resolution_m - 0.5;
        const double ty = (p.y() + half) / options_.resolution_m - 0.5;
        const int x0 = static_cast<int>(std::floor(tx));
        const int y0 = static_cast<int>(std::floor(ty));
        if (x0 < 0 || y0 < 0 || x0 + 1 >= tw || y0 + 1 >= th) continue;
        const double ax = tx - x0, ay = ty - y0;
        const unsigned char* r0 = texture_.ptr<unsigned char>(y0) + x0;
        const unsigned char* r1 = texture_.ptr<unsigned char>(y0 + 1) + x0;
        sum += (1 - ay) * ((1 - ax) * r0[0] + ax * r0[1]) + ay * ((1 - ax) * r1[0] + ax * r1[1]);
      }
      image.at<unsigned char>(v, u) = cv::saturate_cast<unsigned char>(sum / n);
    }
  }
  return image;
}

SE3d DownwardCameraMount(const Eigen::Vector3d& p_body_cam) {
  Eigen::Matrix3d R_body_cam;
  R_body_cam << 0, -1, 0,  //
      -1, 0, 0,            //
      0, 0, -1;
  return SE3d(SO3d::FromMatrix(R_body_cam), p_body_cam);
}

std::shared_ptr<const CameraModel> TestPinhole(int width, int height) {
  const double f = 0.75 * width;
  return std::make_shared<PinholeCamera>(
      Eigen::Vector4d(f, f, 0.5 * (width - 1), 0.5 * (height - 1)), width, height);
}

SE3d ConstantTwistMotion::T_world_body(Timestamp t_ns) const {
  const double t = ToSeconds(t_ns - t0_ns);
  return SE3d(R0 * SO3d::Exp(omega_body * t), p0 + v_world * t);
}

Eigen::Vector3d ConstantTwistMotion::MeanVelocityHeading(Timestamp t1_ns, Timestamp t2_ns) const {
  const SE3d T1 = T_world_body(t1_ns);
  const SE3d T2 = T_world_body(t2_ns);
  const Eigen::Matrix3d R2 = T2.rotation().matrix();
  const double yaw = std::atan2(R2(1, 0), R2(0, 0));
  return SO3d::RotZ(-yaw) * (T2.translation() - T1.translation()) / ToSeconds(t2_ns - t1_ns);
}

std::vector<ImuSample> ConstantTwistMotion::Imu(Timestamp t1_ns, Timestamp t2_ns,
                                                Timestamp period_ns) const {
  std::vector<ImuSample> samples;
  const Timestamp first = ((t1_ns + period_ns - 1) / period_ns) * period_ns;
  for (Timestamp t = first; t <= t2_ns; t += period_ns) {
    ImuSample s;
    s.t_ns = t;
    s.omega_body = omega_body;
    // Specific force of the constant-velocity body: gravity only.
    s.accel_body = T_world_body(t).rotation().inverse() * Eigen::Vector3d(0, 0, 9.80665);
    samples.push_back(s);
  }
  return samples;
}

double SonarRange(const SE3d& T_world_body, const SE3d& T_body_sonar, const FloorProfile& floor) {
  const SE3d T_world_sonar = T_world_body * T_body_sonar;
  const Eigen::Vector3d axis = T_world_sonar.rotation() * Eigen::Vector3d::UnitZ();
  Eigen::Vector3d p;
  if (!floor.Intersect(T_world_sonar.translation(), axis, &p)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return (p - T_world_sonar.translation()).norm();
}

}  // namespace mavis::vo::testing
