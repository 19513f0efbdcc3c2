#include "mavis/fusion/drone_ekf.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <spdlog/spdlog.h>
#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "mavis/base/errors.h"
#include "mavis/fusion/consistency.h"

namespace mavis::fusion {

namespace ix = ekf_index;

namespace {

constexpr int kN = ix::kSize;

bool FiniteSigma(double sigma) { return std::isfinite(sigma) && sigma > 0.0; }

// Replaces a sigma <= 0 by the default; NaN stays NaN and is rejected by the validation.
double SigmaOr(double sigma, double fallback) {
  return sigma > 0.0 || std::isnan(sigma) ? sigma : fallback;
}

EkfUpdateResult Fail(FilterStatus status, std::string reason) {
  EkfUpdateResult r;
  r.status = status;
  r.reason = std::move(reason);
  return r;
}

template <int M>
EkfPartResult KalmanUpdate(DroneEkf::Core& c, const Eigen::Matrix<double, M, 1>& innovation,
                           const Eigen::Matrix<double, M, kN>& H,
                           const Eigen::Matrix<double, M, M>& R, double gate) {
  EkfPartResult r;
  r.dof = M;
  const Eigen::Matrix<double, M, M> S = H * c.P * H.transpose() + R;
  const Eigen::LDLT<Eigen::Matrix<double, M, M>> ldlt(S);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) {
    r.status = FilterStatus::kInvalidInput;
    return r;
  }
  const Eigen::Matrix<double, M, M> S_inv = ldlt.solve(Eigen::Matrix<double, M, M>::Identity());
  r.nis = innovation.dot(S_inv * innovation);
  if (!std::isfinite(r.nis)) {
    r.status = FilterStatus::kInvalidInput;
    return r;
  }
  if (!(r.nis <= gate)) {
    r.status = FilterStatus::kRejectedByGate;
    return r;
  }
  const Eigen::Matrix<double, kN, M> K = c.P * H.transpose() * S_inv;
  c.x += K * innovation;
  c.x(ix::kYaw) = WrapAngle(c.x(ix::kYaw));
  c.x(ix::kMapYaw) = WrapAngle(c.x(ix::kMapYaw));
  const EkfMatrix I_KH = EkfMatrix::Identity() - K * H;
  c.P = I_KH * c.P * I_KH.transpose() + K * R * K.transpose();
  c.P = 0.5 * (c.P + c.P.transpose());
  r.status = FilterStatus::kAccepted;
  return r;
}

EkfPartResult UpdateVelocity(DroneEkf::Core& c, const DroneEkf::Observation& o, double gate) {
  const double cy = std::cos(c.x(ix::kYaw)), sy = std::sin(c.x(ix::kYaw));
  const double vx = c.x(ix::kV), vy = c.x(ix::kV + 1);
  const Eigen::Vector2d h(cy * vx + sy * vy, -sy * vx + cy * vy);
  Eigen::Matrix<double, 2, kN> H = Eigen::Matrix<double, 2, kN>::Zero();
  H(0, ix::kV) = cy;
  H(0, ix::kV + 1) = sy;
  H(0, ix::kYaw) = h(1);
  H(1, ix::kV) = -sy;
  H(1, ix::kV + 1) = cy;
  H(1, ix::kYaw) = -h(0);
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * o.velocity_sigma * o.velocity_sigma;
  return KalmanUpdate<2>(c, o.v_heading - h, H, R, gate);
}

EkfPartResult UpdateAttitude(DroneEkf::Core& c, const DroneEkf::Observation& o,
                             const std::array<double, 7>& gates, bool gated) {
  const double inf = std::numeric_limits<double>::infinity();
  const double rp2 = o.roll_pitch_sigma * o.roll_pitch_sigma;
  if (o.has_yaw) {
    Eigen::Matrix<double, 3, kN> H = Eigen::Matrix<double, 3, kN>::Zero();
    H(0, ix::kRoll) = H(1, ix::kPitch) = H(2, ix::kYaw) = 1.0;
    const Eigen::Vector3d nu(WrapAngle(o.rpy(0) - c.x(ix::kRoll)),
                             WrapAngle(o.rpy(1) - c.x(ix::kPitch)),
                             WrapAngle(o.rpy(2) - c.x(ix::kYaw)));
    const Eigen::Matrix3d R = Eigen::Vector3d(rp2, rp2, o.yaw_sigma * o.yaw_sigma).asDiagonal();
    return KalmanUpdate<3>(c, nu, H, R, gated ? gates[3] : inf);
  }
  Eigen::Matrix<double, 2, kN> H = Eigen::Matrix<double, 2, kN>::Zero();
  H(0, ix::kRoll) = H(1, ix::kPitch) = 1.0;
  const Eigen::Vector2d nu(WrapAngle(o.rpy(0) - c.x(ix::kRoll)),
                           WrapAngle(o.rpy(1) - c.x(ix::kPitch)));
  return KalmanUpdate<2>(c, nu, H, Eigen::Matrix2d::Identity() * rp2, gated ? gates[2] : inf);
}

EkfPartResult UpdateHeight(DroneEkf::Core& c, double height_m, double sigma_m, double gate) {
  Eigen::Matrix<double, 1, kN> H = Eigen::Matrix<double, 1, kN>::Zero();
  H(0, ix::kP + 2) = 1.0;
  const Eigen::Matrix<double, 1, 1> nu(height_m + c.floor_offset_m - c.x(ix::kP + 2));
  const Eigen::Matrix<double, 1, 1> R(sigma_m * sigma_m);
  return KalmanUpdate<1>(c, nu, H, R, gate);
}

// Attaches the map frame at this pose: R0 from the current attitude, t so that the pose maps
// onto the current position, dyaw_map = 0; their covariance follows from the current one and
// the pose's noise (the linearised t = p - lambda Rz(dyaw) R0 p_map, dyaw = yaw error + noise).
// With an anchor, t = p_anchor - lambda Rz(dyaw) R0 p_map_anchor instead: it does not depend on
// the current position, only on the scale, the yaw and the anchor's own noise.
void AttachMap(DroneEkf::Core& c, const DroneEkf::Observation& o, bool gravity_aligned,
               const MapAnchor* anchor) {
  const SO3d R_world_body =
      RotationFromRollPitchYaw(c.x(ix::kRoll), c.x(ix::kPitch), c.x(ix::kYaw));
  const SO3d R_world_map = R_world_body * o.T_map_body.rotation().inverse();
  // A gravity-aligned map differs from the world by a yaw only: the tilt of the estimate at this
  // instant (its error included) must not become a permanent tilt of the map.
  c.R_w0_map = gravity_aligned ? SO3d::RotZ(RollPitchYawOf(R_world_map).z()) : R_world_map;
  const Eigen::Vector3d q =
      c.R_w0_map * (anchor != nullptr ? anchor->p_map : o.T_map_body.translation());
  const double lambda = c.x(ix::kScale);
  const Eigen::Vector3d ez_q = Eigen::Vector3d::UnitZ().cross(q);
  Eigen::Matrix<double, kN, kN + 4> G = Eigen::Matrix<double, kN, kN + 4>::Zero();
  G.leftCols<kN>().setIdentity();
  G.block<4, kN>(ix::kMapT, 0).setZero();
  if (anchor == nullptr) G.block<3, 3>(ix::kMapT, ix::kP).setIdentity();
  G.block<3, 1>(ix::kMapT, ix::kScale) = -q;
  G.block<3, 1>(ix::kMapT, ix::kYaw) = -lambda * ez_q;
  G.block<3, 3>(ix::kMapT, kN).setIdentity() *= -1.0;
  G.block<3, 1>(ix::kMapT, kN + 3) = -lambda * ez_q;
  G(ix::kMapYaw, ix::kYaw) = 1.0;
  G(ix::kMapYaw, kN + 3) = 1.0;
  Eigen::Matrix<double, kN + 4, kN + 4> P_aug = Eigen::Matrix<double, kN + 4, kN + 4>::Zero();
  P_aug.topLeftCorner<kN, kN>() = c.P;
  const double position_sigma = anchor != nullptr ? anchor->sigma_m : o.slam_position_sigma_m;
  P_aug.block<3, 3>(kN, kN).diagonal().setConstant(position_sigma * position_sigma);
  P_aug(kN + 3, kN + 3) = o.slam_attitude_sigma * o.slam_attitude_sigma;
  c.x.segment<3>(ix::kMapT) =
      (anchor != nullptr ? anchor->p_world : Eigen::Vector3d(c.x.segment<3>(ix::kP))) - lambda * q;
  c.x(ix::kMapYaw) = 0.0;
  c.P = G * P_aug * G.transpose();
  c.P = 0.5 * (c.P + c.P.transpose());
  c.map_attached = true;
}

EkfPartResult UpdateSlam(DroneEkf::Core& c, const DroneEkf::Observation& o, double gate) {
  const double lambda = c.x(ix::kScale);
  const double dyaw = c.x(ix::kMapYaw);
  const Eigen::Vector3d q = c.R_w0_map * o.T_map_body.translation();
  const Eigen::Vector3d rpy_meas = RollPitchYawOf(c.R_w0_map * o.T_map_body.rotation());
  const Eigen::Matrix3d Rz_inv = SO3d::RotZ(-dyaw).matrix();
  const Eigen::Vector3d u = Rz_inv * (c.x.segment<3>(ix::kP) - c.x.segment<3>(ix::kMapT));
  Eigen::Matrix<double, 6, kN> H = Eigen::Matrix<double, 6, kN>::Zero();
  H.block<3, 3>(0, ix::kP) = Rz_inv / lambda;
  H.block<3, 3>(0, ix::kMapT) = -Rz_inv / lambda;
  H.block<3, 1>(0, ix::kScale) = -u / (lambda * lambda);
  H.block<3, 1>(0, ix::kMapYaw) = Eigen::Vector3d(u.y(), -u.x(), 0.0) / lambda;
  H(3, ix::kRoll) = 1.0;
  H(4, ix::kPitch) = 1.0;
  H(5, ix::kYaw) = 1.0;
  H(5, ix::kMapYaw) = -1.0;
  Eigen::Matrix<double, 6, 1> nu;
  nu.head<3>() = q - u / lambda;
  nu(3) = WrapAngle(rpy_meas(0) - c.x(ix::kRoll));
  nu(4) = WrapAngle(rpy_meas(1) - c.x(ix::kPitch));
  nu(5) = WrapAngle(rpy_meas(2) - (c.x(ix::kYaw) - dyaw));
  const double sp = o.slam_position_sigma_m / lambda;
  const double sa = o.slam_attitude_sigma;
  Eigen::Matrix<double, 6, 1> r;
  r << sp * sp, sp * sp, sp * sp, sa * sa, sa * sa, sa * sa;
  return KalmanUpdate<6>(c, nu, H, r.asDiagonal().toDenseMatrix(), gate);
}

// Attaches the map; an anchored attachment then applies this pose ungated: what it corrects is
// the dead reckoning's drift since the anchor, which the gate would call an outlier.
EkfPartResult AttachMapAndUpdate(DroneEkf::Core& c, const DroneEkf::Observation& o,
                                 bool gravity_aligned, const MapAnchor* anchor) {
  AttachMap(c, o, gravity_aligned, anchor);
  if (anchor == nullptr) return {FilterStatus::kAccepted, 6, 0.0};
  // The dead reckoning's own covariance does not know how far it drifted (a velocity bias is not
  // in the model), so its position is released: the pose, through the anchored map, sets it.
  constexpr double kReleasedSigmaM = 1.0;
  c.P.block<3, kN>(ix::kP, 0).setZero();
  c.P.block<kN, 3>(0, ix::kP).setZero();
  c.P.block<3, 3>(ix::kP, ix::kP).diagonal().setConstant(kReleasedSigmaM * kReleasedSigmaM);
  return UpdateSlam(c, o, std::numeric_limits<double>::infinity());
}

// Strapdown derivative of the first 10 states on an IMU sample.
DroneModelState ImuDerivative(const DroneModelState& x, const ImuSample* imu, double gravity) {
  DroneModelState d = DroneModelState::Zero();
  d.head<3>() = x.segment<3>(3);
  if (imu == nullptr) return d;
  const double cr = std::cos(x(6)), sr = std::sin(x(6));
  const double cp = std::cos(x(7)), tp = std::tan(x(7));
  const SO3d R = RotationFromRollPitchYaw(x(6), x(7), x(8));
  d.segment<3>(3) = R * imu->accel_body - Eigen::Vector3d(0.0, 0.0, gravity);
  const Eigen::Vector3d& w = imu->omega_body;
  d(6) = w.x() + sr * tp * w.y() + cr * tp * w.z();
  d(7) = cr * w.y() - sr * w.z();
  d(8) = (sr * w.y() + cr * w.z()) / cp;
  constexpr double kYawRateFollow = 50.0;  // 1/s: the yaw-rate state follows the gyro
  d(9) = kYawRateFollow * (d(8) - x(9));
  return d;
}

}  // namespace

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

