#pragma once

// Initializer: picks the two keyframes the map starts from. Live frames with enough corners
// become candidate first keyframes (one every init_reference_interval frames, a few kept); every
// later frame is tested against the oldest candidate that still shares enough tracks with it,
// then the newer ones, with EstimateTwoViewGeometry (essential matrix or homography, whichever
// explains the tracks that span the pair). A pair is accepted only with enough inliers, enough
// parallax (a median of init_min_parallax_deg, or on forward motion a lower median with enough
// points triangulated at init_min_parallax_deg) and few points behind the cameras, and, with a
// metric hook, a metric translation that is long enough and points the same way. Until then each
// frame gets a reason with the numbers ("median parallax 0.6 deg < 2 deg", "only 40 tracks span
// the candidate pair, need 80").

#include <deque>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/base/timestamp.h"
#include "mavis/geometry/se3.h"
#include "mavis/slam/internal/track_set.h"
#include "mavis/slam/slam_options.h"
#include "mavis/slam/slam_system.h"

namespace mavis::slam::internal {

struct InitReference {
  Timestamp t_ns = 0;
  cv::Mat image;
  std::vector<Track> tracks;
  std::unordered_map<features::TrackId, int> index;
};

struct InitAttempt {
  bool success = false;
  std::string reason;  // why not (when !success)
  // On success: T_cur_ref with the map scale applied, and the points (in the reference camera
  // frame) of the tracks that span the pair.
  SE3d T_cur_ref;
  std::vector<features::TrackId> track_ids;
  std::vector<Eigen::Vector3d> points_ref;
  double scale = 1.0;  // metres per unit of the two-view baseline (1 without the metric hook)
  double median_parallax_deg = 0.0;
};

class Initializer {
 public:
  Initializer(const SlamOptions& options, double focal_px);

  InitAttempt Step(Timestamp t_ns, const cv::Mat& image, const std::vector<Track>& tracks,
                   const MetricMotionFn& metric);
  void Reset() {
    references_.clear();
    used_.reset();
  }
  bool has_reference() const { return !references_.empty(); }
  // The first keyframe of the last successful Step (nullptr before one).
  const InitReference* reference() const { return used_ ? &*used_ : nullptr; }

 private:
  void AddReference(Timestamp t_ns, const cv::Mat& image, const std::vector<Track>& tracks);
  InitAttempt TryPair(const InitReference& ref, Timestamp t_ns, const std::vector<Track>& tracks,
                      const MetricMotionFn& metric, bool* spans);

  SlamOptions options_;
  double focal_px_;
  std::deque<InitReference> references_;  // oldest first
  std::optional<InitReference> used_;
  int frames_since_reference_ = 0;
  int attempts_ = 0;
};

}  // namespace mavis::slam::internal
