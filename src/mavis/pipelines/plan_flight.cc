#include "mavis/pipelines/plan_flight.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <utility>
#include <variant>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/control/reference_path.h"
#include "mavis/sim/flight_controller.h"
#include "mavis/sim/quadrotor_params.h"
#include "mavis/sim/world.h"

namespace mavis::pipelines {
namespace {

using Clock = std::chrono::steady_clock;

// A capture must lie this close to a vertex of the polyline.
constexpr double kVertexToleranceM = 1e-3;
// The estimate is never carried further than this past the filter's last IMU sample.
constexpr Timestamp kMaxExtrapolationNs = 100'000'000;

double WrapAngle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

// The forward-looking camera at zero gimbal angles: optical axis (camera z) along body x, image
// x along body -y, image y along body -z.
SO3d HeadingFromCamera() {
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = -Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d::UnitX();
  return SO3d(Eigen::Quaterniond(R));
}

double DistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double n2 = ab.squaredNorm();
  const double s = n2 > 0.0 ? std::clamp((p - a).dot(ab) / n2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

double DistanceToPolyline(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& pts) {
  if (pts.size() == 1) return (p - pts.front()).norm();
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    d = std::min(d, DistanceToSegment(p, pts[i], pts[i + 1]));
  }
  return d;
}

std::string Format(const Eigen::Vector3d& p) {
  return fmt::format("({:.3f}, {:.3f}, {:.3f})", p.x(), p.y(), p.z());
}

bool Finite(const SE3d& T) {
  return T.translation().allFinite() && T.rotation().quaternion().coeffs().allFinite();
}

struct Estimate {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  SO3d R_world_body;
  double yaw_rad = 0.0;
};

// The onboard estimator: an AHRS on the IMU whose yaw is pulled to the navdata heading, and the
// per-axis Kalman filter predicted with the IMU and updated with the navdata velocity (rotated
// into the world by the estimated yaw) and the barometric altitude. It sees measurements only.
class OnboardEstimator {
 public:
  OnboardEstimator(const PlanFlightEstimatorOptions& options, Timestamp t_ns,
                   const Eigen::Vector3d& p_world, double yaw_rad)
      : options_(options), ahrs_(options.ahrs), kf_(options.kf) {
    ahrs_.Initialise(t_ns, SO3d::RotZ(yaw_rad));
    kf_.Initialise(t_ns, p_world);
    velocities_.emplace_back(t_ns, Eigen::Vector3d::Zero());
  }

  void Add(const Measurement& m) {
    if (const auto* imu = std::get_if<ImuSample>(&m)) {
      AddImu(*imu);
    } else if (const auto* nav = std::get_if<NavdataSample>(&m)) {
      AddNavdata(*nav);
    } else if (const auto* alt = std::get_if<AltitudeSample>(&m)) {
      const fusion::FusionResult r =
          kf_.UpdateHeight(alt->t_ns, alt->altitude_m, options_.altimeter_sigma_m);
      if (r.status == fusion::FilterStatus::kRejectedByGate) ++height_rejected_;
    }
  }

  // At t_ns >= the filter time: the position carried at constant velocity.
  Estimate At(Timestamp t_ns) const {
    const fusion::FlowFilterEstimate f = kf_.Estimate();
    Estimate e;
    const Timestamp dt_ns = std::clamp<Timestamp>(t_ns - f.t_ns, 0, kMaxExtrapolationNs);
    e.p_world = f.p_world + f.v_world * ToSeconds(dt_ns);
    e.v_world = f.v_world;
    e.R_world_body = ahrs_.estimate().R_world_body;
    e.yaw_rad = sim::YawOf(e.R_world_body);
    return e;
  }

  int velocity_rejected() const { return velocity_rejected_; }
  int height_rejected() const { return height_rejected_; }

 private:
  std::optional<Eigen::Vector3d> FilterAcceleration() const {
    if (velocities_.size() < 2) return std::nullopt;
    const auto& [t1, v1] = velocities_.back();
    const auto& [t0, v0] = velocities_.front();
    const Timestamp window_ns = FromSeconds(options_.acceleration_window_s);
    if (t1 - t0 < window_ns / 2) return std::nullopt;
    return (v1 - v0) / ToSeconds(t1 - t0);
  }

