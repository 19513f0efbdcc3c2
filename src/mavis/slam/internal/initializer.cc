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

void Initializer::SetReference(Timestamp t_ns, const cv::Mat& image,
                               const std::vector<Track>& tracks) {
  InitReference ref;
  ref.t_ns = t_ns;
  ref.image = image.clone();
  ref.tracks = tracks;
  for (int i = 0; i < static_cast<int>(tracks.size()); ++i) ref.index[tracks[i].id] = i;
  reference_ = std::move(ref);
}

InitAttempt Initializer::Step(Timestamp t_ns, const cv::Mat& image,
                              const std::vector<Track>& tracks, const MetricMotionFn& metric) {
  InitAttempt out;
  const int need = options_.init_min_inliers;
  if (!reference_) {
    if (static_cast<int>(tracks.size()) < need) {
      out.reason =
          fmt::format("only {} corners in the image, need {} (dark, blurred or texture-poor view)",
                      tracks.size(), need);
      return out;
    }
    SetReference(t_ns, image, tracks);
    out.reason = fmt::format("first keyframe candidate set with {} tracks; waiting for motion",
                             tracks.size());
    return out;
  }

  std::vector<Eigen::Vector2d> x_ref, x_cur;
  std::vector<features::TrackId> ids;
  std::vector<double> flow_px;
  for (const Track& t : tracks) {
    const auto it = reference_->index.find(t.id);
    if (it == reference_->index.end()) continue;
    const Track& r = reference_->tracks[it->second];
    x_ref.push_back(r.xn);
    x_cur.push_back(t.xn);
    ids.push_back(t.id);
    flow_px.push_back((t.uv_px - r.uv_px).norm());
  }
  const int spanning = static_cast<int>(ids.size());
  const int ref_count = static_cast<int>(reference_->tracks.size());
  if (spanning < need || spanning < options_.init_min_surviving_ratio * ref_count) {
    out.reason = fmt::format(
        "only {} tracks span the candidate pair, need {}: the first keyframe candidate is "
        "replaced (too fast or too much rotation)",
        spanning, std::max<int>(need, std::ceil(options_.init_min_surviving_ratio * ref_count)));
    if (static_cast<int>(tracks.size()) >= need) {
      SetReference(t_ns, image, tracks);
    } else {
      reference_.reset();
    }
    return out;
  }

  // Parallax needs at least this much image motion; below it the two-view fit is not tried.
  const double median_flow_px = Median(flow_px);
  const double min_flow_px = 0.5 * focal_px_ * std::tan(options_.init_min_parallax_deg / kRadToDeg);
  if (median_flow_px < min_flow_px) {
    out.reason = fmt::format(
        "median image motion {:.1f} px since the first keyframe candidate, a parallax of {} deg "
        "needs more: move the camera sideways",
        median_flow_px, options_.init_min_parallax_deg);
    return out;
  }

  TwoViewOptions tv;
  tv.focal_px = focal_px_;
  tv.max_error_px = options_.init_max_error_px;
  tv.min_inliers = need;
  tv.min_parallax_deg = options_.init_min_parallax_deg;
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

  double scale = 1.0;
  if (metric) {
    const std::optional<Eigen::Vector3d> t_metric = metric(reference_->t_ns, t_ns);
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
