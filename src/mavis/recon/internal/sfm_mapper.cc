#include "mavis/recon/internal/sfm_mapper.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "mavis/base/errors.h"
#include "mavis/geometry/triangulation.h"
#include "mavis/geometry/two_view_geometry.h"

namespace mavis::recon::internal {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

}  // namespace

SfmMapper::SfmMapper(const SfmProblem& problem, const SfmOptions& options)
    : problem_(problem), options_(options), tracks_(BuildTracks(problem)) {
  const int n = num_images();
  x_.resize(n);
  focal_.resize(n);
  double focal_sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const SparseCamera& camera = problem.cameras[problem.images[i].camera_index];
    x_[i] = NormalizePoints(camera, problem.images[i].uv_px);
    focal_[i] = 0.5 * (camera.fx + camera.fy);
    focal_sum += focal_[i];
  }
  mean_focal_ = n > 0 ? focal_sum / n : 1.0;
  has_descriptors_ = n > 0;
  for (const SfmImage& image : problem.images) {
    has_descriptors_ = has_descriptors_ && !image.descriptors.empty() &&
                       image.descriptors.rows == static_cast<int>(image.uv_px.size());
  }
  registered_.assign(n, 0);
  has_prior_.assign(n, 0);
  T_cam_world_.resize(n);
  prior_.resize(n);
  const std::size_t num_tracks = tracks_.tracks.size();
  has_point_.assign(num_tracks, 0);
  points_.assign(num_tracks, Eigen::Vector3d::Zero());
  active_.resize(num_tracks);
  for (std::size_t t = 0; t < num_tracks; ++t) active_[t].assign(tracks_.tracks[t].size(), 0);
}

int SfmMapper::num_registered() const {
  return static_cast<int>(std::count(registered_.begin(), registered_.end(), 1));
}

int SfmMapper::num_points() const {
  return static_cast<int>(std::count(has_point_.begin(), has_point_.end(), 1));
}

void SfmMapper::SetPose(int image, const SE3d& T_cam_world, bool has_prior) {
  registered_[image] = 1;
  T_cam_world_[image] = T_cam_world;
  if (has_prior) {
    has_prior_[image] = 1;
    prior_[image] = T_cam_world;
  } else if (!gauge_image_) {
    gauge_image_ = image;
  }
}

double SfmMapper::ErrorPx(int image, int feature, const Eigen::Vector3d& point) const {
  const Eigen::Vector3d p_cam = T_cam_world_[image] * point;
  if (p_cam.z() <= 1e-9) return std::numeric_limits<double>::infinity();
  const SparseCamera& camera = problem_.cameras[problem_.images[image].camera_index];
  return (ProjectToPixels(camera, p_cam) - problem_.images[image].uv_px[feature]).norm();
}

int SfmMapper::NumVisiblePoints(int image) const {
  int count = 0;
  for (const int t : tracks_.track_of_feature[image]) {
    if (t >= 0 && has_point_[t]) ++count;
  }
  return count;
}

PnpResult SfmMapper::Register(int image) {
  std::vector<Eigen::Vector2d> x;
  std::vector<Eigen::Vector3d> X;
  std::vector<int> features;
  const std::vector<int>& track_of = tracks_.track_of_feature[image];
  for (int f = 0; f < static_cast<int>(track_of.size()); ++f) {
    const int t = track_of[f];
    if (t < 0 || !has_point_[t]) continue;
    x.push_back(x_[image][f]);
    X.push_back(points_[t]);
    features.push_back(f);
  }
  PnpOptions po;
  po.focal_px = focal_[image];
  po.max_error_px = options_.pnp_max_error_px;
  po.min_inliers = options_.min_pnp_inliers;
  po.ransac.max_iterations = 5000;
  po.ransac.min_iterations = 100;
  po.ransac.seed = options_.seed + 31u * static_cast<std::uint64_t>(image);
  if (static_cast<int>(x.size()) < std::max(4, options_.min_pnp_inliers)) {
    PnpResult result;
    result.message = fmt::format("{} 2D-3D correspondences < {}", x.size(),
                                 std::max(4, options_.min_pnp_inliers));
    return result;
  }
  PnpResult result = EstimatePnp(x, X, po);
  if (!result.success) return result;
  if (result.num_inliers < options_.min_pnp_inliers) {
    result.success = false;
    result.message =
        fmt::format("{} PnP inliers < {}", result.num_inliers, options_.min_pnp_inliers);
    return result;
  }
  if (registered_[image]) {
    T_cam_world_[image] = result.T_cam_world;
  } else {
    SetPose(image, result.T_cam_world, false);
  }
  for (std::size_t k = 0; k < features.size(); ++k) {
    if (!result.inlier_mask[k]) continue;
    const int t = track_of[features[k]];
    const auto& track = tracks_.tracks[t];
    for (std::size_t e = 0; e < track.size(); ++e) {
      if (track[e].image == image) active_[t][e] = 1;
    }
  }
  return result;
}