FilterStatus DroneEkf::SetCommand(Timestamp sent_ns, const DroneCommand& command) {
  if (!initialised_) return FilterStatus::kNotInitialised;
  if (!std::isfinite(command.roll) || !std::isfinite(command.pitch) ||
      !std::isfinite(command.yaw_rate) || !std::isfinite(command.gaz)) {
    return FilterStatus::kInvalidInput;
  }
  if (has_command_ && sent_ns < last_command_sent_ns_) return FilterStatus::kOutOfOrder;
  has_command_ = true;
  last_command_sent_ns_ = sent_ns;
  Input in;
  in.effective_ns = sent_ns + FromSeconds(options_.model.command_delay_s);
  in.command = command;
  // A later command with the same effective time replaces the earlier one.
  if (!inputs_.empty() && inputs_.back().effective_ns == in.effective_ns) inputs_.pop_back();
  inputs_.push_back(in);
  return FilterStatus::kAccepted;
}

FilterStatus DroneEkf::AddImu(const ImuSample& imu) {
  if (!initialised_) return FilterStatus::kNotInitialised;
  if (!imu.omega_body.allFinite() || !imu.accel_body.allFinite()) {
    return FilterStatus::kInvalidInput;
  }
  if (has_imu_ && imu.t_ns <= last_imu_ns_) {
    return imu.t_ns == last_imu_ns_ ? FilterStatus::kDuplicateTime : FilterStatus::kOutOfOrder;
  }
  has_imu_ = true;
  last_imu_ns_ = imu.t_ns;
  Input in;
  in.effective_ns = imu.t_ns;
  in.imu = imu;
  inputs_.push_back(in);
  PruneInputs(OldestStateTime());
  return FilterStatus::kAccepted;
}

