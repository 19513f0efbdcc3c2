// The bad inputs of `mavis recon`: each is an InputError whose message says what is wrong.

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"
#include "mavis/pipelines/recon_run.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

namespace fs = std::filesystem;
using mavis::testing::TestTempDir;
using mavis::testing::WriteTestFile;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Blurred noise: SIFT finds blobs, and two images with different seeds share none.
cv::Mat NoiseImage(std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat image(240, 320, CV_8UC1);
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) image.at<std::uint8_t>(v, u) = rng.UniformInt(0, 255);
  }
  cv::GaussianBlur(image, image, cv::Size(0, 0), 2.0);
  cv::normalize(image, image, 0, 255, cv::NORM_MINMAX);
  return image;
}

fs::path MakeFolder(const std::string& name) {
  const fs::path dir = TestTempDir() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

ReconRunOptions SparseOnly() {
  ReconRunOptions options;
  options.dense = false;
  return options;
}

TEST(ReconBadInput, UnreadableImageIsNamed) {
  const fs::path dir = MakeFolder("recon_unreadable");
  cv::imwrite((dir / "a.png").string(), NoiseImage(1));
  WriteTestFile("recon_unreadable/b.jpg", "this is not a JPEG");
  EXPECT_THAT([&] { RunRecon(dir, SparseOnly()); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("b.jpg"), HasSubstr("cannot read"))));
}

TEST(ReconBadInput, OneImageIsNotEnough) {
  const fs::path dir = MakeFolder("recon_one");
  cv::imwrite((dir / "a.png").string(), NoiseImage(1));
  EXPECT_THAT([&] { RunRecon(dir, SparseOnly()); },
              ThrowsMessage<InputError>(
                  HasSubstr("found 1 image; structure from motion needs at least 2")));
}

TEST(ReconBadInput, MissingFolder) {
  EXPECT_THAT([&] { RunRecon(TestTempDir() / "no_such_folder", SparseOnly()); },
              ThrowsMessage<InputError>(HasSubstr("not a folder of images")));
}

TEST(ReconBadInput, ImagesWithoutOverlap) {
  const fs::path dir = MakeFolder("recon_no_overlap");
  for (int i = 0; i < 3; ++i) {
    cv::imwrite((dir / fmt::format("{}.png", i)).string(), NoiseImage(10 + i));
  }
  EXPECT_THAT([&] { RunRecon(dir, SparseOnly()); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("structure from motion failed"),
                                              HasSubstr("do not overlap"),
                                              HasSubstr("0 of 3 image pairs verified"))));
}

TEST(ReconBadInput, MalformedCalibrationNamesTheLine) {
  const fs::path dir = MakeFolder("recon_bad_k");
  cv::imwrite((dir / "a.png").string(), NoiseImage(1));
  cv::imwrite((dir / "b.png").string(), NoiseImage(2));
  WriteTestFile("recon_bad_k/K.txt", "500 0 160\n0 500 x\n0 0 1\n");
  EXPECT_THAT([&] { RunRecon(dir, SparseOnly()); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("K.txt:2"), HasSubstr("'x'"))));
}

}  // namespace
}  // namespace mavis::pipelines
