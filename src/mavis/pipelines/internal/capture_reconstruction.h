#pragma once

// One reconstruction of a capture with known poses, as the active-modeling runs make it again
// after every batch of new views: SIFT features (kept per image), pairs of each image with its
// nearest views looking alike (verified once), known-pose SfM for the sparse anchors, then the
// linear mesh MVS, fusion and Poisson. Depth maps of images already solved are reused.

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "mavis/geometry/se3.h"
#include "mavis/geometry/sparse_model.h"
#include "mavis/nbv/camera_view.h"
#include "mavis/pipelines/active_model.h"
#include "mavis/recon/dense_reconstruction.h"
#include "mavis/recon/feature_database.h"
#include "mavis/recon/incremental_sfm.h"
#include "mavis/recon/pair_matching.h"

namespace mavis::pipelines::internal {

struct CaptureReconstructionOptions {
  nbv::CameraView camera;
  int match_neighbors = 10;
  double match_max_axis_angle_deg = 80.0;
  recon::SiftOptions sift;
  recon::MatchingOptions matching;
  recon::SfmOptions sfm;
  recon::DenseOptions dense;
  bool reuse_depth_maps = true;
};

// Images, their features, the verified pairs and the depth maps so far.
struct CaptureState {
  std::vector<cv::Mat> images;
  std::vector<SE3d> T_world_cams;
  std::vector<recon::ImageFeatures> features;
  std::map<std::pair<int, int>, recon::ImagePairMatches> pairs;
  std::vector<recon::DepthMap> depth_maps;
};

struct CaptureReconstruction {
  SparseModel model;
  recon::DenseResult dense;
  double mvs_s = 0.0;
  int num_reused_depth_maps = 0;
  std::string failure;  // non-empty: SfM failed
};

CaptureReconstruction ReconstructCapture(const CaptureReconstructionOptions& options,
                                         CaptureState* state);

// The reconstruction settings of an active-modeling run; the Poisson surface is cropped to its
// region of interest unless the dense options already name a region.
CaptureReconstructionOptions ReconstructionOptionsOf(const ActiveModelOptions& options,
                                                     bool reuse_depth_maps);

// poses.tum of a run folder: T_world_cam of every image, t = its index in seconds.
void WriteCapturePoses(const std::filesystem::path& file, const std::vector<SE3d>& T_world_cams);

}  // namespace mavis::pipelines::internal
