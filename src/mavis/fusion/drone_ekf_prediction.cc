// DroneEkf: the prediction (drone_ekf.h, "Prediction"): the inputs it runs on (commands or IMU
// samples, by the time they take effect) and the mean and covariance propagation between them.

#include "mavis/fusion/drone_ekf.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace mavis::fusion {

namespace ix = ekf_index;

namespace {

constexpr int kN = ix::kSize;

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

// One classical Runge-Kutta step of x' = f(x).
template <typename Derivative>
DroneModelState Rk4Step(const Derivative& f, const DroneModelState& x0, double dt) {
  const DroneModelState k1 = f(x0);
  const DroneModelState k2 = f(x0 + 0.5 * dt * k1);
  const DroneModelState k3 = f(x0 + 0.5 * dt * k2);
  const DroneModelState k4 = f(x0 + dt * k3);
  return x0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace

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
    c.x.head<10>() = Rk4Step(f, x0, dt);
    A.topLeftCorner<10, 10>() = DroneModelStateJacobian(x0, o.model);
    qc.segment<2>(ix::kV).setConstant(o.accel_xy_psd);
    qc(ix::kV + 2) = o.accel_z_psd;
    qc.segment<2>(ix::kRoll).setConstant(o.attitude_rate_psd);
    qc(ix::kYaw) = o.yaw_rate_psd;
    qc(ix::kYawRate) = o.yaw_accel_psd;
  } else {
    const ImuSample* imu = input != nullptr ? &input->imu : nullptr;
    const auto f = [&](const DroneModelState& x) { return ImuDerivative(x, imu, o.gravity_mps2); };
    c.x.head<10>() = Rk4Step(f, x0, dt);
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

void DroneEkf::PruneInputs(Timestamp oldest_state_ns) {
  while (inputs_.size() >= 2 && inputs_[1].effective_ns <= oldest_state_ns) inputs_.pop_front();
}

}  // namespace mavis::fusion
