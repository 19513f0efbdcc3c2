#include "mavis/io/internal/rotation_checks.h"

#include <cmath>

#include <fmt/format.h>
#include <Eigen/SVD>

#include "mavis/base/errors.h"

namespace mavis::io::internal {

SO3d RotationFromQuaternion(const Eigen::Quaterniond& q, const std::filesystem::path& path,
                            std::int64_t line) {
  const double norm = q.norm();
  if (!(std::abs(norm - 1.0) <= kRotationTolerance)) {
    throw InputError(
        path, line,
        fmt::format("quaternion norm is {:.6g}, not 1 (tolerance {})", norm, kRotationTolerance));
  }
  return SO3d(q);
}

SO3d RotationFromMatrix(const Eigen::Matrix3d& R, const std::filesystem::path& path,
                        std::int64_t line) {
  const double error = (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(error <= kRotationTolerance)) {
    throw InputError(path, line,
                     fmt::format("not a rotation matrix: max |R R^T - I| = {:.3g} (tolerance {})",
                                 error, kRotationTolerance));
  }
  if (R.determinant() < 0.0) {
    throw InputError(path, line, "not a rotation matrix: det(R) < 0 (a reflection)");
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return SO3d::FromMatrix(svd.matrixU() * svd.matrixV().transpose());
}

}  // namespace mavis::io::internal
