#include "mavis/recon/internal/model_merge.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include <fmt/format.h>

#include <Eigen/Dense>
#include "mavis/geometry/triangulation.h"

namespace mavis::recon::internal {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

double AngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(0.5 * ((a.transpose() * b).trace() - 1.0), -1.0, 1.0);
  return std::acos(c) * kRadToDeg;
}

Eigen::Matrix3d ProjectToRotation(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

Eigen::Vector3d Center(const SE3d& T_cam_world) { return T_cam_world.inverse().translation(); }

// One constraint: scale * R * c2 + t = c1 (+ lambda * ray when ray is set).
struct Constraint {
  Eigen::Matrix3d R;  // candidate rotation world2 -> world1
  Eigen::Vector3d c1, c2;
  Eigen::Vector3d ray = Eigen::Vector3d::Zero();
  bool seam = false;
};

// Candidate scales of model 2 in model 1 from the depths, in the common images, of the points
// both models place there: the same track, or the nearest observation of the other model within
// kNeighborPx (a surface has a similar depth there). Coarse: features seen from the two sides
// of a weak link lie on different parts of the surface. Empty when no ratio exists.
constexpr double kNeighborPx = 25.0;
constexpr int kMinScaleTracks = 3;

std::vector<double> DepthRatios(const SfmProblem& problem, const SfmMapper& first,
                                const SfmMapper& second) {
  std::vector<double> ratios;
  for (int i = 0; i < first.num_images(); ++i) {
    if (!first.registered(i) || !second.registered(i)) continue;
    const std::vector<Eigen::Vector2d>& uv = problem.images[i].uv_px;
    const auto in1 = first.ObservedPoints(i);
    const auto in2 = second.ObservedPoints(i);
    for (const auto& [f2, X2] : in2) {
      const double z2 = (second.T_cam_world(i) * X2).z();
      if (z2 <= 0.0) continue;
      double best = kNeighborPx;
      double z1 = 0.0;
      for (const auto& [f1, X1] : in1) {
        const double d = f1 == f2 ? 0.0 : (uv[f1] - uv[f2]).norm();
        if (d < best || (d == 0.0 && z1 == 0.0)) {
          best = d;
          z1 = (first.T_cam_world(i) * X1).z();
        }
      }
      if (z1 > 0.0) ratios.push_back(z1 / z2);
    }
  }
  return ratios;
}

SE3d MapPose(const SE3d& T2, const ModelSim3& sim3) {
  // p_cam = s (R_2 x_2 + t_2) with x_2 = R^T (x_1 - t) / s.
  const Eigen::Matrix3d R_new = T2.rotation().matrix() * sim3.R.transpose();
  const Eigen::Vector3d t_new = sim3.scale * T2.translation() - R_new * sim3.t;
  return SE3d(Eigen::Quaterniond(R_new).normalized(), t_new);
}

// Tracks seen by an image of each model only that, with model 2 mapped by the similarity,
// triangulate within the reprojection bound in every registered view: the scale check.
int NumConsistentCrossTracks(const SfmMapper& first, const SfmMapper& second, const ModelSim3& sim3,
                             const SfmOptions& options, double mean_focal) {
  TriangulationOptions to;
  to.focal_px = mean_focal;
  to.min_angle_deg = options.min_triangulation_angle_deg;
  to.max_error_px = options.max_reprojection_error_px;
  int consistent = 0;
  for (const auto& track : first.tracks().tracks) {
    bool in_first = false, in_second = false;
    std::vector<SE3d> poses;
    std::vector<Eigen::Vector2d> x;
    for (const TrackObservation& o : track) {
      if (first.registered(o.image)) {
        in_first = in_first || !second.registered(o.image);
        poses.push_back(first.T_cam_world(o.image));
      } else if (second.registered(o.image)) {
        in_second = true;
        poses.push_back(MapPose(second.T_cam_world(o.image), sim3));
      } else {
        continue;
      }
      x.push_back(first.normalized(o.image)[o.feature]);
    }
    if (in_first && in_second && TriangulatePoint(poses, x, to).ok()) ++consistent;
  }
  return consistent;
}

}  // namespace

