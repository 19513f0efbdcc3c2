#pragma once

// Cameras with published calibrations, shared by the camera tests and benchmarks.

#include <Eigen/Core>

#include "mavis/cameras/pinhole_camera.h"
#include "mavis/cameras/pinhole_equi_camera.h"
#include "mavis/cameras/pinhole_radtan_camera.h"

namespace mavis::testing {

// EuRoC MAV cam0 (VI-sensor, 752x480, radial-tangential).
inline PinholeRadtanCamera EurocCam0() {
  return PinholeRadtanCamera(Eigen::Vector4d(458.654, 457.296, 367.215, 248.375),
                             Eigen::Vector4d(-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05),
                             752, 480);
}

// EuRoC MAV cam1.
inline PinholeRadtanCamera EurocCam1() {
  return PinholeRadtanCamera(Eigen::Vector4d(457.587, 456.134, 379.999, 255.238),
                             Eigen::Vector4d(-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05),
                             752, 480);
}

// TUM VI cam0, 512x512 fisheye calibrated by Kalibr as pinhole-equi (the example of Kalibr's
// equidistant undistortion). Its corners see beyond 90 degrees.
inline PinholeEquiCamera TumViCam0() {
  return PinholeEquiCamera(
      Eigen::Vector4d(190.97847715128717, 190.9733070521226, 254.93170605935475, 256.8974428996504),
      Eigen::Vector4d(0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202,
                      0.00020293673591811182),
      512, 512);
}

// TUM VI cam1.
inline PinholeEquiCamera TumViCam1() {
  return PinholeEquiCamera(Eigen::Vector4d(190.44236969414825, 190.4344384721956,
                                           252.59949716835982, 254.91723064636983),
                           Eigen::Vector4d(0.0034003170790442797, 0.001766278153469831,
                                           -0.00266312569781606, 0.0003299517423931039),
                           512, 512);
}

// The TUM VI lens on a 752x480 sensor with a longer focal length: every pixel within 80 deg.
inline PinholeEquiCamera WideEqui752() {
  return PinholeEquiCamera(Eigen::Vector4d(300.0, 300.5, 375.2, 241.7),
                           Eigen::Vector4d(0.0034823894022493434, 0.0007150348452162257,
                                           -0.0020532361418706202, 0.00020293673591811182),
                           752, 480);
}

inline PinholeCamera EurocPinhole() {
  return PinholeCamera(Eigen::Vector4d(458.654, 457.296, 367.215, 248.375), 752, 480);
}

}  // namespace mavis::testing
