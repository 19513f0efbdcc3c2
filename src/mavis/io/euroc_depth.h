#pragma once

// The depth images of mavis' EuRoC/ASL extension (<cam>_depth/data/<t_ns>.png, docs/io.md):
// 16-bit unsigned single-channel PNG holding round(z_m * depth_scale), z the distance along the
// camera's optical axis; 0 means no depth and values clamp to 65535 (65.535 m at the default
// scale of 1000, millimetres). So a depth survives the round trip to within 0.5 / depth_scale m.

#include <opencv2/core/mat.hpp>

namespace mavis::io {

inline constexpr double kEurocDefaultDepthScale = 1000.0;  // PNG value per metre: millimetres

// CV_32FC1 or CV_64FC1 metres -> CV_16UC1. Pixels that are not finite or not > 0 become 0 (no
// depth); depths beyond 65535 / depth_scale clamp to 65535.
cv::Mat QuantizeEurocDepth(const cv::Mat& depth_m, double depth_scale = kEurocDefaultDepthScale);

// CV_16UC1 -> CV_32FC1 metres (value / depth_scale); 0 stays 0.
cv::Mat DequantizeEurocDepth(const cv::Mat& raw, double depth_scale = kEurocDefaultDepthScale);

}  // namespace mavis::io
