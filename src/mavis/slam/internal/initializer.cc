#include "mavis/slam/internal/initializer.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "mavis/geometry/two_view_geometry.h"

namespace mavis::slam::internal {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

}  // namespace

Initializer::Initializer(const SlamOptions& options, double focal_px)
    : options_(options), focal_px_(focal_px) {}

void Initializer::AddReference(Timestamp t_ns, const cv::Mat& image,
                               const std::vector<Track>& tracks) {
  InitReference ref;
  ref.t_ns = t_ns;
  ref.image = image.clone();
  ref.tracks = tracks;
  for (int i = 0; i < static_cast<int>(tracks.size()); ++i) ref.index[tracks[i].id] = i;
  references_.push_back(std::move(ref));
  // The oldest candidate stays while it spans the frames (a slow camera needs its long
  // baseline); the newer ones make room, the oldest of them first.
  while (static_cast<int>(references_.size()) > options_.init_max_references) {
    references_.erase(references_.begin() + (references_.size() > 1 ? 1 : 0));
  }
  frames_since_reference_ = 0;
}

InitAttempt Initializer::Step(Timestamp t_ns, const cv::Mat& image,
                              const std::vector<Track>& tracks, const MetricMotionFn& metric) {
  InitAttempt out;
  const int need = options_.init_min_inliers;
  ++frames_since_reference_;
  if (references_.empty()) {
    if (static_cast<int>(tracks.size()) < need) {
      out.reason =
          fmt::format("only {} corners in the image, need {} (dark, blurred or texture-poor view)",
                      tracks.size(), need);
      return out;
    }
    AddReference(t_ns, image, tracks);
    out.reason = fmt::format("first keyframe candidate set with {} tracks; waiting for motion",
                             tracks.size());
    return out;
  }
  // The oldest candidate first: the longest baseline. The reason reported is the one of the
  // oldest candidate that still spans the frame (the most informative), else why none does.
  std::optional<InitAttempt> spanning_reason, dead_reason;
  std::vector<char> dead(references_.size(), 0);
  for (std::size_t i = 0; i < references_.size(); ++i) {
    bool spans = false;
    InitAttempt attempt = TryPair(references_[i], t_ns, tracks, metric, &spans);
    if (attempt.success) {
      used_ = std::move(references_[i]);
      references_.clear();
      return attempt;
    }
    if (!spans) {
      dead[i] = 1;
      if (!dead_reason) dead_reason = std::move(attempt);
    } else if (!spanning_reason) {
      spanning_reason = std::move(attempt);
    }
  }
  std::deque<InitReference> alive;
  for (std::size_t i = 0; i < references_.size(); ++i) {
    if (!dead[i]) alive.push_back(std::move(references_[i]));
  }
  references_ = std::move(alive);
  if ((references_.empty() || frames_since_reference_ >= options_.init_reference_interval) &&
      static_cast<int>(tracks.size()) >= need) {
    AddReference(t_ns, image, tracks);
  }
  out = spanning_reason ? std::move(*spanning_reason) : std::move(*dead_reason);
  return out;
}

