#pragma once

// The input of `mavis recon`: a folder of images, with the calibration and ground truth found
// next to them when the folder is one of the supported layouts.
//
//   plain folder      *.jpg/*.jpeg/*.png/*.ppm/*.tif(f), sorted by name; focal guessed as
//                     1.2 max(width, height) (COLMAP's default), principal point at the centre
//   K.txt             3x3 intrinsic matrix for every image (Strecha's layout)
//   *_par.txt         Middlebury: count, then `name k11..k33 r11..r33 t1 t2 t3`, P = K [R | t]
//                     (intrinsics and ground-truth poses)
//   ../gt_dense_cameras/NAME.camera   Strecha ground truth: K, 3 distortion terms, R (columns =
//                     camera axes in world), C, width height
//
// A dataset root that holds only one folder (e.g. strecha_fountain_p11/fountain-P11) is entered,
// and so is its `images` subfolder. Images larger than max_size_px are downscaled (INTER_AREA)
// with their intrinsics and ground-truth K. Known poses come from a TUM file of T_world_cam,
// matched to images by a time stamp in the file name (integer nanoseconds or decimal seconds)
// or, failing that, by order when the counts agree.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mavis/geometry/se3.h"
#include "mavis/geometry/sparse_model.h"
#include "mavis/recon/sfm_evaluation.h"

namespace mavis::pipelines {

struct ReconInputOptions {
  int max_size_px = 0;                    // 0: keep the size
  std::filesystem::path known_poses_tum;  // empty: none
  void Check() const;
};

struct ReconInput {
  std::filesystem::path image_root;
  std::vector<std::string> names;                      // relative to image_root
  std::vector<cv::Mat> images;                         // CV_8UC3 BGR, downscaled
  std::vector<double> scales;                          // applied to each image
  std::vector<SparseCamera> cameras;                   // ids 1..m
  std::vector<int> image_camera;                       // index into cameras
  std::string calibration_source;                      // where the intrinsics came from
  bool calibrated = false;                             // false: guessed focal length
  std::vector<recon::GroundTruthCamera> ground_truth;  // empty when none
  std::string ground_truth_source;
  std::vector<std::optional<SE3d>> known_T_cam_world;  // empty unless known_poses_tum
};

// Throws InputError for a missing folder, fewer than two images, an unreadable image (naming
// it), malformed calibration files (file:line) and poses that cannot be matched to images.
ReconInput LoadReconInput(const std::filesystem::path& images_or_dataset,
                          const ReconInputOptions& options,
                          const std::function<void(int done, int total)>& progress = {});

}  // namespace mavis::pipelines
