#include "mavis/recon/edge_extraction.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"

namespace mavis::recon {

void EdgeOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(min_length_px, 0.0);
  MAVIS_CHECK_OPTION_GT(sample_spacing_px, 0.0);
  MAVIS_CHECK_OPTION_GE(max_segments, 0);
  MAVIS_CHECK_OPTION_GE(border_margin_px, 0.0);
}

std::vector<EdgePolyline> ExtractEdgePolylines(const cv::Mat& grey, const EdgeOptions& options) {
  options.Check();
  MAVIS_CHECK(grey.type() == CV_8UC1, "edge extraction needs an 8-bit grey image");
  std::vector<EdgePolyline> polylines;
  if (options.max_segments == 0 || grey.empty()) return polylines;

  cv::Ptr<cv::LineSegmentDetector> lsd = cv::createLineSegmentDetector(cv::LSD_REFINE_STD);
  std::vector<cv::Vec4f> lines;
  lsd->detect(grey, lines);

  struct Segment {
    Eigen::Vector2d a, b;
    double length;
  };
  std::vector<Segment> segments;
  const double m = options.border_margin_px;
  const Eigen::Vector2d lo(m, m);
  const Eigen::Vector2d hi(grey.cols - 1 - m, grey.rows - 1 - m);
  for (const cv::Vec4f& l : lines) {
    Eigen::Vector2d a(l[0], l[1]);
    Eigen::Vector2d b(l[2], l[3]);
    a = a.cwiseMax(lo).cwiseMin(hi);
    b = b.cwiseMax(lo).cwiseMin(hi);
    const double length = (b - a).norm();
    if (length >= options.min_length_px) segments.push_back({a, b, length});
  }
  std::sort(segments.begin(), segments.end(),
            [](const Segment& x, const Segment& y) { return x.length > y.length; });
  if (static_cast<int>(segments.size()) > options.max_segments) {
    segments.resize(options.max_segments);
  }
  polylines.reserve(segments.size());
  for (const Segment& s : segments) {
    const int pieces =
        std::max(1, static_cast<int>(std::round(s.length / options.sample_spacing_px)));
    EdgePolyline line;
    line.reserve(pieces + 1);
    for (int k = 0; k <= pieces; ++k) {
      const double t = static_cast<double>(k) / pieces;
      line.push_back(s.a + t * (s.b - s.a));
    }
    polylines.push_back(std::move(line));
  }
  return polylines;
}

}  // namespace mavis::recon