InitAttempt Initializer::TryPair(const InitReference& ref, Timestamp t_ns,
                                 const std::vector<Track>& tracks, const MetricMotionFn& metric,
                                 bool* spans) {
  InitAttempt out;
  const int need = options_.init_min_inliers;
  std::vector<Eigen::Vector2d> x_ref, x_cur;
  std::vector<features::TrackId> ids;
  std::vector<double> flow_px;
  for (const Track& t : tracks) {
    const auto it = ref.index.find(t.id);
    if (it == ref.index.end()) continue;
    const Track& r = ref.tracks[it->second];
    x_ref.push_back(r.xn);
    x_cur.push_back(t.xn);
    ids.push_back(t.id);
    flow_px.push_back((t.uv_px - r.uv_px).norm());
  }
  const int spanning = static_cast<int>(ids.size());
  const int ref_count = static_cast<int>(ref.tracks.size());
  *spans = spanning >= need && spanning >= options_.init_min_surviving_ratio * ref_count;
  if (!*spans) {
    out.reason = fmt::format(
        "only {} tracks span the candidate pair, need {}: the first keyframe candidate is "
        "replaced (too fast or too much rotation)",
        spanning, std::max<int>(need, std::ceil(options_.init_min_surviving_ratio * ref_count)));
    return out;
  }

  // Parallax needs at least this much image motion; below it the two-view fit is not tried.
  const double median_flow_px = Median(flow_px);
  const double min_flow_px =
      0.5 * focal_px_ * std::tan(options_.init_min_median_parallax_deg / kRadToDeg);
  if (median_flow_px < min_flow_px) {
    out.reason = fmt::format(
        "median image motion {:.1f} px since the first keyframe candidate, a parallax of {} deg "
        "needs more: move the camera sideways",
        median_flow_px, options_.init_min_median_parallax_deg);
    return out;
  }

  TwoViewOptions tv;
  tv.focal_px = focal_px_;
  tv.max_error_px = options_.init_max_error_px;
  tv.min_inliers = need;
  tv.min_parallax_deg = options_.init_min_median_parallax_deg;
  tv.max_behind_ratio = options_.init_max_behind_ratio;
  tv.ransac.seed = options_.seed + static_cast<std::uint64_t>(attempts_++);
  tv.ransac.max_iterations = 200;
  const TwoViewResult two_view = EstimateTwoViewGeometry(x_ref, x_cur, tv);
  out.median_parallax_deg = two_view.median_parallax_deg;
  if (!two_view.success) {
    out.reason = fmt::format("{} tracks span the pair: {}", spanning, two_view.message);
    if (two_view.failure == TwoViewFailure::kTooLittleParallax &&
        two_view.model == TwoViewModel::kHomography) {
      out.reason += " (rotation without translation gives no depth: translate the camera)";
    }
    return out;
  }
  if (two_view.num_triangulated < need) {
    out.reason = fmt::format("only {} of {} spanning tracks triangulated, need {}",
                             two_view.num_triangulated, spanning, need);
    return out;
  }
  // Below the thesis' median the pair must still hold enough well-conditioned points (forward
  // motion: the points off the focus of expansion).
  if (two_view.median_parallax_deg < options_.init_min_parallax_deg) {
    const Eigen::Vector3d center_cur =
        -(two_view.T_2_1.rotation().inverse() * two_view.T_2_1.translation());
    int wide = 0;
    for (int i = 0; i < spanning; ++i) {
      if (!two_view.triangulated_mask[i]) continue;
      const Eigen::Vector3d& X = two_view.points_1[i];
      const double c = X.dot(X - center_cur) / (X.norm() * (X - center_cur).norm());
      wide += std::acos(std::clamp(c, -1.0, 1.0)) * kRadToDeg >= options_.init_min_parallax_deg;
    }
    if (wide < options_.init_min_wide_points) {
      out.reason = fmt::format(
          "{} tracks span the pair: median parallax {:.2f} deg < {} deg and only {} points "
          "triangulated with {} deg or more, need {}: move the camera further or sideways",
          spanning, two_view.median_parallax_deg, options_.init_min_parallax_deg, wide,
          options_.init_min_parallax_deg, options_.init_min_wide_points);
      return out;
    }
  }

  double scale = 1.0;
  if (metric) {
    const std::optional<Eigen::Vector3d> t_metric = metric(ref.t_ns, t_ns);
    if (!t_metric) {
      out.reason = "the metric motion between the candidate keyframes is not known yet";
      return out;
    }
    if (t_metric->norm() < options_.init_min_metric_translation_m) {
      out.reason = fmt::format("metric translation {:.3f} m < {} m", t_metric->norm(),
                               options_.init_min_metric_translation_m);
      return out;
    }
    // The two-view translation is t_cur_ref; the camera centre of cur in ref is -R^T t.
    const Eigen::Vector3d c_ref =
        -(two_view.T_2_1.rotation().inverse() * two_view.T_2_1.translation());
    const double cos_angle = c_ref.normalized().dot(t_metric->normalized());
    const double angle_deg = std::acos(std::clamp(cos_angle, -1.0, 1.0)) * kRadToDeg;
    if (angle_deg > options_.init_max_direction_error_deg) {
      out.reason =
          fmt::format("two-view translation is {:.0f} deg from the metric motion (> {} deg)",
                      angle_deg, options_.init_max_direction_error_deg);
      return out;
    }
    scale = t_metric->norm();
  }

  out.success = true;
  out.scale = scale;
  out.T_cur_ref = SE3d(two_view.T_2_1.rotation(), two_view.T_2_1.translation() * scale);
  for (int i = 0; i < spanning; ++i) {
    if (!two_view.triangulated_mask[i]) continue;
    out.track_ids.push_back(ids[i]);
    out.points_ref.push_back(two_view.points_1[i] * scale);
  }
  return out;
}

}  // namespace mavis::slam::internal
