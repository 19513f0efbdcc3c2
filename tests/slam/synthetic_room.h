#pragma once

// A textured box room rendered by ray casting, for SLAM tests with known truth: every pixel's
// ray hits one of the six faces, whose texture (multi-scale smoothed noise, 1 cm texels) is
// sampled bilinearly. World frame: z up, the room spans [-4, 4] x [-4, 4] x [0, 3] m.

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "mavis/cameras/pinhole_camera.h"
#include "mavis/geometry/se3.h"

namespace mavis::slam::testing {

class SyntheticRoom {
 public:
  explicit SyntheticRoom(std::uint64_t seed);
  // 8-bit grey image of the room seen by `camera` at T_world_cam.
  cv::Mat Render(const PinholeCamera& camera, const SE3d& T_world_cam) const;

 private:
  float Sample(int face, double s, double t) const;
  std::vector<cv::Mat> textures_;  // one CV_32F texture per face
};

// A camera looking along +x (optical z) with optical y down (world -z), at position p and yaw.
SE3d ForwardCamera(const Eigen::Vector3d& p_world, double yaw_rad);

struct PoseSample {
  std::int64_t t_ns = 0;
  SE3d T_world_cam;
};
// A smooth flight: sideways and forward sweeps with some yaw and height change, 20 Hz.
std::vector<PoseSample> SweepTrajectory(double duration_s, double speed_scale = 1.0);

}  // namespace mavis::slam::testing
