#include "mavis/cameras/pinhole_radtan_camera.h"

#include <cmath>

#include <Eigen/LU>

#include "mavis/cameras/internal/pinhole_math.h"

namespace mavis {

namespace {

constexpr int kMaxNewtonIterations = 30;
// Newton converges quadratically here, so once a step is below 1e-9 the point is within
// ~1e-18 of the root: stop. The residual check decides whether the answer is accepted
// (1e-10 normalised is < 1e-7 px for f < 1000).
constexpr double kStepTolerance = 1e-9;
constexpr double kResidualTolerance = 1e-10;

// Smallest s = r^2 > 0 where d/dr [r (1 + k1 r^2 + k2 r^4)] = 1 + 3 k1 s + 5 k2 s^2 vanishes.
double MaxValidR2(double k1, double k2) {
  const double a = 5.0 * k2;
  const double b = 3.0 * k1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (a == 0.0) return b < 0.0 ? -1.0 / b : kInf;
  const double disc = b * b - 4.0 * a;
  if (disc < 0.0) return kInf;  // the derivative keeps the sign it has at s = 0: positive
  const double sq = std::sqrt(disc);
  // Roots of a s^2 + b s + 1; their product is 1/a. Computed without cancellation.
  const double q = -0.5 * (b + std::copysign(sq, b));
  const double s1 = q / a;
  const double s2 = 1.0 / q;
  double best = kInf;
  for (const double s : {s1, s2}) {
    if (s > 0.0 && s < best) best = s;
  }
  return best;
}

}  // namespace

PinholeRadtanCamera::PinholeRadtanCamera(const Eigen::Vector4d& intrinsics,
                                         const Eigen::Vector4d& distortion, int width, int height)
    : intrinsics_(intrinsics), distortion_(distortion), width_(width), height_(height) {
  internal::CheckPinholeIntrinsics("pinhole-radtan", intrinsics_, width_, height_);
  internal::CheckFiniteDistortion("pinhole-radtan", distortion_);
  max_r2_ = MaxValidR2(distortion_[0], distortion_[1]);
}

CameraParameters PinholeRadtanCamera::parameters() const {
  return internal::PinholeParameters("radtan", intrinsics_, &distortion_, width_, height_);
}

bool PinholeRadtanCamera::Distort(const Eigen::Vector2d& xn, Eigen::Vector2d* xd,
                                  Eigen::Matrix2d* J_xd_xn) const {
  const double k1 = distortion_[0];
  const double k2 = distortion_[1];
  const double p1 = distortion_[2];
  const double p2 = distortion_[3];
  const double x = xn.x();
  const double y = xn.y();
  const double x2 = x * x;
  const double y2 = y * y;
  const double xy = x * y;
  const double r2 = x2 + y2;
  if (!(r2 <= max_r2_)) return false;  // also rejects NaN
  const double radial = 1.0 + r2 * (k1 + k2 * r2);
  xd->x() = x * radial + 2.0 * p1 * xy + p2 * (r2 + 2.0 * x2);
  xd->y() = y * radial + p1 * (r2 + 2.0 * y2) + 2.0 * p2 * xy;
  if (J_xd_xn != nullptr) {
    // d(radial)/dx = 2 x (k1 + 2 k2 r^2), likewise for y.
    const double dradial = 2.0 * (k1 + 2.0 * k2 * r2);
    const double cross = dradial * xy + 2.0 * p1 * x + 2.0 * p2 * y;
    *J_xd_xn << radial + dradial * x2 + 2.0 * p1 * y + 6.0 * p2 * x, cross, cross,
        radial + dradial * y2 + 6.0 * p1 * y + 2.0 * p2 * x;
  }
  return true;
}

bool PinholeRadtanCamera::Undistort(const Eigen::Vector2d& xd, Eigen::Vector2d* xn) const {
  if (!xd.allFinite()) return false;
  // Start from the first-order inverse of the radial factor, one Newton step closer than xd.
  const double r2_d = xd.squaredNorm();
  const double radial_d = 1.0 + r2_d * (distortion_[0] + distortion_[1] * r2_d);
  Eigen::Vector2d x = radial_d > 0.1 ? Eigen::Vector2d(xd / radial_d) : xd;
  Eigen::Vector2d f;
  Eigen::Matrix2d J;
  bool converged = false;
  for (int i = 0; i < kMaxNewtonIterations; ++i) {
    if (!Distort(x, &f, &J)) {
      // The step left the valid field; pull it back towards the centre and try again, since
      // a barrel lens' solution can sit close to the fold.
      x *= std::sqrt(max_r2_ / x.squaredNorm()) * 0.99;
      if (!Distort(x, &f, &J)) return false;
    }
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-12)) return false;
    const Eigen::Vector2d step = J.inverse() * (f - xd);
    x -= step;
    if (step.squaredNorm() < kStepTolerance * kStepTolerance) {
      converged = true;
      break;
    }
  }
  if (!converged || !Distort(x, &f, nullptr) || !((f - xd).norm() < kResidualTolerance)) {
    return false;
  }
  *xn = x;
  return true;
}

bool PinholeRadtanCamera::Project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv,
                                  Eigen::Matrix<double, 2, 3>* J_uv_p) const {
  return ProjectWithIntrinsicsJacobian(p_cam, uv, J_uv_p, nullptr);
}

bool PinholeRadtanCamera::ProjectWithIntrinsicsJacobian(const Eigen::Vector3d& p_cam,
                                                        Eigen::Vector2d* uv,
                                                        Eigen::Matrix<double, 2, 3>* J_uv_p,
                                                        IntrinsicsJacobian* J_uv_intrinsics) const {
  Eigen::Vector2d xn;
  Eigen::Vector2d xd;
  if (!internal::ProjectDistorted(*this, intrinsics_, p_cam, uv, J_uv_p, &xn, &xd)) return false;
  if (J_uv_intrinsics != nullptr) {
    const double fu = intrinsics_[0];
    const double fv = intrinsics_[1];
    const double x = xn.x();
    const double y = xn.y();
    const double r2 = x * x + y * y;
    const double r4 = r2 * r2;
    *J_uv_intrinsics << xd.x(), 0.0, 1.0, 0.0, fu * x * r2, fu * x * r4, fu * 2.0 * x * y,
        fu * (r2 + 2.0 * x * x),  //
        0.0, xd.y(), 0.0, 1.0, fv * y * r2, fv * y * r4, fv * (r2 + 2.0 * y * y), fv * 2.0 * x * y;
  }
  return true;
}

bool PinholeRadtanCamera::Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* p_cam_z1) const {
  return internal::UnprojectDistorted(*this, intrinsics_, uv, p_cam_z1);
}

Eigen::Matrix3d PinholeRadtanCamera::K() const { return internal::CameraMatrix(intrinsics_); }

}  // namespace mavis
