#pragma once

// A synthetic scene for CoSlamSystem tests: static points (a box of clutter around the origin
// and a ring of walls behind it), an optional rigid target cube moving along a smooth path,
// and cameras orbiting the origin while looking at it. Features are the projections with
// Gaussian pixel noise, track id = point index + 1 per camera, and per point a fixed random ORB-
// like descriptor of which each observation flips a few bits. No occlusion, no rendering.

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/base/rng.h"
#include "mavis/base/timestamp.h"
#include "mavis/cameras/pinhole_camera.h"
#include "mavis/coslam/co_slam_frame.h"
#include "mavis/geometry/se3.h"

namespace mavis::coslam::testing {

// Optical frame looking from eye to target, z up in the world.
inline SE3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x, y, z;
  return SE3d(Eigen::Quaterniond(R), eye);
}

struct SceneOptions {
  int num_static = 700;
  int num_target = 0;  // points on the target cube's surface
  double target_size_m = 0.6;
  double orbit_radius_m = 5.0;
  double orbit_rate_rad_s = 0.12;
  double camera_separation_rad = 0.7;
  double pixel_sigma = 0.5;
  double descriptor_flip_probability = 0.03;
  double frame_rate_hz = 30.0;
  std::uint64_t seed = 3;
};

class SyntheticScene {
 public:
  explicit SyntheticScene(const SceneOptions& o, int num_cameras = 2)
      : options_(o), num_cameras_(num_cameras), rng_(o.seed) {
    camera_ = std::make_shared<PinholeCamera>(Eigen::Vector4d(500, 500, 319.5, 239.5), 640, 480);
    Rng geo = rng_.Fork(1);
    for (int i = 0; i < o.num_static; ++i) {
      if (i % 3 == 0) {  // walls: a ring at 9-10 m
        const double a = geo.Uniform(0.0, 2.0 * M_PI);
        const double r = geo.Uniform(9.0, 10.0);
        static_points_.emplace_back(r * std::cos(a), r * std::sin(a), geo.Uniform(0.0, 4.0));
      } else {  // clutter in the middle, off the target's path
        Eigen::Vector3d p;
        do {
          p = Eigen::Vector3d(geo.Uniform(-3.5, 3.5), geo.Uniform(-3.5, 3.5),
                              geo.Uniform(0.0, 2.5));
        } while (p.head<2>().norm() < 2.2 || p.head<2>().norm() > 3.6);
        static_points_.push_back(p);
      }
    }
    for (int i = 0; i < o.num_target; ++i) {
      // A point on the cube surface: pick a face, then uniform on it.
      const int face = static_cast<int>(geo.UniformInt(0, 5));
      Eigen::Vector3d p(geo.Uniform(-0.5, 0.5), geo.Uniform(-0.5, 0.5), geo.Uniform(-0.5, 0.5));
      p[face / 2] = face % 2 == 0 ? -0.5 : 0.5;
      target_offsets_.push_back(o.target_size_m * p);
    }
    Rng desc = rng_.Fork(2);
    descriptors_ = cv::Mat(num_points(), 32, CV_8U);
    for (int i = 0; i < num_points(); ++i) {
      for (int b = 0; b < 32; ++b) descriptors_.at<std::uint8_t>(i, b) = desc.NextU64() & 0xff;
    }
    noise_ = rng_.Fork(3);
  }

  int num_points() const {
    return static_cast<int>(static_points_.size() + target_offsets_.size());
  }
  bool is_target(int index) const { return index >= static_cast<int>(static_points_.size()); }
  std::shared_ptr<const CameraModel> camera() const { return camera_; }

  Timestamp time(int frame) const {
    return kNanosecondsPerSecond + FromSeconds(frame / options_.frame_rate_hz);
  }
  double seconds(int frame) const { return frame / options_.frame_rate_hz; }

  Eigen::Vector3d TargetCentre(int frame) const {
    const double t = seconds(frame);
    return {1.2 * std::sin(0.5 * t), 0.8 * std::sin(0.37 * t + 0.4), 0.9 + 0.2 * std::sin(0.6 * t)};
  }
  Eigen::Vector3d Point(int index, int frame) const {
    if (!is_target(index)) return static_points_[index];
    return TargetCentre(frame) + target_offsets_[index - static_points_.size()];
  }

  SE3d T_world_cam(int camera, int frame) const {
    const double angle = options_.orbit_rate_rad_s * seconds(frame) +
                         (camera - 0.5 * (num_cameras_ - 1)) * options_.camera_separation_rad;
    const Eigen::Vector3d eye(options_.orbit_radius_m * std::cos(angle),
                              options_.orbit_radius_m * std::sin(angle),
                              1.4 + 0.1 * std::sin(0.8 * seconds(frame) + camera));
    const Eigen::Vector3d look(0.3 * std::sin(0.3 * seconds(frame)), 0.0, 0.9);
    return LookAt(eye, look);
  }

  CameraFeatures Features(int camera, int frame) {
    CameraFeatures f;
    const SE3d T_cam_world = T_world_cam(camera, frame).inverse();
    std::vector<cv::Mat> rows;
    for (int i = 0; i < num_points(); ++i) {
      Eigen::Vector2d uv;
      const Eigen::Vector3d p_cam = T_cam_world * Point(i, frame);
      if (p_cam.z() < 0.3 || !camera_->Project(p_cam, &uv)) continue;
      uv += Eigen::Vector2d(noise_.Gaussian(0.0, options_.pixel_sigma),
                            noise_.Gaussian(0.0, options_.pixel_sigma));
      if (!camera_->InImage(uv, 8.0)) continue;
      f.track_ids.push_back(static_cast<FeatureTrackId>(i) + 1);
      f.uv_px.push_back(uv);
      cv::Mat d = descriptors_.row(i).clone();
      for (int b = 0; b < 256; ++b) {
        if (noise_.Uniform() < options_.descriptor_flip_probability) {
          d.at<std::uint8_t>(0, b / 8) ^= static_cast<std::uint8_t>(1u << (b % 8));
        }
      }
      f.descriptors.push_back(d);
    }
    return f;
  }

 private:
  SceneOptions options_;
  int num_cameras_;
  Rng rng_;
  Rng noise_{1};
  std::shared_ptr<PinholeCamera> camera_;
  std::vector<Eigen::Vector3d> static_points_;
  std::vector<Eigen::Vector3d> target_offsets_;
  cv::Mat descriptors_;
};

// Pose errors of a camera against truth: position (m) and rotation (deg).
struct PoseError {
  double position_m = 0.0;
  double rotation_deg = 0.0;
};
inline PoseError Compare(const SE3d& estimate, const SE3d& truth) {
  const SE3d d = truth.inverse() * estimate;
  return {(estimate.translation() - truth.translation()).norm(),
          d.rotation().Log().norm() * 180.0 / M_PI};
}

}  // namespace mavis::coslam::testing
