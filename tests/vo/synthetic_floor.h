#pragma once

// Test helper (also used by bench_vo and the docs figure): a textured horizontal floor and the
// images a camera sees of it, without a renderer. Every pixel averages sub x sub rays
// (CameraModel::Unproject, so distortion is honoured), each cut with the floor and sampled
// there bilinearly; for a pinhole camera this is the plane-induced homography warp of
// cv::warpPerspective, minus its 1/32-pixel quantisation of sub-pixel positions (a bias that
// is coherent over the whole image under pure translation). The texture is band-limited value
// noise (three octaves, 8-32 mm), so the images have corners at every scale KLT uses.
//
// Also the ground truth a flight over it needs: a body moving at constant world velocity and
// constant body rate, its gyro samples and its sonar ranges.

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"
#include "mavis/sensors/measurement.h"

namespace mavis::vo::testing {

// The floor height: z_m, raised by step_height_m where x >= step_x_m (a platform; its vertical
// side is not drawn).
struct FloorProfile {
  double z_m = 0.0;
  double step_x_m = std::numeric_limits<double>::infinity();
  double step_height_m = 0.0;

  // The first floor point along the ray c + lambda d (lambda > 0), or false.
  bool Intersect(const Eigen::Vector3d& c, const Eigen::Vector3d& d, Eigen::Vector3d* p) const;
};

// The sub x sub rays of every pixel of a camera (z = 1 points; NaN where Unproject fails),
// computed once per camera so that rendering a flight does not unproject every pixel again.
// The image averages them: a box pixel footprint, as a real sensor integrates (and as the
// 4x4 binning of a PX4Flow does), which keeps fine texture from aliasing.
struct CameraRays {
  int width = 0;
  int height = 0;
  int sub = 2;
  std::vector<Eigen::Vector3d> rays;  // row-major pixels, sub^2 rays each

  static CameraRays Of(const CameraModel& camera, int sub = 2);
};

struct SyntheticFloorOptions {
  double extent_m = 6.0;        // square, centred on the world origin
  double resolution_m = 0.004;  // texture pixel
  std::uint64_t seed = 11;
};

class SyntheticFloor {
 public:
  explicit SyntheticFloor(const SyntheticFloorOptions& options = {});

  // The floor (world, z up) as seen from T_world_cam; rays that miss the floor or leave the
  // texture are black. CV_8UC1 of the camera's size.
  cv::Mat Render(const CameraModel& camera, const SE3d& T_world_cam,
                 const FloorProfile& floor = {}) const;
  cv::Mat Render(const CameraRays& rays, const SE3d& T_world_cam,
                 const FloorProfile& floor = {}) const;

  const cv::Mat& texture() const { return texture_; }

 private:
  SyntheticFloorOptions options_;
  cv::Mat texture_;  // CV_8UC1; texel (c, r) at world (x, y) = ((c - c0) res, (r - r0) res)
};

// T_body_cam of a downward camera: optical axis along body -z, image top towards body +x.
SE3d DownwardCameraMount(const Eigen::Vector3d& p_body_cam = Eigen::Vector3d(0.05, 0.0, -0.03));

// A pinhole camera of the given size with focal length 0.75 * width (about 67 deg across).
std::shared_ptr<const CameraModel> TestPinhole(int width, int height);

// R_world_body(t) = R0 Exp(omega_body (t - t0)), p_world_body(t) = p0 + v_world (t - t0).
struct ConstantTwistMotion {
  Timestamp t0_ns = 0;
  SO3d R0;
  Eigen::Vector3d p0 = Eigen::Vector3d(0.0, 0.0, 1.0);
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();

  SE3d T_world_body(Timestamp t_ns) const;
  // Mean velocity over (t1, t2] in the heading frame of t2 (world turned by the yaw at t2).
  Eigen::Vector3d MeanVelocityHeading(Timestamp t1_ns, Timestamp t2_ns) const;
  // Gyro samples every period_ns over [t1, t2] (both included when on the grid).
  std::vector<ImuSample> Imu(Timestamp t1_ns, Timestamp t2_ns, Timestamp period_ns) const;
};

// The slant range of a sonar at T_body_sonar (along its +z) to the floor (NaN: no echo).
double SonarRange(const SE3d& T_world_body, const SE3d& T_body_sonar,
                  const FloorProfile& floor = {});

}  // namespace mavis::vo::testing
