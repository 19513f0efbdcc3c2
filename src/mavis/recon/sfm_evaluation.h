#pragma once

// Accuracy of a sparse model against ground-truth cameras (Strecha's LIDAR-registered cameras,
// Middlebury's calibration): a similarity (Umeyama) aligns the registered camera centres to the
// true ones, then the centre and rotation errors are taken per image, and the model's points,
// mapped by the same similarity, are reprojected with the true cameras into the images that
// observe them (how consistent the model is with the given calibration).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/geometry/se3.h"
#include "mavis/geometry/sim3.h"
#include "mavis/geometry/sparse_model.h"

namespace mavis::recon {

struct GroundTruthCamera {
  std::string name;                                 // matched with SparseImage::name
  SE3d T_cam_world;                                 // in the ground-truth world frame
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // pixels of the model's images (OpenCV)
};

struct SfmAccuracy {
  bool ok = false;
  std::string message;       // why not
  int num_compared = 0;      // registered images with ground truth
  int num_ground_truth = 0;  // images with ground truth
  Sim3d S_truth_model;
  double mean_center_error = 0.0;  // ground-truth units (metres for Strecha)
  double median_center_error = 0.0;
  double max_center_error = 0.0;
  double mean_rotation_error_deg = 0.0;
  double max_rotation_error_deg = 0.0;
  // Mean and median over all track elements of |K_true (R_true S X + t_true) - observation|.
  double mean_truth_reprojection_px = 0.0;
  double median_truth_reprojection_px = 0.0;
};

SfmAccuracy EvaluateSfm(const SparseModel& model, const std::vector<GroundTruthCamera>& truth);

}  // namespace mavis::recon
