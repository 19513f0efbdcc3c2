#pragma once

// Pair matching for structure from motion: which image pairs to match (all pairs, or a sliding
// window over the image order for video and rings), descriptor matching (nearest neighbour with
// Lowe's ratio test and a mutual check) and geometric verification of each pair by RANSAC on the
// essential matrix (calibrated cameras) or the fundamental matrix (unknown intrinsics),
// optionally followed by guided matching of each verified pair: all features re-matched within
// the epipolar band of the pair's geometry, where the ratio test compares only the few
// candidates on the band (repeated or weak texture, where the global ratio test rejects true
// matches).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mavis/geometry/sparse_model.h"
#include "mavis/recon/feature_database.h"

namespace mavis::recon {

enum class PairSelection { kExhaustive, kSequential };
enum class VerificationModel { kEssential, kFundamental };

struct MatchingOptions {
  PairSelection selection = PairSelection::kExhaustive;
  int sequential_overlap = 10;  // kSequential: each image with its next n
  bool sequential_loop = true;  // kSequential: also wrap around (rings, closed paths)

  double max_ratio = 0.8;     // best / second-best descriptor distance
  double max_distance = 0.7;  // L2 between unit descriptors
  bool mutual = true;         // keep a match only when it is the best in both directions

  VerificationModel model = VerificationModel::kEssential;
  double max_error_px = 4.0;  // Sampson (E) or epipolar (F) distance
  int min_inliers = 15;
  double min_inlier_ratio = 0.15;  // of the putative matches
  int max_ransac_iterations = 2000;
  std::uint64_t seed = 1;

  // Guided matching of verified pairs (kEssential), off by default: nearest neighbour among the
  // features of the other image within guided_max_error_px (Sampson) of the epipolar line, in
  // front of both cameras and within the depth range of the verified matches, with the ratio
  // test against the second nearest on that band, the distance bound and the mutual check; the
  // geometry is refitted and the matching repeated guided_rounds times (0: off). On
  // dinoSparseRing it doubles the matches of the weak links but about half of the added ones
  // are wrong (the geometry of a 16-match pair is too loose), and the models get worse
  // (docs/recon.md, "dinoSparseRing").
  int guided_rounds = 0;
  double guided_max_error_px = 2.0;
  double guided_max_ratio = 0.8;
  double guided_max_distance = 0.7;
  // Candidates must triangulate within the depth range of the verified matches (10th to 90th
  // percentile in each camera) widened by this fraction of it on each side; <= 0: no bound.
  double guided_depth_margin = 0.5;
  // Only pairs with fewer verified matches are guided (the weak links); 0: all.
  int guided_max_inliers = 0;

  int num_threads = 2;  // pairs in parallel; the result does not depend on it

  void Check() const;  // throws InvalidOptions naming the field
};

struct FeatureMatch {
  int feature1 = 0;
  int feature2 = 0;
};

struct ImagePairMatches {
  int image1 = 0;  // image1 < image2, indices into the image list
  int image2 = 0;
  int num_putative = 0;
  bool verified = false;
  std::string message;                // why not verified
  std::vector<FeatureMatch> inliers;  // the verified matches (empty unless verified)
};

// The pairs to match for n images, (i, j) with i < j, sorted.
std::vector<std::pair<int, int>> SelectPairs(int num_images, const MatchingOptions& options);

// Ratio test, distance bound and optional mutual check between two descriptor sets (CV_32F,
// rows of unit norm); matches are sorted by feature1.
std::vector<FeatureMatch> MatchDescriptors(const cv::Mat& descriptors1, const cv::Mat& descriptors2,
                                           const MatchingOptions& options);

// Geometric verification of putative matches between two images with the given cameras. Fills
// verified, inliers and message of the result.
ImagePairMatches VerifyMatches(int image1, int image2, const SparseCamera& camera1,
                               const SparseCamera& camera2, const ImageFeatures& features1,
                               const ImageFeatures& features2,
                               const std::vector<FeatureMatch>& putative,
                               const MatchingOptions& options);

// Guided matching of a verified pair (see MatchingOptions::guided_rounds): replaces the pair's
// inliers by the matches within the epipolar band of its refitted geometry when that finds more.
// Only for kEssential; a pair that is not verified is returned unchanged.
void GuideMatches(const SparseCamera& camera1, const SparseCamera& camera2,
                  const ImageFeatures& features1, const ImageFeatures& features2,
                  const MatchingOptions& options, ImagePairMatches* pair);

// Matches and verifies the selected pairs; cameras[image_camera[i]] is image i's camera. Returns
// every selected pair (verified or not) in SelectPairs order.
std::vector<ImagePairMatches> MatchImagePairs(
    const std::vector<ImageFeatures>& features, const std::vector<SparseCamera>& cameras,
    const std::vector<int>& image_camera, const MatchingOptions& options,
    const std::function<void(int done, int total)>& progress = {});

}  // namespace mavis::recon