  void AddImu(const ImuSample& imu) {
    ahrs_.Update(imu, FilterAcceleration());
    const fusion::FusionResult r = kf_.PredictImu(imu, ahrs_.estimate().R_world_body);
    if (r.status != fusion::FilterStatus::kAccepted) return;  // e.g. the sample at the start
    velocities_.emplace_back(imu.t_ns, kf_.Estimate().v_world);
    const Timestamp keep_ns = imu.t_ns - FromSeconds(options_.acceleration_window_s);
    while (velocities_.size() > 2 && velocities_[1].first <= keep_ns) velocities_.pop_front();
    yaws_.emplace_back(imu.t_ns, sim::YawOf(ahrs_.estimate().R_world_body));
    const Timestamp keep_yaw_ns =
        imu.t_ns - 2 * FromSeconds(options_.navdata_velocity_lag_s) - FromSeconds(0.05);
    while (yaws_.size() > 2 && yaws_[1].first <= keep_yaw_ns) yaws_.pop_front();
  }

  // The estimated yaw at t_ns (interpolated in the kept history, clamped to its ends).
  double YawAt(Timestamp t_ns) const {
    if (yaws_.empty()) return sim::YawOf(ahrs_.estimate().R_world_body);
    if (t_ns <= yaws_.front().first) return yaws_.front().second;
    if (t_ns >= yaws_.back().first) return yaws_.back().second;
    const auto it = std::lower_bound(yaws_.begin(), yaws_.end(), t_ns,
                                     [](const auto& e, Timestamp t) { return e.first < t; });
    const auto& [t1, y1] = *it;
    const auto& [t0, y0] = *(it - 1);
    const double alpha = static_cast<double>(t_ns - t0) / static_cast<double>(t1 - t0);
    return y0 + alpha * WrapAngle(y1 - y0);
  }

  void AddNavdata(const NavdataSample& nav) {
    if (!nav.v_body.allFinite() || !nav.rpy_rad.allFinite()) return;
    const fusion::AttitudeEstimate& a = ahrs_.estimate();
    if (has_navdata_ && options_.navdata_yaw_gain_per_s > 0.0 && nav.t_ns > last_navdata_ns_) {
      // A first-order pull of the yaw towards the heading the drone reports; the gain times the
      // sample interval stays well below 1, so each step moves a small share of the error.
      const double dt = ToSeconds(nav.t_ns - last_navdata_ns_);
      const double step = std::min(1.0, options_.navdata_yaw_gain_per_s * dt) *
                          WrapAngle(nav.rpy_rad.z() - sim::YawOf(a.R_world_body));
      ahrs_.Initialise(a.t_ns, SO3d::RotZ(step) * a.R_world_body, a.gyro_bias);
    }
    has_navdata_ = true;
    last_navdata_ns_ = nav.t_ns;
    // The navdata velocity is in the heading frame of the time it describes: rotating it by the
    // current yaw while the vehicle turns would bias it sideways (by yaw rate x lag).
    fusion::VelocityMeasurement m;
    m.t_ns = nav.t_ns - FromSeconds(options_.navdata_velocity_lag_s);
    m.v_world = SO3d::RotZ(YawAt(m.t_ns)) * nav.v_body;
    m.sigma_mps = Eigen::Vector3d::Constant(options_.navdata_velocity_sigma_mps);
    m.horizontal_only = true;
    const fusion::FusionResult r = kf_.UpdateVelocity(m);
    if (r.status == fusion::FilterStatus::kRejectedByGate) ++velocity_rejected_;
  }

