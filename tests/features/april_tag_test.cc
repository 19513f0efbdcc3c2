// AprilTag detection (april_tag.h): markers drawn into an image by a known homography are found
// with their ids and corners, in the documented order; a marker drawn twice is dropped; bad ids
// and images are reported.

#include "mavis/features/april_tag.h"

#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"

namespace mavis::features {
namespace {

// Draws marker `id` so that its black square's corners (bottom-left, bottom-right, top-right,
// top-left of the upright marker) land on `corners`; returns the image.
void DrawMarker(int id, const std::array<Eigen::Vector2d, 4>& corners, cv::Mat* image) {
  const int ppb = 16, border = 2;
  const cv::Mat tag = AprilTagImage(id, ppb, border);
  const double a = border * ppb, b = (border + AprilTagBlackSquareBits()) * ppb;
  // In the tag image (rows down): bottom-left (a, b), bottom-right (b, b), top-right (b, a),
  // top-left (a, a).
  const std::vector<cv::Point2f> src = {{static_cast<float>(a), static_cast<float>(b)},
                                        {static_cast<float>(b), static_cast<float>(b)},
                                        {static_cast<float>(b), static_cast<float>(a)},
                                        {static_cast<float>(a), static_cast<float>(a)}};
  std::vector<cv::Point2f> dst;
  for (const Eigen::Vector2d& c : corners)
    dst.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
  const cv::Mat H = cv::getPerspectiveTransform(src, dst);
  cv::Mat warped, mask;
  cv::warpPerspective(tag, warped, H, image->size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar(0));
  cv::warpPerspective(cv::Mat(tag.size(), CV_8UC1, cv::Scalar(255)), mask, H, image->size(),
                      cv::INTER_NEAREST);
  warped.copyTo(*image, mask);
}

TEST(AprilTag, FindsMarkersWithTheirCornersInOrder) {
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(120));
  // Marker 7 upright, marker 42 seen obliquely (a perspective quad).
  const std::array<Eigen::Vector2d, 4> c7 = {Eigen::Vector2d(100, 300), Eigen::Vector2d(220, 300),
                                             Eigen::Vector2d(220, 180), Eigen::Vector2d(100, 180)};
  const std::array<Eigen::Vector2d, 4> c42 = {Eigen::Vector2d(380, 330), Eigen::Vector2d(540, 300),
                                              Eigen::Vector2d(530, 150), Eigen::Vector2d(390, 170)};
  DrawMarker(7, c7, &image);
  DrawMarker(42, c42, &image);
  cv::GaussianBlur(image, image, cv::Size(3, 3), 0.7);
  const AprilTagDetector detector;
  const std::vector<AprilTagDetection> found = detector.Detect(image);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].id, 7);
  EXPECT_EQ(found[1].id, 42);
  for (const auto& [d, truth] : {std::make_pair(found[0], c7), std::make_pair(found[1], c42)}) {
    for (int i = 0; i < 4; ++i)
      EXPECT_LT((d.corners_px[i] - truth[i]).norm(), 1.0) << "marker " << d.id << " corner " << i;
    // The centre under perspective: where the diagonals cross.
    const Eigen::Vector3d l1 = truth[0].homogeneous().cross(truth[2].homogeneous());
    const Eigen::Vector3d l2 = truth[1].homogeneous().cross(truth[3].homogeneous());
    const Eigen::Vector2d centre = l1.cross(l2).hnormalized();
    EXPECT_LT((d.centre_px - centre).norm(), 1.0);
    EXPECT_EQ(d.hamming, 0);
    EXPECT_GT(d.decision_margin, 25.0);
  }
}

TEST(AprilTag, DropsAMarkerSeenTwiceAndFindsNothingInNoise) {
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(120));
  DrawMarker(3,
             {Eigen::Vector2d(50, 200), Eigen::Vector2d(150, 200), Eigen::Vector2d(150, 100),
              Eigen::Vector2d(50, 100)},
             &image);
  DrawMarker(3,
             {Eigen::Vector2d(300, 200), Eigen::Vector2d(400, 200), Eigen::Vector2d(400, 100),
              Eigen::Vector2d(300, 100)},
             &image);
  DrawMarker(5,
             {Eigen::Vector2d(300, 400), Eigen::Vector2d(400, 400), Eigen::Vector2d(400, 300),
              Eigen::Vector2d(300, 300)},
             &image);
  const AprilTagDetector detector;
  const std::vector<AprilTagDetection> found = detector.Detect(image);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].id, 5);

  cv::Mat noise(480, 640, CV_8UC1);
  cv::randu(noise, 0, 255);
  EXPECT_TRUE(detector.Detect(noise).empty());
}

TEST(AprilTag, CornersAndBadInput) {
  const auto corners = AprilTagCorners(0.4);
  EXPECT_DOUBLE_EQ(corners[0].x(), -0.2);  // bottom-left
  EXPECT_DOUBLE_EQ(corners[0].y(), -0.2);
  EXPECT_DOUBLE_EQ(corners[2].x(), 0.2);  // top-right
  EXPECT_DOUBLE_EQ(corners[2].y(), 0.2);
  EXPECT_THROW(AprilTagImage(587), InvalidOptions);
  EXPECT_THROW(AprilTagImage(-1), InvalidOptions);
  EXPECT_EQ(AprilTagImage(0, 4, 2).rows, 12 * 4);
  const AprilTagDetector detector;
  EXPECT_THROW(detector.Detect(cv::Mat()), std::logic_error);
  EXPECT_THROW(detector.Detect(cv::Mat(10, 10, CV_8UC3)), std::logic_error);
  AprilTagOptions bad;
  bad.quad_decimate = 0.5;
  EXPECT_THROW(AprilTagDetector{bad}, InvalidOptions);
}

}  // namespace
}  // namespace mavis::features