void SfmMapper::ActivateAgreeingObservations(int image, const std::vector<int>& features) {
  const std::vector<int>& track_of = tracks_.track_of_feature[image];
  for (const int f : features) {
    const int t = track_of[f];
    const auto& track = tracks_.tracks[t];
    for (std::size_t e = 0; e < track.size(); ++e) {
      if (track[e].image == image) active_[t][e] = 1;
    }
  }
}

PnpResult SfmMapper::RegisterFromNeighbor(int image, int min_points) {
  PnpResult result;
  // The model points the image sees (features with a triangulated track).
  std::vector<int> features;
  const std::vector<int>& track_of = tracks_.track_of_feature[image];
  for (int f = 0; f < static_cast<int>(track_of.size()); ++f) {
    if (track_of[f] >= 0 && has_point_[track_of[f]]) features.push_back(f);
  }
  if (static_cast<int>(features.size()) < min_points) {
    result.message =
        fmt::format("{} model points for the two-view scale < {}", features.size(), min_points);
    return result;
  }
  // Verified pairs with a registered neighbour, most matches first.
  std::vector<int> pairs;
  for (int p = 0; p < static_cast<int>(problem_.pairs.size()); ++p) {
    const ImagePairMatches& pair = problem_.pairs[p];
    if (!pair.verified) continue;
    const int other = pair.image1 == image ? pair.image2 : pair.image2 == image ? pair.image1 : -1;
    if (other >= 0 && registered_[other]) pairs.push_back(p);
  }
  std::stable_sort(pairs.begin(), pairs.end(), [&](int a, int b) {
    return problem_.pairs[a].inliers.size() > problem_.pairs[b].inliers.size();
  });
  if (pairs.size() > 3) pairs.resize(3);
  result.message = "no registered neighbour with verified matches";
  std::vector<int> best_inliers;
  for (const int p : pairs) {
    const ImagePairMatches& pair = problem_.pairs[p];
    const bool image_first = pair.image1 == image;
    const int other = image_first ? pair.image2 : pair.image1;
    // Camera 1 is the registered neighbour, so T_2_1 = T_image_neighbour.
    std::vector<Eigen::Vector2d> x_other, x_image;
    for (const FeatureMatch& m : pair.inliers) {
      x_other.push_back(x_[other][image_first ? m.feature2 : m.feature1]);
      x_image.push_back(x_[image][image_first ? m.feature1 : m.feature2]);
    }
    TwoViewOptions to;
    to.focal_px = 0.5 * (focal_[image] + focal_[other]);
    to.max_error_px = options_.pnp_max_error_px;
    // The pair passed verification (>= 15 matches): two-view inliers as few as that suffice.
    to.min_inliers = std::min<int>(15, static_cast<int>(x_image.size()));
    to.min_parallax_deg = 1.0;
    to.min_point_parallax_deg = options_.min_triangulation_angle_deg;
    to.ransac.seed = options_.seed + 7919u * static_cast<std::uint64_t>(p + 1);
    to.ransac.max_iterations = 2000;
    if (x_image.size() < 8) continue;
    const TwoViewResult geometry = EstimateTwoViewGeometry(x_other, x_image, to);
    if (!geometry.success) {
      result.message = fmt::format("two-view geometry with image {}: {}", other, geometry.message);
      continue;
    }
    // T_image_world = [R R_o | R t_o + s t]: each point X gives x^ x (R X_o + s t) = 0, linear in
    // s. Every point proposes its s; the proposal most points agree with wins, refitted on them.
    const Eigen::Matrix3d R = geometry.T_2_1.rotation().matrix();
    const Eigen::Vector3d t = geometry.T_2_1.translation();
    const SE3d& T_other_world = T_cam_world_[other];
    std::vector<Eigen::Vector3d> a(features.size()), b(features.size());
    std::vector<double> proposals;
    for (std::size_t k = 0; k < features.size(); ++k) {
      const Eigen::Vector2d& x = x_[image][features[k]];
      const Eigen::Vector3d xh(x.x(), x.y(), 1.0);
      a[k] = xh.cross(t);
      b[k] = xh.cross(R * (T_other_world * points_[track_of[features[k]]]));
      const double aa = a[k].squaredNorm();
      if (aa > 1e-12) proposals.push_back(-a[k].dot(b[k]) / aa);
    }
    const auto pose_for = [&](double scale) {
      return SE3d(geometry.T_2_1.rotation(), scale * t) * T_other_world;
    };
    const auto inliers_for = [&](const SE3d& T) {
      std::vector<int> in;
      for (const int f : features) {
        const Eigen::Vector3d p_cam = T * points_[track_of[f]];
        if (p_cam.z() <= 1e-9) continue;
        const SparseCamera& camera = problem_.cameras[problem_.images[image].camera_index];
        if ((ProjectToPixels(camera, p_cam) - problem_.images[image].uv_px[f]).norm() <
            options_.pnp_max_error_px) {
          in.push_back(f);
        }
      }
      return in;
    };
    double best_scale = 0.0;
    std::vector<int> inliers;
    for (const double s : proposals) {
      if (s <= 0.0) continue;
      std::vector<int> in = inliers_for(pose_for(s));
      if (in.size() > inliers.size()) {
        inliers = std::move(in);
        best_scale = s;
      }
    }
    if (static_cast<int>(inliers.size()) < min_points) {
      result.message = fmt::format("two-view pose with image {}: {} of {} model points agree < {}",
                                   other, inliers.size(), features.size(), min_points);
      continue;
    }
    // Least-squares scale on the agreeing points.
    double num = 0.0, den = 0.0;
    for (std::size_t k = 0; k < features.size(); ++k) {
      if (!std::binary_search(inliers.begin(), inliers.end(), features[k])) continue;
      num -= a[k].dot(b[k]);
      den += a[k].squaredNorm();
    }
    if (den > 0.0 && num / den > 0.0) {
      std::vector<int> refined = inliers_for(pose_for(num / den));
      if (refined.size() >= inliers.size()) {
        best_scale = num / den;
        inliers = std::move(refined);
      }
    }
    if (inliers.size() <= best_inliers.size()) continue;
    best_inliers = inliers;
    result.success = true;
    result.T_cam_world = pose_for(best_scale);
    result.num_inliers = static_cast<int>(inliers.size());
    result.message = fmt::format("two-view pose with image {}, scale from {} of {} points", other,
                                 inliers.size(), features.size());
  }
  if (!result.success) return result;
  SetPose(image, result.T_cam_world, false);
  ActivateAgreeingObservations(image, best_inliers);
  return result;
}

