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

// Grey levels at or beyond these are treated as saturated: they carry no brightness model.
constexpr double kDark = 3.0;
constexpr double kBright = 252.0;

// Grey level below which a fraction p of the histogram's pixels lie (linear in each bin).
double Quantile(const std::vector<double>& cdf, double p) {
  const auto it = std::lower_bound(cdf.begin(), cdf.end(), p);
  const int bin = static_cast<int>(it - cdf.begin());
  if (bin >= 256) return 255.0;
  const double below = bin == 0 ? 0.0 : cdf[bin - 1];
  const double mass = cdf[bin] - below;
  return bin - 0.5 + (mass > 0.0 ? (p - below) / mass : 0.5);
}

std::vector<double> Cdf(const cv::Mat& image) {
  std::vector<double> hist(256, 0.0);
  // Every other pixel of every other row: the quantiles do not need more.
  for (int v = 0; v < image.rows; v += 2) {
    const unsigned char* row = image.ptr<unsigned char>(v);
    for (int u = 0; u < image.cols; u += 2) hist[row[u]] += 1.0;
  }
  double total = 0.0;
  for (double& h : hist) {
    total += h;
    h = total;
  }
  for (double& h : hist) h /= total;
  return hist;
}

// Bilinear grey level; false outside the image.
bool Sample(const cv::Mat& image, double u, double v, double* value) {
  if (u < 0.0 || v < 0.0 || u > image.cols - 1.0 || v > image.rows - 1.0) return false;
  const int u0 = std::min(static_cast<int>(u), image.cols - 2);
  const int v0 = std::min(static_cast<int>(v), image.rows - 2);
  const double fu = u - u0, fv = v - v0;
  const unsigned char* r0 = image.ptr<unsigned char>(v0) + u0;
  const unsigned char* r1 = image.ptr<unsigned char>(v0 + 1) + u0;
  *value = (1 - fv) * ((1 - fu) * r0[0] + fu * r0[1]) + fv * ((1 - fu) * r1[0] + fu * r1[1]);
  return true;
}

// Robust line fit y = gain x + bias (Huber IRLS, scale from the median absolute residual).
bool FitGain(const std::vector<double>& x, const std::vector<double>& y, KltGain* g) {
  const size_t n = x.size();
  if (n < 3) return false;
  double a = g->gain, b = g->bias;
  std::vector<double> r(n), absr(n);
  for (int iteration = 0; iteration < 6; ++iteration) {
    for (size_t i = 0; i < n; ++i) {
      r[i] = y[i] - (a * x[i] + b);
      absr[i] = std::abs(r[i]);
    }
    std::nth_element(absr.begin(), absr.begin() + n / 2, absr.end());
    const double k = 1.345 * std::max(1.4826 * absr[n / 2], 0.5);
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t i = 0; i < n; ++i) {
      const double w = std::abs(r[i]) <= k ? 1.0 : k / std::abs(r[i]);
      sw += w;
      sx += w * x[i];
      sy += w * y[i];
      sxx += w * x[i] * x[i];
      sxy += w * x[i] * y[i];
    }
    const double det = sw * sxx - sx * sx;
    if (!(det > 1e-9 * sw * sw)) return false;  // no spread of grey levels: gain unobservable
    a = (sw * sxy - sx * sy) / det;
    b = (sy - a * sx) / sw;
  }
  if (!std::isfinite(a) || !std::isfinite(b)) return false;
  g->gain = a;
  g->bias = b;
  g->num_samples = static_cast<int>(n);
  return true;
}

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
  MAVIS_CHECK_OPTION_GT(max_gain, 1.0);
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

KltGain KltTracker::EstimateGainFromQuantiles(const cv::Mat& prev, const cv::Mat& next) const {
  MAVIS_CHECK(!prev.empty() && !next.empty() && prev.type() == CV_8UC1 && next.type() == CV_8UC1,
              "EstimateGainFromQuantiles needs two non-empty 8-bit grey images");
  const std::vector<double> cdf_prev = Cdf(prev);
  const std::vector<double> cdf_next = Cdf(next);
  std::vector<double> x, y;
  for (int k = 1; k < 50; ++k) {
    const double qp = Quantile(cdf_prev, 0.02 * k);
    const double qn = Quantile(cdf_next, 0.02 * k);
    if (qp < kDark || qp > kBright || qn < kDark || qn > kBright) continue;
    x.push_back(qp);
    y.push_back(qn);
  }
  KltGain g;
  if (!FitGain(x, y, &g) || g.gain > options_.max_gain || g.gain < 1.0 / options_.max_gain) {
    return KltGain{};
  }
  return g;
}

