#include "mavis/geometry/two_view_geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

#include <Eigen/Dense>

#include "mavis/base/errors.h"
#include "mavis/geometry/internal/two_view_points.h"

namespace mavis {
namespace {

// ORB-SLAM's scoring constants: chi-square 95 % bounds for 1 and 2 degrees of freedom.
constexpr double kChi2OneDof = 3.841;
constexpr double kChi2TwoDof = 5.991;
constexpr double kScoreSigmaPx = 1.0;

double HomographyScore(const Eigen::Matrix3d& H, std::span<const Eigen::Vector2d> x1,
                       std::span<const Eigen::Vector2d> x2, double inv_sigma2) {
  const Eigen::Matrix3d H_inv = H.inverse();
  double score = 0.0;
  for (size_t i = 0; i < x1.size(); ++i) {
    const double forward = ((H * x1[i].homogeneous()).hnormalized() - x2[i]).squaredNorm();
    const double backward = ((H_inv * x2[i].homogeneous()).hnormalized() - x1[i]).squaredNorm();
    for (const double e2 : {forward, backward}) {
      const double chi2 = e2 * inv_sigma2;
      if (chi2 < kChi2TwoDof) score += kChi2TwoDof - chi2;  // NaN scores nothing
    }
  }
  return score;
}

double EssentialScore(const Eigen::Matrix3d& E, std::span<const Eigen::Vector2d> x1,
                      std::span<const Eigen::Vector2d> x2, double inv_sigma2) {
  double score = 0.0;
  for (size_t i = 0; i < x1.size(); ++i) {
    const Eigen::Vector3d a = x1[i].homogeneous(), b = x2[i].homogeneous();
    const Eigen::Vector3d l2 = E * a, l1 = E.transpose() * b;
    const double r = b.dot(l2);
    for (const double e2 :
         {r * r / l2.head<2>().squaredNorm(), r * r / l1.head<2>().squaredNorm()}) {
      const double chi2 = e2 * inv_sigma2;
      if (chi2 < kChi2OneDof) score += kChi2TwoDof - chi2;
    }
  }
  return score;
}

struct Hypothesis {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();  // unit, or zero for a pure rotation
  int num_good = 0;
  int num_behind = 0;
  std::vector<char> good;
  std::vector<Eigen::Vector3d> points_1;
  std::vector<double> parallax_deg;  // of the good points
};

// Triangulates the inliers under one motion and sorts them into good, behind and neither.
void CheckMotion(std::span<const Eigen::Vector2d> x1, std::span<const Eigen::Vector2d> x2,
                 std::span<const char> inliers, const TwoViewOptions& options, Hypothesis* h) {
  const size_t n = x1.size();
  h->good.assign(n, 0);
  h->points_1.assign(n, Eigen::Vector3d::Zero());
  h->parallax_deg.clear();
  h->num_good = h->num_behind = 0;
  if (h->t.norm() == 0.0) return;  // no baseline: nothing can be triangulated
  const Eigen::Vector3d center2_1 = -h->R.transpose() * h->t;
  const double max_error2 = std::pow(2.0 * options.max_error_px / options.focal_px, 2);
  for (size_t i = 0; i < n; ++i) {
    if (!inliers[i]) continue;
    internal::TwoViewPoint p;
    if (!internal::TriangulateMidpoint(h->R, h->t, x1[i], x2[i], &p)) continue;
    const double parallax = internal::ParallaxDeg(p.X_1, center2_1);
    if (p.depth_1 <= 0.0 || p.depth_2 <= 0.0) {
      if (parallax >= options.min_point_parallax_deg) ++h->num_behind;
      continue;
    }
    const Eigen::Vector3d X_2 = h->R * p.X_1 + h->t;
    if (p.X_1.z() <= 0.0 || X_2.z() <= 0.0) continue;
    if ((p.X_1.hnormalized() - x1[i]).squaredNorm() > max_error2 ||
        (X_2.hnormalized() - x2[i]).squaredNorm() > max_error2) {
      continue;
    }
    h->good[i] = 1;
    h->points_1[i] = p.X_1;
    h->parallax_deg.push_back(parallax);
    ++h->num_good;
  }
}

std::vector<Hypothesis> EssentialHypotheses(const Eigen::Matrix3d& E) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  if (U.determinant() < 0.0) U = -U;
  if (V.determinant() < 0.0) V = -V;
  Eigen::Matrix3d W;
  W << 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  std::vector<Hypothesis> out;
  for (const Eigen::Matrix3d& R : {Eigen::Matrix3d(U * W * V.transpose()),
                                   Eigen::Matrix3d(U * W.transpose() * V.transpose())}) {
    for (const double sign : {1.0, -1.0}) {
      Hypothesis h;
      h.R = R;
      h.t = sign * U.col(2).normalized();
      out.push_back(std::move(h));
    }
  }
  return out;
}

std::vector<Hypothesis> HomographyHypotheses(const Eigen::Matrix3d& H,
                                             std::span<const Eigen::Vector2d> x1,
                                             std::span<const char> inliers) {
  std::vector<Eigen::Vector2d> in1;
  for (size_t i = 0; i < x1.size(); ++i) {
    if (inliers[i]) in1.push_back(x1[i]);
  }
  std::vector<Hypothesis> out;
  for (const HomographyMotion& m : DecomposeHomography(H, in1)) {
    Hypothesis h;
    h.R = m.T_2_1.rotation().matrix();
    const double norm = m.T_2_1.translation().norm();
    // t/d below 1e-6 is a rotation to double precision: the views have no baseline.
    if (norm > 1e-6) h.t = m.T_2_1.translation() / norm;
    out.push_back(std::move(h));
  }
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

}  // namespace

std::string_view ToString(TwoViewFailure failure) {
  switch (failure) {
    case TwoViewFailure::kNone:
      return "none";
    case TwoViewFailure::kInvalidInput:
      return "invalid input";
    case TwoViewFailure::kTooFewCorrespondences:
      return "too few correspondences";
    case TwoViewFailure::kTooFewInliers:
      return "too few inliers";
    case TwoViewFailure::kTooLittleParallax:
      return "too little parallax";
    case TwoViewFailure::kAmbiguous:
      return "ambiguous";
    case TwoViewFailure::kPointsBehind:
      return "points behind";
  }
  return "unknown";
}

void TwoViewOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(focal_px, 0.0);
  MAVIS_CHECK_OPTION_GT(max_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(min_inliers, 8);
  MAVIS_CHECK_OPTION_GE(min_parallax_deg, 0.0);
  MAVIS_CHECK_OPTION_GE(min_point_parallax_deg, 0.0);
  MAVIS_CHECK_OPTION_GE(max_behind_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(max_behind_ratio, 1.0);
  MAVIS_CHECK_OPTION_GT(homography_ratio, 0.0);
  MAVIS_CHECK_OPTION_LT(homography_ratio, 1.0);
  MAVIS_CHECK_OPTION_GT(max_ambiguity, 0.0);
  MAVIS_CHECK_OPTION_LE(max_ambiguity, 1.0);
  ransac.Check();
}

TwoViewResult EstimateTwoViewGeometry(std::span<const Eigen::Vector2d> x1,
                                      std::span<const Eigen::Vector2d> x2,
                                      const TwoViewOptions& options) {
  options.Check();
  MAVIS_CHECK(x1.size() == x2.size(), "{} vs {} points", x1.size(), x2.size());
  const int n = static_cast<int>(x1.size());
  TwoViewResult result;
  result.inlier_mask.assign(x1.size(), 0);
  result.points_1.assign(x1.size(), Eigen::Vector3d::Zero());
  result.triangulated_mask.assign(x1.size(), 0);
  auto fail = [&](TwoViewFailure failure, std::string message) {
    result.success = false;
    result.failure = failure;
    result.message = std::move(message);
    return result;
  };
  if (n < options.min_inliers) {
    return fail(TwoViewFailure::kTooFewCorrespondences,
                fmt::format("{} correspondences, need {}", n, options.min_inliers));
  }
  for (int i = 0; i < n; ++i) {
    if (!x1[i].allFinite() || !x2[i].allFinite()) {
      return fail(TwoViewFailure::kInvalidInput, fmt::format("correspondence {} is not finite", i));
    }
  }

  const HomographyResult homography =
      HomographyEstimator({.inlier_threshold = options.max_error_px / options.focal_px,
                           .confidence = options.ransac.confidence,
                           .min_iterations = std::max(1, options.ransac.min_iterations),
                           .max_iterations = options.ransac.max_iterations,
                           .seed = options.ransac.seed})
          .Estimate(x1, x2);
  const EssentialResult essential = EstimateEssential(x1, x2,
                                                      {.max_error_px = options.max_error_px,
                                                       .focal_px = options.focal_px,
                                                       .ransac = options.ransac});
  if (!homography.success && !essential.success) {
    return fail(TwoViewFailure::kTooFewInliers,
                fmt::format("no model: homography: {}; essential: {}", homography.message,
                            essential.message));
  }
  const double inv_sigma2 = std::pow(options.focal_px / kScoreSigmaPx, 2);
  const double score_h =
      homography.success ? HomographyScore(homography.H, x1, x2, inv_sigma2) : 0.0;
  const double score_e =
      essential.success ? EssentialScore(essential.model, x1, x2, inv_sigma2) : 0.0;
  result.homography_ratio = score_h + score_e > 0.0 ? score_h / (score_h + score_e) : 0.0;
  const bool use_h = homography.success &&
                     (!essential.success || result.homography_ratio > options.homography_ratio);
  result.model = use_h ? TwoViewModel::kHomography : TwoViewModel::kEssential;
  result.inlier_mask = use_h ? homography.inlier_mask : essential.inlier_mask;
  const int num_inliers = use_h ? homography.num_inliers : essential.num_inliers;
  const char* model_name = use_h ? "homography" : "essential";
  if (num_inliers < options.min_inliers) {
    return fail(TwoViewFailure::kTooFewInliers,
                fmt::format("{} (R_H {:.2f}) has {} inliers of {}, need {}", model_name,
                            result.homography_ratio, num_inliers, n, options.min_inliers));
  }

  std::vector<Hypothesis> hypotheses =
      use_h ? HomographyHypotheses(homography.H, x1, result.inlier_mask)
            : EssentialHypotheses(essential.model);
  if (hypotheses.empty()) {
    return fail(TwoViewFailure::kPointsBehind,
                fmt::format("no decomposition of the {} puts the inliers in front", model_name));
  }
  for (Hypothesis& h : hypotheses) CheckMotion(x1, x2, result.inlier_mask, options, &h);
  std::sort(hypotheses.begin(), hypotheses.end(),
            [](const Hypothesis& a, const Hypothesis& b) { return a.num_good > b.num_good; });
  const Hypothesis& best = hypotheses.front();
  result.T_2_1 = SE3d(SO3d::FromMatrix(best.R), best.t);
  result.median_parallax_deg = Median(best.parallax_deg);

  if (best.t.norm() == 0.0) {
    return fail(TwoViewFailure::kTooLittleParallax,
                fmt::format("{} of a pure rotation: no baseline, parallax 0 deg < {}", model_name,
                            options.min_parallax_deg));
  }
  const double behind_ratio = static_cast<double>(best.num_behind) / num_inliers;
  if (behind_ratio > options.max_behind_ratio) {
    return fail(TwoViewFailure::kPointsBehind,
                fmt::format("{}: {} of {} inliers ({:.0f} %) behind a camera, at most {:.0f} %",
                            model_name, best.num_behind, num_inliers, 100.0 * behind_ratio,
                            100.0 * options.max_behind_ratio));
  }
  if (result.median_parallax_deg < options.min_parallax_deg) {
    return fail(TwoViewFailure::kTooLittleParallax,
                fmt::format("{}: median parallax {:.3g} deg < {} over {} good points", model_name,
                            result.median_parallax_deg, options.min_parallax_deg, best.num_good));
  }
  if (hypotheses.size() > 1 && hypotheses[1].num_good > options.max_ambiguity * best.num_good) {
    return fail(TwoViewFailure::kAmbiguous,
                fmt::format("{}: two decompositions keep {} and {} of {} inliers in front "
                            "(ratio {:.2f} > {})",
                            model_name, best.num_good, hypotheses[1].num_good, num_inliers,
                            static_cast<double>(hypotheses[1].num_good) / best.num_good,
                            options.max_ambiguity));
  }
  for (int i = 0; i < n; ++i) {
    if (!best.good[i]) continue;
    const Eigen::Vector3d center2_1 = -best.R.transpose() * best.t;
    if (internal::ParallaxDeg(best.points_1[i], center2_1) < options.min_point_parallax_deg) {
      continue;
    }
    result.points_1[i] = best.points_1[i];
    result.triangulated_mask[i] = 1;
    ++result.num_triangulated;
  }
  if (result.num_triangulated < options.min_inliers) {
    return fail(
        TwoViewFailure::kTooFewInliers,
        fmt::format("{}: {} points triangulated with parallax >= {} deg, need {}", model_name,
                    result.num_triangulated, options.min_point_parallax_deg, options.min_inliers));
  }
  result.success = true;
  result.failure = TwoViewFailure::kNone;
  return result;
}

}  // namespace mavis
