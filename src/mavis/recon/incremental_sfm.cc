#include "mavis/recon/incremental_sfm.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/geometry/two_view_geometry.h"
#include "mavis/recon/internal/model_merge.h"
#include "mavis/recon/internal/sfm_mapper.h"

namespace mavis::recon {

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct InitialPair {
  int pair_index = -1;
  TwoViewResult geometry;
};

// The verified pair whose two-view geometry triangulates the most points with enough parallax.
InitialPair ChooseInitialPair(const SfmProblem& problem, const internal::SfmMapper& mapper,
                              const SfmOptions& options, double min_parallax_deg, int min_inliers,
                              const std::vector<char>& allowed_images = {}) {
  std::vector<int> order;
  for (int p = 0; p < static_cast<int>(problem.pairs.size()); ++p) {
    if (!allowed_images.empty() &&
        (!allowed_images[problem.pairs[p].image1] || !allowed_images[problem.pairs[p].image2])) {
      continue;
    }
    if (problem.pairs[p].verified &&
        static_cast<int>(problem.pairs[p].inliers.size()) >= min_inliers) {
      order.push_back(p);
    }
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return problem.pairs[a].inliers.size() > problem.pairs[b].inliers.size();
  });
  if (static_cast<int>(order.size()) > options.init_max_pairs_tried) {
    order.resize(options.init_max_pairs_tried);
  }
  InitialPair best;
  for (const int p : order) {
    const ImagePairMatches& pair = problem.pairs[p];
    std::vector<Eigen::Vector2d> x1, x2;
    for (const FeatureMatch& m : pair.inliers) {
      x1.push_back(mapper.normalized(pair.image1)[m.feature1]);
      x2.push_back(mapper.normalized(pair.image2)[m.feature2]);
    }
    TwoViewOptions to;
    to.focal_px = 0.5 * (mapper.focal(pair.image1) + mapper.focal(pair.image2));
    to.max_error_px = options.max_reprojection_error_px;
    to.min_inliers = min_inliers;
    to.min_parallax_deg = min_parallax_deg;
    to.min_point_parallax_deg = options.min_triangulation_angle_deg;
    to.ransac.seed = options.seed + static_cast<std::uint64_t>(p);
    to.ransac.max_iterations = 2000;
    TwoViewResult geometry = EstimateTwoViewGeometry(x1, x2, to);
    if (!geometry.success) {
      spdlog::debug("sfm: pair {}-{} rejected for initialisation: {}", pair.image1, pair.image2,
                    geometry.message);
      continue;
    }
    if (best.pair_index < 0 || geometry.num_triangulated > best.geometry.num_triangulated) {
      best.pair_index = p;
      best.geometry = std::move(geometry);
    }
  }
  return best;
}

