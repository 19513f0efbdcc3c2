#include "mavis/cameras/pinhole_equi_camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mavis/cameras/internal/pinhole_math.h"

namespace mavis {

namespace {

constexpr int kMaxNewtonIterations = 30;
constexpr double kStepTolerance = 1e-9;       // rad; Newton converges quadratically here
constexpr double kResidualTolerance = 1e-11;  // rad of theta_d, < 1e-8 px for f < 1000
// Below this normalised radius theta_d / r and its derivative use their limits at r = 0, where
// the closed forms are 0/0.
constexpr double kSmallRadius = 1e-8;
// A ray exactly at 90 degrees has no point on z = 1; stay this far inside (rad).
constexpr double kMaxThetaMargin = 1e-6;

}  // namespace

PinholeEquiCamera::PinholeEquiCamera(const Eigen::Vector4d& intrinsics,
                                     const Eigen::Vector4d& distortion, int width, int height)
    : intrinsics_(intrinsics), distortion_(distortion), width_(width), height_(height) {
  internal::CheckPinholeIntrinsics("pinhole-equi", intrinsics_, width_, height_);
  internal::CheckFiniteDistortion("pinhole-equi", distortion_);
  // First zero of d(theta_d)/d(theta) on (0, pi/2): scan, then bisect the bracketing step.
  const double limit = std::numbers::pi / 2.0 - kMaxThetaMargin;
  constexpr int kScanSteps = 2000;
  max_theta_ = limit;
  double previous = 0.0;
  for (int i = 1; i <= kScanSteps; ++i) {
    const double theta = limit * i / kScanSteps;
    if (ThetaDDerivative(theta) <= 0.0) {
      double lo = previous;
      double hi = theta;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (ThetaDDerivative(mid) > 0.0 ? lo : hi) = mid;
      }
      max_theta_ = lo;
      break;
    }
    previous = theta;
  }
}

double PinholeEquiCamera::ThetaD(double theta) const {
  const double t2 = theta * theta;
  return theta * (1.0 + t2 * (distortion_[0] +
                              t2 * (distortion_[1] + t2 * (distortion_[2] + t2 * distortion_[3]))));
}

double PinholeEquiCamera::ThetaDDerivative(double theta) const {
  const double t2 = theta * theta;
  return 1.0 + t2 * (3.0 * distortion_[0] +
                     t2 * (5.0 * distortion_[1] +
                           t2 * (7.0 * distortion_[2] + t2 * 9.0 * distortion_[3])));
}

CameraParameters PinholeEquiCamera::parameters() const {
  return internal::PinholeParameters("equidistant", intrinsics_, &distortion_, width_, height_);
}

bool PinholeEquiCamera::Distort(const Eigen::Vector2d& xn, Eigen::Vector2d* xd,
                                Eigen::Matrix2d* J_xd_xn) const {
  const double r2 = xn.squaredNorm();
  if (!std::isfinite(r2)) return false;
  const double r = std::sqrt(r2);
  const double theta = std::atan(r);
  if (!(theta <= max_theta_)) return false;
  // xd = s(r) xn with s = theta_d / r; d(xd)/d(xn) = s I + (s'(r) / r) xn xn^T.
  double s;
  double ds_dr_over_r;
  if (r < kSmallRadius) {
    // theta_d / r = 1 + (k1 - 1/3) r^2 + O(r^4).
    s = 1.0;
    ds_dr_over_r = 2.0 * (distortion_[0] - 1.0 / 3.0);
  } else {
    const double theta_d = ThetaD(theta);
    s = theta_d / r;
    const double dtheta_d_dr = ThetaDDerivative(theta) / (1.0 + r2);
    ds_dr_over_r = (dtheta_d_dr * r - theta_d) / (r2 * r);
  }
  *xd = s * xn;
  if (J_xd_xn != nullptr) {
    *J_xd_xn = ds_dr_over_r * xn * xn.transpose();
    J_xd_xn->diagonal().array() += s;
  }
  return true;
}

bool PinholeEquiCamera::Undistort(const Eigen::Vector2d& xd, Eigen::Vector2d* xn) const {
  const double theta_d = xd.norm();
  if (!std::isfinite(theta_d)) return false;
  if (theta_d < kSmallRadius) {
    *xn = xd;  // theta = theta_d and tan(theta) / theta_d = 1 to O(theta_d^2)
    return true;
  }
  double theta = std::min(theta_d, max_theta_);
  bool converged = false;
  for (int i = 0; i < kMaxNewtonIterations; ++i) {
    const double step = (ThetaD(theta) - theta_d) / ThetaDDerivative(theta);
    // theta_d(theta) is increasing on [0, max_theta]: keep the iterate inside.
    theta = std::clamp(theta - step, 0.0, max_theta_);
    if (std::abs(step) < kStepTolerance) {
      converged = true;
      break;
    }
  }
  if (!converged || !(std::abs(ThetaD(theta) - theta_d) < kResidualTolerance) ||
      theta >= max_theta_) {
    return false;
  }
  *xn = xd * (std::tan(theta) / theta_d);
  return true;
}

bool PinholeEquiCamera::Project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv,
                                Eigen::Matrix<double, 2, 3>* J_uv_p) const {
  return ProjectWithIntrinsicsJacobian(p_cam, uv, J_uv_p, nullptr);
}

bool PinholeEquiCamera::ProjectWithIntrinsicsJacobian(const Eigen::Vector3d& p_cam,
                                                      Eigen::Vector2d* uv,
                                                      Eigen::Matrix<double, 2, 3>* J_uv_p,
                                                      IntrinsicsJacobian* J_uv_intrinsics) const {
  Eigen::Vector2d xn;
  Eigen::Vector2d xd;
  if (!internal::ProjectDistorted(*this, intrinsics_, p_cam, uv, J_uv_p, &xn, &xd)) return false;
  if (J_uv_intrinsics != nullptr) {
    const double fu = intrinsics_[0];
    const double fv = intrinsics_[1];
    // d(xd)/d(k_i) = theta^(2i+1) xn / r; theta / r -> 1 as r -> 0.
    const double r = xn.norm();
    const double theta = std::atan(r);
    const double theta_over_r = r < kSmallRadius ? 1.0 : theta / r;
    const double t2 = theta * theta;
    Eigen::Vector4d powers;  // theta^3, ^5, ^7, ^9 divided by r
    powers[0] = theta_over_r * t2;
    for (int i = 1; i < 4; ++i) powers[i] = powers[i - 1] * t2;
    J_uv_intrinsics->setZero();
    (*J_uv_intrinsics)(0, 0) = xd.x();
    (*J_uv_intrinsics)(1, 1) = xd.y();
    (*J_uv_intrinsics)(0, 2) = 1.0;
    (*J_uv_intrinsics)(1, 3) = 1.0;
    J_uv_intrinsics->block<1, 4>(0, 4) = (fu * xn.x()) * powers.transpose();
    J_uv_intrinsics->block<1, 4>(1, 4) = (fv * xn.y()) * powers.transpose();
  }
  return true;
}

bool PinholeEquiCamera::Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* p_cam_z1) const {
  return internal::UnprojectDistorted(*this, intrinsics_, uv, p_cam_z1);
}

Eigen::Matrix3d PinholeEquiCamera::K() const { return internal::CameraMatrix(intrinsics_); }

}  // namespace mavis