const DroneEkf::Input* DroneEkf::InputAt(Timestamp t_ns) const {
  const auto it =
      std::upper_bound(inputs_.begin(), inputs_.end(), t_ns,
                       [](Timestamp t, const Input& in) { return t < in.effective_ns; });
  if (it == inputs_.begin()) return nullptr;
  return &*std::prev(it);
}

void DroneEkf::Step(Core& c, const Input* input, double dt) const {
  const DroneEkfOptions& o = options_;
  const DroneModelState x0 = c.x.head<10>();
  Eigen::Matrix<double, kN, kN> A = Eigen::Matrix<double, kN, kN>::Zero();
  EkfVector qc = EkfVector::Zero();
  if (o.process == ProcessModel::kCommandModel) {
    const DroneCommand u = input != nullptr ? input->command : DroneCommand{};
    const auto f = [&](const DroneModelState& x) { return DroneModelDerivative(x, u, o.model); };
    const DroneModelState k1 = f(x0);
    const DroneModelState k2 = f(x0 + 0.5 * dt * k1);
    const DroneModelState k3 = f(x0 + 0.5 * dt * k2);
    const DroneModelState k4 = f(x0 + dt * k3);
    c.x.head<10>() = x0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    A.topLeftCorner<10, 10>() = DroneModelStateJacobian(x0, o.model);
    qc.segment<2>(ix::kV).setConstant(o.accel_xy_psd);
    qc(ix::kV + 2) = o.accel_z_psd;
    qc.segment<2>(ix::kRoll).setConstant(o.attitude_rate_psd);
    qc(ix::kYaw) = o.yaw_rate_psd;
    qc(ix::kYawRate) = o.yaw_accel_psd;
  } else {
    const ImuSample* imu = input != nullptr ? &input->imu : nullptr;
    const auto f = [&](const DroneModelState& x) { return ImuDerivative(x, imu, o.gravity_mps2); };
    const DroneModelState k1 = f(x0);
    const DroneModelState k2 = f(x0 + 0.5 * dt * k1);
    const DroneModelState k3 = f(x0 + 0.5 * dt * k2);
    const DroneModelState k4 = f(x0 + dt * k3);
    c.x.head<10>() = x0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    // The strapdown Jacobian by central differences: 20 evaluations of a cheap function.
    constexpr double kH = 1e-6;
    for (int j = 0; j < 10; ++j) {
      DroneModelState xp = x0, xm = x0;
      xp(j) += kH;
      xm(j) -= kH;
      A.block<10, 1>(0, j) = (f(xp) - f(xm)) / (2.0 * kH);
    }
    qc.segment<3>(ix::kV).setConstant(o.imu_accel_psd);
    qc.segment<3>(ix::kRoll).setConstant(o.imu_gyro_psd);
    qc(ix::kYawRate) = o.yaw_accel_psd;
  }
  c.x(ix::kYaw) = WrapAngle(c.x(ix::kYaw));
  if (c.map_attached) {
    const double lambda = c.x(ix::kScale);
    qc(ix::kScale) = o.scale_random_walk_psd * lambda * lambda;
    qc.segment<3>(ix::kMapT).setConstant(o.map_position_random_walk_psd);
    qc(ix::kMapYaw) = o.map_yaw_random_walk_psd;
  }
  const EkfMatrix Ad = A * dt;
  const EkfMatrix F = EkfMatrix::Identity() + Ad + 0.5 * Ad * Ad;
  const EkfMatrix Qc = qc.asDiagonal();
  const EkfMatrix AQ = A * Qc;
  const EkfMatrix Q =
      Qc * dt + 0.5 * dt * dt * (AQ + AQ.transpose()) + dt * dt * dt / 3.0 * AQ * A.transpose();
  c.P = F * c.P * F.transpose() + Q;
  c.P = 0.5 * (c.P + c.P.transpose());
}

