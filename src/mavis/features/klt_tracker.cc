#include "mavis/features/klt_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "mavis/base/errors.h"

namespace mavis::features {
namespace {

std::vector<cv::Point2f> ToCv(std::span<const Eigen::Vector2d> points) {
  std::vector<cv::Point2f> out;
  out.reserve(points.size());
  for (const Eigen::Vector2d& p : points) {
    out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  return out;
}

bool Finite(const cv::Point2f& p) { return std::isfinite(p.x) && std::isfinite(p.y); }

}  // namespace

void KltTrackerOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(window_size_px, 5);
  if (window_size_px % 2 == 0) {
    throw InvalidOptions(
        fmt::format("invalid option: window_size_px = {}, must be odd", window_size_px));
  }
  MAVIS_CHECK_OPTION_GE(num_levels, 1);
  MAVIS_CHECK_OPTION_LE(num_levels, 8);
  MAVIS_CHECK_OPTION_GT(max_iterations, 0);
  MAVIS_CHECK_OPTION_GT(epsilon_px, 0.0);
  MAVIS_CHECK_OPTION_GE(min_eigenvalue, 0.0);
  MAVIS_CHECK_OPTION_GT(max_forward_backward_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(border_px, 0.0);
}

std::string_view ToString(KltStatus status) {
  switch (status) {
    case KltStatus::kTracked:
      return "tracked";
    case KltStatus::kNotFound:
      return "not_found";
    case KltStatus::kOutOfImage:
      return "out_of_image";
    case KltStatus::kForwardBackward:
      return "forward_backward";
  }
  return "unknown";
}

KltTracker::KltTracker(const KltTrackerOptions& options) : options_(options) { options_.Check(); }

KltPyramid KltTracker::BuildPyramid(const cv::Mat& image) const {
  KltPyramid pyramid;
  BuildPyramid(image, &pyramid);
  return pyramid;
}

void KltTracker::BuildPyramid(const cv::Mat& image, KltPyramid* pyramid) const {
  MAVIS_CHECK(!image.empty(), "KltTracker needs a non-empty image");
  MAVIS_CHECK(image.type() == CV_8UC1, "KltTracker needs an 8-bit grey image, got {}",
              cv::typeToString(image.type()));
  const cv::Size window(options_.window_size_px, options_.window_size_px);
  // tryReuseInputImage = false: the caller may overwrite its buffer while we keep the pyramid.
  const int max_level =
      cv::buildOpticalFlowPyramid(image, pyramid->levels_, window, options_.num_levels - 1,
                                  /*withDerivatives=*/true, cv::BORDER_REFLECT_101,
                                  cv::BORDER_CONSTANT, /*tryReuseInputImage=*/false);
  pyramid->size_ = image.size();
  pyramid->num_levels_ = max_level + 1;
  pyramid->window_size_px_ = options_.window_size_px;
}

std::vector<KltPoint> KltTracker::Track(const KltPyramid& prev, const KltPyramid& next,
                                        std::span<const Eigen::Vector2d> prev_uv,
                                        std::span<const Eigen::Vector2d> predicted_uv) const {
  MAVIS_CHECK(!prev.empty() && !next.empty(), "KltTracker::Track needs two built pyramids");
  MAVIS_CHECK(prev.size() == next.size(), "pyramids of different image sizes");
  MAVIS_CHECK(prev.window_size_px() >= options_.window_size_px &&
                  next.window_size_px() >= options_.window_size_px,
              "pyramid built for a smaller window");
  MAVIS_CHECK(predicted_uv.empty() || predicted_uv.size() == prev_uv.size(),
              "{} predictions for {} points", predicted_uv.size(), prev_uv.size());
  std::vector<KltPoint> result(prev_uv.size());
  if (prev_uv.empty()) return result;

  const cv::Size window(options_.window_size_px, options_.window_size_px);
  const int max_level = std::min({options_.num_levels, prev.num_levels(), next.num_levels()}) - 1;
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                  options_.max_iterations, options_.epsilon_px);
  const std::vector<cv::Point2f> p0 = ToCv(prev_uv);
  std::vector<cv::Point2f> p1 = predicted_uv.empty() ? p0 : ToCv(predicted_uv);
  std::vector<std::uint8_t> status;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(prev.levels(), next.levels(), p0, p1, status, error, window, max_level,
                           criteria, cv::OPTFLOW_USE_INITIAL_FLOW, options_.min_eigenvalue);

  const double b = options_.border_px;
  const double max_u = next.size().width - 1.0 - b;
  const double max_v = next.size().height - 1.0 - b;
  std::vector<int> candidates;  // forward-tracked, inside the border
  candidates.reserve(p0.size());
  for (size_t i = 0; i < p0.size(); ++i) {
    KltPoint& out = result[i];
    out.uv_px = Eigen::Vector2d(p1[i].x, p1[i].y);
    if (!status[i] || !Finite(p1[i])) {
      out.status = KltStatus::kNotFound;
    } else if (out.uv_px.x() < b || out.uv_px.y() < b || out.uv_px.x() > max_u ||
               out.uv_px.y() > max_v) {
      out.status = KltStatus::kOutOfImage;
    } else {
      out.status = KltStatus::kTracked;
      candidates.push_back(static_cast<int>(i));
    }
  }
  if (!options_.forward_backward_check || candidates.empty()) return result;

  // Back-tracking starts where reversing the prediction puts each point: at its forward result
  // without a prediction (Kalal's scheme), near its start with one (so a prediction that
  // bridged a motion beyond the pyramid's reach is bridged back).
  std::vector<cv::Point2f> forward, back;
  forward.reserve(candidates.size());
  back.reserve(candidates.size());
  for (int i : candidates) {
    forward.push_back(p1[i]);
    const cv::Point2f guess =
        predicted_uv.empty()
            ? p1[i]
            : p0[i] + (p1[i] - cv::Point2f(static_cast<float>(predicted_uv[i].x()),
                                           static_cast<float>(predicted_uv[i].y())));
    back.push_back(guess);
  }
  cv::calcOpticalFlowPyrLK(next.levels(), prev.levels(), forward, back, status, error, window,
                           max_level, criteria, cv::OPTFLOW_USE_INITIAL_FLOW,
                           options_.min_eigenvalue);
  for (size_t k = 0; k < candidates.size(); ++k) {
    KltPoint& out = result[candidates[k]];
    const cv::Point2f& start = p0[candidates[k]];
    if (!status[k] || !Finite(back[k])) {
      out.status = KltStatus::kForwardBackward;
      out.fb_error_px = std::numeric_limits<double>::infinity();
      continue;
    }
    out.fb_error_px = std::hypot(back[k].x - start.x, back[k].y - start.y);
    if (out.fb_error_px > options_.max_forward_backward_error_px) {
      out.status = KltStatus::kForwardBackward;
    }
  }
  return result;
}

}  // namespace mavis::features