ModelMergeEstimate EstimateModelMerge(const SfmProblem& problem, const SfmMapper& first,
                                      const SfmMapper& second, const SfmOptions& options) {
  const double max_rotation_spread_deg = options.merge_max_rotation_spread_deg;
  ModelMergeEstimate estimate;
  std::vector<Constraint> constraints;
  for (int i = 0; i < first.num_images(); ++i) {
    if (!first.registered(i) || !second.registered(i)) continue;
    Constraint c;
    c.R = first.T_cam_world(i).rotation().matrix().transpose() *
          second.T_cam_world(i).rotation().matrix();
    c.c1 = Center(first.T_cam_world(i));
    c.c2 = Center(second.T_cam_world(i));
    constraints.push_back(c);
  }
  for (int p = 0; p < static_cast<int>(problem.pairs.size()); ++p) {
    const ImagePairMatches& pair = problem.pairs[p];
    if (!pair.verified) continue;
    const auto only_first = [&](int i) { return first.registered(i) && !second.registered(i); };
    const auto only_second = [&](int i) { return second.registered(i) && !first.registered(i); };
    int a = -1, b = -1;
    if (only_first(pair.image1) && only_second(pair.image2)) {
      a = pair.image1;
      b = pair.image2;
    } else if (only_first(pair.image2) && only_second(pair.image1)) {
      a = pair.image2;
      b = pair.image1;
    } else {
      continue;
    }
    const std::optional<SE3d> T_b_a = first.RelativePose(p, a);
    if (!T_b_a) continue;
    const SE3d& T_a_w1 = first.T_cam_world(a);
    Constraint c;
    const Eigen::Matrix3d R_b_w1 = T_b_a->rotation().matrix() * T_a_w1.rotation().matrix();
    c.R = R_b_w1.transpose() * second.T_cam_world(b).rotation().matrix();
    c.c1 = Center(T_a_w1);
    c.c2 = Center(second.T_cam_world(b));
    // Centre of b in a's frame is -R_ba^T t_ba; in world 1 rotate by R_a_w1^T.
    c.ray = T_a_w1.rotation().matrix().transpose() *
            (-(T_b_a->rotation().matrix().transpose() * T_b_a->translation()));
    c.seam = true;
    constraints.push_back(c);
  }
  if (constraints.empty()) {
    estimate.message = "no common image or seam pair between the models";
    return estimate;
  }
  // The rotation most candidates agree with; the others are dropped.
  std::vector<int> best_support;
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    std::vector<int> support;
    for (std::size_t j = 0; j < constraints.size(); ++j) {
      if (AngleDeg(constraints[k].R, constraints[j].R) < max_rotation_spread_deg) {
        support.push_back(static_cast<int>(j));
      }
    }
    if (support.size() > best_support.size()) best_support = std::move(support);
  }
  const bool single_common = constraints.size() == 1 && !constraints[0].seam;
  if (best_support.size() < 2 && !single_common) {
    estimate.message = fmt::format(
        "the {} links between the models disagree on the rotation (no two within {} deg)",
        constraints.size(), max_rotation_spread_deg);
    return estimate;
  }
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const int k : best_support) sum += constraints[k].R;
  const Eigen::Matrix3d R = ProjectToRotation(sum);
  // Unknowns: scale, t (3), one baseline length per seam.
  int num_seams = 0;
  for (const int k : best_support) num_seams += constraints[k].seam ? 1 : 0;
  const int m = static_cast<int>(best_support.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * m, 4 + num_seams);
  Eigen::VectorXd y(3 * m);
  int seam = 0;
  for (int r = 0; r < m; ++r) {
    const Constraint& c = constraints[best_support[r]];
    A.block<3, 1>(3 * r, 0) = R * c.c2;
    A.block<3, 3>(3 * r, 1) = Eigen::Matrix3d::Identity();
    if (c.seam) A.block<3, 1>(3 * r, 4 + seam++) = -c.ray;
    y.segment<3>(3 * r) = c.c1;
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  bool depth_scale = false;
  if (qr.rank() < A.cols()) {
    // One common image (or collinear links) leaves the scale free. Candidates: the depth ratios
    // in the common images and a sweep around their median; the one under which the most tracks
    // across the models triangulate consistently wins.
    std::vector<double> candidates = DepthRatios(problem, first, second);
    if (!candidates.empty()) {
      std::vector<double> sorted = candidates;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      const double median = sorted[sorted.size() / 2];
      for (int k = -40; k <= 40; ++k) candidates.push_back(median * std::exp(0.03 * k));
    }
    double mean_focal = 0.0;
    for (int i = 0; i < first.num_images(); ++i) mean_focal += first.focal(i) / first.num_images();
    const double weight = 1e3 * std::max(1.0, A.norm());
    Eigen::MatrixXd A_s(A.rows() + 1, A.cols());
    A_s << A, Eigen::RowVectorXd::Zero(A.cols());
    A_s(A.rows(), 0) = weight;
    Eigen::VectorXd y_s(y.size() + 1);
    y_s << y, 0.0;
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr_s(A_s);
    int best_count = 0;
    double best_scale = 0.0;
    for (const double scale : candidates) {
      if (qr_s.rank() < A_s.cols()) break;
      y_s(y.size()) = weight * scale;
      const Eigen::VectorXd xs = qr_s.solve(y_s);
      ModelSim3 sim3;
      sim3.scale = scale;
      sim3.R = R;
      sim3.t = xs.segment<3>(1);
      const int count = NumConsistentCrossTracks(first, second, sim3, options, mean_focal);
      if (count > best_count) {
        best_count = count;
        best_scale = scale;
      }
    }
    if (best_count >= kMinScaleTracks) {
      y_s(y.size()) = weight * best_scale;
      A = A_s;
      y = y_s;
      qr.compute(A);
      depth_scale = true;
      estimate.num_scale_tracks = best_count;
    }
  }
  if (qr.rank() < A.cols()) {
    estimate.message = fmt::format(
        "the {} agreeing links ({} seam pairs) do not fix the similarity (rank {} < {})", m,
        num_seams, qr.rank(), A.cols());
    return estimate;
  }
  const Eigen::VectorXd x = qr.solve(y);
  if (x(0) <= 0.0 || (num_seams > 0 && x.tail(num_seams).minCoeff() <= 0.0)) {
    estimate.message = "the links give a negative scale or baseline";
    return estimate;
  }
  estimate.success = true;
  estimate.num_common_images = m - num_seams;
  estimate.num_seam_pairs = num_seams;
  estimate.sim3_1_2.scale = x(0);
  estimate.sim3_1_2.R = R;
  estimate.sim3_1_2.t = x.segment<3>(1);
  estimate.message = fmt::format(
      "similarity from {} common images and {} seam pairs, scale {:.3g}{}",
      estimate.num_common_images, num_seams, x(0),
      depth_scale
          ? fmt::format(" (checked by {} tracks across the models)", estimate.num_scale_tracks)
          : std::string());
  return estimate;
}

std::vector<int> MergeModelPoses(SfmMapper& first, const SfmMapper& second, const ModelSim3& sim3) {
  std::vector<int> added;
  for (int i = 0; i < first.num_images(); ++i) {
    if (first.registered(i) || !second.registered(i)) continue;
    first.SetPose(i, MapPose(second.T_cam_world(i), sim3), false);
    added.push_back(i);
  }
  return added;
}

}  // namespace mavis::recon::internal