void DroneEkf::PredictTo(Core& c, Timestamp t_ns) const {
  const Timestamp max_step_ns = std::max<Timestamp>(1, FromSeconds(options_.max_step_s));
  while (c.t_ns < t_ns) {
    const Input* input = InputAt(c.t_ns);
    Timestamp next = std::min(t_ns, c.t_ns + max_step_ns);
    const auto later =
        std::upper_bound(inputs_.begin(), inputs_.end(), c.t_ns,
                         [](Timestamp t, const Input& in) { return t < in.effective_ns; });
    if (later != inputs_.end()) next = std::min(next, later->effective_ns);
    Step(c, input, ToSeconds(next - c.t_ns));
    c.t_ns = next;
  }
}

EkfUpdateResult DroneEkf::ApplyFirst(Core& c, const Observation& o, Event* record) {
  EkfUpdateResult r;
  r.status = FilterStatus::kAccepted;
  const auto merge = [&r](const EkfPartResult& part, const char* what) {
    if (part.status != FilterStatus::kAccepted && r.status == FilterStatus::kAccepted) {
      r.status = part.status;
      r.reason = fmt::format("{}: {} (NIS {:.2f}, {} dof)", what, ToString(part.status), part.nis,
                             part.dof);
    }
  };
  std::array<bool, 4> accepted{};
  if (o.has_velocity) {
    r.velocity = UpdateVelocity(c, o, gates_[2]);
    accepted[0] = r.velocity.status == FilterStatus::kAccepted;
    merge(r.velocity, "velocity");
  }
  if (o.has_attitude) {
    r.attitude = UpdateAttitude(c, o, gates_, true);
    accepted[1] = r.attitude.status == FilterStatus::kAccepted;
    merge(r.attitude, "attitude");
  }
  if (o.has_height) {
    // A jump faster than the vehicle can climb is the floor, not the vehicle.
    if (has_last_height_ && c.t_ns > last_height_ns_) {
      const double dt = ToSeconds(c.t_ns - last_height_ns_);
      const double jump = o.height_m - last_height_m_;
      if (std::abs(jump) >
          options_.max_vertical_speed_mps * dt + 4.0 * std::sqrt(2.0) * o.height_sigma) {
        c.floor_offset_m -= jump;
        r.floor_step = true;
        r.reason = fmt::format("floor step of {:+.3f} m (height jump in {:.3f} s)", -jump, dt);
        rejected_height_innovations_.clear();
      }
    }
    has_last_height_ = true;
    last_height_ns_ = c.t_ns;
    last_height_m_ = o.height_m;
    r.height = UpdateHeight(c, o.height_m, o.height_sigma, gates_[1]);
    if (r.height.status == FilterStatus::kRejectedByGate &&
        options_.floor_step_after_rejections > 0) {
      auto& run = rejected_height_innovations_;
      run.push_back(o.height_m + c.floor_offset_m - c.x(ix::kP + 2));
      const auto n = static_cast<std::size_t>(options_.floor_step_after_rejections);
      if (run.size() > n) run.erase(run.begin());
      const auto [lo, hi] = std::minmax_element(run.begin(), run.end());
      if (run.size() == n && *hi - *lo <= options_.floor_step_consistency_m) {
        const double step = std::accumulate(run.begin(), run.end(), 0.0) / static_cast<double>(n);
        c.floor_offset_m -= step;
        run.clear();
        r.height =
            UpdateHeight(c, o.height_m, o.height_sigma, std::numeric_limits<double>::infinity());
        r.floor_step = true;
        r.reason = fmt::format("floor step of {:+.3f} m ({} consistent gated heights)", step, n);
      }
    } else if (r.height.status == FilterStatus::kAccepted) {
      rejected_height_innovations_.clear();
    }
    accepted[2] = r.height.status == FilterStatus::kAccepted;
    merge(r.height, "height");
  }
  if (o.has_slam) {
    if (!c.map_attached) {
      r.slam = AttachMapAndUpdate(c, o, options_.slam_map_gravity_aligned,
                                  anchor_ ? &*anchor_ : nullptr);
      r.map_attached = true;
      if (r.reason.empty()) r.reason = "map frame attached at this pose";
    } else {
      r.slam = UpdateSlam(c, o, gates_[6]);
    }
    accepted[3] = r.slam.status == FilterStatus::kAccepted;
    merge(r.slam, "SLAM pose");
  }
  if (record != nullptr) {
    record->accepted = accepted;
    record->floor_offset_after = c.floor_offset_m;
  }
  return r;
}

