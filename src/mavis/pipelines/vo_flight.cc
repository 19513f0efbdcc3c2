#include "mavis/pipelines/vo_flight.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/control/missions.h"
#include "mavis/pipelines/internal/flight_loop.h"
#include "mavis/sim/flight_controller.h"
#include "mavis/sim/world.h"

namespace mavis::pipelines {
namespace {

using internal::Clock;
using internal::InAnyWindow;
using internal::MillisecondsSince;
using sim::YawOf;

// Frames that wait for the IMU longer than this are handled anyway (the IMU stopped): the VO
// then reports the gyro gap itself.
constexpr Timestamp kMaxPendingSpanNs = 200'000'000;
// EstimateAt never extrapolates further than this.
constexpr Timestamp kMaxExtrapolationNs = 100'000'000;

}  // namespace

// ---------------------------------------------------------------------------------------------
// FlowNavigator

vo::FlowOdometryOptions FlowNavigatorOptions::DefaultVoOptions() { return {}; }

fusion::FlowKalmanFilterOptions FlowNavigatorOptions::DefaultKfOptions() {
  fusion::FlowKalmanFilterOptions o;
  // The IMU carries the motion between VO frames; what it gets wrong is mostly the AHRS tilt
  // error (g times the tilt, slowly varying), which the bias state absorbs.
  o.horizontal.accel_noise_psd = 0.02;
  o.horizontal.estimate_accel_bias = true;
  o.horizontal.bias_random_walk_psd = 1e-3;
  o.horizontal.initial_position_sigma_m = 0.01;  // started at the known take-off point
  o.horizontal.initial_velocity_sigma_mps = 0.05;
  o.horizontal.initial_bias_sigma_mps2 = 0.1;
  // Vertically the accelerometer is good (no tilt error in cos): a small noise smooths the
  // 1 cm sonar noise (halves the vertical velocity error against 0.05).
  o.vertical.accel_noise_psd = 0.005;
  o.vertical.initial_position_sigma_m = 0.05;
  o.vertical.initial_velocity_sigma_mps = 0.05;
  o.sonar_sigma_m = 0.015;
  // The VO covariance already grows as inliers get few; the quality gate only has to refuse
  // velocities from a handful of tracks. At the 0.3 default a floor at 18 % of the default
  // contrast (~14 inliers, quality ~0.19, raw VO error 0.02 m/s) was never fused.
  o.min_velocity_quality = 0.1;
  return o;
}

fusion::AttitudeFilterOptions FlowNavigatorOptions::DefaultAhrsOptions() {
  fusion::AttitudeFilterOptions o;
  o.kp_rad_s = 0.5;
  o.ki_rad_s2 = 0.02;
  return o;
}

void FlowNavigatorOptions::Check() const {
  vo.Check();
  kf.Check();
  ahrs.Check();
  MAVIS_CHECK_OPTION_GT(acceleration_window_s, 0.0);
  MAVIS_CHECK_OPTION_GT(velocity_sigma_scale, 0.0);
  MAVIS_CHECK_OPTION_GT(min_velocity_sigma_mps, 0.0);
  MAVIS_CHECK_OPTION_GE(attitude_history_s, acceleration_window_s);
}

FlowNavigator::FlowNavigator(const CameraCalibration& camera, const FlowNavigatorOptions& options)
    : options_((options.Check(), options)),
      camera_offset_ns_(FromSeconds(camera.time_offset_s)),
      odometry_(camera, options.vo),
      kf_(options.kf),
      ahrs_(options.ahrs) {}

void FlowNavigator::Initialise(Timestamp t_ns, const Eigen::Vector3d& p_world,
                               const SO3d& R_world_body, bool level_from_accelerometer) {
  MAVIS_CHECK(p_world.allFinite(), "initial position is not finite");
  ahrs_.Initialise(t_ns, R_world_body);
  kf_.Initialise(t_ns, p_world);
  odometry_.Reset();
  initialised_ = true;
  level_pending_ = level_from_accelerometer;
  has_imu_ = true;
  last_imu_ns_ = t_ns;
  attitudes_.assign({{t_ns, R_world_body}});
  velocities_.assign({{t_ns, Eigen::Vector3d::Zero()}});
  pending_.clear();
  imu_since_frame_.clear();
  ranges_since_frame_.clear();
  kf_ms_since_frame_ = 0.0;
}

std::optional<Eigen::Vector3d> FlowNavigator::FilterAcceleration() const {
  if (!options_.ahrs_acceleration_from_filter || velocities_.size() < 2) return std::nullopt;
  const Timestamp window_ns = FromSeconds(options_.acceleration_window_s);
  const auto& [t1, v1] = velocities_.back();
  // The oldest kept velocity within the window (or just beyond it).
  auto it = std::lower_bound(velocities_.begin(), velocities_.end(), t1 - window_ns,
                             [](const auto& e, Timestamp t) { return e.first < t; });
  if (it != velocities_.begin()) --it;
  const auto& [t0, v0] = *it;
  if (t1 - t0 < window_ns / 2) return std::nullopt;  // not enough history yet
  return (v1 - v0) / ToSeconds(t1 - t0);
}

void FlowNavigator::AddImu(const ImuSample& imu) {
  if (!initialised_) return;
  imu_since_frame_.push_back(imu);
  const Clock::time_point start = Clock::now();
  bool first = false;
  if (level_pending_ && imu.accel_body.allFinite() && imu.t_ns >= ahrs_.estimate().t_ns) {
    // Roll and pitch from the first usable accelerometer reading (the vehicle is at rest).
    const double yaw = YawOf(ahrs_.estimate().R_world_body);
    ahrs_.InitialiseFromAccelerometer(imu, yaw);
    level_pending_ = false;
    first = true;
  }
  if (!first && ahrs_.Update(imu, FilterAcceleration()) != fusion::FilterStatus::kAccepted) {
    ++counts_.ahrs_rejected;
  }
  const SO3d R = ahrs_.estimate().R_world_body;
  if (imu.t_ns == kf_.t_ns() && first) {
    // The sample at the initialisation time: nothing to predict.
  } else {
    const fusion::FusionResult r = kf_.PredictImu(imu, R);
    ++counts_.imu_predictions[std::string(fusion::ToString(r.status))];
    if (r.status == fusion::FilterStatus::kAccepted) {
      last_imu_ns_ = imu.t_ns;
      has_imu_ = true;
      attitudes_.emplace_back(imu.t_ns, R);
      velocities_.emplace_back(imu.t_ns, kf_.Estimate().v_world);
      const Timestamp keep_ns = imu.t_ns - FromSeconds(options_.attitude_history_s);
      while (attitudes_.size() > 2 && attitudes_[1].first <= keep_ns) attitudes_.pop_front();
      while (velocities_.size() > 2 && velocities_[1].first <= keep_ns) velocities_.pop_front();
    }
  }
  kf_ms_since_frame_ += MillisecondsSince(start);
}

void FlowNavigator::AddRange(const RangeSample& range) {
  if (!initialised_) return;
  Pending p;
  p.t_ns = range.t_ns;
  p.range = range;
  auto it = std::upper_bound(pending_.begin(), pending_.end(), p.t_ns,
                             [](Timestamp t, const Pending& e) { return t < e.t_ns; });
  pending_.insert(it, std::move(p));
}

void FlowNavigator::AddFrame(const ImageFrame& frame, bool dropped) {
  if (!initialised_) return;
  Pending p;
  p.t_ns = frame.t_ns + camera_offset_ns_;
  p.is_frame = true;
  p.frame = frame;
  p.dropped = dropped;
  auto it = std::upper_bound(pending_.begin(), pending_.end(), p.t_ns,
                             [](Timestamp t, const Pending& e) { return t < e.t_ns; });
  pending_.insert(it, std::move(p));
}

void FlowNavigator::Add(const Measurement& measurement) {
  if (const auto* imu = std::get_if<ImuSample>(&measurement)) {
    AddImu(*imu);
  } else if (const auto* range = std::get_if<RangeSample>(&measurement)) {
    AddRange(*range);
  } else if (const auto* frame = std::get_if<ImageFrame>(&measurement)) {
    AddFrame(*frame);
  }
}

std::vector<NavigatorFrame> FlowNavigator::Process(bool flush) {
  std::vector<NavigatorFrame> frames;
  while (!pending_.empty()) {
    const Pending& next = pending_.front();
    const bool ready =
        flush || next.t_ns <= last_imu_ns_ || pending_.back().t_ns - next.t_ns > kMaxPendingSpanNs;
    if (!ready) break;
    Pending p = std::move(pending_.front());
    pending_.pop_front();
    if (p.is_frame) {
      frames.push_back(HandleFrame(p.frame, p.dropped));
    } else {
      HandleRange(p.range);
    }
  }
  return frames;
}

SO3d FlowNavigator::AttitudeAt(Timestamp t_ns) const {
  MAVIS_CHECK(!attitudes_.empty(), "no attitude history");
  if (t_ns <= attitudes_.front().first) return attitudes_.front().second;
  if (t_ns >= attitudes_.back().first) return attitudes_.back().second;
  auto it = std::lower_bound(attitudes_.begin(), attitudes_.end(), t_ns,
                             [](const auto& e, Timestamp t) { return e.first < t; });
  const auto& [t1, R1] = *it;
  const auto& [t0, R0] = *(it - 1);
  const double alpha = static_cast<double>(t_ns - t0) / static_cast<double>(t1 - t0);
  return SO3d::Interpolate(R0, R1, alpha);
}

void FlowNavigator::HandleRange(const RangeSample& range) {
  ranges_since_frame_.push_back(range);
  const Clock::time_point start = Clock::now();
  const fusion::FusionResult r = kf_.UpdateSonar(range, AttitudeAt(range.t_ns));
  ++counts_.sonar_updates[std::string(fusion::ToString(r.status))];
  if (r.rebased) {
    ++counts_.floor_rebases;
    spdlog::debug("FlowNavigator: {}", r.reason);
  }
  kf_ms_since_frame_ += MillisecondsSince(start);
}

NavigatorFrame FlowNavigator::HandleFrame(const ImageFrame& frame, bool dropped) {
  NavigatorFrame record;
  record.t_ns = frame.t_ns + camera_offset_ns_;
  record.dropped = dropped;
  ++counts_.frames;
  if (dropped) {
    // The IMU and sonar since the last processed frame stay buffered for the next one.
    ++counts_.frames_dropped;
    record.vo_message = "dropped (camera blackout)";
    record.kf_ms = std::exchange(kf_ms_since_frame_, 0.0);
    return record;
  }
  const SO3d R_frame = AttitudeAt(record.t_ns);
  vo::FlowOdometryInput input;
  input.frame = frame;
  input.imu = imu_since_frame_;
  input.ranges = ranges_since_frame_;
  input.R_world_body = R_frame;
  input.gyro_bias = ahrs_.estimate().gyro_bias;
  const Clock::time_point vo_start = Clock::now();
  const vo::FlowVelocity flow = odometry_.Process(input);
  record.vo_ms = MillisecondsSince(vo_start);
  imu_since_frame_.clear();
  ranges_since_frame_.clear();

  record.vo_status = flow.status;
  record.vo_message = flow.message;
  record.quality = flow.quality.score;
  record.num_tracks = flow.num_tracks;
  record.num_inliers = flow.num_inliers;
  record.height_m = flow.height_m;
  ++counts_.vo_status[std::string(vo::ToString(flow.status))];

  if (flow.has_velocity()) {
    const Clock::time_point kf_start = Clock::now();
    // The heading frame of the frame is the world turned by the body's yaw at the frame.
    const Eigen::Matrix3d R_world_heading = SO3d::RotZ(YawOf(R_frame)).matrix();
    const Eigen::Matrix3d cov = R_world_heading * flow.cov_v_heading * R_world_heading.transpose();
    fusion::VelocityMeasurement m;
    // The VO velocity is the mean over the frame interval: the velocity at its middle.
    m.t_ns = flow.t_prev_ns + (flow.t_ns - flow.t_prev_ns) / 2;
    m.v_world = R_world_heading * flow.v_heading_body;
    m.sigma_mps = (cov.diagonal().cwiseMax(0.0).cwiseSqrt() * options_.velocity_sigma_scale)
                      .cwiseMax(options_.min_velocity_sigma_mps);
    m.quality = flow.quality.score;
    m.horizontal_only = !options_.vo_vertical_velocity;
    const fusion::FusionResult r = kf_.UpdateVelocity(m);
    kf_ms_since_frame_ += MillisecondsSince(kf_start);
    record.t_velocity_ns = m.t_ns;
    record.v_world_vo = m.v_world;
    record.sigma_mps = m.sigma_mps;
    record.kf_status = r.status;
    ++counts_.velocity_updates[std::string(fusion::ToString(r.status))];
  }
  record.kf_ms = std::exchange(kf_ms_since_frame_, 0.0);
  return record;
}

NavigationEstimate FlowNavigator::Estimate() const {
  NavigationEstimate e;
  if (!initialised_) return e;
  const fusion::FlowFilterEstimate f = kf_.Estimate();
  e.t_ns = f.t_ns;
  e.p_world = f.p_world;
  e.v_world = f.v_world;
  e.R_world_body = ahrs_.estimate().R_world_body;
  e.gyro_bias = ahrs_.estimate().gyro_bias;
  e.position_sigma_m = f.position_covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  e.velocity_sigma_mps = f.velocity_covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  e.coasting = f.coasting;
  e.floor_offset_m = f.floor_offset_m;
  return e;
}

NavigationEstimate FlowNavigator::EstimateAt(Timestamp t_ns) const {
  NavigationEstimate e = Estimate();
  const Timestamp dt_ns = std::clamp<Timestamp>(t_ns - e.t_ns, 0, kMaxExtrapolationNs);
  e.p_world += e.v_world * ToSeconds(dt_ns);
  e.t_ns = std::max(e.t_ns, t_ns);
  return e;
}

// ---------------------------------------------------------------------------------------------
// Missions

const char* MissionTypeName(MissionType type) {
  switch (type) {
    case MissionType::kHover:
      return "hover";
    case MissionType::kSquare:
      return "square";
    case MissionType::kLawnmower:
      return "lawnmower";
    case MissionType::kWaypoints:
      return "waypoints";
  }
  return "unknown";
}

void MissionOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(altitude_m, 0.0);
  MAVIS_CHECK_OPTION_GT(speed_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(acceptance_radius_m, 0.0);
  MAVIS_CHECK_OPTION_GE(hold_time_s, 0.0);
  if (!position_xy.allFinite() || !std::isfinite(yaw_rad)) {
    throw InvalidOptions("mission: non-finite position or yaw");
  }
  if (type == MissionType::kSquare) {
    MAVIS_CHECK_OPTION_GT(side_m, 0.0);
    MAVIS_CHECK_OPTION_GE(laps, 1);
  }
  if (type == MissionType::kLawnmower) {
    MAVIS_CHECK_OPTION_GT(length_m, 0.0);
    MAVIS_CHECK_OPTION_GE(width_m, 0.0);
    MAVIS_CHECK_OPTION_GT(lane_spacing_m, 0.0);
  }
  if (type == MissionType::kWaypoints && waypoints.empty()) {
    throw InvalidOptions("mission: a waypoints mission needs at least one waypoint");
  }
}

std::vector<control::Waypoint> MissionOptions::Waypoints(double flight_duration_s) const {
  Check();
  const Eigen::Vector3d p(position_xy.x(), position_xy.y(), altitude_m);
  switch (type) {
    case MissionType::kHover:
      return control::HoverMission(p, flight_duration_s, yaw_rad);
    case MissionType::kSquare:
      return control::SquareMission({.center_world = p,
                                     .side_m = side_m,
                                     .yaw_rad = yaw_rad,
                                     .laps = laps,
                                     .return_to_start = true,
                                     .acceptance_radius_m = acceptance_radius_m,
                                     .hold_time_s = hold_time_s});
    case MissionType::kLawnmower:
      return control::LawnmowerMission({.corner_world = p,
                                        .length_m = length_m,
                                        .width_m = width_m,
                                        .lane_spacing_m = lane_spacing_m,
                                        .yaw_rad = yaw_rad,
                                        .acceptance_radius_m = acceptance_radius_m,
                                        .hold_time_s = hold_time_s});
    case MissionType::kWaypoints: {
      std::vector<control::Waypoint> out;
      for (const Eigen::Vector3d& w : waypoints) {
        out.push_back({.p_world = w,
                       .yaw_rad = yaw_rad,
                       .acceptance_radius_m = acceptance_radius_m,
                       .hold_time_s = hold_time_s});
      }
      return out;
    }
  }
  return {};
}

void VoFlightOptions::Check() const {
  mission.Check();
  MAVIS_CHECK_OPTION_GT(control_rate_hz, 0.0);
  MAVIS_CHECK_OPTION_LE(control_rate_hz, 1000.0);
  MAVIS_CHECK_OPTION_GE(settle_s, 0.0);
  internal::CheckTimeWindows(camera_blackouts, "camera blackout");
  navigator.Check();
  controller.Check();
  sequencer.Check();
}

// ---------------------------------------------------------------------------------------------
// The flight

namespace {

void CheckFlyable(const sim::VehicleOptions& vehicle) {
  internal::CheckClosedLoopQuadrotor(vehicle);
  const std::string& name = vehicle.name;
  if (!vehicle.sensors.imu) throw InvalidOptions(fmt::format("vehicle '{}' has no imu", name));
  if (!vehicle.sensors.sonar) throw InvalidOptions(fmt::format("vehicle '{}' has no sonar", name));
  const SE3d& T_body_imu = vehicle.sensors.imu->T_body_imu;
  if (T_body_imu.translation().norm() > 1e-9 || T_body_imu.rotation().angle() > 1e-9) {
    throw InvalidOptions(fmt::format(
        "vehicle '{}': the navigator needs the IMU at the body frame (T_body_sensor identity)",
        name));
  }
}

}  // namespace

VoFlightResult RunVoFlight(const sim::Scenario& scenario, const VoFlightOptions& options,
                           const FlightProgress& progress) {
  return RunVoFlight(scenario, sim::BuildScenarioScene(scenario), options, progress);
}

VoFlightResult RunVoFlight(const sim::Scenario& scenario, sim::Scene scene,
                           const VoFlightOptions& options, const FlightProgress& progress) {
  const Clock::time_point wall_start = Clock::now();
  options.Check();
  scenario.Check();
  const int v = internal::FindVehicle(scenario, options.vehicle);
  const sim::VehicleOptions& vehicle = scenario.world.vehicles[v];
  CheckFlyable(vehicle);
  const sim::CameraMount& mount = internal::FindMount(vehicle, options.camera);

  VoFlightResult result;
  result.scenario = scenario.name;
  result.vehicle = vehicle.name;
  result.camera = mount.name;
  const Timestamp start_ns = scenario.world.start_ns;
  const Timestamp end_ns = start_ns + scenario.duration_ns;
  result.start_ns = start_ns;

  // The navigator knows the sonar's mounting and range limits, as one would from its datasheet.
  FlowNavigatorOptions nav_options = options.navigator;
  const sim::RangeSensorOptions& sonar = *vehicle.sensors.sonar;
  nav_options.vo.sonar.T_body_sonar = sonar.T_body_sensor;
  nav_options.vo.sonar.min_range_m = std::max(nav_options.vo.sonar.min_range_m, sonar.min_range_m);
  nav_options.vo.sonar.max_range_m = std::min(nav_options.vo.sonar.max_range_m, sonar.max_range_m);
  FlowNavigator navigator(mount.calibration(), nav_options);

  control::CascadedPositionControllerOptions controller_options = options.controller;
  controller_options.max_speed_xy_mps = options.mission.speed_mps;
  control::CascadedPositionController controller(controller_options);
  result.waypoints = options.mission.Waypoints(ToSeconds(scenario.duration_ns));
  control::WaypointSequencer sequencer(result.waypoints, options.sequencer);

  sim::World world(std::move(scene), scenario.world);
  result.setup_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  const internal::GroundTruthRecorder ground_truth(vehicle);

  // The filter starts at the known take-off pose (at rest); roll and pitch come from the IMU.
  const SE3d T_world_body0 = world.VehicleState(v).T_world_body;
  const SO3d R_yaw0 = SO3d::RotZ(YawOf(T_world_body0.rotation()));
  navigator.Initialise(start_ns, T_world_body0.translation(), R_yaw0);

  const Timestamp period_ns = FromSeconds(1.0 / options.control_rate_hz);
  int last_index = 0;
  bool was_complete = false;
  Timestamp complete_ns = 0;
  Timestamp coasting_since_ns = -1;  // < 0: not coasting
  for (Timestamp t = start_ns + period_ns; t <= end_ns; t += period_ns) {
    for (sim::WorldMeasurement& m : world.StepTo(t)) {
      if (m.vehicle != v || ground_truth.Record(m, result.ground_truth)) continue;
      if (m.sensor == mount.name) {
        if (auto* frame = std::get_if<ImageFrame>(&m.measurement)) {
          const bool dropped =
              InAnyWindow(options.camera_blackouts, ToSeconds(frame->t_ns - start_ns));
          navigator.AddFrame(*frame, dropped);
        }
      } else {
        navigator.Add(m.measurement);
      }
    }
    for (NavigatorFrame& f : navigator.Process()) result.frames.push_back(std::move(f));

    const NavigationEstimate est = navigator.EstimateAt(t);
    const control::SequencerState seq = sequencer.Update(t, est.p_world, est.v_world);
    const Clock::time_point control_start = Clock::now();
    const control::ControlOutput out = controller.Update({.t_ns = t,
                                                          .p_world = est.p_world,
                                                          .v_world = est.v_world,
                                                          .R_world_body = est.R_world_body},
                                                         seq.reference);
    control::AttitudeThrustSetpoint c = out.command;
    if (!est.coasting) {
      coasting_since_ns = -1;
    } else if (coasting_since_ns < 0) {
      coasting_since_ns = t;
    }
    const bool failsafe = options.failsafe_after_coasting_s > 0.0 && coasting_since_ns >= 0 &&
                          t - coasting_since_ns >= FromSeconds(options.failsafe_after_coasting_s);
    if (failsafe) {
      // Level at the height loop's thrust: no horizontal acceleration commanded.
      c.roll_rad = 0.0;
      c.pitch_rad = 0.0;
    }
    world.SendCommand(
        v, sim::QuadrotorCommand(sim::AttitudeThrustCommand{.roll_rad = c.roll_rad,
                                                            .pitch_rad = c.pitch_rad,
                                                            .yaw_rad = c.yaw_rad,
                                                            .yaw_rate_rad_s = c.yaw_rate_rad_s,
                                                            .yaw_is_rate = c.yaw_is_rate,
                                                            .thrust_n = c.thrust_n}));
    const double controller_ms = MillisecondsSince(control_start);

    const sim::KinematicState truth = world.VehicleState(v);
    FlightSample s;
    s.t_ns = t;
    s.p_est = est.p_world;
    s.v_est = est.v_world;
    s.R_est = est.R_world_body;
    s.p_true = truth.T_world_body.translation();
    s.v_true = truth.v_world;
    s.R_true = truth.T_world_body.rotation();
    s.p_ref = seq.reference.p_world;
    s.waypoint = seq.index;
    s.coasting = est.coasting;
    s.camera_blackout = InAnyWindow(options.camera_blackouts, ToSeconds(t - start_ns));
    s.failsafe = failsafe;
    s.controller_ms = controller_ms;
    result.samples.push_back(s);
    result.estimate.push_back({t, SE3d(est.R_world_body, est.p_world)});
    ground_truth.RecordTick(t, truth, result.ground_truth);

    // A waypoint is reached when the sequencer moves on (or completes on the last one).
    const auto record_reached = [&](int index) {
      result.reached.push_back({.index = index,
                                .t_ns = t,
                                .p_waypoint = result.waypoints[index].p_world,
                                .p_true = s.p_true,
                                .p_est = s.p_est});
    };
    for (int i = last_index; i < seq.index; ++i) record_reached(i);
    last_index = seq.index;
    if (seq.complete && !was_complete) {
      record_reached(seq.index);
      was_complete = true;
      complete_ns = t;
      result.mission_complete = true;
    }
    if (progress) progress(t - start_ns, end_ns - start_ns);
    result.simulated_s = ToSeconds(t - start_ns);

    if (options.abort_distance_m > 0.0 &&
        (s.p_true - T_world_body0.translation()).norm() > options.abort_distance_m) {
      result.aborted = true;
      result.abort_reason =
          fmt::format("{:.1f} m from the start at {:.2f} s: runaway",
                      (s.p_true - T_world_body0.translation()).norm(), result.simulated_s);
      break;
    }
    if (options.stop_after_complete_s >= 0.0 && was_complete &&
        t - complete_ns >= FromSeconds(options.stop_after_complete_s)) {
      break;
    }
  }
  for (NavigatorFrame& f : navigator.Process(/*flush=*/true)) result.frames.push_back(std::move(f));
  result.counts = navigator.counts();
  result.wall_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  spdlog::debug("RunVoFlight: {:.1f} simulated s in {:.1f} s", result.simulated_s,
                result.wall_time_s);
  return result;
}

}  // namespace mavis::pipelines
