#include "mavis/geometry/umeyama.h"

#include <cmath>

#include <fmt/format.h>
#include <Eigen/SVD>

#include "mavis/base/errors.h"

namespace mavis {

namespace {

// evo rejects a covariance with fewer than 2 singular values above machine epsilon. An absolute
// threshold depends on the units of the points, so we compare with the largest singular value:
// exactly collinear points leave d1 / d0 at rounding level (~1e-16), real trajectories far above.
constexpr double kRelativeRankTolerance = 1e-12;

UmeyamaResult Fail(std::string reason) {
  UmeyamaResult result;
  result.reason = std::move(reason);
  return result;
}

}  // namespace

UmeyamaResult AlignUmeyama(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target,
                           bool with_scale) {
  MAVIS_CHECK(source.cols() == target.cols(), "Umeyama needs registered points: {} vs {}",
              source.cols(), target.cols());
  const Eigen::Index n = source.cols();
  if (n < 3) return Fail(fmt::format("{} point pairs, need at least 3", n));
  if (!source.allFinite() || !target.allFinite()) return Fail("non-finite coordinates");

  // Umeyama eqs. 34-38: means, variance of the source, cross-covariance target x source.
  const Eigen::Vector3d mean_source = source.rowwise().mean();
  const Eigen::Vector3d mean_target = target.rowwise().mean();
  const Eigen::Matrix3Xd centred_source = source.colwise() - mean_source;
  const Eigen::Matrix3Xd centred_target = target.colwise() - mean_target;
  const double inv_n = 1.0 / static_cast<double>(n);
  const double variance_source = centred_source.squaredNorm() * inv_n;
  const Eigen::Matrix3d covariance = centred_target * centred_source.transpose() * inv_n;

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  if (!(d(0) > 0.0) || variance_source <= 0.0) {
    return Fail("all points coincide: zero covariance");
  }
  if (d(1) <= kRelativeRankTolerance * d(0)) {
    UmeyamaResult result = Fail("collinear points: covariance rank 1, need 2");
    result.singular_values = d;
    return result;
  }

  // Eq. 43: flip the smallest axis when U V^T would be a reflection (Kabsch).
  Eigen::Vector3d s_diag(1.0, 1.0, 1.0);
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s_diag(2) = -1.0;
  const Eigen::Matrix3d R = svd.matrixU() * s_diag.asDiagonal() * svd.matrixV().transpose();
  // Eq. 42 and 41.
  const double scale = with_scale ? d.dot(s_diag) / variance_source : 1.0;
  const Eigen::Vector3d t = mean_target - scale * (R * mean_source);

  UmeyamaResult result;
  result.ok = true;
  result.S_target_source = Sim3d(scale, SO3d::FromMatrix(R), t);
  result.singular_values = d;
  return result;
}

UmeyamaResult AlignUmeyama(const std::vector<Eigen::Vector3d>& source,
                           const std::vector<Eigen::Vector3d>& target, bool with_scale) {
  MAVIS_CHECK(source.size() == target.size(), "Umeyama needs registered points: {} vs {}",
              source.size(), target.size());
  Eigen::Matrix3Xd s(3, static_cast<Eigen::Index>(source.size()));
  Eigen::Matrix3Xd t(3, static_cast<Eigen::Index>(target.size()));
  for (std::size_t i = 0; i < source.size(); ++i) {
    s.col(static_cast<Eigen::Index>(i)) = source[i];
    t.col(static_cast<Eigen::Index>(i)) = target[i];
  }
  return AlignUmeyama(s, t, with_scale);
}

}  // namespace mavis