std::optional<SE3d> SfmMapper::RelativePose(int pair_index, int first) const {
  const ImagePairMatches& pair = problem_.pairs[pair_index];
  const bool swap = pair.image1 != first;
  const int i1 = swap ? pair.image2 : pair.image1;
  const int i2 = swap ? pair.image1 : pair.image2;
  std::vector<Eigen::Vector2d> x1, x2;
  for (const FeatureMatch& m : pair.inliers) {
    x1.push_back(x_[i1][swap ? m.feature2 : m.feature1]);
    x2.push_back(x_[i2][swap ? m.feature1 : m.feature2]);
  }
  if (x1.size() < 8) return std::nullopt;
  TwoViewOptions to;
  to.focal_px = 0.5 * (focal_[i1] + focal_[i2]);
  to.max_error_px = options_.pnp_max_error_px;
  to.min_inliers = std::min<int>(15, static_cast<int>(x1.size()));
  to.min_parallax_deg = 1.0;
  to.min_point_parallax_deg = options_.min_triangulation_angle_deg;
  to.ransac.seed = options_.seed + 7919u * static_cast<std::uint64_t>(pair_index + 1);
  to.ransac.max_iterations = 2000;
  const TwoViewResult geometry = EstimateTwoViewGeometry(x1, x2, to);
  if (!geometry.success) return std::nullopt;
  return geometry.T_2_1;
}

PnpResult SfmMapper::RelocalizeImage(int image) {
  MAVIS_CHECK(registered_[image], "image {} is not registered", image);
  return Register(image);
}

