#pragma once

// `mavis recon`: images -> SIFT features -> pair matching with geometric verification ->
// incremental (or known-pose) SfM -> linear mesh MVS, fusion and Poisson surface, or MVS from an
// existing COLMAP model. The run folder holds
//
//   out/sparse/{cameras,images,points3D}.txt   COLMAP text model (pixels of the images as used)
//   out/sparse.ply                             sparse points with colours and error_px
//   out/dense/fused.ply, out/dense/mesh.ply    fused oriented points and Poisson surface
//   out/timings.csv                            stage,seconds
//   out/metrics.json                           counts, reprojection error, stage timings and,
//                                              with ground truth, the pose errors after Sim3
//   out/pairs.csv                              per matched pair: putative, verified matches
//   out/unregistered.txt                       images SfM could not register, with the reason

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mavis/geometry/sparse_model.h"
#include "mavis/pipelines/recon_input.h"
#include "mavis/recon/feature_database.h"
#include "mavis/recon/incremental_sfm.h"
#include "mavis/recon/pair_matching.h"
#include "mavis/recon/sfm_evaluation.h"
#ifdef MAVIS_RECON_DENSE
#include "mavis/recon/dense_reconstruction.h"
#endif

namespace mavis::pipelines {

struct ReconRunOptions {
  ReconInputOptions input;
  recon::SiftOptions sift;
  recon::MatchingOptions matching;
  recon::SfmOptions sfm;
  std::filesystem::path from_colmap;  // non-empty: skip SfM, read this COLMAP text model
  bool dense = true;                  // run the MVS stage (when it is built)
#ifdef MAVIS_RECON_DENSE
  recon::DenseOptions dense_options;
#endif
  void Check() const;
};

struct StageTiming {
  std::string stage;
  double seconds = 0.0;
};

struct ReconRunResult {
  std::filesystem::path image_root;
  std::string calibration_source;
  std::string ground_truth_source;
  int num_images = 0;
  int num_features = 0;  // summed over images
  int num_pairs = 0;     // matched
  int num_verified_pairs = 0;
  std::vector<recon::ImagePairMatches> pairs;  // matched pairs, without their matches
  SparseModel model;
  recon::SfmReport sfm;  // default when from_colmap
  std::optional<recon::SfmAccuracy> accuracy;
  bool has_dense = false;
#ifdef MAVIS_RECON_DENSE
  recon::DenseResult dense;
#endif
  std::vector<StageTiming> timings;  // in run order, then "total"
};

// stage: "images", "features", "matching", "sfm", "mvs"; done/total in that stage's units.
using ReconProgress = std::function<void(const std::string& stage, int done, int total)>;

// Throws InputError for bad input (see LoadReconInput) and when SfM cannot start or registers
// fewer than two images (the message says why: no overlap, too little parallax, ...).
ReconRunResult RunRecon(const std::filesystem::path& images_or_dataset,
                        const ReconRunOptions& options, const ReconProgress& progress = {});

// A COLMAP model whose cameras are at another resolution than the images: cameras and 2D points
// scaled to the images' size (poses and points unchanged).
void RescaleModelToImages(SparseModel* model, const std::vector<cv::Mat>& images,
                          const std::vector<std::string>& names);

void WriteReconRun(const std::filesystem::path& out, const ReconRunResult& result);
std::string FormatReconMetricsJson(const ReconRunResult& result);

}  // namespace mavis::pipelines
