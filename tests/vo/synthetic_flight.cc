#include "synthetic_flight.h"

#include <cmath>

namespace mavis::vo::testing {
namespace {

Timestamp Period(double rate_hz) { return static_cast<Timestamp>(std::llround(1e9 / rate_hz)); }

}  // namespace

FlowOdometryInput SyntheticFrame::Input() const {
  FlowOdometryInput input;
  input.frame = frame;
  input.imu = imu;
  input.ranges = ranges;
  input.R_world_body = R_world_body;
  return input;
}

SyntheticFlight::SyntheticFlight(const SyntheticFloor& floor, const SyntheticFlightOptions& options)
    : floor_(floor), options_(options) {
  if (options_.camera == nullptr) options_.camera = TestPinhole(options_.width, options_.height);
  options_.motion.t0_ns = FromSeconds(options_.start_s);
  rays_ = CameraRays::Of(*options_.camera);
}

CameraCalibration SyntheticFlight::calibration() const {
  CameraCalibration calibration;
  calibration.camera = options_.camera;
  calibration.T_body_cam = options_.T_body_cam;
  calibration.rate_hz = options_.frame_rate_hz;
  return calibration;
}

FlowOdometryOptions SyntheticFlight::odometry_options() const {
  FlowOdometryOptions options;
  options.sonar.T_body_sonar = options_.T_body_sonar;
  return options;
}

Timestamp SyntheticFlight::FrameTime(int k) const {
  return FromSeconds(options_.start_s) + k * Period(options_.frame_rate_hz);
}

SyntheticFrame SyntheticFlight::Frame(int k) const {
  SyntheticFrame out;
  const Timestamp t = FrameTime(k);
  out.t_prev_ns = k > 0 ? FrameTime(k - 1) : t - FromMilliseconds(100);
  const SE3d T_world_body = options_.motion.T_world_body(t);
  out.R_world_body = T_world_body.rotation();
  out.frame.t_ns = t;
  out.frame.image = floor_.Render(rays_, T_world_body * options_.T_body_cam, options_.floor);
  out.imu = options_.motion.Imu(out.t_prev_ns + 1, t, Period(options_.imu_rate_hz));
  const Timestamp sonar_period = Period(options_.sonar_rate_hz);
  for (Timestamp ts = ((out.t_prev_ns / sonar_period) + 1) * sonar_period; ts <= t;
       ts += sonar_period) {
    const double range =
        SonarRange(options_.motion.T_world_body(ts), options_.T_body_sonar, options_.floor);
    out.ranges.push_back(RangeSample{
        .t_ns = ts, .range_m = std::isfinite(range) ? range : 0.0, .valid = std::isfinite(range)});
  }
  if (k > 0) out.v_heading_true = options_.motion.MeanVelocityHeading(out.t_prev_ns, t);
  return out;
}

}  // namespace mavis::vo::testing