  PlanFlightEstimatorOptions options_;
  fusion::AttitudeFilter ahrs_;
  fusion::FlowKalmanFilter kf_;
  std::deque<std::pair<Timestamp, Eigen::Vector3d>> velocities_;  // KF velocity history
  std::deque<std::pair<Timestamp, double>> yaws_;                 // AHRS yaw history
  bool has_navdata_ = false;
  Timestamp last_navdata_ns_ = 0;
  int velocity_rejected_ = 0;
  int height_rejected_ = 0;
};

// One stretch of the flight, from a stop to the next: a capture vertex or the path's end.
struct Leg {
  control::ReferencePath path = control::HoverPath(Eigen::Vector3d::Zero(), 0.1);
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  int capture = -1;  // index of the request taken at the end, -1: the path's end
};

}  // namespace

CaptureAngles CaptureAnglesOf(const SE3d& T_world_cam) {
  const Eigen::Matrix3d M =
      (T_world_cam.rotation() * HeadingFromCamera().inverse()).matrix();  // Rz Ry Rx
  CaptureAngles a;
  const double cos_pitch = std::hypot(M(2, 1), M(2, 2));
  a.gimbal_pitch_rad = std::atan2(-M(2, 0), cos_pitch);
  if (cos_pitch > 1e-9) {
    a.gimbal_roll_rad = std::atan2(M(2, 1), M(2, 2));
    a.body_yaw_rad = std::atan2(M(1, 0), M(0, 0));
  } else {
    // Gimbal lock: Rz(yaw) Ry(+-90 deg) has (-sin yaw, cos yaw) in its second column's x, y.
    a.gimbal_roll_rad = 0.0;
    a.body_yaw_rad = std::atan2(-M(0, 1), M(1, 1));
  }
  return a;
}

SE3d CameraPose(const Eigen::Vector3d& p_world, const CaptureAngles& a) {
  return SE3d(sim::FromRollPitchYaw(a.gimbal_roll_rad, a.gimbal_pitch_rad, a.body_yaw_rad) *
                  HeadingFromCamera(),
              p_world);
}

fusion::AttitudeFilterOptions PlanFlightEstimatorOptions::DefaultAhrsOptions() {
  fusion::AttitudeFilterOptions o;
  o.kp_rad_s = 0.5;
  o.ki_rad_s2 = 0.02;
  return o;
}

fusion::FlowKalmanFilterOptions PlanFlightEstimatorOptions::DefaultKfOptions() {
  fusion::FlowKalmanFilterOptions o;
  // The IMU carries the motion between navdata samples; its error is mostly the AHRS tilt error
  // (g times the tilt, slowly varying), which the bias states absorb.
  o.horizontal.accel_noise_psd = 0.05;
  o.horizontal.estimate_accel_bias = true;
  o.horizontal.bias_random_walk_psd = 1e-3;
  o.horizontal.initial_position_sigma_m = 0.01;  // started at a known point
  o.horizontal.initial_velocity_sigma_mps = 0.05;
  o.horizontal.initial_bias_sigma_mps2 = 0.1;
  o.vertical.accel_noise_psd = 0.01;
  o.vertical.estimate_accel_bias = true;
  o.vertical.bias_random_walk_psd = 1e-4;
  o.vertical.initial_position_sigma_m = 0.05;
  o.vertical.initial_velocity_sigma_mps = 0.05;
  o.vertical.initial_bias_sigma_mps2 = 0.1;
  // A barometer sees no floor steps: no re-basing.
  o.rebase_after_rejections = 0;
  return o;
}

void PlanFlightEstimatorOptions::Check() const {
  ahrs.Check();
  kf.Check();
  MAVIS_CHECK_OPTION_GT(navdata_velocity_sigma_mps, 0.0);
  MAVIS_CHECK_OPTION_GE(navdata_velocity_lag_s, 0.0);
  MAVIS_CHECK_OPTION_LT(navdata_velocity_lag_s, ToSeconds(kf.max_delay_ns));
  MAVIS_CHECK_OPTION_GT(altimeter_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GE(navdata_yaw_gain_per_s, 0.0);
  MAVIS_CHECK_OPTION_GT(acceleration_window_s, 0.0);
}

control::CascadedPositionControllerOptions PlanFlightOptions::DefaultControllerOptions() {
  control::CascadedPositionControllerOptions o;
  // The Bebop's attitude loop answers in ~0.1 s behind 80 ms of WiFi latency: a velocity loop
  // of ~2 rad/s and a position loop of ~1 rad/s keep the 3x separation of the defaults.
  o.position_gain_xy = 1.0;
  o.position_gain_z = 1.0;
  o.max_speed_xy_mps = 2.0;
  o.max_climb_rate_mps = 1.0;
  o.max_descent_rate_mps = 1.0;
  o.velocity_xy = {.kp = 2.0, .ki = 0.2, .kd = 0.0};
  o.max_tilt_rad = 0.30;
  o.max_yaw_rate_rad_s = 1.0;
  o.first_dt_s = 0.04;
  return o;
}

sim::AltimeterOptions PlanFlightOptions::DefaultAltimeterOptions() {
  sim::AltimeterOptions o;
  // A barometer over a flight of minutes: 0.1 m noise, 0.2 m of slow drift (the sim default of
  // 0.5 m is weather over an hour).
  o.rate_hz = 50.0;
  o.noise_sigma_m = 0.1;
  o.drift_sigma_m = 0.2;
  o.drift_time_constant_s = 300.0;
  return o;
}

void PlanFlightOptions::Check() const {
  sim::QuadrotorPreset(vehicle_preset).Check();  // unknown: InvalidOptions naming the presets
  MAVIS_CHECK_OPTION_GT(cruise_speed_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(max_accel_mps2, 0.0);
  MAVIS_CHECK_OPTION_GE(corner_radius_m, 0.0);
  MAVIS_CHECK_OPTION_GE(stop_turn_angle_rad, 0.0);
  MAVIS_CHECK_OPTION_LE(stop_turn_angle_rad, std::numbers::pi);
  MAVIS_CHECK_OPTION_GT(capture_tolerance_m, 0.0);
  MAVIS_CHECK_OPTION_GT(capture_max_speed_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(capture_yaw_tolerance_rad, 0.0);
  MAVIS_CHECK_OPTION_GE(settle_s, 0.0);
  MAVIS_CHECK_OPTION_GT(capture_timeout_s, settle_s);
  if (start_yaw_rad && !std::isfinite(*start_yaw_rad)) {
    throw InvalidOptions(
        fmt::format("invalid option: start_yaw_rad = {}, must be finite", *start_yaw_rad));
  }
  MAVIS_CHECK_OPTION_GT(control_rate_hz, 0.0);
  MAVIS_CHECK_OPTION_LE(control_rate_hz, 1000.0);
  MAVIS_CHECK_OPTION_GT(path_sample_rate_hz, 0.0);
  MAVIS_CHECK_OPTION_GE(max_duration_s, 0.0);
  MAVIS_CHECK_OPTION_GT(yaw_gain_per_s, 0.0);
  MAVIS_CHECK_OPTION_GT(max_yaw_rate_rad_s, 0.0);
  controller.Check();
  imu.Check();
  navdata.Check();
  altimeter.Check();
  estimator.Check();
}

const char* PlanFlightStatusName(PlanFlightStatus status) {
  switch (status) {
    case PlanFlightStatus::kOk:
      return "ok";
    case PlanFlightStatus::kCaptureMissed:
      return "capture_missed";
    case PlanFlightStatus::kEndNotReached:
      return "end_not_reached";
    case PlanFlightStatus::kTimeLimit:
      return "time_limit";
  }
  return "unknown";
}

PlanFlightStart PlanFlightStart::At(const Eigen::Vector3d& p_world) {
  PlanFlightStart start;
  start.p_world_true = p_world;
  start.p_world_estimated = p_world;
  return start;
}

PlanFlightStart PlanFlightStart::ContinueFrom(const PlanFlightResult& previous) {
  MAVIS_CHECK(!previous.true_path.empty() && !previous.estimated_path.empty());
  const SE3d& T_true = previous.true_path.back().T_world_x;
  const SE3d& T_estimated = previous.estimated_path.back().T_world_x;
  PlanFlightStart start;
  start.p_world_true = T_true.translation();
  start.p_world_estimated = T_estimated.translation();
  start.yaw_true_rad = sim::YawOf(T_true.rotation());
  start.yaw_estimated_rad = sim::YawOf(T_estimated.rotation());
  return start;
}

PlanFlightResult FlyPlan(const Eigen::Vector3d& start_world,
                         const std::vector<Eigen::Vector3d>& waypoints_world,
                         const std::vector<SE3d>& T_world_cams, const PlanFlightOptions& options) {
  return FlyPlan(PlanFlightStart::At(start_world), waypoints_world, T_world_cams, options);
}

PlanFlightResult FlyPlan(const PlanFlightStart& start,
                         const std::vector<Eigen::Vector3d>& waypoints_world,
                         const std::vector<SE3d>& T_world_cams, const PlanFlightOptions& options) {
  const Clock::time_point wall_start = Clock::now();
  options.Check();

  // The polyline (from where the vehicle believes it is) and where each capture lies on it.
  const Eigen::Vector3d& start_world = start.p_world_estimated;
  for (const auto& [name, value] :
       {std::pair{"true", start.yaw_true_rad}, std::pair{"estimated", start.yaw_estimated_rad}}) {
    if (value && !std::isfinite(*value)) {
      throw InvalidOptions(fmt::format("FlyPlan: {} start yaw {} is not finite", name, *value));
    }
  }
  if (!start_world.allFinite() || !start.p_world_true.allFinite()) {
    throw InvalidOptions(fmt::format("FlyPlan: start {} (true {}) is not finite",
                                     Format(start_world), Format(start.p_world_true)));
  }
  if (waypoints_world.empty()) throw InvalidOptions("FlyPlan: no waypoints");
  std::vector<Eigen::Vector3d> pts = {start_world};
  for (std::size_t i = 0; i < waypoints_world.size(); ++i) {
    if (!waypoints_world[i].allFinite()) {
      throw InvalidOptions(
          fmt::format("FlyPlan: waypoint {} {} is not finite", i, Format(waypoints_world[i])));
    }
    if (i == 0 && (waypoints_world[0] - start_world).norm() <= kVertexToleranceM) continue;
    pts.push_back(waypoints_world[i]);
  }
  std::vector<int> capture_vertex(T_world_cams.size(), 0);
  std::vector<CaptureAngles> angles(T_world_cams.size());
  for (std::size_t k = 0; k < T_world_cams.size(); ++k) {
    if (!Finite(T_world_cams[k]))
      throw InvalidOptions(fmt::format("FlyPlan: capture {} is not finite", k));
    const Eigen::Vector3d p = T_world_cams[k].translation();
    const int from = k == 0 ? 0 : capture_vertex[k - 1];
    int found = -1;
    for (int i = from; i < static_cast<int>(pts.size()) && found < 0; ++i) {
      if ((pts[i] - p).norm() <= kVertexToleranceM) found = i;
    }
    if (found < 0) {
      int nearest = 0;
      for (int i = 1; i < static_cast<int>(pts.size()); ++i) {
        if ((pts[i] - p).norm() < (pts[nearest] - p).norm()) nearest = i;
      }
      throw InvalidOptions(fmt::format(
          "FlyPlan: capture {} at {} is not a vertex of the path at or after vertex {} (nearest "
          "vertex {} at {:.3f} m)",
          k, Format(p), from, nearest, (pts[nearest] - p).norm()));
    }
    capture_vertex[k] = found;
    angles[k] = CaptureAnglesOf(T_world_cams[k]);
  }

  // The legs: from the start (or the last capture) to the next capture, then to the path's end.
  const double start_yaw_true = start.yaw_true_rad.value_or(
      options.start_yaw_rad.value_or(angles.empty() ? 0.0 : angles.front().body_yaw_rad));
  const double start_yaw = start.yaw_estimated_rad.value_or(start_yaw_true);
  control::ReferencePathOptions ro;
  ro.speed_mps = options.cruise_speed_mps;
  ro.max_accel_mps2 = options.max_accel_mps2;
  ro.corner_radius_m = options.corner_radius_m;
  ro.stop_turn_angle_rad = options.stop_turn_angle_rad;
  std::vector<Leg> legs;
  int from_vertex = 0;
  double yaw = start_yaw;
  const auto add_leg = [&](int to_vertex, int capture) {
    ro.yaw_rad = yaw;
    const std::vector<Eigen::Vector3d> leg_pts(pts.begin() + from_vertex,
                                               pts.begin() + to_vertex + 1);
    legs.push_back(
        {control::ReferencePath::FromWaypoints(leg_pts, ro), pts[to_vertex], yaw, capture});
    from_vertex = to_vertex;
  };
  for (std::size_t k = 0; k < T_world_cams.size(); ++k) {
    yaw = angles[k].body_yaw_rad;
    add_leg(capture_vertex[k], static_cast<int>(k));
  }
  if (from_vertex + 1 < static_cast<int>(pts.size())) {
    add_leg(static_cast<int>(pts.size()) - 1, -1);
  }

  // The vehicle, hovering at the start, and its sensors.
  const sim::QuadrotorParams params = sim::QuadrotorPreset(options.vehicle_preset);
  const Rng seeds(options.seed);
  sim::VehicleOptions vehicle;
  vehicle.name = "mav0";
  vehicle.kind = sim::VehicleKind::kQuadrotor;
  vehicle.quadrotor = params;
  vehicle.quadrotor_options.T_world_body_initial =
      SE3d(SO3d::RotZ(start_yaw_true), start.p_world_true);
  vehicle.quadrotor_options.start_on_ground = false;
  vehicle.sensors.imu = options.imu;
  vehicle.sensors.imu->seed = seeds.Fork(1).NextU64();
  vehicle.sensors.navdata = options.navdata;
  vehicle.sensors.navdata->seed = seeds.Fork(2).NextU64();
  vehicle.sensors.altimeter = options.altimeter;
  vehicle.sensors.altimeter->seed = seeds.Fork(3).NextU64();
  sim::WorldOptions world_options;
  world_options.render_images = false;
  world_options.vehicles = {vehicle};
  sim::World world(sim::Scene{}, world_options);
  const Timestamp start_ns = world.time_ns();

  control::CascadedPositionControllerOptions co = options.controller;
  const double gravity = vehicle.quadrotor_options.gravity_mps2;
  co.mass_kg = params.mass_kg;
  co.gravity_mps2 = gravity;
  co.drag_n_per_mps = params.linear_drag_n_per_mps;
  co.min_thrust_n = 0.3 * params.mass_kg * gravity;
  co.max_thrust_n = std::min(params.MaxThrust(), 2.0 * params.mass_kg * gravity);
  co.max_tilt_rad = std::min(co.max_tilt_rad, params.limits.max_tilt_rad);
  control::CascadedPositionController controller(co);
  OnboardEstimator estimator(options.estimator, start_ns, start_world, start_yaw);
  const double lookahead_s =
      options.reference_lead_s >= 0.0 ? options.reference_lead_s : params.command_latency_s;

  PlanFlightResult result;
  result.captures.resize(T_world_cams.size());
  for (std::size_t k = 0; k < T_world_cams.size(); ++k) {
    PlanCapture& c = result.captures[k];
    c.index = static_cast<int>(k);
    c.vertex = capture_vertex[k];
    c.T_world_cam_requested = T_world_cams[k];
    c.message = "not reached";
  }

  const auto feed = [&](Timestamp t_ns) {
    for (const sim::WorldMeasurement& m : world.StepTo(t_ns)) estimator.Add(m.measurement);
  };
  const auto record_path = [&](Timestamp t_ns) {
    const sim::KinematicState truth = world.VehicleState(0);
    const Estimate e = estimator.At(t_ns);
    result.true_path.push_back({t_ns, truth.T_world_body});
    result.estimated_path.push_back({t_ns, SE3d(e.R_world_body, e.p_world)});
  };

  const Timestamp period_ns = std::max<Timestamp>(1, FromSeconds(1.0 / options.control_rate_hz));
  const Timestamp path_period_ns =
      std::max<Timestamp>(1, FromSeconds(1.0 / options.path_sample_rate_hz));
  const Timestamp max_ns = options.max_duration_s > 0.0
                               ? start_ns + FromSeconds(options.max_duration_s)
                               : std::numeric_limits<Timestamp>::max();
  feed(start_ns);
  record_path(start_ns);
  Timestamp next_path_ns = start_ns + path_period_ns;
  std::size_t leg_index = 0;
  Timestamp leg_start_ns = start_ns;
  Timestamp arrival_ns = -1;  // the reference of the current leg reached its end
  Timestamp inside_since_ns = -1;
  Eigen::Vector3d p_previous = start.p_world_true;
  double sum_sq_tracking = 0.0;
  double sum_sq_cross = 0.0;
  double sum_sq_control = 0.0;
  double sum_sq_estimate = 0.0;
  int num_ticks = 0;
  std::vector<std::string> problems;
  bool end_missed = false;
  Timestamp t = start_ns;

  while (leg_index < legs.size()) {
    if (t >= max_ns) {
      result.status = PlanFlightStatus::kTimeLimit;
      problems.push_back(fmt::format("time limit of {:.1f} s reached on leg {} of {}",
                                     options.max_duration_s, leg_index + 1, legs.size()));
      break;
    }
    t += period_ns;
    for (; next_path_ns < t; next_path_ns += path_period_ns) {
      feed(next_path_ns);
      record_path(next_path_ns);
    }
    feed(t);
    if (next_path_ns == t) {
      record_path(t);
      next_path_ns += path_period_ns;
    }
    const sim::KinematicState truth = world.VehicleState(0);
    const Eigen::Vector3d p_true = truth.T_world_body.translation();
    const Estimate e = estimator.At(t);

    // Arrival and capture, judged on the estimate.
    const Leg* leg = &legs[leg_index];
    if (ToSeconds(t - leg_start_ns) >= leg->path.duration_s()) {
      if (arrival_ns < 0) arrival_ns = t;
      const bool inside = (e.p_world - leg->target).norm() <= options.capture_tolerance_m &&
                          e.v_world.norm() <= options.capture_max_speed_mps &&
                          (leg->capture < 0 || std::abs(WrapAngle(leg->yaw_rad - e.yaw_rad)) <=
                                                   options.capture_yaw_tolerance_rad);
      if (!inside) {
        inside_since_ns = -1;
      } else if (inside_since_ns < 0) {
        inside_since_ns = t;
      }
      const bool settled =
          inside_since_ns >= 0 && ToSeconds(t - inside_since_ns) >= options.settle_s;
      const bool timed_out = ToSeconds(t - arrival_ns) >= options.capture_timeout_s;
      if (settled || timed_out) {
        if (leg->capture >= 0) {
          PlanCapture& c = result.captures[leg->capture];
          const CaptureAngles& requested = angles[leg->capture];
          c.captured = settled;
          c.t_ns = t;
          c.wait_s = ToSeconds(t - arrival_ns);
          c.T_world_cam_true =
              CameraPose(p_true, {.body_yaw_rad = sim::YawOf(truth.T_world_body.rotation()),
                                  .gimbal_pitch_rad = requested.gimbal_pitch_rad,
                                  .gimbal_roll_rad = requested.gimbal_roll_rad});
          c.T_world_cam_estimated =
              CameraPose(e.p_world, {.body_yaw_rad = e.yaw_rad,
                                     .gimbal_pitch_rad = requested.gimbal_pitch_rad,
                                     .gimbal_roll_rad = requested.gimbal_roll_rad});
          c.position_error_m = (p_true - leg->target).norm();
          c.yaw_error_rad =
              std::abs(WrapAngle(sim::YawOf(truth.T_world_body.rotation()) - leg->yaw_rad));
          c.estimated_position_error_m = (e.p_world - leg->target).norm();
          if (settled) {
            c.message.clear();
            ++result.num_captured;
          } else {
            c.message = fmt::format(
                "capture {} not settled within {:.1f} s of the reference's arrival (estimate "
                "{:.3f} m from the request, speed {:.2f} m/s)",
                leg->capture, options.capture_timeout_s, c.estimated_position_error_m,
                e.v_world.norm());
            problems.push_back(c.message);
          }
        } else if (timed_out && !settled) {
          end_missed = true;
          problems.push_back(fmt::format(
              "the path's end {} not reached within {:.1f} s (estimate {:.3f} m away)",
              Format(leg->target), options.capture_timeout_s, (e.p_world - leg->target).norm()));
        }
        ++leg_index;
        leg_start_ns = t;
        arrival_ns = -1;
        inside_since_ns = -1;
        if (leg_index >= legs.size()) break;
        leg = &legs[leg_index];
      }
    }

    // Tracking records (truth against the commanded reference and the plan's polyline).
    const control::PathSample ref_now = leg->path.Sample(ToSeconds(t - leg_start_ns));
    const double tracking = (p_true - ref_now.p_world).norm();
    const double cross = DistanceToPolyline(p_true, pts);
    const double control_error = (e.p_world - ref_now.p_world).norm();
    const double estimate_error = (e.p_world - p_true).norm();
    sum_sq_control += control_error * control_error;
    sum_sq_estimate += estimate_error * estimate_error;
    result.estimate_error_max_m = std::max(result.estimate_error_max_m, estimate_error);
    sum_sq_tracking += tracking * tracking;
    sum_sq_cross += cross * cross;
    result.tracking_max_m = std::max(result.tracking_max_m, tracking);
    result.cross_track_max_m = std::max(result.cross_track_max_m, cross);
    ++num_ticks;
    result.length_m += (p_true - p_previous).norm();
    p_previous = p_true;

    // Control on the estimate, aiming reference_lead_s ahead.
    const control::PathSample ref = leg->path.Sample(ToSeconds(t - leg_start_ns) + lookahead_s);
    const control::VehicleState state{
        .t_ns = t, .p_world = e.p_world, .v_world = e.v_world, .R_world_body = e.R_world_body};
    control::PositionReference reference;
    reference.p_world = ref.p_world;
    reference.v_world = ref.v_world;
    reference.a_world = ref.a_world;
    reference.yaw_is_rate = true;  // the tilt is then computed in the current heading frame
    reference.yaw_rate_rad_s =
        std::clamp(options.yaw_gain_per_s * WrapAngle(ref.yaw_rad - e.yaw_rad),
                   -options.max_yaw_rate_rad_s, options.max_yaw_rate_rad_s);
    const control::ControlOutput out = controller.Update(state, reference);
    const sim::QuadrotorLimits& lim = params.limits;
    const double vz = out.v_setpoint_world.z();
    world.SendCommand(0, sim::QuadrotorCommand(sim::ToyDroneCommand{
                             .roll = out.command.roll_rad / lim.max_tilt_rad,
                             .pitch = out.command.pitch_rad / lim.max_tilt_rad,
                             .yaw_rate = out.command.yaw_rate_rad_s / lim.max_yaw_rate_rad_s,
                             .vertical_speed = vz / (vz >= 0.0 ? lim.max_climb_rate_mps
                                                               : lim.max_descent_rate_mps)}));
  }

  // The end state.
  if (result.true_path.empty() || result.true_path.back().t_ns != t) record_path(t);
  const sim::KinematicState truth = world.VehicleState(0);
  const Estimate e = estimator.At(t);
  result.final_drift_world = e.p_world - truth.T_world_body.translation();
  result.final_drift_m = result.final_drift_world.norm();
  result.final_yaw_drift_rad =
      std::abs(WrapAngle(e.yaw_rad - sim::YawOf(truth.T_world_body.rotation())));
  result.duration_s = ToSeconds(t - start_ns);
  if (num_ticks > 0) {
    result.tracking_rms_m = std::sqrt(sum_sq_tracking / num_ticks);
    result.cross_track_rms_m = std::sqrt(sum_sq_cross / num_ticks);
    result.control_rms_m = std::sqrt(sum_sq_control / num_ticks);
    result.estimate_error_rms_m = std::sqrt(sum_sq_estimate / num_ticks);
  }
  result.velocity_updates_rejected = estimator.velocity_rejected();
  result.height_updates_rejected = estimator.height_rejected();
  if (result.status != PlanFlightStatus::kTimeLimit) {
    if (result.num_captured < static_cast<int>(result.captures.size())) {
      result.status = PlanFlightStatus::kCaptureMissed;
    } else if (end_missed) {
      result.status = PlanFlightStatus::kEndNotReached;
    }
  }
  result.message =
      problems.empty()
          ? fmt::format("{} of {} captures taken", result.num_captured, result.captures.size())
          : fmt::format("{} of {} captures taken; {}", result.num_captured, result.captures.size(),
                        fmt::join(problems, "; "));
  result.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  result.realtime_factor = result.wall_s > 0.0 ? result.duration_s / result.wall_s : 0.0;
  spdlog::debug("FlyPlan: {:.1f} simulated s in {:.2f} s: {}", result.duration_s, result.wall_s,
                result.message);
  return result;
}

}  // namespace mavis::pipelines
