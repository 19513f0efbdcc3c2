#pragma once

// RotationAligner: the camera's rotation between two frames from their small blurred images
// (PTAM's "small blurry image" rotation estimator, Klein & Murray 2008), for frames where the
// constant-velocity model predicts the rotation badly. A shaken multirotor's attitude follows
// its acceleration: near the low points of a vertical shake (thrust well below g) the camera
// swings by 20-30 deg in one 50 ms frame and the rotation rate reverses within two frames, so
// the constant-velocity prediction is off by as much as the motion itself and KLT, started
// there, loses the view. Whole-image alignment sees the rotation in the images themselves.
//
// Model: the newer image is the older one warped by the infinite homography H = K R K^-1
// (R = R_cur_prev, rays p_cur = R p_prev), grey levels zero-mean per image, Gauss-Newton on the
// rotation, coarse to fine over two sizes, started from a grid of pitch, yaw and roll offsets (+-20
// deg) around each guess (the prediction, no motion), the best few refined and the lowest cost
// kept. Translation shows as a small bias (0.1 m at 3 m is ~2 deg); the caller keeps its own
// prediction when the correction is small. K is the pinhole part of the camera (distortion left
// out: an approximation for a start point, not a measurement).

#include <span>

#include <Eigen/Core>

#include <opencv2/core/mat.hpp>

#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/so3.h"

namespace mavis::slam::internal {

struct SmallImage {
  cv::Mat fine;    // CV_32F, zero mean, blurred
  cv::Mat coarse;  // half the size of fine
  // Their grey-level gradients (Sobel / 8), computed once: the image is the previous one of
  // every start the next frame's alignment refines.
  cv::Mat fine_gx, fine_gy, coarse_gx, coarse_gy;
  bool usable = false;  // enough texture to align (not black or blank)
};

struct RotationAlignment {
  SO3d R_cur_prev;
  double rms = 0.0;        // RMS grey-level residual at the fine size
  double rms_start = 0.0;  // the same at the best guess before refinement
  int num_pixels = 0;      // pixels that overlap
  bool ok = false;
};

class RotationAligner {
 public:
  // `width_px`: width of the fine image (the coarse one is half).
  RotationAligner(const CameraModel* camera, int width_px);

  SmallImage Shrink(const cv::Mat& image) const;

  // K R K^-1 at full resolution: where a pixel of the previous image goes under a rotation.
  Eigen::Matrix3d Homography(const SO3d& R_cur_prev) const;

  // R_cur_prev that best warps `prev` onto `cur`, refined from each guess.
  RotationAlignment Align(const SmallImage& prev, const SmallImage& cur,
                          std::span<const SO3d> guesses) const;

 private:
  // Gauss-Newton at one size; returns the RMS residual (infinity without overlap).
  // `gx`, `gy`: the gradients of `prev` (read only when iterations > 0).
  double Refine(const cv::Mat& prev, const cv::Mat& gx, const cv::Mat& gy, const cv::Mat& cur,
                double scale, int iterations, SO3d* R_cur_prev, int* num_pixels) const;

  int width_px_;
  double fx_, fy_, cx_, cy_;  // full-resolution pinhole intrinsics
  double shrink_;             // fine width / full width
};

}  // namespace mavis::slam::internal