std::vector<KltPoint> KltTracker::Track(const KltPyramid& prev, const KltPyramid& next,
                                        std::span<const Eigen::Vector2d> prev_uv,
                                        std::span<const Eigen::Vector2d> predicted_uv,
                                        KltGain* gain) const {
  MAVIS_CHECK(!prev.empty() && !next.empty(), "KltTracker::Track needs two built pyramids");
  MAVIS_CHECK(prev.size() == next.size(), "pyramids of different image sizes");
  MAVIS_CHECK(prev.window_size_px() >= options_.window_size_px &&
                  next.window_size_px() >= options_.window_size_px,
              "pyramid built for a smaller window");
  MAVIS_CHECK(predicted_uv.empty() || predicted_uv.size() == prev_uv.size(),
              "{} predictions for {} points", predicted_uv.size(), prev_uv.size());
  if (gain != nullptr) *gain = KltGain{};
  if (!options_.gain_compensation) {
    return TrackLevels(prev, next.levels(), next.size(), prev_uv, predicted_uv);
  }

  const cv::Mat prev_image = prev.image();
  const cv::Mat next_image = next.image();
  KltPyramid compensated;
  // The new pyramid in the previous image's brightness; the identity needs no copy.
  auto track_with = [&](const KltGain& g) {
    if (std::abs(g.gain - 1.0) < 1e-3 && std::abs(g.bias) < 0.1) {
      return TrackLevels(prev, next.levels(), next.size(), prev_uv, predicted_uv);
    }
    cv::Mat mapped;
    next_image.convertTo(mapped, CV_8U, 1.0 / g.gain, -g.bias / g.gain);
    BuildPyramid(mapped, &compensated);
    return TrackLevels(prev, compensated.levels(), next.size(), prev_uv, predicted_uv);
  };
  KltGain estimate = EstimateGainFromQuantiles(prev_image, next_image);
  std::vector<KltPoint> result = track_with(estimate);

  // Refinement from the tracked windows: the quantiles also see what moved in or out of view.
  // Window means, not pixel pairs: interpolating the new image smooths its pixels (which would
  // flatten a pixel-wise slope) but not their mean. A window holding a saturated pixel in
  // either image is left out; that depends on the brightness (x), not on the residual, so it
  // does not bias the fit.
  const int h = options_.window_size_px / 2;
  std::vector<double> x, y;
  for (size_t i = 0; i < result.size(); ++i) {
    if (result[i].status != KltStatus::kTracked) continue;
    const Eigen::Vector2d& p0 = prev_uv[i];
    const Eigen::Vector2d& p1 = result[i].uv_px;
    double sum_a = 0.0, sum_b = 0.0;
    int n = 0;
    bool usable = true;
    for (int dv = -h; dv <= h && usable; ++dv) {
      for (int du = -h; du <= h; ++du) {
        double a = 0.0, b = 0.0;
        if (!Sample(prev_image, p0.x() + du, p0.y() + dv, &a) ||
            !Sample(next_image, p1.x() + du, p1.y() + dv, &b) || a < kDark || a > kBright ||
            b < kDark || b > kBright) {
          usable = false;
          break;
        }
        sum_a += a;
        sum_b += b;
        ++n;
      }
    }
    if (!usable || n == 0) continue;
    x.push_back(sum_a / n);
    y.push_back(sum_b / n);
  }
  KltGain refined = estimate;
  double x_min = 255.0, x_max = 0.0;
  for (double v : x) {
    x_min = std::min(x_min, v);
    x_max = std::max(x_max, v);
  }
  // Ten windows whose means span 10 grey levels pin the gain to a few percent.
  if (x.size() >= 10 && x_max - x_min >= 10.0 && FitGain(x, y, &refined) &&
      refined.gain <= options_.max_gain && refined.gain >= 1.0 / options_.max_gain) {
    refined.refined = true;
    // Re-track only when the refinement changes the prediction of a mid-grey by > 0.5 levels.
    if (std::abs((refined.gain - estimate.gain) * 128.0 + refined.bias - estimate.bias) > 0.5) {
      result = track_with(refined);
    }
    estimate = refined;
  }
  if (gain != nullptr) *gain = estimate;
  return result;
}

std::vector<KltPoint> KltTracker::TrackLevels(const KltPyramid& prev,
                                              const std::vector<cv::Mat>& next_levels,
                                              const cv::Size& next_size,
                                              std::span<const Eigen::Vector2d> prev_uv,
                                              std::span<const Eigen::Vector2d> predicted_uv) const {
  std::vector<KltPoint> result(prev_uv.size());
  if (prev_uv.empty()) return result;
  const int next_num_levels = static_cast<int>(next_levels.size()) / 2;

  const cv::Size window(options_.window_size_px, options_.window_size_px);
  const int max_level = std::min({options_.num_levels, prev.num_levels(), next_num_levels}) - 1;
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                  options_.max_iterations, options_.epsilon_px);
  const std::vector<cv::Point2f> p0 = ToCv(prev_uv);
  std::vector<cv::Point2f> p1 = predicted_uv.empty() ? p0 : ToCv(predicted_uv);
  std::vector<std::uint8_t> status;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(prev.levels(), next_levels, p0, p1, status, error, window, max_level,
                           criteria, cv::OPTFLOW_USE_INITIAL_FLOW, options_.min_eigenvalue);

  const double b = options_.border_px;
  const double max_u = next_size.width - 1.0 - b;
  const double max_v = next_size.height - 1.0 - b;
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
  cv::calcOpticalFlowPyrLK(next_levels, prev.levels(), forward, back, status, error, window,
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