// Next-best-view registration until no image can be added; local BA after each, global BA when
// the model has grown.
void RegisterRemaining(internal::SfmMapper& mapper, const SfmOptions& options,
                       const SfmProgress& progress, SfmReport& report) {
  const int n = mapper.num_images();
  std::vector<int> attempts(n, 0);
  std::vector<std::string> last_failure(n);
  // A failed image is retried only once it sees more of the model than when it failed.
  std::vector<int> visible_at_failure(n, 0);
  std::vector<char> two_view_tried(n, 0);
  std::vector<char> active_search_tried(n, 0);
  int registered_at_global = mapper.num_registered();
  while (true) {
    int best = -1, best_visible = 0;
    for (int i = 0; i < n; ++i) {
      if (mapper.registered(i) || attempts[i] >= options.max_registration_attempts) continue;
      const int visible = mapper.NumVisiblePoints(i);
      if (attempts[i] > 0 && visible < 1.2 * visible_at_failure[i]) continue;
      if (visible > best_visible) {
        best = i;
        best_visible = visible;
      }
    }
    auto t0 = Clock::now();
    if (best >= 0 && best_visible >= options.min_pnp_inliers) {
      const PnpResult pnp = mapper.Register(best);
      report.timings.registration_s += SecondsSince(t0);
      if (!pnp.success) {
        ++attempts[best];
        visible_at_failure[best] = best_visible;
        last_failure[best] = pnp.message;
        spdlog::debug("sfm: image {} not registered: {}", best, pnp.message);
        continue;
      }
    } else {
      // No image sees enough of the model for PnP: register from the two-view geometry with a
      // registered neighbour (each image once per model growth), most visible points first.
      best = -1;
      if (options.active_search && mapper.has_descriptors()) {
        // 2D-3D matching first: every registered view of a point votes for it, so it does not
        // hinge on one neighbour's pair geometry as the two-view path does.
        std::vector<int> order;
        for (int i = 0; i < n; ++i) {
          if (!mapper.registered(i) && !active_search_tried[i]) order.push_back(i);
        }
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
          return mapper.NumVisiblePoints(a) > mapper.NumVisiblePoints(b);
        });
        for (const int i : order) {
          active_search_tried[i] = 1;
          const PnpResult r = mapper.RegisterByActiveSearch(i);
          if (r.success) {
            spdlog::debug("sfm: image {} registered by {}", i, r.message);
            best = i;
            break;
          }
          spdlog::debug("sfm: image {} not registered by 2D-3D matching: {}", i, r.message);
          last_failure[i] = r.message;
        }
      }
      if (best < 0 && options.two_view_registration) {
        std::vector<int> order;
        for (int i = 0; i < n; ++i) {
          if (!mapper.registered(i) && !two_view_tried[i]) order.push_back(i);
        }
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
          return mapper.NumVisiblePoints(a) > mapper.NumVisiblePoints(b);
        });
        for (const int i : order) {
          two_view_tried[i] = 1;
          const PnpResult r = mapper.RegisterFromNeighbor(i, options.min_two_view_scale_points);
          if (r.success) {
            spdlog::debug("sfm: image {} registered by {}", i, r.message);
            best = i;
            break;
          }
          last_failure[i] = r.message;
        }
      }
      report.timings.registration_s += SecondsSince(t0);
      if (best < 0) break;
    }
    std::fill(two_view_tried.begin(), two_view_tried.end(), 0);
    std::fill(active_search_tried.begin(), active_search_tried.end(), 0);
    t0 = Clock::now();
    if (options.projection_search) mapper.ExtendByProjection(best);
    mapper.TriangulateImage(best);
    report.timings.triangulation_s += SecondsSince(t0);
    t0 = Clock::now();
    std::vector<int> free = mapper.CovisibleImages(best, options.local_ba_num_images);
    free.insert(free.begin(), best);
    mapper.Adjust(free, options.local_ba_iterations);
    ++report.num_local_ba;
    report.timings.bundle_adjustment_s += SecondsSince(t0);
    t0 = Clock::now();
    mapper.FilterPoints();
    report.timings.filtering_s += SecondsSince(t0);
    if (mapper.num_registered() >= options.global_ba_growth * registered_at_global) {
      t0 = Clock::now();
      mapper.Adjust({}, options.global_ba_iterations);
      ++report.num_global_ba;
      report.timings.bundle_adjustment_s += SecondsSince(t0);
      t0 = Clock::now();
      mapper.FilterPoints();
      mapper.Retriangulate();
      report.timings.filtering_s += SecondsSince(t0);
      registered_at_global = mapper.num_registered();
    }
    if (progress) progress(mapper.num_registered(), n);
  }
  for (int i = 0; i < n; ++i) {
    if (mapper.registered(i)) continue;
    const int visible = mapper.NumVisiblePoints(i);
    std::string why = !last_failure[i].empty()
                          ? last_failure[i]
                          : fmt::format("sees {} triangulated points, needs {}", visible,
                                        options.min_pnp_inliers);
    report.unregistered.push_back(std::to_string(i) + ": " + why);
  }
}

// The initial pair (strict, then relaxed) among the allowed images (all when empty).
InitialPair ChooseInitialPairRelaxed(const SfmProblem& problem, const internal::SfmMapper& mapper,
                                     const SfmOptions& options,
                                     const std::vector<char>& allowed_images = {}) {
  InitialPair init = ChooseInitialPair(problem, mapper, options, options.init_min_parallax_deg,
                                       options.init_min_inliers, allowed_images);
  if (init.pair_index < 0) {
    // Small baselines or weak texture: accept what the two-view geometry itself accepts.
    init = ChooseInitialPair(problem, mapper, options, 1.0, std::min(options.init_min_inliers, 30),
                             allowed_images);
  }
  return init;
}

