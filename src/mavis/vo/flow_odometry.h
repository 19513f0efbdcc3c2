#pragma once

// FlowOdometry: the per-frame downward optical-flow odometry of thesis chapter 3. For each
// image of a downward camera it tracks features from the previous image (KLT, gyro-predicted,
// forward–backward checked), finds the planar consensus (homography RANSAC on undistorted
// normalised coordinates), and turns the flow into a metric velocity with
//   - R_c2_c1 from the gyro samples between the frames (de-rotation),
//   - the floor normal n from the attitude (roll, pitch), and
//   - the distance d from the sonar (tilt-corrected, dropout-held, step-gated: SonarHeight),
// by solving the plane-induced motion x2 ~ (R + t n^T / d) x1 for t (planar_translation.h).
//
// Attitude: roll and pitch come from the caller (FlowOdometryInput::R_world_body, e.g. the
// fusion filter or the autopilot's AHRS), because the accelerometer alone is biased whenever
// the vehicle accelerates, which it does whenever it flies. Without a caller attitude (and with
// use_accelerometer_tilt) the mean accelerometer of the interval is used and the result says so.
//
// Inputs are checked, never trusted: an unusable image or timestamp (empty, wrong type or size,
// dt <= 0) gives kBadInput and leaves the odometry as it was; unusable side inputs (non-finite
// attitude or bias, gyro gaps) give kBadInput but the image still becomes the new reference;
// non-finite IMU samples are dropped and counted; a non-finite sonar range is a dropout. Nothing
// throws for bad data; InvalidOptions only for bad options or a calibration without a camera.
// One thread; deterministic (RANSAC is seeded per frame from options.seed).

#include <deque>
#include <memory>
#include <optional>
#include <span>

#include <Eigen/Core>

#include "mavis/cameras/camera_model.h"
#include "mavis/features/feature_tracker.h"
#include "mavis/sensors/calibration.h"
#include "mavis/sensors/measurement.h"
#include "mavis/vo/flow_velocity.h"
#include "mavis/vo/homography_estimator.h"
#include "mavis/vo/planar_translation.h"
#include "mavis/vo/sonar_height.h"

namespace mavis::vo {

enum class FlowMethod : std::uint8_t {
  kPlanarPoints,       // method 1: t from the correspondences, R, n, d known (default)
  kHomographyEntries,  // method 1 in textbook form: t from the RANSAC homography's entries
  kDifferentialFlow,   // method 2: least squares on de-rotated flows (PX4Flow-like)
};

struct FlowOdometryOptions {
  features::FeatureTrackerOptions tracker = DefaultTrackerOptions();
  FlowMethod method = FlowMethod::kPlanarPoints;
  bool homography_ransac = true;     // off: all tracks, trimmed by the metric residual only
  double ransac_threshold_px = 1.0;  // symmetric transfer error
  double ransac_confidence = 0.999;
  int ransac_max_iterations = 200;
  // Reprojection error under the metric model beyond which a track is dropped: residual_sigmas
  // times the robust (median-based) sigma of the residuals, within [min_, max_].
  double residual_sigmas = 4.0;
  double min_residual_threshold_px = 0.1;
  double residual_threshold_px = 1.0;
  int min_tracks = 12;
  int min_inliers = 10;
  double min_inlier_ratio = 0.4;
  SonarHeightOptions sonar{};
  double max_gyro_gap_s = 0.03;
  double max_frame_gap_s = 0.5;  // a longer gap restarts tracking (kFirstFrame)
  bool predict_rotation = true;  // start KLT at the gyro-predicted position
  bool use_accelerometer_tilt = true;
  double min_pixel_sigma_px = 0.05;  // floor of the flow noise in the covariance
  int good_num_inliers = 40;         // quality: this many inliers count as plenty
  double quality_residual_px = 0.5;
  bool output_tracks = false;
  std::uint64_t seed = 1;

  static features::FeatureTrackerOptions DefaultTrackerOptions();
  void Check() const;
};

struct FlowOdometryInput {
  ImageFrame frame;                     // CV_8UC1, the calibrated size
  std::span<const ImuSample> imu;       // samples since the last call, time order
  std::span<const RangeSample> ranges;  // sonar readings since the last call
  std::optional<SO3d> R_world_body;     // attitude at the frame; only roll/pitch are used
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  // rad/s, subtracted from the gyro
};

class FlowOdometry {
 public:
  // Throws InvalidOptions for bad options or a calibration without a camera model.
  FlowOdometry(const CameraCalibration& camera, const FlowOdometryOptions& options = {});

  FlowVelocity Process(const FlowOdometryInput& input);

  // Forgets the previous frame, the tracks, the sonar state and the buffered IMU samples.
  void Reset();

  const features::FeatureTracker& tracker() const { return tracker_; }
  const SonarHeight& sonar() const { return sonar_; }
  const FlowOdometryOptions& options() const { return options_; }

 private:
  int IngestImu(std::span<const ImuSample> samples);
  void IngestRanges(std::span<const RangeSample> ranges, const SO3d& R_level_body);
  void PruneImu(Timestamp keep_from_ns);
  std::vector<ImuSample> ImuBetween(Timestamp t1_ns, Timestamp t2_ns) const;
  void StartOver(const cv::Mat& image, Timestamp t_ns, FlowVelocity* result);
  void Estimate(const cv::Mat& image, const SO3d& R_level_b2, FlowVelocity* result);

  FlowOdometryOptions options_;
  std::shared_ptr<const CameraModel> camera_;
  SE3d T_body_cam_;
  Timestamp time_offset_ns_ = 0;
  double focal_px_ = 1.0;
  features::FeatureTracker tracker_;
  HomographyEstimator homography_;
  SonarHeight sonar_;
  std::deque<ImuSample> imu_;
  bool has_prev_ = false;
  Timestamp t_prev_ns_ = 0;
  std::optional<SO3d> last_level_;
};

}  // namespace mavis::vo