void DroneEkf::Replay(Core& c, const Event& e) const {
  PredictTo(c, e.t_ns);
  const double inf = std::numeric_limits<double>::infinity();
  if (e.accepted[0]) UpdateVelocity(c, e.obs, inf);
  if (e.accepted[1]) UpdateAttitude(c, e.obs, gates_, false);
  c.floor_offset_m = e.floor_offset_after;
  if (e.accepted[2]) UpdateHeight(c, e.obs.height_m, e.obs.height_sigma, inf);
  if (e.accepted[3]) {
    if (!c.map_attached) {
      AttachMapAndUpdate(c, e.obs, options_.slam_map_gravity_aligned,
                         anchor_ ? &*anchor_ : nullptr);
    } else {
      UpdateSlam(c, e.obs, inf);
    }
  }
}

double DroneEkf::history_window_s() const {
  double max_latency = 0.0;
  for (const LatencyStats& s : latency_) max_latency = std::max(max_latency, s.max_s);
  return std::clamp(1.5 * max_latency + 2.0 * options_.max_step_s, options_.min_history_s,
                    options_.max_history_s);
}

void DroneEkf::RecordLatency(SensorKind kind, double latency_s) {
  LatencyStats& s = latency_[static_cast<std::size_t>(kind)];
  ++s.count;
  s.mean_s += (latency_s - s.mean_s) / s.count;
  s.max_s = std::max(s.max_s, latency_s);
  s.last_s = latency_s;
}

