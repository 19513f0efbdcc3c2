#include "mavis/vo/flow_odometry.h"

#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>
#include <opencv2/core.hpp>

#include "mavis/base/errors.h"
#include "mavis/vo/gyro_integrator.h"

namespace mavis::vo {
namespace {

// IMU kept beyond the previous frame when frames stop coming (bounds the buffer).
constexpr Timestamp kMaxImuHistoryNs = 2 * kNanosecondsPerSecond;
// Samples for the accelerometer tilt of a first frame.
constexpr size_t kTiltSamples = 20;

bool FiniteSample(const ImuSample& s) {
  return s.omega_body.allFinite() && s.accel_body.allFinite();
}

bool FiniteRotation(const SO3d& R) { return R.quaternion().coeffs().allFinite(); }

double Clamp01(double x) { return std::clamp(x, 0.0, 1.0); }

}  // namespace

std::string_view ToString(FlowStatus status) {
  switch (status) {
    case FlowStatus::kOk:
      return "ok";
    case FlowStatus::kFirstFrame:
      return "first_frame";
    case FlowStatus::kLowTexture:
      return "low_texture";
    case FlowStatus::kTooFewInliers:
      return "too_few_inliers";
    case FlowStatus::kNoHeight:
      return "no_height";
    case FlowStatus::kHeightStepRejected:
      return "height_step_rejected";
    case FlowStatus::kBadInput:
      return "bad_input";
  }
  return "unknown";
}

features::FeatureTrackerOptions FlowOdometryOptions::DefaultTrackerOptions() {
  features::FeatureTrackerOptions options;
  options.detector.max_features = 100;
  options.detector.min_distance_px = 6.0;
  options.klt.window_size_px = 11;
  options.klt.num_levels = 3;
  options.klt.max_forward_backward_error_px = 0.5;
  return options;
}

void FlowOdometryOptions::Check() const {
  tracker.Check();
  sonar.Check();
  MAVIS_CHECK_OPTION_GT(ransac_threshold_px, 0.0);
  MAVIS_CHECK_OPTION_GT(ransac_confidence, 0.0);
  MAVIS_CHECK_OPTION_LT(ransac_confidence, 1.0);
  MAVIS_CHECK_OPTION_GE(ransac_max_iterations, 1);
  MAVIS_CHECK_OPTION_GT(residual_sigmas, 0.0);
  MAVIS_CHECK_OPTION_GT(min_residual_threshold_px, 0.0);
  MAVIS_CHECK_OPTION_GE(residual_threshold_px, min_residual_threshold_px);
  MAVIS_CHECK_OPTION_GE(min_tracks, 4);
  MAVIS_CHECK_OPTION_GE(min_inliers, 4);
  MAVIS_CHECK_OPTION_GE(min_inlier_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(min_inlier_ratio, 1.0);
  MAVIS_CHECK_OPTION_GT(max_gyro_gap_s, 0.0);
  MAVIS_CHECK_OPTION_GT(max_frame_gap_s, 0.0);
  MAVIS_CHECK_OPTION_GT(min_pixel_sigma_px, 0.0);
  MAVIS_CHECK_OPTION_GE(good_num_inliers, 1);
  MAVIS_CHECK_OPTION_GT(quality_residual_px, 0.0);
}

FlowOdometry::FlowOdometry(const CameraCalibration& camera, const FlowOdometryOptions& options)
    : options_((options.Check(), options)),
      camera_(camera.camera),
      T_body_cam_(camera.T_body_cam),
      time_offset_ns_(FromSeconds(camera.time_offset_s)),
      tracker_(options.tracker),
      homography_(HomographyEstimatorOptions{
          .inlier_threshold = 1.0,  // replaced below, once the focal length is known
          .confidence = options.ransac_confidence,
          .min_iterations = 5,
          .max_iterations = options.ransac_max_iterations,
          .max_refine_iterations = 10,
          .seed = options.seed}),
      sonar_(options.sonar) {
  if (camera_ == nullptr) {
    throw InvalidOptions(fmt::format("camera calibration '{}' has no camera model", camera.name));
  }
  const CameraParameters parameters = camera_->parameters();
  MAVIS_CHECK(parameters.intrinsics.size() >= 2, "camera without focal lengths");
  focal_px_ = 0.5 * (parameters.intrinsics[0] + parameters.intrinsics[1]);
  HomographyEstimatorOptions h = homography_.options();
  h.inlier_threshold = options_.ransac_threshold_px / focal_px_;
  homography_ = HomographyEstimator(h);
}

void FlowOdometry::Reset() {
  tracker_.Reset();
  sonar_.Reset();
  imu_.clear();
  has_prev_ = false;
  t_prev_ns_ = 0;
  last_level_.reset();
}

int FlowOdometry::IngestImu(std::span<const ImuSample> samples) {
  int rejected = 0;
  for (const ImuSample& s : samples) {
    // Overlap with samples already buffered is harmless: keep strictly increasing times.
    if (!FiniteSample(s) || (!imu_.empty() && s.t_ns <= imu_.back().t_ns)) {
      ++rejected;
      continue;
    }
    imu_.push_back(s);
  }
  if (!imu_.empty()) PruneImu(imu_.back().t_ns - kMaxImuHistoryNs);
  return rejected;
}

void FlowOdometry::PruneImu(Timestamp keep_from_ns) {
  // Keep the last sample at or before keep_from_ns: the interpolation needs it.
  while (imu_.size() >= 2 && imu_[1].t_ns <= keep_from_ns) imu_.pop_front();
}

std::vector<ImuSample> FlowOdometry::ImuBetween(Timestamp t1_ns, Timestamp t2_ns) const {
  std::vector<ImuSample> out;
  for (const ImuSample& s : imu_) {
    if (s.t_ns >= t1_ns && s.t_ns <= t2_ns) out.push_back(s);
  }
  return out;
}

void FlowOdometry::IngestRanges(std::span<const RangeSample> ranges, const SO3d& R_level_body) {
  for (const RangeSample& range : ranges) sonar_.Add(range, R_level_body);
}

void FlowOdometry::StartOver(const cv::Mat& image, Timestamp t_ns, FlowVelocity* result) {
  tracker_.Reset();
  tracker_.Process(image);
  has_prev_ = true;
  t_prev_ns_ = t_ns;
  PruneImu(t_ns);
  result->status = FlowStatus::kFirstFrame;
}

FlowVelocity FlowOdometry::Process(const FlowOdometryInput& input) {
  FlowVelocity result;
  const Timestamp t = input.frame.t_ns + time_offset_ns_;
  result.t_ns = t;
  result.t_prev_ns = t_prev_ns_;
  result.num_rejected_imu = IngestImu(input.imu);
  const double floor_before = sonar_.floor_elevation_m();

  // Attitude: the caller's, else the accelerometer's (hover assumption).
  std::optional<SO3d> level;
  std::string attitude_problem;
  if (input.R_world_body.has_value()) {
    if (FiniteRotation(*input.R_world_body)) {
      level = LevelFromAttitude(*input.R_world_body);
    } else {
      attitude_problem = "attitude R_world_body is not finite";
    }
  } else if (options_.use_accelerometer_tilt) {
    std::vector<ImuSample> recent =
        has_prev_ ? ImuBetween(t_prev_ns_, t) : std::vector<ImuSample>{};
    if (recent.empty()) {
      const size_t n = std::min(imu_.size(), kTiltSamples);
      recent.assign(imu_.end() - static_cast<std::ptrdiff_t>(n), imu_.end());
    }
    level = TiltFromAccelerometer(recent);
    result.attitude_from_accelerometer = level.has_value();
    if (!level) attitude_problem = "no attitude given and no usable accelerometer samples";
  } else {
    attitude_problem = "no attitude given (R_world_body) and use_accelerometer_tilt is off";
  }
  if (level) last_level_ = level;
  // Sonar readings are tilt-corrected with the frame's attitude (or the last one known).
  IngestRanges(input.ranges, last_level_.value_or(SO3d()));
  result.floor_step_m = sonar_.floor_elevation_m() - floor_before;
  if (const HeightEstimate now = sonar_.At(t); now.valid) result.altitude_m = now.altitude_m;

  // The frame itself: an unusable one leaves the odometry untouched.
  const cv::Mat& image = input.frame.image;
  auto bad = [&](std::string message) {
    result.status = FlowStatus::kBadInput;
    result.message = std::move(message);
    spdlog::debug("FlowOdometry: {}", result.message);
    return result;
  };
  if (image.empty()) return bad("empty image");
  if (image.type() != CV_8UC1) {
    return bad(
        fmt::format("image type {}, need 8-bit grey (CV_8UC1)", cv::typeToString(image.type())));
  }
  if (image.cols != camera_->width() || image.rows != camera_->height()) {
    return bad(fmt::format("image is {}x{}, the camera is calibrated for {}x{}", image.cols,
                           image.rows, camera_->width(), camera_->height()));
  }
  if (has_prev_ && t <= t_prev_ns_) {
    return bad(fmt::format("frame time {} s is not after the previous frame's {} s (dt = {} s)",
                           FormatSeconds(t), FormatSeconds(t_prev_ns_), ToSeconds(t - t_prev_ns_)));
  }
  result.dt_s = has_prev_ ? ToSeconds(t - t_prev_ns_) : 0.0;

  if (!has_prev_ || result.dt_s > options_.max_frame_gap_s) {
    if (has_prev_) {
      result.message = fmt::format("restarted after a gap of {:.3f} s", result.dt_s);
    }
    StartOver(image, t, &result);
    return result;
  }
  if (!input.gyro_bias.allFinite()) attitude_problem = "gyro bias is not finite";
  const GyroIntegration gyro =
      IntegrateGyro(std::vector<ImuSample>(imu_.begin(), imu_.end()), t_prev_ns_, t,
                    input.gyro_bias.allFinite() ? input.gyro_bias : Eigen::Vector3d::Zero(),
                    options_.max_gyro_gap_s);
  if (!level || !attitude_problem.empty() || !gyro.ok) {
    // The image is fine: it becomes the new reference so the next interval can be measured.
    tracker_.Process(image);
    t_prev_ns_ = t;
    PruneImu(t);
    return bad(!attitude_problem.empty() ? attitude_problem : gyro.message);
  }
  result.R_b1_b2 = gyro.R_b1_b2;
  result.R_level_body = *level;
  Estimate(image, *level, &result);
  t_prev_ns_ = t;
  PruneImu(t);
  return result;
}

void FlowOdometry::Estimate(const cv::Mat& image, const SO3d& R_level_b2, FlowVelocity* result) {
  const SO3d& R_b1_b2 = result->R_b1_b2;
  const SO3d R_body_cam = T_body_cam_.rotation();
  const SO3d R_c1_c2 = R_body_cam.inverse() * R_b1_b2 * R_body_cam;
  const Eigen::Matrix3d R_c2_c1 = R_c1_c2.inverse().matrix();

  // Track, starting each point where the measured rotation alone would move it.
  features::FeatureTracker::Predictor predict;
  if (options_.predict_rotation) {
    predict = [&](const Eigen::Vector2d& uv) {
      Eigen::Vector3d ray;
      Eigen::Vector2d out;
      if (!camera_->Unproject(uv, &ray) || !camera_->Project(R_c2_c1 * ray, &out)) return uv;
      return out;
    };
  }
  const std::vector<features::FeatureTrack>& tracks = tracker_.Process(image, predict);

  // Copies, not pointers: RemoveTracks below compacts the tracker's vector.
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<features::FeatureTrack> used;
  for (const features::FeatureTrack& track : tracks) {
    if (track.age < 1) continue;
    Eigen::Vector3d r1, r2;
    if (!camera_->Unproject(track.uv_prev_px, &r1) || !camera_->Unproject(track.uv_px, &r2)) {
      continue;
    }
    x1.push_back(r1.head<2>());
    x2.push_back(r2.head<2>());
    used.push_back(track);
  }
  const int n = static_cast<int>(x1.size());
  result->num_tracks = n;
  if (n < options_.min_tracks) {
    result->status = FlowStatus::kLowTexture;
    result->message = fmt::format("{} tracked features, need {}", n, options_.min_tracks);
    return;
  }

  // Planar consensus.
  std::vector<char> inlier(n, 1);
  HomographyResult homography;
  if (options_.homography_ransac) {
    homography = homography_.Estimate(x1, x2);
    if (homography.success) inlier = homography.inlier_mask;
  }
  auto drop_outliers = [&]() {
    std::vector<features::TrackId> outliers;
    for (int i = 0; i < n; ++i) {
      if (!inlier[i]) outliers.push_back(used[i].id);
    }
    return outliers;
  };
  auto count = [&]() { return static_cast<int>(std::count(inlier.begin(), inlier.end(), 1)); };
  auto too_few = [&](const std::string& why) {
    result->status = FlowStatus::kTooFewInliers;
    result->num_inliers = count();
    result->message = why;
  };
  if (options_.homography_ransac && !homography.success) {
    too_few("homography: " + homography.message);
    return;
  }

  // The plane and the scale at the previous frame.
  const SO3d R_level_b1 = LevelFromAttitude(R_level_b2 * R_b1_b2.inverse());
  const Eigen::Vector3d down_b1 = R_b1_b2 * (R_level_b2.inverse() * -Eigen::Vector3d::UnitZ());
  const HeightEstimate height = sonar_.At(result->t_prev_ns);
  PlaneMotionPrior prior;
  prior.R_c2_c1 = R_c2_c1;
  prior.n_c1 = R_body_cam.inverse() * down_b1;
  prior.d_m = height.height_m + (R_level_b1 * T_body_cam_.translation()).z();
  result->height_m = prior.d_m;

  // Outliers leave the tracker whatever happens next, and their cells get new corners at once
  // (usable from the next frame on).
  auto remove_outliers = [&]() {
    const std::vector<features::TrackId> outliers = drop_outliers();
    if (tracker_.RemoveTracks(outliers) > 0) tracker_.Replenish(image);
  };
  if (!height.valid || !(prior.d_m > 0.0)) {
    result->status = FlowStatus::kNoHeight;
    result->num_inliers = count();
    if (!sonar_.initialised()) {
      result->message = "no sonar reading yet";
    } else if (!height.valid) {
      result->message = fmt::format("last sonar height is {:.3f} s old (limit {} s)", height.age_s,
                                    options_.sonar.max_hold_s);
    } else {
      result->message = fmt::format("camera height {:.3f} m is not above the floor", prior.d_m);
    }
    remove_outliers();
    return;
  }

  TranslationSolveOptions solve;
  solve.min_sigma = options_.min_pixel_sigma_px / focal_px_;
  auto solve_t = [&]() {
    switch (options_.method) {
      case FlowMethod::kHomographyEntries:
        if (homography.success)
          return TranslationFromHomography(homography.H, x1, x2, prior, inlier, solve);
        return SolvePlanarTranslation(x1, x2, prior, inlier, solve);
      case FlowMethod::kDifferentialFlow:
        return SolveDifferentialFlow(x1, x2, prior, inlier, solve);
      case FlowMethod::kPlanarPoints:
        break;
    }
    return SolvePlanarTranslation(x1, x2, prior, inlier, solve);
  };
  // Second consensus under the metric model (R, n, d fixed): points the homography accepted
  // but the known rotation and plane do not explain (tracks straddling an occluding edge,
  // slightly off the plane) are dropped, and t is solved again. The threshold follows the
  // residuals' own robust sigma, since KLT noise differs from scene to scene.
  TranslationEstimate estimate;
  if (count() >= options_.min_inliers) estimate = solve_t();
  std::vector<double> kept;
  for (int round = 0; round < 3 && estimate.success; ++round) {
    kept.clear();
    for (int i = 0; i < n; ++i) {
      if (inlier[i]) kept.push_back(estimate.residuals[i]);
    }
    std::nth_element(kept.begin(), kept.begin() + kept.size() / 2, kept.end());
    // The norm of a 2D Gaussian residual has median 1.1774 sigma.
    const double sigma = kept[kept.size() / 2] / 1.1774;
    const double threshold =
        std::clamp(options_.residual_sigmas * sigma, options_.min_residual_threshold_px / focal_px_,
                   options_.residual_threshold_px / focal_px_);
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      if (inlier[i] && !(estimate.residuals[i] <= threshold)) {
        inlier[i] = 0;
        changed = true;
      }
    }
    if (!changed || count() < options_.min_inliers) break;
    estimate = solve_t();
  }
  remove_outliers();
  const int num_inliers = count();
  result->num_inliers = num_inliers;
  const double ratio = static_cast<double>(num_inliers) / n;
  if (num_inliers < options_.min_inliers || ratio < options_.min_inlier_ratio) {
    too_few(fmt::format("{} of {} tracks fit the floor plane (need {} and {:.0f}%)", num_inliers, n,
                        options_.min_inliers, 100.0 * options_.min_inlier_ratio));
    return;
  }
  if (!estimate.success) {
    too_few("translation: " + estimate.message);
    return;
  }

  // Camera motion -> body displacement and velocity in the heading frame of this frame.
  const Eigen::Vector3d p_c1_c2 = -(R_c1_c2 * estimate.t_c2_c1);
  result->T_c1_c2 = SE3d(R_c1_c2, p_c1_c2);
  const Eigen::Vector3d& p_body_cam = T_body_cam_.translation();
  const Eigen::Vector3d p_b1_b2 = R_body_cam * p_c1_c2 + p_body_cam - R_b1_b2 * p_body_cam;
  const Eigen::Matrix3d R_h2_b1 = (R_level_b2 * R_b1_b2.inverse()).matrix();
  result->delta_p_heading_m = R_h2_b1 * p_b1_b2;
  result->v_heading_body = result->delta_p_heading_m / result->dt_s;
  const Eigen::Matrix3d J_v_t = -R_h2_b1 * R_body_cam.matrix() * R_c1_c2.matrix() / result->dt_s;
  const Eigen::Vector3d v_flow = J_v_t * estimate.t_c2_c1;  // the part that scales with d
  const double rel_d = height.sigma_m / prior.d_m;
  result->cov_v_heading =
      J_v_t * estimate.cov_t * J_v_t.transpose() + rel_d * rel_d * v_flow * v_flow.transpose();

  // Diagnostics and quality.
  double flow_sum = 0.0, derotated_sum = 0.0;
  int blocks = 0;
  bool block_hit[16] = {};
  for (int i = 0; i < n; ++i) {
    FlowTrack ft;
    ft.id = used[i].id;
    ft.uv_prev_px = used[i].uv_prev_px;
    ft.uv_px = used[i].uv_px;
    Eigen::Vector3d ray;
    ft.uv_derotated_px = ft.uv_prev_px;
    if (camera_->Unproject(ft.uv_prev_px, &ray))
      camera_->Project(R_c2_c1 * ray, &ft.uv_derotated_px);
    ft.inlier = inlier[i] != 0;
    ft.residual_px = estimate.residuals[i] * focal_px_;
    if (ft.inlier) {
      flow_sum += (ft.uv_px - ft.uv_prev_px).norm();
      derotated_sum += (ft.uv_px - ft.uv_derotated_px).norm();
      const int bu = std::clamp(static_cast<int>(4.0 * ft.uv_px.x() / image.cols), 0, 3);
      const int bv = std::clamp(static_cast<int>(4.0 * ft.uv_px.y() / image.rows), 0, 3);
      if (!block_hit[4 * bv + bu]) ++blocks;
      block_hit[4 * bv + bu] = true;
    }
    if (options_.output_tracks) result->tracks.push_back(ft);
  }
  result->mean_flow_px = flow_sum / num_inliers;
  result->mean_derotated_flow_px = derotated_sum / num_inliers;
  result->rms_residual_px = estimate.rms_residual * focal_px_;

  FlowQuality& q = result->quality;
  q.tracks = Clamp01(static_cast<double>(num_inliers) / options_.good_num_inliers);
  q.inliers = Clamp01(ratio);
  q.coverage = blocks / 16.0;
  const double e = result->rms_residual_px / options_.quality_residual_px;
  q.residual = 1.0 / (1.0 + e * e);
  q.conditioning = Clamp01(estimate.plane_conditioning);
  // KLT follows about half a window per level; beyond half that reach it starts to fail.
  const auto& klt = options_.tracker.klt;
  const double reach_px = 0.5 * klt.window_size_px * ((1 << klt.num_levels) - 1);
  q.flow = Clamp01(2.0 - 2.0 * result->mean_derotated_flow_px / reach_px);
  q.score = q.tracks * q.inliers * q.coverage * q.residual * q.conditioning * q.flow;

  if (height.step_pending) {
    result->status = FlowStatus::kHeightStepRejected;
    result->message = "sonar jump pending: scaled by the held height";
  } else {
    result->status = FlowStatus::kOk;
  }
}

}  // namespace mavis::vo
