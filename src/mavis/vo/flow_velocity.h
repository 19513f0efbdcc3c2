#pragma once

// FlowVelocity: what FlowOdometry reports for one camera frame (the velocity measurement a
// Kalman filter fuses), with its status, covariance, quality and diagnostics.
//
// Frames: the heading frame H of the current frame is the world frame turned by the body's yaw
// (x forward and y left in the horizontal plane, z up; docs/conventions.md), so v_heading_body
// is the body velocity without any yaw or world-position dependence: x, y horizontal, z
// vertical. Velocities are means over (t_prev, t], m/s; times in the IMU clock (camera stamps
// shifted by CameraCalibration::time_offset_s).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/features/feature_tracker.h"
#include "mavis/geometry/se3.h"

namespace mavis::vo {

enum class FlowStatus : std::uint8_t {
  kOk,
  kFirstFrame,          // no previous frame (start, reset, or a gap beyond max_frame_gap_s)
  kLowTexture,          // too few tracked features
  kTooFewInliers,       // no planar consensus, or too few points fit the metric model
  kNoHeight,            // no sonar height within SonarHeightOptions::max_hold_s
  kHeightStepRejected,  // velocity valid, but scaled by a held height: a sonar jump is pending
  kBadInput,            // the inputs are unusable; `message` says which and why
};
std::string_view ToString(FlowStatus status);

// Quality in [0, 1] as a product of factors, each in [0, 1] (1 = no reason for doubt).
struct FlowQuality {
  double score = 0.0;
  double tracks = 0.0;        // min(1, inliers / good_num_inliers)
  double inliers = 0.0;       // inlier ratio of the correspondences
  double coverage = 0.0;      // share of the 4x4 image blocks holding an inlier (texture spread)
  double residual = 0.0;      // 1 / (1 + (rms_px / quality_residual_px)^2)
  double conditioning = 0.0;  // of horizontal motion (TranslationEstimate::plane_conditioning)
  double flow = 0.0;          // 1 until the de-rotated flow nears the KLT reach, then falls to 0
};

// One correspondence of the frame, for plots and debugging (FlowOdometryOptions::output_tracks).
struct FlowTrack {
  features::TrackId id = features::kInvalidTrackId;
  Eigen::Vector2d uv_prev_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d uv_derotated_px = Eigen::Vector2d::Zero();  // uv_prev rotated by the gyro
  bool inlier = false;
  double residual_px = 0.0;  // reprojection error under the metric model
};

struct FlowVelocity {
  FlowStatus status = FlowStatus::kFirstFrame;
  std::string message;  // why, whenever status is not kOk
  Timestamp t_ns = 0;
  Timestamp t_prev_ns = 0;
  double dt_s = 0.0;

  // Valid when has_velocity():
  Eigen::Vector3d v_heading_body = Eigen::Vector3d::Zero();     // m/s
  Eigen::Matrix3d cov_v_heading = Eigen::Matrix3d::Identity();  // (m/s)^2
  Eigen::Vector3d delta_p_heading_m = Eigen::Vector3d::Zero();  // body displacement, H frame
  SE3d T_c1_c2;  // metric camera motion: previous camera from current camera
  FlowQuality quality;

  // Known whenever the inputs were usable:
  SO3d R_b1_b2;               // gyro rotation over the interval
  SO3d R_level_body;          // roll and pitch used (see gyro_integrator.h)
  double height_m = 0.0;      // camera above the surface at t_prev: the scale
  double altitude_m = 0.0;    // body above the first surface (continuous over steps)
  double floor_step_m = 0.0;  // surface rise accepted by the sonar in this call (+ = up)
  bool attitude_from_accelerometer = false;

  int num_tracks = 0;  // correspondences with the previous frame
  int num_inliers = 0;
  double rms_residual_px = 0.0;
  double mean_flow_px = 0.0;            // raw flow of the inliers
  double mean_derotated_flow_px = 0.0;  // after removing the gyro rotation
  int num_rejected_imu = 0;             // non-finite or out-of-order samples dropped
  std::vector<FlowTrack> tracks;        // only with output_tracks

  bool has_velocity() const {
    return status == FlowStatus::kOk || status == FlowStatus::kHeightStepRejected;
  }
};

}  // namespace mavis::vo
