#include "mavis/recon/pair_matching.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/rng.h"
#include "synthetic_scene.h"

namespace mavis::recon {
namespace {

cv::Mat RandomDescriptors(Rng& rng, int n) {
  cv::Mat d(n, 128, CV_32F);
  for (int i = 0; i < n; ++i) {
    double norm = 0.0;
    for (int k = 0; k < 128; ++k) {
      d.at<float>(i, k) = static_cast<float>(std::abs(rng.Gaussian()));
      norm += d.at<float>(i, k) * d.at<float>(i, k);
    }
    d.row(i) /= std::sqrt(norm);
  }
  return d;
}

TEST(MatchDescriptors, FindsTheNoisyCopiesAndRejectsTheRest) {
  Rng rng(3);
  const int n = 300;
  const cv::Mat d1 = RandomDescriptors(rng, n);
  // Image 2: a permuted, perturbed copy of the first 200 and 150 unrelated descriptors.
  cv::Mat d2(350, 128, CV_32F);
  std::vector<int> truth(n, -1);
  for (int i = 0; i < 200; ++i) {
    const int row = 349 - i;
    for (int k = 0; k < 128; ++k) {
      d2.at<float>(row, k) = d1.at<float>(i, k) + static_cast<float>(rng.Gaussian(0, 0.02));
    }
    d2.row(row) /= cv::norm(d2.row(row));
    truth[i] = row;
  }
  RandomDescriptors(rng, 150).copyTo(d2.rowRange(0, 150));
  const std::vector<FeatureMatch> matches = MatchDescriptors(d1, d2, {});
  int correct = 0;
  for (const FeatureMatch& m : matches) correct += truth[m.feature1] == m.feature2;
  EXPECT_GE(correct, 195);
  EXPECT_LE(static_cast<int>(matches.size()) - correct, 2);
}

TEST(MatchDescriptors, RatioTestDropsAmbiguousMatches) {
  Rng rng(4);
  const cv::Mat d1 = RandomDescriptors(rng, 50);
  // Every descriptor appears twice in image 2: nearest and second nearest are equally close.
  cv::Mat d2;
  cv::vconcat(d1, d1, d2);
  EXPECT_TRUE(MatchDescriptors(d1, d2, {}).empty());
}

TEST(SelectPairs, SequentialWindowWrapsAround) {
  MatchingOptions options;
  options.selection = PairSelection::kSequential;
  options.sequential_overlap = 2;
  const auto pairs = SelectPairs(6, options);
  // 0-1 0-2 1-2 1-3 2-3 2-4 3-4 3-5 4-5, plus the wrap 0-4 0-5 1-5.
  EXPECT_EQ(pairs.size(), 12u);
  EXPECT_THAT(pairs, ::testing::Contains(std::pair<int, int>(0, 5)));
  EXPECT_THAT(pairs, ::testing::Contains(std::pair<int, int>(1, 5)));
  EXPECT_THAT(pairs, ::testing::Not(::testing::Contains(std::pair<int, int>(0, 3))));
  options.sequential_loop = false;
  EXPECT_EQ(SelectPairs(6, options).size(), 9u);
  EXPECT_EQ(SelectPairs(6, MatchingOptions{}).size(), 15u);
}

// Features of two synthetic views with 30 % wrong putative matches.
struct TwoViews {
  ImageFeatures f1, f2;
  std::vector<FeatureMatch> putative;
  std::vector<char> correct;
  SparseCamera camera;
};

TwoViews MakeTwoViews(VerificationModel model, std::uint64_t seed) {
  testing::SyntheticSceneOptions so;
  so.num_images = 2;
  so.arc_deg = 20.0;
  so.seed = seed;
  const testing::SyntheticScene scene = testing::MakeSyntheticScene(so);
  (void)model;
  TwoViews v;
  v.camera = scene.problem.cameras[0];
  v.f1.uv_px = scene.problem.images[0].uv_px;
  v.f2.uv_px = scene.problem.images[1].uv_px;
  Rng rng(seed + 100);
  for (const FeatureMatch& m : scene.problem.pairs.at(0).inliers) {
    v.putative.push_back(m);
    v.correct.push_back(1);
    if (rng.Uniform() < 0.43) {  // 0.43 / 1.43 = 30 % of all putatives are wrong
      v.putative.push_back({m.feature1, static_cast<int>(rng.UniformInt(0, v.f2.size() - 1))});
      v.correct.push_back(scene.point_of_feature[1][v.putative.back().feature2] ==
                          scene.point_of_feature[0][m.feature1]);
    }
  }
  return v;
}

class VerifyMatchesTest : public ::testing::TestWithParam<VerificationModel> {};

TEST_P(VerifyMatchesTest, KeepsTheTrueMatchesAndDropsWrongOnes) {
  const TwoViews v = MakeTwoViews(GetParam(), 11);
  MatchingOptions options;
  options.model = GetParam();
  options.max_error_px = 2.0;
  const ImagePairMatches result =
      VerifyMatches(0, 1, v.camera, v.camera, v.f1, v.f2, v.putative, options);
  ASSERT_TRUE(result.verified) << result.message;
  int num_correct = 0;
  for (const char c : v.correct) num_correct += c;
  int kept_correct = 0, kept_wrong = 0;
  for (const FeatureMatch& m : result.inliers) {
    const auto it = std::find_if(v.putative.begin(), v.putative.end(), [&](const FeatureMatch& p) {
      return p.feature1 == m.feature1 && p.feature2 == m.feature2;
    });
    const bool correct = v.correct[it - v.putative.begin()];
    (correct ? kept_correct : kept_wrong) += 1;
  }
  EXPECT_GE(kept_correct, 0.95 * num_correct);
  // A wrong match can lie on its epipolar line by chance: a few percent pass any epipolar test.
  EXPECT_LE(kept_wrong, 0.06 * (v.putative.size() - num_correct));
}

INSTANTIATE_TEST_SUITE_P(Models, VerifyMatchesTest,
                         ::testing::Values(VerificationModel::kEssential,
                                           VerificationModel::kFundamental));

TEST(VerifyMatches, RejectsRandomMatchesWithAReason) {
  TwoViews v = MakeTwoViews(VerificationModel::kEssential, 12);
  Rng rng(5);
  for (FeatureMatch& m : v.putative)
    m.feature2 = static_cast<int>(rng.UniformInt(0, v.f2.size() - 1));
  const ImagePairMatches result =
      VerifyMatches(0, 1, v.camera, v.camera, v.f1, v.f2, v.putative, {});
  EXPECT_FALSE(result.verified);
  EXPECT_TRUE(result.inliers.empty());
  EXPECT_THAT(result.message, ::testing::AnyOf(::testing::HasSubstr("fit the epipolar geometry"),
                                               ::testing::HasSubstr("no essential matrix")));
}

// Repeated texture: every scene point shares its descriptor with a twin elsewhere in the scene,
// so the global ratio test rejects nearly all true matches; within the epipolar band of the
// geometry that a few verified matches give, the twin is almost never a candidate.
TEST(GuideMatches, RecoversMatchesTheGlobalRatioTestRejects) {
  testing::SyntheticSceneOptions so;
  so.num_images = 2;
  so.arc_deg = 20.0;
  so.seed = 21;
  const testing::SyntheticScene scene = testing::MakeSyntheticScene(so);
  Rng rng(22);
  const int num_points = static_cast<int>(scene.points_world.size());
  const cv::Mat base = RandomDescriptors(rng, (num_points + 1) / 2);
  ImageFeatures f[2];
  for (int i = 0; i < 2; ++i) {
    f[i].uv_px = scene.problem.images[i].uv_px;
    const cv::Mat clutter = RandomDescriptors(rng, f[i].size());
    f[i].descriptors.create(f[i].size(), 128, CV_32F);
    for (int k = 0; k < f[i].size(); ++k) {
      const int point = scene.point_of_feature[i][k];
      cv::Mat row = f[i].descriptors.row(k);
      if (point < 0) {
        clutter.row(k).copyTo(row);
        continue;
      }
      base.row(point / 2).copyTo(row);
      for (int d = 0; d < 128; ++d) row.at<float>(d) += static_cast<float>(rng.Gaussian(0, 0.004));
      row /= cv::norm(row);
    }
  }
  // The true correspondences, and a verified pair of the first 20 of them.
  std::vector<int> truth(f[0].size(), -1);
  for (int k = 0; k < f[1].size(); ++k) {
    const int point = scene.point_of_feature[1][k];
    if (point < 0) continue;
    for (int j = 0; j < f[0].size(); ++j) {
      if (scene.point_of_feature[0][j] == point) truth[j] = k;
    }
  }
  const int num_true =
      static_cast<int>(std::count_if(truth.begin(), truth.end(), [](int k) { return k >= 0; }));
  ASSERT_GT(num_true, 200);
  const auto count_correct = [&](const std::vector<FeatureMatch>& matches) {
    int correct = 0;
    for (const FeatureMatch& m : matches) correct += truth[m.feature1] == m.feature2;
    return correct;
  };
  MatchingOptions options;
  options.guided_rounds = 2;
  const std::vector<FeatureMatch> global =
      MatchDescriptors(f[0].descriptors, f[1].descriptors, options);
  EXPECT_LT(count_correct(global), 0.2 * num_true);

  ImagePairMatches pair;
  pair.image1 = 0;
  pair.image2 = 1;
  pair.verified = true;
  for (int j = 0; j < f[0].size() && pair.inliers.size() < 20; ++j) {
    if (truth[j] >= 0) pair.inliers.push_back({j, truth[j]});
  }
  const SparseCamera& camera = scene.problem.cameras[0];
  GuideMatches(camera, camera, f[0], f[1], options, &pair);
  const int correct = count_correct(pair.inliers);
  EXPECT_GE(correct, 0.9 * num_true);
  // A twin on the band of its point's epipolar line, closer in descriptor than the truth.
  EXPECT_LE(static_cast<int>(pair.inliers.size()) - correct, 0.03 * num_true);

  MatchingOptions off = options;
  off.guided_rounds = 0;
  ImagePairMatches unchanged = pair;
  unchanged.inliers.resize(20);
  GuideMatches(camera, camera, f[0], f[1], off, &unchanged);
  EXPECT_EQ(unchanged.inliers.size(), 20u);
}

}  // namespace
}  // namespace mavis::recon
