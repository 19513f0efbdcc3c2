#pragma once

// Merging a second incremental model into the first (incremental_sfm.cc), for image sets whose
// overlap graph has links too weak for next-best-view registration to cross (wide-baseline
// rings with a few poorly matched neighbours): the second model, grown from a pair of the
// images the first could not register, is mapped into the first by a similarity from
//  - common images (registered in both): x_1 = s R x_2 + t maps the camera centre of one model
//    onto the other, and the orientations give R;
//  - seam pairs (a verified pair with one image in each model only): the two-view geometry gives
//    the relative rotation and the baseline direction, so R and a ray from the centre in model 1
//    on which the other centre lies, its length unknown.
// R is the rotation most candidates agree with (averaged over them); s, t and the seam baselines
// then solve one linear least-squares system, which needs at least two constraints of which not
// all are collinear rays. Private to recon.

#include <string>

#include <Eigen/Core>

#include "mavis/recon/internal/sfm_mapper.h"

namespace mavis::recon::internal {

struct ModelSim3 {
  double scale = 1.0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();  // x_1 = scale * R * x_2 + t
};

struct ModelMergeEstimate {
  bool success = false;
  std::string message;
  int num_common_images = 0;
  int num_seam_pairs = 0;    // whose rotation agrees
  int num_scale_tracks = 0;  // consistent tracks across the models, when they fixed the scale
  ModelSim3 sim3_1_2;
};

// The rotation candidates must agree within options.merge_max_rotation_spread_deg. When the
// links leave the scale free (a single common image), it is the candidate (depth ratios of
// nearby points in the common images, a sweep around them) under which the most tracks seen by
// both models triangulate within the reprojection bound, at least 3 of them.
ModelMergeEstimate EstimateModelMerge(const SfmProblem& problem, const SfmMapper& first,
                                      const SfmMapper& second, const SfmOptions& options);

// Registers in `first` every image registered in `second` only, with its pose mapped by the
// similarity. Returns the images added.
std::vector<int> MergeModelPoses(SfmMapper& first, const SfmMapper& second, const ModelSim3& sim3);

}  // namespace mavis::recon::internal
