#include "mavis/fusion/drone_ekf.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/fusion/consistency.h"
#include "mavis/fusion/internal/drone_ekf_updates.h"

namespace mavis::fusion {

namespace ix = ekf_index;
using internal::FiniteSigma;

void DroneEkfOptions::Check() const {
  model.Check();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  MAVIS_CHECK_OPTION_GT(gravity_mps2, 0.0);
  for (const double psd : {accel_xy_psd, accel_z_psd, attitude_rate_psd, yaw_rate_psd,
                           yaw_accel_psd, imu_accel_psd, imu_gyro_psd, scale_random_walk_psd,
                           map_position_random_walk_psd, map_yaw_random_walk_psd}) {
    if (!(psd >= 0.0 && psd < kInf)) {
      throw InvalidOptions(
          fmt::format("invalid option: a process noise PSD = {}, must be >= 0", psd));
    }
  }
  MAVIS_CHECK_OPTION_GT(navdata_velocity_sigma_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(attitude_sigma_rad, 0.0);
  MAVIS_CHECK_OPTION_GT(yaw_sigma_rad, 0.0);
  MAVIS_CHECK_OPTION_GT(height_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GT(slam_position_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GT(slam_attitude_sigma_rad, 0.0);
  MAVIS_CHECK_OPTION_GT(gate_probability, 0.0);
  MAVIS_CHECK_OPTION_LT(gate_probability, 1.0);
  MAVIS_CHECK_OPTION_GT(max_vertical_speed_mps, 0.0);
  MAVIS_CHECK_OPTION_GE(floor_step_after_rejections, 0);
  MAVIS_CHECK_OPTION_GT(floor_step_consistency_m, 0.0);
  MAVIS_CHECK_OPTION_GT(initial_position_sigma_m, 0.0);
  MAVIS_CHECK_OPTION_GT(initial_velocity_sigma_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(initial_attitude_sigma_rad, 0.0);
  MAVIS_CHECK_OPTION_GT(initial_yaw_sigma_rad, 0.0);
  MAVIS_CHECK_OPTION_GT(initial_yaw_rate_sigma_rad_s, 0.0);
  MAVIS_CHECK_OPTION_GT(max_step_s, 0.0);
  MAVIS_CHECK_OPTION_LE(max_step_s, 0.05);
  MAVIS_CHECK_OPTION_GT(min_history_s, 0.0);
  MAVIS_CHECK_OPTION_GE(max_history_s, min_history_s);
  MAVIS_CHECK_OPTION_LT(max_history_s, 60.0);
}

DroneEkfOptions ArDrone2EkfOptions() { return DroneEkfOptions{}; }

const char* ToString(DelayPlan plan) {
  switch (plan) {
    case DelayPlan::kApplyOnArrival:
      return "A (apply on arrival)";
    case DelayPlan::kReplay:
      return "B (roll back and replay)";
    case DelayPlan::kFrameThenDeadReckon:
      return "C (update at frame time, dead-reckon to now)";
  }
  return "unknown";
}

SO3d DroneEstimate::R_world_body() const {
  return RotationFromRollPitchYaw(x(ix::kRoll), x(ix::kPitch), x(ix::kYaw));
}

double DroneEstimate::scale_sigma() const { return std::sqrt(P(ix::kScale, ix::kScale)); }

Sim3d DroneEstimate::S_world_map() const {
  if (!map_attached) return Sim3d();
  return Sim3d(scale(), SO3d::RotZ(x(ix::kMapYaw)) * R_w0_map, x.segment<3>(ix::kMapT));
}

double DroneEstimate::PositionVelocityNees(const Eigen::Vector3d& p_true,
                                           const Eigen::Vector3d& v_true) const {
  Eigen::Matrix<double, 6, 1> e;
  e << p_world() - p_true, v_world() - v_true;
  return NormalisedErrorSquared(e, P.topLeftCorner<6, 6>());
}

double DroneEstimate::AttitudeNees(const Eigen::Vector3d& rpy_true) const {
  Eigen::Vector3d e;
  for (int i = 0; i < 3; ++i) e(i) = WrapAngle(x(ix::kRoll + i) - rpy_true(i));
  return NormalisedErrorSquared(e, P.block<3, 3>(ix::kRoll, ix::kRoll));
}

DroneEkf::DroneEkf(const DroneEkfOptions& options) : options_(options) {
  options_.Check();
  gates_[0] = 0.0;
  for (int dof = 1; dof <= 6; ++dof) {
    gates_[dof] = ChiSquareQuantileAnyDof(dof, options_.gate_probability);
  }
}

void DroneEkf::Initialise(Timestamp t_ns, const Eigen::Vector3d& p_world,
                          const Eigen::Vector3d& v_world,
                          const Eigen::Vector3d& roll_pitch_yaw_rad) {
  MAVIS_CHECK(p_world.allFinite() && v_world.allFinite() && roll_pitch_yaw_rad.allFinite(),
              "non-finite initial state");
  const DroneEkfOptions& o = options_;
  core_ = Core{};
  core_.t_ns = t_ns;
  core_.x.segment<3>(ix::kP) = p_world;
  core_.x.segment<3>(ix::kV) = v_world;
  core_.x.segment<3>(ix::kRoll) = roll_pitch_yaw_rad;
  core_.x(ix::kYaw) = WrapAngle(core_.x(ix::kYaw));
  core_.x(ix::kScale) = 1.0;
  auto d = core_.P.diagonal();
  d.segment<3>(ix::kP).setConstant(o.initial_position_sigma_m * o.initial_position_sigma_m);
  d.segment<3>(ix::kV).setConstant(o.initial_velocity_sigma_mps * o.initial_velocity_sigma_mps);
  d.segment<2>(ix::kRoll).setConstant(o.initial_attitude_sigma_rad * o.initial_attitude_sigma_rad);
  d(ix::kYaw) = o.initial_yaw_sigma_rad * o.initial_yaw_sigma_rad;
  d(ix::kYawRate) = o.initial_yaw_rate_sigma_rad_s * o.initial_yaw_rate_sigma_rad_s;
  base_ = core_;
  history_.clear();
  cache_.clear();
  inputs_.clear();
  latency_ = {};
  initialised_ = true;
  scale_known_ = false;
  anchor_.reset();
  has_arrival_ = false;
  has_command_ = false;
  has_imu_ = false;
  has_last_height_ = false;
  rejected_height_innovations_.clear();
}

void DroneEkf::InitialiseFromNavdata(const NavdataSample& n, const Eigen::Vector2d& xy_world) {
  const double yaw = n.rpy_rad.z();
  const Eigen::Vector3d v_world = SO3d::RotZ(yaw) * Eigen::Vector3d(n.v_body.x(), n.v_body.y(), 0);
  Initialise(n.t_ns, Eigen::Vector3d(xy_world.x(), xy_world.y(), n.altitude_m), v_world, n.rpy_rad);
}

FilterStatus DroneEkf::InitialiseScale(double scale, double sigma,
                                       const std::optional<MapAnchor>& anchor) {
  if (!initialised_) return FilterStatus::kNotInitialised;
  if (!(std::isfinite(scale) && scale > 0.0) || !FiniteSigma(sigma)) {
    return FilterStatus::kInvalidInput;
  }
  if (anchor &&
      !(anchor->p_world.allFinite() && anchor->p_map.allFinite() && FiniteSigma(anchor->sigma_m))) {
    return FilterStatus::kInvalidInput;
  }
  if (core_.map_attached || base_.map_attached) return FilterStatus::kInvalidInput;
  // Before the map is attached lambda is correlated with nothing, so setting it in every kept
  // state is exact.
  const auto set = [&](Core& c) {
    c.x(ix::kScale) = scale;
    c.P.row(ix::kScale).setZero();
    c.P.col(ix::kScale).setZero();
    c.P(ix::kScale, ix::kScale) = sigma * sigma;
  };
  set(core_);
  set(base_);
  for (Event& e : history_) set(e.after);
  scale_known_ = true;
  anchor_ = anchor;
  scale_ = scale;
  scale_sigma_ = sigma;
  return FilterStatus::kAccepted;
}

}  // namespace mavis::fusion