Timestamp DroneEkf::OldestStateTime() const {
  return options_.plan == DelayPlan::kReplay ? base_.t_ns : core_.t_ns;
}

void DroneEkf::PruneInputs(Timestamp oldest_state_ns) {
  while (inputs_.size() >= 2 && inputs_[1].effective_ns <= oldest_state_ns) inputs_.pop_front();
}

void DroneEkf::PruneHistory(Timestamp now_ns) {
  const Timestamp window_ns = FromSeconds(history_window_s());
  while (!history_.empty() && history_.front().t_ns < now_ns - window_ns) {
    base_ = history_.front().after;
    history_.pop_front();
  }
}

void DroneEkf::FoldCacheUpTo(Timestamp t_ns, bool inclusive) {
  while (!cache_.empty() &&
         (cache_.front().t_ns < t_ns || (inclusive && cache_.front().t_ns == t_ns))) {
    PredictTo(core_, cache_.front().t_ns);
    ApplyFirst(core_, cache_.front().obs, nullptr);
    cache_.pop_front();
  }
}

EkfUpdateResult DroneEkf::Process(Timestamp t_ns, Timestamp arrival_ns, Observation obs) {
  if (!initialised_) return Fail(FilterStatus::kNotInitialised, "filter not initialised");
  const bool finite = obs.v_heading.allFinite() && obs.rpy.allFinite() &&
                      std::isfinite(obs.height_m) && obs.T_map_body.translation().allFinite() &&
                      obs.T_map_body.rotation().quaternion().coeffs().allFinite() &&
                      (!obs.has_velocity || FiniteSigma(obs.velocity_sigma)) &&
                      (!obs.has_attitude || FiniteSigma(obs.roll_pitch_sigma)) &&
                      (!obs.has_attitude || !obs.has_yaw || FiniteSigma(obs.yaw_sigma)) &&
                      (!obs.has_height || FiniteSigma(obs.height_sigma)) &&
                      (!obs.has_slam || (FiniteSigma(obs.slam_position_sigma_m) &&
                                         FiniteSigma(obs.slam_attitude_sigma)));
  if (!finite) return Fail(FilterStatus::kInvalidInput, "non-finite value or sigma <= 0");
  if (arrival_ns < t_ns) {
    return Fail(FilterStatus::kInvalidInput,
                fmt::format("measured at {} s, after its arrival at {} s", FormatSeconds(t_ns),
                            FormatSeconds(arrival_ns)));
  }
  if (has_arrival_ && arrival_ns < last_arrival_ns_) {
    return Fail(FilterStatus::kOutOfOrder,
                fmt::format("arrival at {} s is before the previous one at {} s (time going "
                            "backwards)",
                            FormatSeconds(arrival_ns), FormatSeconds(last_arrival_ns_)));
  }
  if (obs.has_slam && !scale_known_) {
    return Fail(FilterStatus::kNotInitialised,
                "SLAM pose before the map scale is known (InitialiseScale)");
  }
  // The stamps are valid from here on: the latency counts even if the measurement is too old,
  // so the history grows to the stream's latency.
  has_arrival_ = true;
  last_arrival_ns_ = arrival_ns;
  const double latency_s = ToSeconds(arrival_ns - t_ns);
  RecordLatency(obs.kind, latency_s);
  if (t_ns < core_.t_ns && options_.plan != DelayPlan::kReplay) {
    // Plans A and C cannot go back past the state they hold.
    if (options_.plan == DelayPlan::kFrameThenDeadReckon || arrival_ns < core_.t_ns) {
      return Fail(FilterStatus::kTooOld,
                  fmt::format("measurement at {} s is before the filter state at {} s",
                              FormatSeconds(t_ns), FormatSeconds(core_.t_ns)));
    }
  }
  if (options_.plan == DelayPlan::kReplay && t_ns < base_.t_ns) {
    return Fail(FilterStatus::kTooOld,
                fmt::format("measurement at {} s is {:.3f} s late, history covers {:.3f} s",
                            FormatSeconds(t_ns), ToSeconds(arrival_ns - t_ns),
                            ToSeconds(arrival_ns - base_.t_ns)));
  }

  EkfUpdateResult r;
  switch (options_.plan) {
    case DelayPlan::kApplyOnArrival: {
      PredictTo(core_, arrival_ns);
      r = ApplyFirst(core_, obs, nullptr);
      break;
    }
    case DelayPlan::kReplay: {
      const auto later = std::upper_bound(history_.begin(), history_.end(), t_ns,
                                          [](Timestamp t, const Event& e) { return t < e.t_ns; });
      const auto index = static_cast<std::size_t>(later - history_.begin());
      Core c = index == 0 ? base_ : history_[index - 1].after;
      if (index == history_.size()) c = core_;
      PredictTo(c, t_ns);
      Event e;
      e.t_ns = t_ns;
      e.obs = obs;
      r = ApplyFirst(c, obs, &e);
      if (std::none_of(e.accepted.begin(), e.accepted.end(), [](bool a) { return a; })) break;
      e.after = c;
      auto it = history_.insert(history_.begin() + static_cast<std::ptrdiff_t>(index), e) + 1;
      for (; it != history_.end(); ++it) {
        Replay(c, *it);
        it->after = c;
      }
      core_ = c;
      PruneHistory(arrival_ns);
      break;
    }
    case DelayPlan::kFrameThenDeadReckon: {
      if (obs.has_slam) {
        FoldCacheUpTo(t_ns, /*inclusive=*/true);
        PredictTo(core_, t_ns);
        r = ApplyFirst(core_, obs, nullptr);
      } else {
        Event e;
        e.t_ns = t_ns;
        e.obs = obs;
        const auto later = std::upper_bound(cache_.begin(), cache_.end(), t_ns,
                                            [](Timestamp t, const Event& x) { return t < x.t_ns; });
        cache_.insert(later, e);
        r.status = FilterStatus::kAccepted;
        r.deferred = true;
        // Without frames the vision state still follows, one history window behind.
        FoldCacheUpTo(arrival_ns - FromSeconds(history_window_s()), /*inclusive=*/false);
      }
      break;
    }
  }
  r.latency_s = latency_s;
  PruneInputs(OldestStateTime());
  if (r.floor_step || r.map_attached) spdlog::debug("DroneEkf: {}", r.reason);
  return r;
}

