#include "mavis/sim/procedural_texture.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "test_support.h"

namespace mavis::sim {
namespace {

using ::testing::HasSubstr;

ProceduralTextureOptions Options(TextureKind kind, std::uint64_t seed = 1) {
  ProceduralTextureOptions o;
  o.kind = kind;
  o.width_px = 1024;
  o.height_px = 768;
  o.texels_per_metre = 256;
  o.seed = seed;
  return o;
}

// Shi-Tomasi corners of `grey` and how many of a 4 x 4 grid of cells hold at least min_per_cell.
struct CornerStats {
  int count = 0;
  int cells_covered = 0;
};

CornerStats Corners(const cv::Mat& grey, int min_per_cell) {
  std::vector<cv::Point2f> corners;
  // An absolute quality bar: corners must be trackable, not merely the best of a flat image.
  cv::Mat eig;
  cv::cornerMinEigenVal(grey, eig, 3);
  double max_eig = 0.0;
  cv::minMaxLoc(eig, nullptr, &max_eig);
  constexpr double kMinEigen = 0.0005;  // of cornerMinEigenVal on 8-bit input, 3x3 block
  const double quality = std::min(1.0, kMinEigen / std::max(max_eig, 1e-12));
  cv::goodFeaturesToTrack(grey, corners, 2000, std::max(quality, 1e-3), 6);
  CornerStats s;
  int cells[4][4] = {};
  for (const cv::Point2f& c : corners) {
    if (eig.at<float>(cvRound(c.y), cvRound(c.x)) < kMinEigen) continue;
    ++s.count;
    ++cells[std::min(3, static_cast<int>(4 * c.y / grey.rows))]
           [std::min(3, static_cast<int>(4 * c.x / grey.cols))];
  }
  for (auto& row : cells) {
    for (int n : row) s.cells_covered += n >= min_per_cell ? 1 : 0;
  }
  return s;
}

TEST(ProceduralTexture, KindNamesRoundTrip) {
  for (TextureKind kind : AllTextureKinds()) {
    EXPECT_EQ(ParseTextureKind(TextureKindName(kind)), kind);
  }
  EXPECT_EQ(ParseTextureKind("marble"), std::nullopt);
  EXPECT_EQ(AllTextureKinds().size(), 9u);
}

TEST(ProceduralTexture, SameSeedSameBytesOtherSeedOtherImage) {
  for (TextureKind kind : AllTextureKinds()) {
    ProceduralTextureOptions o = Options(kind, 7);
    o.width_px = 256;
    o.height_px = 192;
    const cv::Mat a = BakeProceduralTexture(o);
    const cv::Mat b = BakeProceduralTexture(o);
    ASSERT_EQ(a.type(), CV_8UC3);
    ASSERT_EQ(a.size(), cv::Size(256, 192));
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << TextureKindName(kind);
    o.seed = 8;
    EXPECT_GT(cv::norm(a, BakeProceduralTexture(o), cv::NORM_L1), 0.0) << TextureKindName(kind);
  }
}

TEST(ProceduralTexture, EveryKindButPlainHasCornersEverywhereAtEveryScale) {
  for (TextureKind kind : AllTextureKinds()) {
    cv::Mat grey;
    cv::cvtColor(BakeProceduralTexture(Options(kind, 3)), grey, cv::COLOR_BGR2GRAY);
    // Seen at one texel per pixel, and 4 times further away (what mip-mapping shows).
    const cv::Mat near = grey(cv::Rect(100, 100, 640, 480));
    cv::Mat far;
    cv::resize(grey, far, cv::Size(), 0.25, 0.25, cv::INTER_AREA);
    const CornerStats n = Corners(near, 5);
    const CornerStats f = Corners(far, 2);
    if (kind == TextureKind::kPlain) {
      EXPECT_LT(n.count, 5) << "plain must stay low-texture";
      EXPECT_LT(f.count, 5);
      continue;
    }
    EXPECT_GT(n.count, 300) << TextureKindName(kind);
    // A poster keeps some bare paper between its shapes and text.
    const int min_cells = kind == TextureKind::kPoster ? 13 : 16;
    EXPECT_GE(n.cells_covered, min_cells) << TextureKindName(kind);
    EXPECT_GT(f.count, 60) << TextureKindName(kind) << " at quarter scale";
    EXPECT_GE(f.cells_covered, min_cells - 1) << TextureKindName(kind) << " at quarter scale";
  }
}

TEST(ProceduralTexture, NoiseIsTileable) {
  // The wrap seam must look like any other column: periodic noise has no edge there.
  ProceduralTextureOptions o = Options(TextureKind::kNoise, 5);
  cv::Mat grey;
  cv::cvtColor(BakeProceduralTexture(o), grey, cv::COLOR_BGR2GRAY);
  cv::Mat g;
  grey.convertTo(g, CV_32F);
  const double seam = cv::mean(cv::abs(g.col(0) - g.col(g.cols - 1)))[0];
  const double inner = cv::mean(cv::abs(g.col(500) - g.col(501)))[0];
  EXPECT_LT(seam, 3.0 * inner + 1.0);
}

TEST(ProceduralTexture, RejectsBadOptions) {
  ProceduralTextureOptions o;
  o.width_px = 8;
  EXPECT_THAT([&] { BakeProceduralTexture(o); },
              ::testing::ThrowsMessage<InvalidOptions>(HasSubstr("width_px")));
}

TEST(ImageTexture, LoadsPngAndNamesTheFileWhenUnreadable) {
  const auto dir = mavis::testing::TestTempDir();
  cv::Mat image(20, 30, CV_8UC3, cv::Scalar(10, 20, 30));
  ASSERT_TRUE(cv::imwrite((dir / "t.png").string(), image));
  const Texture t = LoadImageTexture("t", dir / "t.png");
  EXPECT_EQ(t.image.size(), cv::Size(30, 20));
  EXPECT_EQ(t.image.type(), CV_8UC3);
  const auto junk = mavis::testing::WriteTestFile("junk.png", "not an image");
  EXPECT_THAT([&] { LoadImageTexture("j", junk); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("junk.png")));
  EXPECT_THAT([&] { LoadImageTexture("m", dir / "missing.png"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("missing.png")));
}

}  // namespace
}  // namespace mavis::sim
