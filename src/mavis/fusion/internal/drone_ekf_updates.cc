#include "mavis/fusion/internal/drone_ekf_updates.h"

#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "mavis/fusion/drone_model.h"

namespace mavis::fusion::internal {

namespace ix = ekf_index;

namespace {

constexpr int kN = ix::kSize;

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

}  // namespace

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

}  // namespace mavis::fusion::internal
