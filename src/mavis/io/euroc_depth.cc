#include "mavis/io/euroc_depth.h"

#include <cmath>
#include <cstdint>

#include "mavis/base/errors.h"

namespace mavis::io {

namespace {

template <typename T>
void Quantize(const cv::Mat& depth_m, double depth_scale, cv::Mat& raw) {
  for (int r = 0; r < depth_m.rows; ++r) {
    const T* in = depth_m.ptr<T>(r);
    std::uint16_t* out = raw.ptr<std::uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const double z = static_cast<double>(in[c]) * depth_scale;
      // !(z > 0) also catches NaN; +inf is "nothing hit", not a far surface.
      if (!(z > 0.0) || !std::isfinite(z)) {
        out[c] = 0;
      } else {
        out[c] = z >= 65535.0 ? std::uint16_t{65535} : static_cast<std::uint16_t>(std::lround(z));
      }
    }
  }
}

}  // namespace

cv::Mat QuantizeEurocDepth(const cv::Mat& depth_m, double depth_scale) {
  MAVIS_CHECK(depth_scale > 0.0 && std::isfinite(depth_scale), "depth_scale {} must be > 0",
              depth_scale);
  MAVIS_CHECK(depth_m.type() == CV_32FC1 || depth_m.type() == CV_64FC1,
              "depth must be CV_32FC1 or CV_64FC1 metres, got type {}", depth_m.type());
  cv::Mat raw(depth_m.rows, depth_m.cols, CV_16UC1);
  if (depth_m.type() == CV_32FC1) {
    Quantize<float>(depth_m, depth_scale, raw);
  } else {
    Quantize<double>(depth_m, depth_scale, raw);
  }
  return raw;
}

cv::Mat DequantizeEurocDepth(const cv::Mat& raw, double depth_scale) {
  MAVIS_CHECK(depth_scale > 0.0 && std::isfinite(depth_scale), "depth_scale {} must be > 0",
              depth_scale);
  MAVIS_CHECK(raw.type() == CV_16UC1, "raw depth must be CV_16UC1, got type {}", raw.type());
  cv::Mat depth_m(raw.rows, raw.cols, CV_32FC1);
  for (int r = 0; r < raw.rows; ++r) {
    const std::uint16_t* in = raw.ptr<std::uint16_t>(r);
    float* out = depth_m.ptr<float>(r);
    for (int c = 0; c < raw.cols; ++c) {
      out[c] = static_cast<float>(static_cast<double>(in[c]) / depth_scale);
    }
  }
  return depth_m;
}

}  // namespace mavis::io