std::vector<std::pair<int, Eigen::Vector3d>> SfmMapper::ObservedPoints(int image) const {
  std::vector<std::pair<int, Eigen::Vector3d>> observed;
  const std::vector<int>& track_of = tracks_.track_of_feature[image];
  for (int f = 0; f < static_cast<int>(track_of.size()); ++f) {
    const int t = track_of[f];
    if (t < 0 || !has_point_[t]) continue;
    const auto& obs = tracks_.tracks[t];
    for (std::size_t e = 0; e < obs.size(); ++e) {
      if (obs[e].image == image && active_[t][e]) observed.emplace_back(f, points_[t]);
    }
  }
  return observed;
}

int SfmMapper::NumActiveObservations(int image) const {
  int count = 0;
  const std::vector<int>& track_of = tracks_.track_of_feature[image];
  for (const int t : track_of) {
    if (t < 0 || !has_point_[t]) continue;
    const auto& obs = tracks_.tracks[t];
    for (std::size_t e = 0; e < obs.size(); ++e) {
      if (obs[e].image == image && active_[t][e]) ++count;
    }
  }
  return count;
}

double SfmMapper::MaxAngleDeg(int track) const {
  const auto& obs = tracks_.tracks[track];
  std::vector<Eigen::Vector3d> centers;
  for (std::size_t e = 0; e < obs.size(); ++e) {
    if (active_[track][e]) centers.push_back(T_cam_world_[obs[e].image].inverse().translation());
  }
  double best = 0.0;
  for (std::size_t a = 0; a < centers.size(); ++a) {
    for (std::size_t b = a + 1; b < centers.size(); ++b) {
      best = std::max(best, TriangulationAngleDeg(centers[a], centers[b], points_[track]));
    }
  }
  return best;
}

bool SfmMapper::TriangulateTrack(int track) {
  const auto& obs = tracks_.tracks[track];
  std::vector<int> elems;
  for (std::size_t e = 0; e < obs.size(); ++e) {
    if (registered_[obs[e].image]) elems.push_back(static_cast<int>(e));
  }
  if (elems.size() < 2) return false;
  TriangulationOptions to;
  to.focal_px = mean_focal_;
  to.min_angle_deg = options_.min_triangulation_angle_deg;
  to.max_error_px = options_.max_reprojection_error_px;
  const auto triangulate = [&](const std::vector<int>& subset) {
    std::vector<SE3d> poses;
    std::vector<Eigen::Vector2d> x;
    for (const int e : subset) {
      poses.push_back(T_cam_world_[obs[e].image]);
      x.push_back(x_[obs[e].image][obs[e].feature]);
    }
    return TriangulatePoint(poses, x, to);
  };
  TriangulatedPoint point = triangulate(elems);
  if (!point.ok() && elems.size() > 2) {
    // Some observation disagrees: take the two-view point that most observations agree with,
    // then refit on those.
    int best_support = 0;
    std::vector<int> best_subset;
    int tries = 0;
    for (std::size_t a = 0; a < elems.size() && tries < 15; ++a) {
      for (std::size_t b = a + 1; b < elems.size() && tries < 15; ++b, ++tries) {
        const TriangulatedPoint pair = triangulate({elems[a], elems[b]});
        if (!pair.ok()) continue;
        std::vector<int> support;
        for (const int e : elems) {
          if (ErrorPx(obs[e].image, obs[e].feature, pair.point_world) <
              options_.max_reprojection_error_px) {
            support.push_back(e);
          }
        }
        if (static_cast<int>(support.size()) > best_support) {
          best_support = static_cast<int>(support.size());
          best_subset = support;
        }
      }
    }
    if (best_support < 2) return false;
    point = triangulate(best_subset);
    elems = best_subset;
  }
  if (!point.ok()) return false;
  has_point_[track] = 1;
  points_[track] = point.point_world;
  std::fill(active_[track].begin(), active_[track].end(), 0);
  for (const int e : elems) {
    if (ErrorPx(obs[e].image, obs[e].feature, point.point_world) <
        options_.max_reprojection_error_px) {
      active_[track][e] = 1;
    }
  }
  if (std::count(active_[track].begin(), active_[track].end(), 1) < 2) {
    has_point_[track] = 0;
    return false;
  }
  return true;
}

