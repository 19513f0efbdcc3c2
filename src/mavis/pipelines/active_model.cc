#include "mavis/pipelines/active_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/nbv/coverage_confidence.h"
#include "mavis/pipelines/internal/capture_reconstruction.h"
#include "mavis/pipelines/internal/structure_studio.h"
#include "mavis/pipelines/plan_flight.h"

namespace mavis::pipelines {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPi = 3.14159265358979323846;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// CPU time of the process: planning runs alone, so this is its cost on a machine shared with
// other work, where the wall time says little.
double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::vector<nbv::CameraView> Views(const ActiveModelOptions& options,
                                   const std::vector<SE3d>& T_world_cams) {
  std::vector<nbv::CameraView> views;
  for (const SE3d& T : T_world_cams) views.push_back(nbv::WithPose(options.camera, T));
  return views;
}

}  // namespace

void ActiveModelOptions::Check() const {
  camera.Check();
  if (fly_vehicle) flight.Check();
  MAVIS_CHECK_OPTION_GE(initial_views, 3);
  MAVIS_CHECK_OPTION_GT(circle_radius_m, 0.0);
  MAVIS_CHECK_OPTION_GT(circle_height_m, 0.0);
  MAVIS_CHECK_OPTION_GE(max_iterations, 0);
  MAVIS_CHECK_OPTION_GE(views_per_iteration, 1);
  MAVIS_CHECK_OPTION_GE(min_coverage_gain, 0.0);
  MAVIS_CHECK_OPTION_GT(region_half_size_m, 0.0);
  MAVIS_CHECK_OPTION_GE(region_half_size_y_m, 0.0);
  MAVIS_CHECK_OPTION_GT(region_height_m, 0.0);
  MAVIS_CHECK_OPTION_GE(match_neighbors, 1);
  MAVIS_CHECK_OPTION_GT(confidence_radius_m, 0.0);
  MAVIS_CHECK_OPTION_GT(tau_m, 0.0);
  sift.Check();
  sfm.Check();
  dense.Check();
  coverage.Check();
}

recon::DenseOptions ActiveModelOptions::DefaultDenseOptions() {
  recon::DenseOptions dense;
  dense.poisson_density_quantile = 0.0;
  dense.surface_max_distance_m = 0.1;
  return dense;
}

Eigen::AlignedBox3d ActiveModelOptions::RegionOfInterest() const {
  const Eigen::Vector3d half(region_half_size_m,
                             region_half_size_y_m > 0.0 ? region_half_size_y_m : region_half_size_m,
                             0.0);
  Eigen::Vector3d lo = look_at_world - half;
  Eigen::Vector3d hi = look_at_world + half;
  lo.z() = planner.ground_z_m - 0.5;
  hi.z() = planner.ground_z_m + region_height_m;
  return Eigen::AlignedBox3d(lo, hi);
}

