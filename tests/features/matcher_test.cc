// Matching: brute-force Hamming and L2 against a naive reference, the ratio test, the mutual
// check, max_distance, validity flags, guided matching by radius, determinism, input checks.

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include "mavis/base/errors.h"
#include "mavis/base/rng.h"

#include "mavis/features/matcher.h"

namespace mavis::features {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

cv::Mat RandomBinary(int rows, int cols, Rng& rng) {
  cv::Mat m(rows, cols, CV_8U);
  for (int i = 0; i < rows; ++i) {
    for (int k = 0; k < cols; ++k)
      m.at<unsigned char>(i, k) = static_cast<unsigned char>(rng.UniformInt(0, 255));
  }
  return m;
}

// Train = query rows with a few bits flipped, shuffled, plus distractors.
struct BinaryCase {
  cv::Mat query, train;
  std::vector<int> truth;  // train index of each query
};

BinaryCase MakeBinaryCase(int n, int distractors, int flips, std::uint64_t seed) {
  Rng rng(seed);
  BinaryCase c;
  c.query = RandomBinary(n, 32, rng);
  std::vector<int> order(n + distractors);
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  for (size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng.UniformInt(0, i)]);
  c.train = RandomBinary(n + distractors, 32, rng);
  c.truth.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    const int j = order[i];
    c.query.row(i).copyTo(c.train.row(j));
    for (int f = 0; f < flips; ++f) {
      const int bit = static_cast<int>(rng.UniformInt(0, 255));
      c.train.at<unsigned char>(j, bit / 8) ^= static_cast<unsigned char>(1 << (bit % 8));
    }
    c.truth[i] = j;
  }
  return c;
}

TEST(MatchBinary, FindsTheNoisyCopiesAndAgreesWithANaiveSearch) {
  const BinaryCase c = MakeBinaryCase(300, 200, 20, /*seed=*/71);
  const std::vector<Match> matches = MatchBinary(c.query, c.train, {.max_ratio = 1.0});
  ASSERT_EQ(matches.size(), 300u);
  for (const Match& m : matches) {
    EXPECT_EQ(m.train, c.truth[m.query]);
    EXPECT_EQ(m.distance, HammingDistance(c.query, m.query, c.train, m.train));
    int best = 1 << 30, best_j = -1;
    for (int j = 0; j < c.train.rows; ++j) {
      const int d =
          static_cast<int>(cv::norm(c.query.row(m.query), c.train.row(j), cv::NORM_HAMMING));
      if (d < best) {
        best = d;
        best_j = j;
      }
    }
    EXPECT_EQ(m.train, best_j);
    EXPECT_EQ(m.distance, best);
  }
}

TEST(MatchBinary, RatioMutualAndMaxDistanceFilter) {
  Rng rng(72);
  // Query 0 has two equally near trains (ambiguous); query 1 and 2 both want train 2.
  cv::Mat query = RandomBinary(3, 32, rng);
  cv::Mat train = RandomBinary(4, 32, rng);
  query.row(0).copyTo(train.row(0));
  query.row(0).copyTo(train.row(1));
  train.at<unsigned char>(1, 0) ^= 1;
  train.at<unsigned char>(0, 5) ^= 1;  // both one bit away
  query.row(1).copyTo(train.row(2));
  query.row(1).copyTo(query.row(2));
  query.at<unsigned char>(2, 3) ^= 7;  // query 2: 3 bits from train 2
  const std::vector<Match> plain = MatchBinary(query, train, {.max_ratio = 1.0});
  ASSERT_EQ(plain.size(), 3u);
  EXPECT_EQ(plain[0].train, 0);  // tie: lower index
  const std::vector<Match> ratio = MatchBinary(query, train, {.max_ratio = 0.8});
  ASSERT_EQ(ratio.size(), 2u);  // query 0 ambiguous
  EXPECT_EQ(ratio[0].query, 1);
  EXPECT_EQ(ratio[1].query, 2);
  const std::vector<Match> mutual = MatchBinary(query, train, {.max_ratio = 0.8, .mutual = true});
  ASSERT_EQ(mutual.size(), 1u);
  EXPECT_EQ(mutual[0].query, 1);
  EXPECT_EQ(mutual[0].distance, 0.0);
  const std::vector<Match> close = MatchBinary(query, train, {.max_ratio = 1.0, .max_distance = 2});
  ASSERT_EQ(close.size(), 2u);
  EXPECT_EQ(close[0].query, 0);
  EXPECT_EQ(close[1].query, 1);
  // Invalid rows take no part: without train 2, query 1 finds nothing near.
  const std::vector<std::uint8_t> train_valid = {1, 1, 0, 1};
  const std::vector<Match> some =
      MatchBinary(query, train, {.max_ratio = 1.0, .max_distance = 10}, {}, train_valid);
  for (const Match& m : some) EXPECT_NE(m.train, 2);
  EXPECT_EQ(some.size(), 1u);
}