// Two-view start of a model on the chosen pair: poses, points, bundle adjustment, filtering.
void Initialize(const SfmProblem& problem, internal::SfmMapper& mapper, const SfmOptions& options,
                const InitialPair& init, SfmReport& report) {
  const ImagePairMatches& pair = problem.pairs[init.pair_index];
  mapper.SetPose(pair.image1, SE3d(), false);
  mapper.SetPose(pair.image2, init.geometry.T_2_1, false);
  mapper.TriangulateImage(pair.image2);
  const int num_initial_points = mapper.num_points();
  const BundleReport ba = mapper.Adjust({}, options.global_ba_iterations);
  ++report.num_global_ba;
  const int num_deleted = mapper.FilterPoints();
  spdlog::debug("sfm: initial BA {:.2f} -> {:.2f} px, {} of {} points removed: {}",
                ba.initial_rms_px, ba.final_rms_px, num_deleted, num_initial_points, ba.message);
}

void AddTimings(const SfmTimings& from, SfmTimings& to) {
  to.initialization_s += from.initialization_s;
  to.registration_s += from.registration_s;
  to.triangulation_s += from.triangulation_s;
  to.bundle_adjustment_s += from.bundle_adjustment_s;
  to.filtering_s += from.filtering_s;
}

// Grows a second model from the best pair of the images `mapper` has not registered and merges
// it into `mapper`. Returns the images added (none when no pair starts a model or the models
// cannot be related).
std::vector<int> GrowAndMergeSecondModel(const SfmProblem& problem, internal::SfmMapper& mapper,
                                         const SfmOptions& options, SfmReport& report) {
  const int n = mapper.num_images();
  std::vector<char> unregistered(n, 0);
  for (int i = 0; i < n; ++i) unregistered[i] = mapper.registered(i) ? 0 : 1;
  auto t0 = Clock::now();
  internal::SfmMapper second(problem, options);
  const InitialPair init = ChooseInitialPairRelaxed(problem, second, options, unregistered);
  if (init.pair_index < 0) {
    report.timings.initialization_s += SecondsSince(t0);
    spdlog::debug("sfm: no pair of the unregistered images starts a second model");
    return {};
  }
  SfmReport sub;
  Initialize(problem, second, options, init, sub);
  sub.timings.initialization_s = SecondsSince(t0);
  RegisterRemaining(second, options, {}, sub);
  t0 = Clock::now();
  second.Adjust({}, options.global_ba_iterations);
  second.FilterPoints();
  sub.timings.bundle_adjustment_s += SecondsSince(t0);
  AddTimings(sub.timings, report.timings);
  report.num_local_ba += sub.num_local_ba;
  report.num_global_ba += sub.num_global_ba + 1;
  const internal::ModelMergeEstimate merge =
      internal::EstimateModelMerge(problem, mapper, second, options);
  const ImagePairMatches& pair = problem.pairs[init.pair_index];
  spdlog::info("sfm: second model from {} - {}: {} images; merge: {}",
               problem.images[pair.image1].name, problem.images[pair.image2].name,
               second.num_registered(), merge.message);
  if (!merge.success) return {};
  t0 = Clock::now();
  const std::vector<int> added = internal::MergeModelPoses(mapper, second, merge.sim3_1_2);
  for (const int i : added) mapper.TriangulateImage(i);
  mapper.Retriangulate();
  report.timings.triangulation_s += SecondsSince(t0);
  t0 = Clock::now();
  mapper.Adjust({}, options.global_ba_iterations);
  ++report.num_global_ba;
  report.timings.bundle_adjustment_s += SecondsSince(t0);
  t0 = Clock::now();
  mapper.FilterPoints();
  mapper.Retriangulate();
  report.timings.filtering_s += SecondsSince(t0);
  ++report.num_merged_models;
  return added;
}

void Finish(internal::SfmMapper& mapper, const SfmOptions& options, SfmReport& report) {
  auto t0 = Clock::now();
  mapper.Retriangulate();
  report.timings.triangulation_s += SecondsSince(t0);
  for (int round = 0; round < 2; ++round) {
    t0 = Clock::now();
    const BundleReport ba = mapper.Adjust({}, options.global_ba_iterations);
    spdlog::debug("sfm: global BA {:.3f} -> {:.3f} px ({} residuals): {}", ba.initial_rms_px,
                  ba.final_rms_px, ba.num_residuals, ba.message);
    ++report.num_global_ba;
    report.timings.bundle_adjustment_s += SecondsSince(t0);
    t0 = Clock::now();
    mapper.FilterPoints();
    if (round == 0) mapper.Retriangulate();
    report.timings.filtering_s += SecondsSince(t0);
  }
}