int SfmMapper::TriangulateImage(int image) {
  int created = 0;
  for (int f = 0; f < static_cast<int>(tracks_.track_of_feature[image].size()); ++f) {
    const int t = tracks_.track_of_feature[image][f];
    if (t < 0) continue;
    if (has_point_[t]) {
      const auto& obs = tracks_.tracks[t];
      for (std::size_t e = 0; e < obs.size(); ++e) {
        if (obs[e].image == image && !active_[t][e] &&
            ErrorPx(image, f, points_[t]) < options_.max_reprojection_error_px) {
          active_[t][e] = 1;
        }
      }
    } else if (TriangulateTrack(t)) {
      ++created;
    }
  }
  return created;
}

int SfmMapper::Retriangulate() {
  int created = 0;
  for (int t = 0; t < static_cast<int>(tracks_.tracks.size()); ++t) {
    const auto& obs = tracks_.tracks[t];
    if (!has_point_[t]) {
      if (TriangulateTrack(t)) ++created;
      continue;
    }
    for (std::size_t e = 0; e < obs.size(); ++e) {
      if (!active_[t][e] && registered_[obs[e].image] &&
          ErrorPx(obs[e].image, obs[e].feature, points_[t]) < options_.max_reprojection_error_px) {
        active_[t][e] = 1;
      }
    }
  }
  return created;
}

std::vector<int> SfmMapper::CovisibleImages(int image, int n) const {
  std::vector<int> shared(num_images(), 0);
  for (const int t : tracks_.track_of_feature[image]) {
    if (t < 0 || !has_point_[t]) continue;
    const auto& obs = tracks_.tracks[t];
    for (std::size_t e = 0; e < obs.size(); ++e) {
      if (active_[t][e] && obs[e].image != image) ++shared[obs[e].image];
    }
  }
  std::vector<int> order;
  for (int i = 0; i < num_images(); ++i) {
    if (shared[i] > 0 && registered_[i]) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return shared[a] > shared[b]; });
  if (static_cast<int>(order.size()) > n) order.resize(n);
  return order;
}

BundleReport SfmMapper::Adjust(const std::vector<int>& free_images, int max_iterations) {
  const bool global = free_images.empty();
  std::vector<char> is_free(num_images(), 0);
  if (global) {
    for (int i = 0; i < num_images(); ++i) is_free[i] = registered_[i];
  } else {
    for (const int i : free_images) is_free[i] = 1;
  }
  // Points: all (global), or those the free images see (local).
  std::vector<int> track_ids;
  for (int t = 0; t < static_cast<int>(tracks_.tracks.size()); ++t) {
    if (!has_point_[t]) continue;
    bool take = global;
    if (!take) {
      const auto& obs = tracks_.tracks[t];
      for (std::size_t e = 0; e < obs.size() && !take; ++e) {
        take = active_[t][e] && is_free[obs[e].image];
      }
    }
    if (take) track_ids.push_back(t);
  }
  BundleProblem ba;
  std::map<int, int> pose_index;
  const auto pose_of = [&](int image) {
    const auto [it, inserted] =
        pose_index.try_emplace(image, static_cast<int>(ba.T_cam_world.size()));
    if (inserted) {
      ba.T_cam_world.push_back(T_cam_world_[image]);
      bool fixed = !is_free[image];
      if (global && gauge_image_ && *gauge_image_ == image) fixed = true;
      ba.pose_fixed.push_back(fixed ? 1 : 0);
      if (has_prior_[image] && !fixed) {
        PosePrior prior;
        prior.pose_index = it->second;
        prior.T_cam_world = prior_[image];
        prior.sigma_position_m = options_.prior_sigma_position_m;
        prior.sigma_rotation_rad = options_.prior_sigma_rotation_deg * kDegToRad;
        ba.pose_priors.push_back(prior);
      }
    }
    return it->second;
  };
  for (const int i : free_images) pose_of(i);
  for (const int t : track_ids) {
    const int point_index = static_cast<int>(ba.points_world.size());
    ba.points_world.push_back(points_[t]);
    const auto& obs = tracks_.tracks[t];
    for (std::size_t e = 0; e < obs.size(); ++e) {
      if (!active_[t][e]) continue;
      BundleObservation o;
      o.pose_index = pose_of(obs[e].image);
      o.point_index = point_index;
      o.x_normalized = x_[obs[e].image][obs[e].feature];
      o.sigma_px = mean_focal_ / focal_[obs[e].image];
      ba.observations.push_back(o);
    }
  }
  BundleOptions bo;
  bo.focal_px = mean_focal_;
  bo.huber_px = options_.huber_px;
  bo.max_iterations = max_iterations;
  bo.num_threads = options_.num_threads;
  // The gauge is held by the fixed first image (and the priors); the scale stays free, which
  // Levenberg-Marquardt's damping handles.
  bo.fix_gauge_if_free = false;
  if (ba.observations.empty()) {
    BundleReport empty;
    empty.message = "nothing to adjust";
    return empty;
  }
  BundleReport report = AdjustBundle(&ba, bo);
  for (const auto& [image, index] : pose_index) {
    if (!ba.pose_fixed[index]) T_cam_world_[image] = ba.T_cam_world[index];
  }
  for (std::size_t k = 0; k < track_ids.size(); ++k) points_[track_ids[k]] = ba.points_world[k];
  return report;
}

