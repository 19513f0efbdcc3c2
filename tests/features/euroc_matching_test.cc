// Real images: two EuRoC V1_01 cam0 frames 0.5 s apart (10 frames at 20 Hz). ORB and SIFT
// matches must agree with one epipolar geometry (a RANSAC fundamental matrix), which a wrong
// orientation, descriptor or matcher would break. The MAV barely moves in this clip, so the
// matches also stay within a few pixels.

#include <algorithm>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "mavis/features/matcher.h"
#include "mavis/features/orb.h"
#include "mavis/features/sift.h"
#include "test_support.h"

namespace mavis::features {
namespace {

struct FramePair {
  cv::Mat a, b;
};

bool LoadPair(FramePair* pair, std::string* why) {
  const auto dir = testing::SharedDataDir() / "euroc_v1_01_micro" / "mav0" / "cam0" / "data";
  if (!std::filesystem::is_directory(dir)) {
    *why = "no EuRoC sample at " + dir.string();
    return false;
  }
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".png") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.size() < 11) {
    *why = "fewer than 11 images in " + dir.string();
    return false;
  }
  pair->a = cv::imread(files[0].string(), cv::IMREAD_GRAYSCALE);
  pair->b = cv::imread(files[10].string(), cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(pair->a.empty()) << files[0];
  EXPECT_FALSE(pair->b.empty()) << files[10];
  return !pair->a.empty() && !pair->b.empty();
}

struct Consistency {
  int matches = 0;
  int inliers = 0;
  double median_motion_px = 0.0;
};

Consistency Check(const std::vector<Eigen::Vector2d>& uv_a,
                  const std::vector<Eigen::Vector2d>& uv_b, const std::vector<Match>& matches) {
  std::vector<cv::Point2f> pa, pb;
  std::vector<double> motion;
  for (const Match& m : matches) {
    pa.emplace_back(uv_a[m.query].x(), uv_a[m.query].y());
    pb.emplace_back(uv_b[m.train].x(), uv_b[m.train].y());
    motion.push_back((uv_a[m.query] - uv_b[m.train]).norm());
  }
  Consistency c;
  c.matches = static_cast<int>(matches.size());
  if (matches.size() < 8) return c;
  std::vector<std::uint8_t> inlier;
  cv::setRNGSeed(1);
  cv::findFundamentalMat(pa, pb, cv::FM_RANSAC, 1.0, 0.999, inlier);
  c.inliers = static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
  std::nth_element(motion.begin(), motion.begin() + motion.size() / 2, motion.end());
  c.median_motion_px = motion[motion.size() / 2];
  return c;
}

TEST(EurocMatching, OrbMatchesAreGeometricallyConsistent) {
  FramePair pair;
  std::string why;
  if (!LoadPair(&pair, &why)) GTEST_SKIP() << why;
  const OrbFeatures fa = DetectAndDescribeOrb(pair.a, {.max_features = 1000});
  const OrbFeatures fb = DetectAndDescribeOrb(pair.b, {.max_features = 1000});
  std::vector<Eigen::Vector2d> ua, ub;
  for (const auto& k : fa.keypoints) ua.push_back(k.uv_px);
  for (const auto& k : fb.keypoints) ub.push_back(k.uv_px);
  const auto matches =
      MatchBinary(fa.descriptors, fb.descriptors, {.max_ratio = 0.8, .mutual = true});
  const Consistency c = Check(ua, ub, matches);
  std::printf(
      "EuRoC ORB: %zu + %zu features, %d matches, %d epipolar inliers, median motion %.2f px\n",
      fa.keypoints.size(), fb.keypoints.size(), c.matches, c.inliers, c.median_motion_px);
  EXPECT_GE(fa.keypoints.size(), 500u);  // 642 measured: the room has bare walls
  EXPECT_GE(c.matches, 250);
  EXPECT_GE(c.inliers, 0.85 * c.matches);
  EXPECT_LT(c.median_motion_px, 5.0);
}

TEST(EurocMatching, SiftMatchesAreGeometricallyConsistent) {
  FramePair pair;
  std::string why;
  if (!LoadPair(&pair, &why)) GTEST_SKIP() << why;
  const SiftFeatures fa = DetectSift(pair.a, {.max_features = 1000, .root_sift = true});
  const SiftFeatures fb = DetectSift(pair.b, {.max_features = 1000, .root_sift = true});
  std::vector<Eigen::Vector2d> ua, ub;
  for (const auto& k : fa.keypoints) ua.push_back(k.uv_px);
  for (const auto& k : fb.keypoints) ub.push_back(k.uv_px);
  const auto matches =
      MatchFloat(fa.descriptors, fb.descriptors, {.max_ratio = 0.8, .mutual = true});
  const Consistency c = Check(ua, ub, matches);
  std::printf("EuRoC RootSIFT: %d matches, %d epipolar inliers, median motion %.2f px\n", c.matches,
              c.inliers, c.median_motion_px);
  EXPECT_GE(c.matches, 250);
  EXPECT_GE(c.inliers, 0.85 * c.matches);
  EXPECT_LT(c.median_motion_px, 5.0);
}

}  // namespace
}  // namespace mavis::features
