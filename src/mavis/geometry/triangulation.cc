#include "mavis/geometry/triangulation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "mavis/base/errors.h"

namespace mavis {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// A homogeneous DLT solution whose w is below this (relative to the point's norm) lies at
// infinity for every practical purpose.
constexpr double kMinHomogeneousW = 1e-12;
// Camera z below this is not in front.
constexpr double kMinDepth = 1e-9;

// Angle between two directions, accurate for small angles (acos of a dot product is not).
double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

std::string_view ToString(TriangulationStatus status) {
  switch (status) {
    case TriangulationStatus::kOk:
      return "ok";
    case TriangulationStatus::kTooFewViews:
      return "too few views";
    case TriangulationStatus::kDegenerate:
      return "degenerate";
    case TriangulationStatus::kSmallAngle:
      return "small triangulation angle";
    case TriangulationStatus::kBehindCamera:
      return "behind a camera";
    case TriangulationStatus::kLargeError:
      return "large reprojection error";
  }
  return "unknown";
}

void TriangulationOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(focal_px, 0.0);
  MAVIS_CHECK_OPTION_GT(sigma_px, 0.0);
  MAVIS_CHECK_OPTION_GE(min_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_GT(max_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(max_iterations, 0);
}

double TriangulationAngleDeg(const Eigen::Vector3d& center_a, const Eigen::Vector3d& center_b,
                             const Eigen::Vector3d& point) {
  return kRadToDeg * AngleBetween(center_a - point, center_b - point);
}

TriangulatedPoint TriangulatePoint(std::span<const SE3d> T_cam_world,
                                   std::span<const Eigen::Vector2d> x_normalized,
                                   const TriangulationOptions& options) {
  options.Check();
  MAVIS_CHECK(T_cam_world.size() == x_normalized.size(), "{} poses, {} observations",
              T_cam_world.size(), x_normalized.size());
  TriangulatedPoint result;
  const std::size_t n = T_cam_world.size();
  if (n < 2) return result;
  for (std::size_t i = 0; i < n; ++i) {
    MAVIS_CHECK(x_normalized[i].allFinite() && T_cam_world[i].translation().allFinite() &&
                    T_cam_world[i].rotation().quaternion().coeffs().allFinite(),
                "view {} is not finite", i);
  }

  // Rotations once; the rays in world coordinates give the angle without the point estimate.
  std::vector<Eigen::Matrix3d> R(n);
  std::vector<Eigen::Vector3d> rays_world(n);
  for (std::size_t i = 0; i < n; ++i) {
    R[i] = T_cam_world[i].rotation().matrix();
    rays_world[i] = R[i].transpose() * x_normalized[i].homogeneous();
  }
  double max_angle = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      max_angle = std::max(max_angle, AngleBetween(rays_world[i], rays_world[j]));
    }
  }
  result.max_angle_deg = kRadToDeg * max_angle;

  // DLT: x (P3 X) - P1 X = 0, y (P3 X) - P2 X = 0 for P = [R | t]. Each row pair is normalised
  // so that every view weighs the same; A^T A (4x4) holds all of them.
  Eigen::Matrix4d AtA = Eigen::Matrix4d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Matrix<double, 3, 4> P;
    P << R[i], T_cam_world[i].translation();
    Eigen::Matrix<double, 2, 4> A;
    A.row(0) = x_normalized[i].x() * P.row(2) - P.row(0);
    A.row(1) = x_normalized[i].y() * P.row(2) - P.row(1);
    A.row(0).normalize();
    A.row(1).normalize();
    AtA.noalias() += A.transpose() * A;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(AtA);
  const Eigen::Vector4d& lambda = eigen.eigenvalues();  // ascending
  // A second (near) null vector means the rays do not pin down a single point (one ray, or
  // views that coincide).
  if (eigen.info() != Eigen::Success || lambda(1) <= 1e-14 * lambda(3)) {
    result.status = TriangulationStatus::kDegenerate;
    return result;
  }
  const Eigen::Vector4d X_h = eigen.eigenvectors().col(0);
  if (std::abs(X_h(3)) <= kMinHomogeneousW * X_h.head<3>().norm()) {
    result.status = TriangulationStatus::kDegenerate;
    return result;
  }
  Eigen::Vector3d X = X_h.head<3>() / X_h(3);

  // Gauss-Newton on the normalised reprojection error; a step that raises the cost ends it.
  const auto cost_at = [&](const Eigen::Vector3d& p) {
    double cost = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d pc = R[i] * p + T_cam_world[i].translation();
      cost += (pc.head<2>() / pc.z() - x_normalized[i]).squaredNorm();
    }
    return cost;
  };
  const auto normal_equations = [&](const Eigen::Vector3d& p, Eigen::Matrix3d* H,
                                    Eigen::Vector3d* g) {
    H->setZero();
    g->setZero();
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d pc = R[i] * p + T_cam_world[i].translation();
      const double inv_z = 1.0 / pc.z();
      const Eigen::Vector2d uv = pc.head<2>() * inv_z;
      Eigen::Matrix<double, 2, 3> Jp;
      Jp << inv_z, 0.0, -uv.x() * inv_z, 0.0, inv_z, -uv.y() * inv_z;
      const Eigen::Matrix<double, 2, 3> J = Jp * R[i];
      H->noalias() += J.transpose() * J;
      g->noalias() += J.transpose() * (uv - x_normalized[i]);
    }
  };
  Eigen::Matrix3d H;
  Eigen::Vector3d g;
  double cost = cost_at(X);
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    normal_equations(X, &H, &g);
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(H);
    if (ldlt.info() != Eigen::Success) break;
    const Eigen::Vector3d step = -ldlt.solve(g);
    if (!step.allFinite()) break;
    const Eigen::Vector3d X_new = X + step;
    const double cost_new = cost_at(X_new);
    if (!(cost_new <= cost)) break;
    X = X_new;
    cost = cost_new;
    if (step.norm() <= 1e-12 * (1.0 + X.norm())) break;
  }
  result.point_world = X;

  double max_error = 0.0;
  bool in_front = true;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d pc = R[i] * X + T_cam_world[i].translation();
    if (pc.z() <= kMinDepth) {
      in_front = false;
      continue;
    }
    max_error = std::max(max_error, (pc.head<2>() / pc.z() - x_normalized[i]).norm());
  }
  result.max_error_px = options.focal_px * max_error;

  if (in_front) {
    normal_equations(X, &H, &g);
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(H);
    const double sigma_normalized = options.sigma_px / options.focal_px;
    if (ldlt.info() == Eigen::Success && ldlt.isPositive() && ldlt.vectorD().minCoeff() > 0.0) {
      result.covariance =
          sigma_normalized * sigma_normalized * ldlt.solve(Eigen::Matrix3d::Identity());
    }
  }

  if (result.max_angle_deg < options.min_angle_deg) {
    result.status = TriangulationStatus::kSmallAngle;
  } else if (!in_front) {
    result.status = TriangulationStatus::kBehindCamera;
  } else if (result.max_error_px > options.max_error_px) {
    result.status = TriangulationStatus::kLargeError;
  } else {
    result.status = TriangulationStatus::kOk;
  }
  return result;
}

}  // namespace mavis