int SfmMapper::FilterPoints() {
  int deleted = 0;
  for (int t = 0; t < static_cast<int>(tracks_.tracks.size()); ++t) {
    if (!has_point_[t]) continue;
    const auto& obs = tracks_.tracks[t];
    int num_active = 0;
    for (std::size_t e = 0; e < obs.size(); ++e) {
      if (!active_[t][e]) continue;
      if (ErrorPx(obs[e].image, obs[e].feature, points_[t]) > options_.max_reprojection_error_px) {
        active_[t][e] = 0;
      } else {
        ++num_active;
      }
    }
    if (num_active < 2 || MaxAngleDeg(t) < options_.min_triangulation_angle_deg) {
      has_point_[t] = 0;
      std::fill(active_[t].begin(), active_[t].end(), 0);
      ++deleted;
    }
  }
  return deleted;
}

double SfmMapper::MeanReprojectionErrorPx() const {
  double sum = 0.0;
  std::int64_t count = 0;
  for (int t = 0; t < static_cast<int>(tracks_.tracks.size()); ++t) {
    if (!has_point_[t]) continue;
    const auto& obs = tracks_.tracks[t];
    for (std::size_t e = 0; e < obs.size(); ++e) {
      if (!active_[t][e]) continue;
      sum += ErrorPx(obs[e].image, obs[e].feature, points_[t]);
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.0;
}

SparseModel SfmMapper::ToModel() const {
  SparseModel model;
  for (std::size_t c = 0; c < problem_.cameras.size(); ++c) {
    SparseCamera camera = problem_.cameras[c];
    camera.id = static_cast<std::uint32_t>(c + 1);
    model.cameras.push_back(camera);
  }
  for (int i = 0; i < num_images(); ++i) {
    SparseImage image;
    image.id = static_cast<std::uint32_t>(i + 1);
    image.camera_id = static_cast<std::uint32_t>(problem_.images[i].camera_index + 1);
    image.name = problem_.images[i].name;
    image.registered = registered_[i];
    image.T_cam_world = T_cam_world_[i];
    image.observations.resize(problem_.images[i].uv_px.size());
    for (std::size_t f = 0; f < image.observations.size(); ++f) {
      image.observations[f].uv_px = problem_.images[i].uv_px[f];
    }
    model.images.push_back(std::move(image));
  }
  std::int64_t next_id = 1;
  for (int t = 0; t < static_cast<int>(tracks_.tracks.size()); ++t) {
    if (!has_point_[t]) continue;
    SparsePoint point;
    point.id = next_id++;
    point.point_world = points_[t];
    const auto& obs = tracks_.tracks[t];
    Eigen::Vector3d rgb = Eigen::Vector3d::Zero();
    double error_sum = 0.0;
    for (std::size_t e = 0; e < obs.size(); ++e) {
      if (!active_[t][e]) continue;
      point.track.push_back({static_cast<std::uint32_t>(obs[e].image + 1),
                             static_cast<std::uint32_t>(obs[e].feature)});
      model.images[obs[e].image].observations[obs[e].feature].point_id = point.id;
      error_sum += ErrorPx(obs[e].image, obs[e].feature, points_[t]);
      const auto& colors = problem_.images[obs[e].image].colors;
      if (!colors.empty()) rgb += colors[obs[e].feature].cast<double>();
    }
    const double n = static_cast<double>(point.track.size());
    point.error_px = error_sum / n;
    if (problem_.images[obs[0].image].colors.empty()) {
      point.rgb = {128, 128, 128};
    } else {
      point.rgb = (rgb / n).array().round().cast<std::uint8_t>();
    }
    model.points.push_back(std::move(point));
  }
  return model;
}

}  // namespace mavis::recon::internal
