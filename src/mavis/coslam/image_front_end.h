#pragma once

// The image front end of CoSlamSystem: per camera, persistent KLT tracks (features::
// FeatureTracker, Shi-Tomasi corners on a grid) and an ORB descriptor at every live track, which
// inter-camera mapping and camera registration match across cameras. CoSLAM uses 1000 KLT
// features for two cameras (thesis fork) and NCC patches; the descriptor is the mavis choice.

#include <vector>

#include <opencv2/core/mat.hpp>

#include "mavis/coslam/co_slam_frame.h"
#include "mavis/features/feature_tracker.h"
#include "mavis/features/orb.h"

namespace mavis::coslam {

struct ImageFrontEndOptions {
  features::FeatureTrackerOptions tracker = DefaultTracker();
  features::OrbOptions orb{};

  static features::FeatureTrackerOptions DefaultTracker();
  void Check() const;
};

class ImageFrontEnd {
 public:
  ImageFrontEnd(int num_cameras, const ImageFrontEndOptions& options = {});

  // `image`: CV_8UC1 (checked by the caller). An empty image gives has_data = false and leaves
  // the camera's tracks as they were.
  CameraFeatures Process(int camera, const cv::Mat& image);

  int num_cameras() const { return static_cast<int>(trackers_.size()); }

 private:
  ImageFrontEndOptions options_;
  std::vector<features::FeatureTracker> trackers_;
};

}  // namespace mavis::coslam