EkfUpdateResult DroneEkf::AddNavdata(const NavdataSample& n, Timestamp arrival_ns) {
  Observation o;
  o.kind = SensorKind::kNavdata;
  o.has_velocity = true;
  o.v_heading = n.v_body.head<2>();
  o.velocity_sigma = options_.navdata_velocity_sigma_mps;
  o.has_attitude = true;
  o.has_yaw = options_.use_navdata_yaw;
  o.rpy = n.rpy_rad;
  o.roll_pitch_sigma = options_.attitude_sigma_rad;
  o.yaw_sigma = options_.yaw_sigma_rad;
  o.has_height = true;
  o.height_m = n.altitude_m;
  o.height_sigma = options_.height_sigma_m;
  if (!n.v_body.allFinite()) o.v_heading.setConstant(std::numeric_limits<double>::quiet_NaN());
  return Process(n.t_ns, arrival_ns, o);
}

EkfUpdateResult DroneEkf::AddVelocity(Timestamp t_ns, Timestamp arrival_ns,
                                      const Eigen::Vector2d& v_heading, double sigma_mps) {
  Observation o;
  o.kind = SensorKind::kVelocity;
  o.has_velocity = true;
  o.v_heading = v_heading;
  o.velocity_sigma = SigmaOr(sigma_mps, options_.navdata_velocity_sigma_mps);
  return Process(t_ns, arrival_ns, o);
}