SfmResult MakeResult(const SfmProblem& problem, const internal::SfmMapper& mapper, SfmReport report,
                     Clock::time_point start) {
  SfmResult result;
  result.model = mapper.ToModel();
  // Unregistered reasons carry the image index; name the file instead.
  for (std::string& line : report.unregistered) {
    const std::size_t colon = line.find(':');
    const int index = std::stoi(line.substr(0, colon));
    line = problem.images[index].name + line.substr(colon);
  }
  report.num_images = mapper.num_images();
  report.num_registered = mapper.num_registered();
  report.num_points = static_cast<int>(result.model.points.size());
  report.num_tracks = static_cast<int>(mapper.tracks().tracks.size());
  report.mean_reprojection_error_px = result.model.MeanReprojectionErrorPx();
  std::size_t elements = 0;
  for (const SparsePoint& p : result.model.points) elements += p.track.size();
  report.mean_track_length = result.model.points.empty()
                                 ? 0.0
                                 : static_cast<double>(elements) / result.model.points.size();
  report.success = report.num_registered >= 2 && report.num_points > 0;
  if (report.success) {
    report.message = fmt::format("{} of {} images registered, {} points, {:.2f} px mean error",
                                 report.num_registered, report.num_images, report.num_points,
                                 report.mean_reprojection_error_px);
  }
  report.timings.total_s = SecondsSince(start);
  result.report = std::move(report);
  return result;
}

}  // namespace

void SfmOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(init_min_inliers, 8);
  MAVIS_CHECK_OPTION_GT(init_min_parallax_deg, 0.0);
  MAVIS_CHECK_OPTION_GT(init_max_pairs_tried, 0);
  MAVIS_CHECK_OPTION_GE(min_pnp_inliers, 4);
  MAVIS_CHECK_OPTION_GT(pnp_max_error_px, 0.0);
  MAVIS_CHECK_OPTION_GT(max_registration_attempts, 0);
  MAVIS_CHECK_OPTION_GE(min_two_view_scale_points, 3);
  MAVIS_CHECK_OPTION_GT(active_search_max_ratio, 0.0);
  MAVIS_CHECK_OPTION_GT(active_search_max_distance, 0.0);
  MAVIS_CHECK_OPTION_GE(active_search_min_inliers, 4);
  MAVIS_CHECK_OPTION_GT(projection_search_px, 0.0);
  MAVIS_CHECK_OPTION_GT(projection_search_max_ratio, 0.0);
  MAVIS_CHECK_OPTION_GT(projection_search_max_distance, 0.0);
  MAVIS_CHECK_OPTION_GE(max_merged_models, 0);
  MAVIS_CHECK_OPTION_GT(merge_max_rotation_spread_deg, 0.0);
  MAVIS_CHECK_OPTION_GT(max_reprojection_error_px, 0.0);
  MAVIS_CHECK_OPTION_GE(min_triangulation_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_GE(local_ba_num_images, 0);
  MAVIS_CHECK_OPTION_GT(global_ba_growth, 1.0);
  MAVIS_CHECK_OPTION_GT(huber_px, 0.0);
  MAVIS_CHECK_OPTION_GT(local_ba_iterations, 0);
  MAVIS_CHECK_OPTION_GT(global_ba_iterations, 0);
  MAVIS_CHECK_OPTION_GT(num_threads, 0);
  MAVIS_CHECK_OPTION_GT(prior_sigma_position_m, 0.0);
  MAVIS_CHECK_OPTION_GT(prior_sigma_rotation_deg, 0.0);
}

