#pragma once

// SfmProblem: what structure from motion starts from, with or without images: per image its
// camera and keypoints (pixels), and the geometrically verified matches between image pairs. The
// incremental mapper (incremental_sfm.h) turns it into a SparseModel; tests build it from
// projected synthetic points.

#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mavis/geometry/point_cloud.h"
#include "mavis/geometry/sparse_model.h"
#include "mavis/recon/pair_matching.h"

namespace mavis::recon {

struct SfmImage {
  std::string name;                    // file name relative to the image root
  int camera_index = 0;                // into SfmProblem::cameras
  std::vector<Eigen::Vector2d> uv_px;  // keypoints, OpenCV pixel convention
  std::vector<Rgb8> colors;            // empty, or one per keypoint
  // Empty, or one CV_32F row of unit norm per keypoint (feature_database.h): lets the mapper
  // match an image against the model's points directly (SfmOptions::active_search).
  cv::Mat descriptors;
};

struct SfmProblem {
  std::vector<SparseCamera> cameras;  // pinhole + radtan, OpenCV pixel convention
  std::vector<SfmImage> images;
  std::vector<ImagePairMatches> pairs;  // verified pairs (others are ignored)

  // MAVIS_CHECK on indices (a bug of whoever filled it).
  void CheckConsistent() const;
};

// The keypoints of a camera on the normalised plane z = 1, radtan distortion removed.
std::vector<Eigen::Vector2d> NormalizePoints(const SparseCamera& camera,
                                             std::span<const Eigen::Vector2d> uv_px);
// Pixels of a point in the camera frame (z > 0), with the camera's distortion.
Eigen::Vector2d ProjectToPixels(const SparseCamera& camera, const Eigen::Vector3d& p_cam);

}  // namespace mavis::recon