ActiveModelResult RunActiveModel(const ActiveModelOptions& options,
                                 const ActiveModelProgress& progress) {
  options.Check();
  const auto start = Clock::now();
  auto say = [&](const std::string& message) {
    spdlog::info("model: {}", message);
    if (progress) progress(message);
  };
  ActiveModelResult result;
  result.camera_path = options.fly_vehicle ? "bebop2 on its estimate" : "kinematic";
  internal::StructureStudio studio(options.scene_seed, options.texel_scale, options.camera,
                                   options.tau_m);
  result.ground_truth = studio.ground_truth();
  result.observable_ground_truth = studio.observable_ground_truth();
  result.observable_fraction = studio.observable_fraction();
  const internal::CaptureReconstructionOptions recon_options =
      internal::ReconstructionOptionsOf(options, options.reuse_depth_maps);

  internal::CaptureState state;
  auto capture = [&](const SE3d& T_world_cam, int iteration) {
    state.images.push_back(studio.Render(T_world_cam));
    state.T_world_cams.push_back(T_world_cam);
    result.T_world_cams.push_back(T_world_cam);
    result.image_iteration.push_back(iteration);
  };

  // Flies a path through capture poses (on its vertices) and captures the images: with the
  // simulated vehicle on its own estimate (plan_flight.h), the images are rendered where it
  // truly is when it captures; kinematically, where the plan says.
  // The flown vehicle between flights: where it truly hovers and what it believes (the next
  // plan starts from its belief, and its estimator keeps its drift).
  std::optional<PlanFlightStart> vehicle;
  auto fly = [&](const Eigen::Vector3d& start_world, const std::vector<Eigen::Vector3d>& waypoints,
                 const std::vector<SE3d>& requests, int iteration) -> FlightLeg {
    FlightLeg leg;
    const auto t0 = Clock::now();
    if (!options.fly_vehicle) {
      for (const SE3d& T : requests) capture(T, iteration);
      for (const Eigen::Vector3d& p : waypoints) {
        if (!result.flight_path_world.empty() && (p - result.flight_path_world.back()).norm() == 0)
          continue;
        result.flight_path_world.push_back(p);
      }
      leg.num_captured = static_cast<int>(requests.size());
      leg.render_s = SecondsSince(t0);
      return leg;
    }
    PlanFlightOptions flight = options.flight;
    flight.seed = options.flight.seed + static_cast<std::uint64_t>(iteration);
    const PlanFlightResult r =
        FlyPlan(vehicle ? *vehicle : PlanFlightStart::At(start_world), waypoints, requests, flight);
    vehicle = PlanFlightStart::ContinueFrom(r);
    leg.flight_s = r.duration_s;
    leg.tracking_rms_m = r.tracking_rms_m;
    leg.tracking_max_m = r.tracking_max_m;
    leg.final_drift_m = r.final_drift_m;
    leg.status = r.message.empty() ? PlanFlightStatusName(r.status) : r.message;
    const auto t1 = Clock::now();
    for (const PlanCapture& c : r.captures) {
      if (!c.captured) {
        ++leg.num_missed;
        continue;
      }
      capture(c.T_world_cam_true, iteration);
      ++leg.num_captured;
      leg.max_capture_error_m = std::max(leg.max_capture_error_m, c.position_error_m);
    }
    leg.render_s = SecondsSince(t1);
    for (const StampedPose& p : r.true_path)
      result.flight_path_world.push_back(p.T_world_x.translation());
    result.flight_duration_s += r.duration_s;
    return leg;
  };

  // 0. The initial circle, counter-clockwise from the south; the vehicle starts at its first
  // view.
  std::vector<Eigen::Vector3d> circle;
  std::vector<SE3d> circle_views;
  for (int i = 0; i < options.initial_views; ++i) {
    const double a = -0.5 * kPi + 2.0 * kPi * i / options.initial_views;
    const Eigen::Vector3d p =
        options.look_at_world + Eigen::Vector3d(options.circle_radius_m * std::cos(a),
                                                options.circle_radius_m * std::sin(a), 0.0);
    circle.emplace_back(p.x(), p.y(), options.circle_height_m);
    circle_views.push_back(nbv::LookAt(circle.back(), options.look_at_world));
  }
  FlightLeg leg = fly(circle.front(), circle, circle_views, 0);
  say(fmt::format(
      "initial circle: {} of {} views captured{}", leg.num_captured, circle_views.size(),
      options.fly_vehicle
          ? fmt::format(" in {:.0f} s of flight, tracking {:.3f} m RMS, capture error "
                        "<= {:.3f} m ({})",
                        leg.flight_s, leg.tracking_rms_m, leg.max_capture_error_m, leg.status)
          : std::string(" (kinematic camera)")));
  int new_views = leg.num_captured;
  auto t = Clock::now();

  nbv::NbvPlannerOptions planner = options.planner;
  const Eigen::AlignedBox3d region = options.RegionOfInterest();
  planner.region_min = region.min();
  planner.region_max = region.max();
  planner.max_views = options.views_per_iteration;

  for (int iteration = 0;; ++iteration) {
    ActiveIteration it;
    it.index = iteration;
    it.num_images = static_cast<int>(state.images.size());
    it.num_new_views = new_views;
    it.flight = leg;
    say(fmt::format("iteration {}: reconstructing {} images", iteration, it.num_images));
    t = Clock::now();
    internal::CaptureReconstruction rec = internal::ReconstructCapture(recon_options, &state);
    it.recon_s = SecondsSince(t);
    it.mvs_s = rec.mvs_s;
    it.num_reused_depth_maps = rec.num_reused_depth_maps;
    if (!rec.failure.empty()) {
      result.stop_reason = "reconstruction failed: " + rec.failure;
      result.iterations.push_back(std::move(it));
      break;
    }
    it.num_registered = rec.model.NumRegistered();
    it.num_sparse_points = static_cast<int>(rec.model.points.size());
    it.surface = std::move(rec.dense.surface);
    it.num_surface_faces = static_cast<int>(it.surface.triangles.size());

    t = Clock::now();
    const std::vector<nbv::CameraView> views = Views(options, state.T_world_cams);
    const nbv::CoverageResult coverage =
        nbv::EvaluateCoverage(it.surface, views, options.coverage,
                              it.surface.triangles.empty()
                                  ? std::vector<double>{}
                                  : nbv::FaceSupportConfidence(it.surface, rec.dense.fused_points,
                                                               options.confidence_radius_m));
    it.coverage = nbv::SummarizeInBox(coverage, planner.region_min, planner.region_max);
    for (const nbv::FaceCoverage& f : coverage.faces) it.face_states.push_back(f.state);
    it.coverage_s = SecondsSince(t);
    const internal::ModelEvaluation evaluation = studio.Evaluate(it.surface);
    it.accuracy = evaluation.accuracy;
    it.observable = evaluation.observable;
    say(fmt::format(
        "iteration {}: {} faces, region {:.1f}% reconstructed, {:.1f}% weak; completeness of the "
        "observable surface {:.1f}% / {:.1f}% at tau / 2 tau (of all {:.1f}% / {:.1f}%), mean "
        "error {:.3f} m",
        iteration, it.num_surface_faces, 100.0 * it.coverage.reconstructed_fraction(),
        100.0 * it.coverage.weak_fraction(), 100.0 * it.observable.completeness_tau,
        100.0 * it.observable.completeness_2tau, 100.0 * it.accuracy.completeness_tau,
        100.0 * it.accuracy.completeness_2tau, it.accuracy.mean_m));

    const bool last = iteration >= options.max_iterations;
    const bool small_gain =
        iteration > 0 && it.coverage.reconstructed_fraction() -
                                 result.iterations.back().coverage.reconstructed_fraction() <
                             options.min_coverage_gain;
    if (last || small_gain) {
      result.stop_reason = last ? fmt::format("{} iterations flown", options.max_iterations)
                                : "coverage gain below min_coverage_gain";
      result.iterations.push_back(std::move(it));
      break;
    }
    t = Clock::now();
    const double plan_cpu = ProcessCpuSeconds();
    const Eigen::Vector3d from =
        vehicle ? vehicle->p_world_estimated : result.flight_path_world.back();
    it.plan = nbv::PlanNextBestViews(it.surface, coverage, views, options.camera, from, planner);
    it.plan_s = SecondsSince(t);
    it.plan_cpu_s = ProcessCpuSeconds() - plan_cpu;
    if (it.plan.status != nbv::PlanStatus::kOk) {
      result.stop_reason =
          fmt::format("planner: {}: {}", nbv::PlanStatusName(it.plan.status), it.plan.message);
      result.iterations.push_back(std::move(it));
      break;
    }
    say(
        fmt::format("iteration {}: planned {} views on {} plane(s) in {:.2f} s ({:.2f} CPU s), "
                    "path {:.1f} m",
                    iteration, it.plan.views.size(), it.plan.plane_heights_m.size(), it.plan_s,
                    it.plan_cpu_s, it.plan.path_length_m));
    std::vector<SE3d> requests;
    for (const nbv::PlannedView& v : it.plan.views) requests.push_back(v.T_world_cam);
    leg = fly(from, it.plan.path_world, requests, iteration + 1);
    new_views = leg.num_captured;
    if (options.fly_vehicle) {
      say(
          fmt::format("iteration {}: flown in {:.0f} s, {} captured, {} missed, tracking {:.3f} m "
                      "RMS, capture error <= {:.3f} m",
                      iteration, leg.flight_s, leg.num_captured, leg.num_missed, leg.tracking_rms_m,
                      leg.max_capture_error_m));
    }
    result.iterations.push_back(std::move(it));
  }
  double length = 0.0;
  for (std::size_t i = 1; i < result.flight_path_world.size(); ++i) {
    length += (result.flight_path_world[i] - result.flight_path_world[i - 1]).norm();
  }
  result.flight_length_m = length;
  result.min_distance_to_scene_m = studio.MinDistanceToScene(result.flight_path_world);
  result.wall_s = SecondsSince(start);
  return result;
}

}  // namespace mavis::pipelines