SfmResult RunIncrementalSfm(const SfmProblem& problem, const SfmOptions& options,
                            const SfmProgress& progress) {
  options.Check();
  const auto start = Clock::now();
  internal::SfmMapper mapper(problem, options);
  SfmReport report;
  auto t0 = Clock::now();
  const InitialPair init = ChooseInitialPairRelaxed(problem, mapper, options);
  report.timings.initialization_s = SecondsSince(t0);
  if (init.pair_index < 0) {
    int verified = 0;
    for (const ImagePairMatches& pair : problem.pairs) verified += pair.verified ? 1 : 0;
    report.message =
        verified == 0 ? fmt::format(
                            "no image pair of {} images shares enough verified matches: the images "
                            "do not overlap (or lack texture)",
                            problem.images.size())
                      : fmt::format(
                            "none of the {} verified image pairs gives a two-view start (too "
                            "little parallax or too few matches)",
                            verified);
    SfmResult result;
    result.model = mapper.ToModel();
    result.report = std::move(report);
    result.report.num_images = mapper.num_images();
    result.report.timings.total_s = SecondsSince(start);
    return result;
  }
  const ImagePairMatches& pair = problem.pairs[init.pair_index];
  report.initial_pair = {pair.image1, pair.image2};
  spdlog::info("sfm: initial pair {} - {} ({} matches, {} points, median parallax {:.1f} deg)",
               problem.images[pair.image1].name, problem.images[pair.image2].name,
               pair.inliers.size(), init.geometry.num_triangulated,
               init.geometry.median_parallax_deg);
  Initialize(problem, mapper, options, init, report);
  report.timings.initialization_s = SecondsSince(t0);
  if (progress) progress(mapper.num_registered(), mapper.num_images());
  RegisterRemaining(mapper, options, progress, report);
  for (int k = 0; k < options.max_merged_models && mapper.num_registered() < mapper.num_images();
       ++k) {
    if (GrowAndMergeSecondModel(problem, mapper, options, report).empty()) break;
    if (progress) progress(mapper.num_registered(), mapper.num_images());
    report.unregistered.clear();  // RegisterRemaining lists the ones still left
    RegisterRemaining(mapper, options, progress, report);
  }
  Finish(mapper, options, report);
  return MakeResult(problem, mapper, std::move(report), start);
}

SfmResult RunKnownPoseSfm(const SfmProblem& problem,
                          const std::vector<std::optional<SE3d>>& T_cam_world,
                          const SfmOptions& options, const SfmProgress& progress) {
  options.Check();
  MAVIS_CHECK(T_cam_world.size() == problem.images.size(), "{} poses for {} images",
              T_cam_world.size(), problem.images.size());
  const int num_known = static_cast<int>(std::count_if(
      T_cam_world.begin(), T_cam_world.end(), [](const auto& T) { return T.has_value(); }));
  MAVIS_CHECK(num_known >= 2, "known-pose SfM needs two known poses, got {}", num_known);
  const auto start = Clock::now();
  internal::SfmMapper mapper(problem, options);
  SfmReport report;
  for (int i = 0; i < mapper.num_images(); ++i) {
    if (T_cam_world[i]) mapper.SetPose(i, *T_cam_world[i], true);
  }
  auto t0 = Clock::now();
  mapper.Retriangulate();
  report.timings.triangulation_s += SecondsSince(t0);
  t0 = Clock::now();
  mapper.Adjust({}, options.global_ba_iterations);
  ++report.num_global_ba;
  report.timings.bundle_adjustment_s += SecondsSince(t0);
  mapper.FilterPoints();
  // A pose prior far enough off that few of its image's observations agree with the points
  // (those the other images triangulated) is replaced by PnP on them; the prior still pulls.
  bool relocalized = false;
  for (int i = 0; i < mapper.num_images(); ++i) {
    if (!T_cam_world[i] || mapper.NumActiveObservations(i) >= 0.5 * mapper.NumVisiblePoints(i))
      continue;
    const PnpResult pnp = mapper.RelocalizeImage(i);
    spdlog::info("sfm: pose prior of {} disagrees with the points; PnP: {}", problem.images[i].name,
                 pnp.success ? fmt::format("{} inliers", pnp.num_inliers) : pnp.message);
    relocalized = relocalized || pnp.success;
  }
  if (relocalized) {
    mapper.Retriangulate();
    mapper.Adjust({}, options.global_ba_iterations);
    ++report.num_global_ba;
    mapper.FilterPoints();
  }
  if (progress) progress(mapper.num_registered(), mapper.num_images());
  RegisterRemaining(mapper, options, progress, report);
  Finish(mapper, options, report);
  return MakeResult(problem, mapper, std::move(report), start);
}

}  // namespace mavis::recon
