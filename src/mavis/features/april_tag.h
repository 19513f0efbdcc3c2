#pragma once

// AprilTag fiducial markers (Olson, ICRA 2011; Wang & Olson, IROS 2016) through Debian's
// libapriltag: detection of tag36h11 markers in grey images, for fixing a map's metric world
// frame from markers of known placement (coslam/marker_frame.h), and the marker images the
// simulator renders onto walls.
//
// Marker frame (docs/conventions.md): origin at the marker's centre, x to the right and y up on
// the upright printed marker, z out of its face towards the viewer. The marker's size is the
// edge of its black square (libapriltag's convention; the white border around it is not part
// of it). Corners, in the order AprilTagDetection::corners_px gives them: bottom-left,
// bottom-right, top-right, top-left, i.e. (-s/2, -s/2), (s/2, -s/2), (s/2, s/2), (-s/2, s/2).
// Pixels: OpenCV convention (docs/conventions.md).

#include <array>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mavis/geometry/se3.h"

namespace mavis::features {

struct AprilTagOptions {
  // libapriltag's quad_decimate: quads are searched at this reduction (faster, fewer far tags);
  // the corners are then refined at full resolution.
  double quad_decimate = 1.0;
  double quad_sigma = 0.0;            // Gaussian blur before the quad search, pixels
  int max_hamming = 0;                // bit errors corrected; > 0 accepts more false detections
  double min_decision_margin = 25.0;  // libapriltag's decode quality; below: rejected
  int threads = 1;                    // deterministic and cheap enough for 640x480

  void Check() const;  // throws InvalidOptions naming the field
};

struct AprilTagDetection {
  int id = -1;
  std::array<Eigen::Vector2d, 4> corners_px;  // bottom-left, bottom-right, top-right, top-left
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  int hamming = 0;
  double decision_margin = 0.0;
};

// The marker's corners in its own frame, in the order of AprilTagDetection::corners_px.
std::array<Eigen::Vector3d, 4> AprilTagCorners(double size_m);

// T_world_marker of an upright marker (its y along world +z, z up being the world's convention)
// centred at centre_world and facing along facing_world (a wall's inward normal; its vertical
// part is dropped). MAVIS_CHECK: a facing direction with no horizontal part.
SE3d UprightMarkerPose(const Eigen::Vector3d& centre_world, const Eigen::Vector3d& facing_world);

class AprilTagDetector {
 public:
  explicit AprilTagDetector(const AprilTagOptions& options = {});
  ~AprilTagDetector();
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;

  // `grey`: CV_8UC1, not empty (else MAVIS_CHECK). Detections sorted by id (a marker seen
  // twice in one image is ambiguous: both copies are dropped).
  std::vector<AprilTagDetection> Detect(const cv::Mat& grey) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  AprilTagOptions options_;
};

// The tag36h11 marker `id` as an image: its 8 x 8 black square and data bits plus
// white_border_bits of white around it, pixels_per_bit pixels per bit (nearest neighbour),
// CV_8UC1. Throws InvalidOptions for an id outside the family (0..586).
cv::Mat AprilTagImage(int id, int pixels_per_bit = 16, int white_border_bits = 2);

// Bits of the square the size refers to (8 for tag36h11): a rendered plate of an image with
// white_border_bits is (8 + 2 white_border_bits) / 8 times the marker's size.
int AprilTagBlackSquareBits();

}  // namespace mavis::features
