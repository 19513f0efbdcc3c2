#include "mavis/features/april_tag.h"

#include <algorithm>
#include <map>

#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/tag36h11.h>
#include <fmt/format.h>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"

namespace mavis::features {

void AprilTagOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(quad_decimate, 1.0);
  MAVIS_CHECK_OPTION_GE(quad_sigma, 0.0);
  MAVIS_CHECK_OPTION_GE(max_hamming, 0);
  MAVIS_CHECK_OPTION_LE(max_hamming, 2);
  MAVIS_CHECK_OPTION_GE(min_decision_margin, 0.0);
  MAVIS_CHECK_OPTION_GE(threads, 1);
}

std::array<Eigen::Vector3d, 4> AprilTagCorners(double size_m) {
  const double h = 0.5 * size_m;
  return {Eigen::Vector3d(-h, -h, 0.0), Eigen::Vector3d(h, -h, 0.0), Eigen::Vector3d(h, h, 0.0),
          Eigen::Vector3d(-h, h, 0.0)};
}

SE3d UprightMarkerPose(const Eigen::Vector3d& centre_world, const Eigen::Vector3d& facing_world) {
  const Eigen::Vector3d horizontal(facing_world.x(), facing_world.y(), 0.0);
  MAVIS_CHECK(horizontal.norm() > 1e-9, "an upright marker needs a horizontal facing direction");
  const Eigen::Vector3d z = horizontal.normalized();
  const Eigen::Vector3d y = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d R;
  R << y.cross(z), y, z;
  return SE3d(Eigen::Quaterniond(R), centre_world);
}

struct AprilTagDetector::Impl {
  apriltag_family_t* family = nullptr;
  apriltag_detector_t* detector = nullptr;
};

AprilTagDetector::AprilTagDetector(const AprilTagOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options) {
  options_.Check();
  impl_->family = tag36h11_create();
  impl_->detector = apriltag_detector_create();
  apriltag_detector_add_family_bits(impl_->detector, impl_->family, options_.max_hamming);
  impl_->detector->quad_decimate = static_cast<float>(options_.quad_decimate);
  impl_->detector->quad_sigma = static_cast<float>(options_.quad_sigma);
  impl_->detector->nthreads = options_.threads;
  impl_->detector->refine_edges = true;
}

AprilTagDetector::~AprilTagDetector() {
  apriltag_detector_destroy(impl_->detector);
  tag36h11_destroy(impl_->family);
}

std::vector<AprilTagDetection> AprilTagDetector::Detect(const cv::Mat& grey) const {
  MAVIS_CHECK(!grey.empty() && grey.type() == CV_8UC1, "AprilTag detection needs a CV_8UC1 image");
  // libapriltag reads rows with a stride; a continuous copy keeps its input const-correct.
  cv::Mat image = grey.isContinuous() ? grey : grey.clone();
  image_u8_t im{image.cols, image.rows, static_cast<int32_t>(image.step[0]), image.data};
  zarray_t* found = apriltag_detector_detect(impl_->detector, &im);
  std::map<int, int> count;
  std::vector<AprilTagDetection> out;
  for (int k = 0; k < zarray_size(found); ++k) {
    apriltag_detection_t* d = nullptr;
    zarray_get(found, k, &d);
    ++count[d->id];
    if (d->decision_margin < options_.min_decision_margin) continue;
    AprilTagDetection det;
    det.id = d->id;
    det.hamming = d->hamming;
    det.decision_margin = d->decision_margin;
    det.centre_px = Eigen::Vector2d(d->c[0], d->c[1]);
    for (int i = 0; i < 4; ++i) det.corners_px[i] = Eigen::Vector2d(d->p[i][0], d->p[i][1]);
    out.push_back(det);
  }
  apriltag_detections_destroy(found);
  std::erase_if(out, [&](const AprilTagDetection& d) { return count[d.id] > 1; });
  std::sort(out.begin(), out.end(),
            [](const AprilTagDetection& a, const AprilTagDetection& b) { return a.id < b.id; });
  return out;
}

int AprilTagBlackSquareBits() { return 8; }

cv::Mat AprilTagImage(int id, int pixels_per_bit, int white_border_bits) {
  MAVIS_CHECK_OPTION_GE(pixels_per_bit, 1);
  MAVIS_CHECK_OPTION_GE(white_border_bits, 1);
  apriltag_family_t* family = tag36h11_create();
  const int ncodes = static_cast<int>(family->ncodes);
  if (id < 0 || id >= ncodes) {
    tag36h11_destroy(family);
    throw InvalidOptions(
        fmt::format("invalid option: AprilTag id {}: tag36h11 has ids 0..{}", id, ncodes - 1));
  }
  image_u8_t* im = apriltag_to_image(family, id);
  // libapriltag's image has one white bit around the black square; ours has white_border_bits.
  const int inner = im->width - 2;
  const int bits = inner + 2 * white_border_bits;
  cv::Mat small(bits, bits, CV_8UC1, cv::Scalar(255));
  for (int y = 0; y < inner; ++y) {
    for (int x = 0; x < inner; ++x) {
      small.at<std::uint8_t>(y + white_border_bits, x + white_border_bits) =
          im->buf[(y + 1) * im->stride + x + 1];
    }
  }
  image_u8_destroy(im);
  tag36h11_destroy(family);
  cv::Mat out;
  cv::resize(small, out, cv::Size(bits * pixels_per_bit, bits * pixels_per_bit), 0, 0,
             cv::INTER_NEAREST);
  return out;
}

}  // namespace mavis::features
