#pragma once

// Image edges for the depth meshes of linear MVS: straight line segments (OpenCV's LSD) on the
// grey image, resampled to polylines whose vertices become Delaunay vertices and whose pieces
// become constraint edges, so that depth creases and jumps can follow image edges.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace mavis::recon {

struct EdgeOptions {
  double min_length_px = 20.0;     // shorter segments are dropped
  double sample_spacing_px = 8.0;  // polyline vertex spacing along a segment
  int max_segments = 400;          // the longest ones are kept
  double border_margin_px = 2.0;   // segments are clipped this far inside the image
  void Check() const;
};

// One edge polyline: points along a straight image edge, in pixels (OpenCV convention).
using EdgePolyline = std::vector<Eigen::Vector2d>;

// grey: CV_8UC1. Polylines hold at least two points each.
std::vector<EdgePolyline> ExtractEdgePolylines(const cv::Mat& grey, const EdgeOptions& options);

}  // namespace mavis::recon
