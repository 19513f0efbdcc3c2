#include "mavis/recon/track_builder.h"

#include <gtest/gtest.h>

namespace mavis::recon {
namespace {

SfmProblem ThreeImages() {
  SfmProblem problem;
  problem.cameras.resize(1);
  for (int i = 0; i < 3; ++i) {
    SfmImage image;
    image.name = std::to_string(i);
    image.uv_px.assign(4, Eigen::Vector2d::Zero());
    problem.images.push_back(image);
  }
  const auto pair = [](int a, int b, std::vector<FeatureMatch> m) {
    ImagePairMatches p;
    p.image1 = a;
    p.image2 = b;
    p.verified = true;
    p.inliers = std::move(m);
    return p;
  };
  // Track A: 0.0 - 1.0 - 2.0. Track B: 0.1 - 1.1 and 1.1 - 2.1 - 0.2 (conflict: 0.1 and 0.2).
  problem.pairs.push_back(pair(0, 1, {{0, 0}, {1, 1}}));
  problem.pairs.push_back(pair(1, 2, {{0, 0}, {1, 1}}));
  problem.pairs.push_back(pair(0, 2, {{2, 1}}));
  ImagePairMatches unverified = pair(0, 1, {{3, 3}});
  unverified.verified = false;
  problem.pairs.push_back(unverified);
  return problem;
}

TEST(BuildTracks, JoinsMatchesAcrossPairsAndRefusesConflicts) {
  const FeatureTracks tracks = BuildTracks(ThreeImages());
  ASSERT_EQ(tracks.tracks.size(), 2u);
  EXPECT_EQ(tracks.tracks[0].size(), 3u);
  // 0.2 - 2.1 would put two features of image 0 into track B: it is not applied.
  EXPECT_EQ(tracks.tracks[1].size(), 3u);
  EXPECT_EQ(tracks.num_conflicting_matches, 1);
  EXPECT_EQ(tracks.num_dropped_observations, 0);
  EXPECT_EQ(tracks.track_of_feature[0][1], 1);
  EXPECT_EQ(tracks.track_of_feature[0][2], -1);
  // The unverified pair adds nothing.
  EXPECT_EQ(tracks.track_of_feature[0][3], -1);
}

}  // namespace
}  // namespace mavis::recon
