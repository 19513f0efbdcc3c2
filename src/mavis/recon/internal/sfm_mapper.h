#pragma once

// The state of an incremental reconstruction and the operations the SfM drivers compose
// (incremental_sfm.cc): registration, triangulation, bundle adjustment, filtering. Private to
// recon.

#include <optional>
#include <vector>

#include "mavis/geometry/bundle_adjustment.h"
#include "mavis/geometry/pnp.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/sparse_model.h"
#include "mavis/recon/incremental_sfm.h"
#include "mavis/recon/track_builder.h"

namespace mavis::recon::internal {

class SfmMapper {
 public:
  SfmMapper(const SfmProblem& problem, const SfmOptions& options);

  int num_images() const { return static_cast<int>(problem_.images.size()); }
  int num_registered() const;
  int num_points() const;
  bool registered(int image) const { return registered_[image]; }
  const FeatureTracks& tracks() const { return tracks_; }
  const std::vector<Eigen::Vector2d>& normalized(int image) const { return x_[image]; }
  double focal(int image) const { return focal_[image]; }
  const SE3d& T_cam_world(int image) const { return T_cam_world_[image]; }
  // The image's active observations of triangulated points: (feature, point in the world).
  std::vector<std::pair<int, Eigen::Vector3d>> ObservedPoints(int image) const;

  // Sets an image's pose as registered (initialisation, known poses).
  void SetPose(int image, const SE3d& T_cam_world, bool has_prior);
  // Triangulated tracks the image sees (next-best-view score).
  int NumVisiblePoints(int image) const;
  // PnP on the image's triangulated tracks; registers it on success.
  PnpResult Register(int image);
  // Registration of an image that sees too few triangulated points for PnP (rings with wide
  // angles between views, where most tracks span two views): the two-view geometry with its
  // best-matched registered neighbour gives the rotation and the baseline direction, the model
  // points it sees give the baseline length. Succeeds when at least min_points of them then
  // reproject within pnp_max_error_px; the result's inliers count those points.
  PnpResult RegisterFromNeighbor(int image, int min_points);
  // Whether every image carries one descriptor per keypoint (SfmImage::descriptors).
  bool has_descriptors() const { return has_descriptors_; }
  // Registration by 2D-3D matching of the image's descriptors against the model's points
  // (SfmOptions::active_search), then the search by projection; registers it and attaches the
  // matched features to the points' tracks on success.
  PnpResult RegisterByActiveSearch(int image);
  // Search by projection for a registered image (SfmOptions::projection_search): attaches its
  // features to the tracks of the model points they match. Returns the observations added.
  int ExtendByProjection(int image);
  // Relative pose T_2_1 (|t| = 1) of verified pair `pair` from its two-view geometry, camera 1
  // being `first` (one of the pair's images); nullopt when the geometry fails.
  std::optional<SE3d> RelativePose(int pair, int first) const;
  // PnP for a registered image with a prior (known-pose mode) whose prior is too far off for its
  // observations to agree with the points: replaces the pose (the prior stays) and activates
  // the inliers. Returns the PnP result.
  PnpResult RelocalizeImage(int image);
  int NumActiveObservations(int image) const;
  // Triangulates the tracks of the image that have none yet, and extends triangulated tracks to
  // its observations that agree with the point. Returns the new points.
  int TriangulateImage(int image);
  // Every track without a point that has >= 2 registered views, and inactive observations of
  // triangulated tracks that now agree (track completion). Returns the new points.
  int Retriangulate();
  // Local (free_images not empty) or global bundle adjustment.
  BundleReport Adjust(const std::vector<int>& free_images, int max_iterations);
  // The images sharing the most points with `image`, best first, at most n.
  std::vector<int> CovisibleImages(int image, int n) const;
  // Deactivates observations above the reprojection bound and deletes points with fewer than
  // two active observations or a too small triangulation angle. Returns the points deleted.
  int FilterPoints();

  double MeanReprojectionErrorPx() const;
  SparseModel ToModel() const;

 private:
  double ErrorPx(int image, int feature, const Eigen::Vector3d& point) const;
  // (feature, track) correspondences of an image with the model's points.
  using Correspondences = std::vector<std::pair<int, int>>;
  // Nearest model point of each feature by descriptor, with the ratio test against the second
  // nearest point; one feature per point (the closest).
  Correspondences MatchToModel(int image) const;
  // Features around the projections of the model points under T_cam_world whose descriptor
  // matches the point (SfmOptions::projection_search_*); skips the points in `skip_tracks`.
  Correspondences SearchByProjection(int image, const SE3d& T_cam_world,
                                     const std::vector<char>& skip_tracks) const;
  // Smallest descriptor distance between a feature and a track's active observations.
  double DescriptorDistance(int image, int feature, int track) const;
  // Makes (image, feature) an active observation of track: the feature's own track, or it joins
  // the track when it has none and the track has no observation in the image yet.
  bool Attach(int image, int feature, int track);
  // Makes the image's observations of triangulated points that agree with its pose active.
  void ActivateAgreeingObservations(int image, const std::vector<int>& features);
  bool TriangulateTrack(int track);
  double MaxAngleDeg(int track) const;

  const SfmProblem& problem_;
  SfmOptions options_;
  FeatureTracks tracks_;
  std::vector<std::vector<Eigen::Vector2d>> x_;  // normalised keypoints
  std::vector<double> focal_;                    // mean focal of each image's camera
  bool has_descriptors_ = false;
  double mean_focal_ = 1.0;
  std::vector<char> registered_;
  std::vector<char> has_prior_;
  std::vector<SE3d> T_cam_world_;
  std::vector<SE3d> prior_;
  std::optional<int> gauge_image_;  // fixed in global BA without priors
  // Per track: its point (when has_point_) and which observations support it.
  std::vector<char> has_point_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<std::vector<char>> active_;
};

}  // namespace mavis::recon::internal