TEST(MatchFloat, AgreesWithANaiveSearch) {
  Rng rng(73);
  cv::Mat query(200, 128, CV_32F), train(400, 128, CV_32F);
  for (int i = 0; i < train.rows; ++i) {
    for (int k = 0; k < 128; ++k) train.at<float>(i, k) = static_cast<float>(rng.Uniform());
  }
  for (int i = 0; i < query.rows; ++i) {
    for (int k = 0; k < 128; ++k) {
      query.at<float>(i, k) = train.at<float>(2 * i, k) + static_cast<float>(rng.Gaussian(0, 0.05));
    }
  }
  const std::vector<Match> matches = MatchFloat(query, train, {.max_ratio = 0.9, .mutual = true});
  EXPECT_EQ(matches.size(), 200u);
  for (const Match& m : matches) {
    EXPECT_EQ(m.train, 2 * m.query);
    EXPECT_NEAR(m.distance, cv::norm(query.row(m.query), train.row(m.train)), 1e-3);
  }
}

TEST(MatchGuided, ComparesOnlyCandidatesWithinTheRadius) {
  const BinaryCase c = MakeBinaryCase(100, 0, 10, /*seed=*/74);
  Rng rng(75);
  std::vector<Eigen::Vector2d> train_uv(c.train.rows), predicted(c.query.rows);
  for (auto& uv : train_uv) uv = Eigen::Vector2d(rng.Uniform(0, 640), rng.Uniform(0, 480));
  for (int i = 0; i < c.query.rows; ++i) {
    predicted[i] = train_uv[c.truth[i]] + Eigen::Vector2d(rng.Uniform(-5, 5), rng.Uniform(-5, 5));
  }
  // Query 0's true train is moved out of reach; query 1 has no prediction.
  predicted[0] += Eigen::Vector2d(100, 0);
  predicted[1] = Eigen::Vector2d(std::nan(""), 0);
  const std::vector<Match> matches =
      MatchBinaryGuided(c.query, c.train, predicted, train_uv, 10.0, {.max_ratio = 1.0});
  int correct = 0;
  for (const Match& m : matches) {
    EXPECT_NE(m.query, 1);
    EXPECT_LE((train_uv[m.train] - predicted[m.query]).norm(), 10.0);
    correct += m.train == c.truth[m.query];
  }
  EXPECT_EQ(correct, 98);  // all but query 0 (out of reach) and query 1 (no prediction)
  for (const Match& m : matches) {
    if (m.query == 0) {
      EXPECT_NE(m.train, c.truth[0]);
    }
  }
  // Float variant on the same geometry.
  cv::Mat fq, ft;
  c.query.convertTo(fq, CV_32F);
  c.train.convertTo(ft, CV_32F);
  const std::vector<Match> fm =
      MatchFloatGuided(fq, ft, predicted, train_uv, 10.0, {.max_ratio = 1.0});
  int fcorrect = 0;
  for (const Match& m : fm) fcorrect += m.train == c.truth[m.query];
  EXPECT_GE(fcorrect, 95);
}

TEST(Match, IsDeterministic) {
  const BinaryCase c = MakeBinaryCase(500, 500, 40, /*seed=*/76);
  const auto a = MatchBinary(c.query, c.train, {.mutual = true});
  const auto b = MatchBinary(c.query, c.train, {.mutual = true});
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].query, b[i].query);
    EXPECT_EQ(a[i].train, b[i].train);
  }
}

TEST(Match, RejectsBadInput) {
  const cv::Mat b32(5, 32, CV_8U, cv::Scalar(0)), b16(5, 16, CV_8U, cv::Scalar(0));
  const cv::Mat f(5, 32, CV_32F, cv::Scalar(0));
  EXPECT_THAT([&] { MatchBinary(b32, b16); }, ThrowsMessage<std::logic_error>(HasSubstr("widths")));
  EXPECT_THAT([&] { MatchBinary(f, f); }, ThrowsMessage<std::logic_error>(HasSubstr("type")));
  EXPECT_THAT([&] { MatchFloat(b32, b32); }, ThrowsMessage<std::logic_error>(HasSubstr("type")));
  const std::vector<std::uint8_t> three = {1, 1, 1};
  EXPECT_THAT([&] { MatchBinary(b32, b32, {}, three); },
              ThrowsMessage<std::logic_error>(HasSubstr("validity flags")));
  EXPECT_THAT([&] { MatchBinary(b32, b32, {.max_ratio = 0.0}); },
              ThrowsMessage<InvalidOptions>(HasSubstr("max_ratio")));
  const std::vector<Eigen::Vector2d> uv(5, Eigen::Vector2d::Zero()),
      uv4(4, Eigen::Vector2d::Zero());
  EXPECT_THAT([&] { MatchBinaryGuided(b32, b32, uv4, uv, 5.0); },
              ThrowsMessage<std::logic_error>(HasSubstr("predictions")));
  EXPECT_THAT([&] { MatchBinaryGuided(b32, b32, uv, uv, 0.0); },
              ThrowsMessage<std::logic_error>(HasSubstr("radius")));
  EXPECT_TRUE(MatchBinary(cv::Mat(), b32).empty());
}

}  // namespace
}  // namespace mavis::features