EkfUpdateResult DroneEkf::AddHeight(Timestamp t_ns, Timestamp arrival_ns, double height_m,
                                    double sigma_m) {
  Observation o;
  o.kind = SensorKind::kHeight;
  o.has_height = true;
  o.height_m = height_m;
  o.height_sigma = SigmaOr(sigma_m, options_.height_sigma_m);
  return Process(t_ns, arrival_ns, o);
}

EkfUpdateResult DroneEkf::AddAttitude(Timestamp t_ns, Timestamp arrival_ns, double roll_rad,
                                      double pitch_rad, double yaw_rad, bool has_yaw,
                                      double sigma_rad) {
  Observation o;
  o.kind = SensorKind::kAttitude;
  o.has_attitude = true;
  o.has_yaw = has_yaw;
  o.rpy = Eigen::Vector3d(roll_rad, pitch_rad, has_yaw ? yaw_rad : 0.0);
  o.roll_pitch_sigma = SigmaOr(sigma_rad, options_.attitude_sigma_rad);
  o.yaw_sigma = SigmaOr(sigma_rad, options_.yaw_sigma_rad);
  return Process(t_ns, arrival_ns, o);
}

EkfUpdateResult DroneEkf::AddSlamPose(const SlamPoseMeasurement& pose) {
  Observation o;
  o.kind = SensorKind::kSlamPose;
  o.has_slam = true;
  o.T_map_body = pose.T_map_body;
  o.slam_position_sigma_m = SigmaOr(pose.position_sigma_m, options_.slam_position_sigma_m);
  o.slam_attitude_sigma = SigmaOr(pose.attitude_sigma_rad, options_.slam_attitude_sigma_rad);
  return Process(pose.t_ns, pose.arrival_ns, o);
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

DroneEstimate DroneEkf::State() const {
  DroneEstimate e;
  e.t_ns = core_.t_ns;
  e.x = core_.x;
  e.P = core_.P;
  e.scale_known = scale_known_;
  e.map_attached = core_.map_attached;
  e.floor_offset_m = core_.floor_offset_m;
  e.R_w0_map = core_.R_w0_map;
  return e;
}

DroneEstimate DroneEkf::Estimate(Timestamp now_ns) const {
  Core c = core_;
  if (options_.plan == DelayPlan::kFrameThenDeadReckon) {
    // Dead reckoning from the vision state: predict through the measurements cached since the
    // frame and apply each of them as an EKF update (velocity, attitude, height, with their
    // gates), so the estimate keeps everything plan B would have used. Floor steps and the
    // gate-run bookkeeping are decided once, when the cache is folded into the vision state;
    // here the floor offset of the vision state holds.
    for (const Event& e : cache_) {
      if (e.t_ns > now_ns) break;
      PredictTo(c, e.t_ns);
      if (e.obs.has_velocity) UpdateVelocity(c, e.obs, gates_[2]);
      if (e.obs.has_attitude) UpdateAttitude(c, e.obs, gates_, true);
      if (e.obs.has_height) UpdateHeight(c, e.obs.height_m, e.obs.height_sigma, gates_[1]);
    }
  }
  PredictTo(c, now_ns);
  DroneEstimate e;
  e.t_ns = c.t_ns;
  e.x = c.x;
  e.P = c.P;
  e.scale_known = scale_known_;
  e.map_attached = c.map_attached;
  e.floor_offset_m = c.floor_offset_m;
  e.R_w0_map = c.R_w0_map;
  return e;
}

}  // namespace mavis::fusion
