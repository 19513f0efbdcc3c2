#include "mavis/recon/dense_reconstruction.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <mutex>
#include <thread>
#include <unordered_map>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"
#include "mavis/recon/depth_fusion.h"
#include "mavis/recon/depth_maps.h"
#include "mavis/recon/edge_extraction.h"
#include "mavis/recon/inverse_depth_mesh.h"
#include "mavis/recon/linear_mvs.h"
#include "mavis/recon/poisson_surface.h"

namespace mavis::recon {

namespace {

using Clock = std::chrono::steady_clock;

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

constexpr double kDeg = M_PI / 180.0;

// One registered image with pixels, prepared for stereo.
struct View {
  int model_index = -1;
  Pinhole camera;  // of the (scaled, undistorted) pixels
  SE3d T_cam_world;
  Eigen::Vector3d centre_world;
  Eigen::Vector3d axis_world;
  cv::Mat grey, colour;
  ImagePyramid pyramid;
  std::vector<std::int64_t> point_ids;  // sorted, unique
};

struct Candidate {
  int view;
  double score;
};

int NumThreads(int requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

// Runs f(0..n-1) on `threads` threads; the first exception is rethrown after all have joined.
template <typename F>
void ParallelFor(int n, int threads, F&& f) {
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (int i = next++; i < n; i = next++) {
      try {
        f(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, n); ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

View PrepareView(const SparseModel& model, int index, const cv::Mat& image, double scale) {
  const SparseImage& si = model.images[index];
  const SparseCamera* cam = nullptr;
  for (const SparseCamera& c : model.cameras) {
    if (c.id == si.camera_id) cam = &c;
  }
  if (cam == nullptr) {
    throw InputError(si.name, 0, fmt::format("image refers to unknown camera {}", si.camera_id));
  }
  if (image.cols != cam->width || image.rows != cam->height) {
    throw InputError(si.name, 0,
                     fmt::format("image is {}x{} but its camera {} is {}x{}", image.cols,
                                 image.rows, cam->id, cam->width, cam->height));
  }
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw InputError(si.name, 0, "image must be 8-bit grey or BGR colour");
  }
  View v;
  v.model_index = index;
  cv::Mat pixels = image;
  const Pinhole full{cam->fx, cam->fy, cam->cx, cam->cy};
  if (!cam->radtan.isZero()) {
    const cv::Mat K = (cv::Mat_<double>(3, 3) << cam->fx, 0, cam->cx, 0, cam->fy, cam->cy, 0, 0, 1);
    const cv::Mat dist =
        (cv::Mat_<double>(1, 4) << cam->radtan[0], cam->radtan[1], cam->radtan[2], cam->radtan[3]);
    cv::Mat undistorted;
    cv::undistort(image, undistorted, K, dist, K);
    pixels = undistorted;
  }
  if (scale != 1.0) {
    const cv::Size size(std::max(2, static_cast<int>(std::lround(pixels.cols * scale))),
                        std::max(2, static_cast<int>(std::lround(pixels.rows * scale))));
    cv::Mat resized;
    cv::resize(pixels, resized, size, 0, 0, cv::INTER_AREA);
    pixels = resized;
    v.camera = full.Scaled(static_cast<double>(size.width) / image.cols);
  } else {
    v.camera = full;
  }
  if (pixels.channels() == 3) {
    v.colour = pixels;
    cv::cvtColor(pixels, v.grey, cv::COLOR_BGR2GRAY);
  } else {
    v.grey = pixels;
    v.colour = pixels;
  }
  v.T_cam_world = si.T_cam_world;
  const SE3d T_world_cam = si.T_cam_world.inverse();
  v.centre_world = T_world_cam.translation();
  v.axis_world = T_world_cam.rotation().matrix().col(2);
  for (const SparseObservation& o : si.observations) {
    if (o.point_id >= 0) v.point_ids.push_back(o.point_id);
  }
  std::sort(v.point_ids.begin(), v.point_ids.end());
  v.point_ids.erase(std::unique(v.point_ids.begin(), v.point_ids.end()), v.point_ids.end());
  return v;
}

std::vector<std::int64_t> Shared(const View& a, const View& b) {
  std::vector<std::int64_t> out;
  std::set_intersection(a.point_ids.begin(), a.point_ids.end(), b.point_ids.begin(),
                        b.point_ids.end(), std::back_inserter(out));
  return out;
}

}  // namespace

void DenseOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(image_scale, 0.0);
  MAVIS_CHECK_OPTION_LE(image_scale, 1.0);
  MAVIS_CHECK_OPTION_GE(min_neighbors, 1);
  MAVIS_CHECK_OPTION_GE(max_neighbors, min_neighbors);
  MAVIS_CHECK_OPTION_LE(max_neighbors, 8);
  MAVIS_CHECK_OPTION_GE(min_triangulation_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_GT(max_view_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_GE(min_shared_points, 1);
  MAVIS_CHECK_OPTION_GE(num_threads, 0);
  MAVIS_CHECK_OPTION_GE(reuse_max_translation_m, 0.0);
  MAVIS_CHECK_OPTION_GE(reuse_max_rotation_deg, 0.0);
  MAVIS_CHECK_OPTION_GE(fusion_check_views, min_consistent_views);
  EdgeOptions{min_edge_length_px, edge_sample_spacing_px, max_edge_segments, 2.0}.Check();
  DepthMeshOptions{border_spacing_px, grid_spacing_px, 3.0}.Check();
  LinearMvsOptions{pyramid_levels,        iterations,           sample_step_px,
                   photo_weight,          anchor_weight,        smooth_weight,
                   edge_smooth_factor,    huber_intensity,      max_photo_residual,
                   max_grazing_angle_deg, min_texture_gradient, fine_iterations}
      .Check();
  FusionOptions{min_consistent_views, max_relative_depth_diff,
                max_normal_angle_deg, fusion_pixel_step,
                voxel_size_m,         1}
      .Check();
  PoissonOptions{poisson_depth, poisson_density_quantile, surface_max_distance_m, 1}.Check();
}

int DenseResult::num_solved_images() const {
  return static_cast<int>(std::count_if(images.begin(), images.end(),
                                        [](const DepthMeshStats& s) { return s.solved; }));
}

DenseResult ReconstructDense(const SparseModel& model, const std::vector<cv::Mat>& images,
                             const DenseOptions& options,
                             const std::function<void(int done, int total)>& progress,
                             const std::vector<DepthMap>* reuse_depth_maps) {
  options.Check();
  const Clock::time_point t_start = Clock::now();
  const double cpu_start = ProcessCpuSeconds();
  if (images.size() != model.images.size()) {
    throw InputError(
        "sparse model", 0,
        fmt::format("{} images given for {} model images", images.size(), model.images.size()));
  }
  const int threads = NumThreads(options.num_threads);
  DenseResult result;
  result.images.resize(model.images.size());
  std::vector<int> active;
  for (std::size_t i = 0; i < model.images.size(); ++i) {
    result.images[i].image_id = model.images[i].id;
    if (!model.images[i].registered) {
      result.images[i].skip_reason = "not registered";
    } else if (images[i].empty()) {
      result.images[i].skip_reason = "no pixels";
    } else {
      active.push_back(static_cast<int>(i));
    }
  }
  if (active.size() < 2) {
    throw InputError("sparse model", 0,
                     fmt::format("dense reconstruction needs at least two registered images with "
                                 "pixels, got {}",
                                 active.size()));
  }
  std::unordered_map<std::int64_t, int> point_index;
  for (std::size_t p = 0; p < model.points.size(); ++p) {
    point_index[model.points[p].id] = static_cast<int>(p);
  }

  std::vector<View> views(active.size());
  std::vector<double> prepare_cpu(active.size(), 0.0);
  ParallelFor(static_cast<int>(active.size()), threads, [&](int k) {
    const double c0 = ThreadCpuSeconds();
    views[k] = PrepareView(model, active[k], images[active[k]], options.image_scale);
    views[k].pyramid = MakeImagePyramid(views[k].grey, options.pyramid_levels);
    prepare_cpu[k] = ThreadCpuSeconds() - c0;
  });
  for (const double c : prepare_cpu) result.timings.prepare_cpu_s += c;

  // Neighbours for stereo (baseline angle, view angle, shared points) and for fusion checks.
  const int n = static_cast<int>(views.size());
  std::vector<std::vector<int>> stereo(n), fusion(n);
  for (int r = 0; r < n; ++r) {
    std::vector<Candidate> stereo_candidates, fusion_candidates;
    for (int j = 0; j < n; ++j) {
      if (j == r) continue;
      const double axis_angle =
          std::acos(std::clamp(views[r].axis_world.dot(views[j].axis_world), -1.0, 1.0));
      if (axis_angle > options.max_view_angle_deg * kDeg) continue;
      const std::vector<std::int64_t> shared = Shared(views[r], views[j]);
      if (static_cast<int>(shared.size()) < options.min_shared_points) continue;
      fusion_candidates.push_back({j, static_cast<double>(shared.size())});
      std::vector<double> angles;
      const std::size_t stride = std::max<std::size_t>(1, shared.size() / 50);
      for (std::size_t s = 0; s < shared.size(); s += stride) {
        const auto it = point_index.find(shared[s]);
        if (it == point_index.end()) continue;
        const Eigen::Vector3d& X = model.points[it->second].point_world;
        const Eigen::Vector3d a = (views[r].centre_world - X).normalized();
        const Eigen::Vector3d b = (views[j].centre_world - X).normalized();
        angles.push_back(std::acos(std::clamp(a.dot(b), -1.0, 1.0)));
      }
      if (angles.empty()) continue;
      std::nth_element(angles.begin(), angles.begin() + angles.size() / 2, angles.end());
      const double angle_deg = angles[angles.size() / 2] / kDeg;
      if (angle_deg < options.min_triangulation_angle_deg) continue;
      // Prefer angles near 10 degrees: smaller ones resolve depth poorly, larger ones change the
      // appearance of the surface.
      const double w = angle_deg < 10.0 ? angle_deg / 10.0 : 10.0 / angle_deg;
      stereo_candidates.push_back({j, std::min<double>(shared.size(), 300.0) * w});
    }
    auto top = [](std::vector<Candidate> c, int k) {
      std::sort(c.begin(), c.end(),
                [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
      std::vector<int> out;
      for (int i = 0; i < std::min<int>(k, c.size()); ++i) out.push_back(c[i].view);
      return out;
    };
    stereo[r] = top(stereo_candidates, options.max_neighbors);
    fusion[r] = top(fusion_candidates, options.fusion_check_views);
  }

  // Per reference image: mesh, linear MVS, depth map.
  const EdgeOptions edge_options{options.min_edge_length_px, options.edge_sample_spacing_px,
                                 options.max_edge_segments, 2.0};
  const DepthMeshOptions mesh_options{options.border_spacing_px, options.grid_spacing_px, 3.0};
  const LinearMvsOptions mvs_options{
      options.pyramid_levels,        options.iterations,           options.sample_step_px,
      options.photo_weight,          options.anchor_weight,        options.smooth_weight,
      options.edge_smooth_factor,    options.huber_intensity,      options.max_photo_residual,
      options.max_grazing_angle_deg, options.min_texture_gradient, options.fine_iterations};
  std::vector<DepthMap> maps(n);
  std::vector<double> mesh_s(n, 0.0), solve_s(n, 0.0);
  std::vector<double> mesh_cpu(n, 0.0), solve_cpu(n, 0.0), raster_cpu(n, 0.0);
  std::vector<double> median_depth(n, 0.0);
  std::mutex progress_mutex;
  int done = 0;
  const Clock::time_point t_depth = Clock::now();
  ParallelFor(n, threads, [&](int r) {
    const Clock::time_point t0 = Clock::now();
    const double c0 = ThreadCpuSeconds();
    const View& view = views[r];
    DepthMeshStats& stats = result.images[view.model_index];
    stats.num_neighbors = static_cast<int>(stereo[r].size());
    std::vector<DepthAnchor> anchors;
    const int w = view.grey.cols, h = view.grey.rows;
    for (std::int64_t id : view.point_ids) {
      const auto it = point_index.find(id);
      if (it == point_index.end()) continue;
      const Eigen::Vector3d p_cam = view.T_cam_world * model.points[it->second].point_world;
      if (p_cam.z() <= 1e-6) continue;
      const Eigen::Vector2d uv = view.camera.Project(p_cam);
      if (uv.x() < 0 || uv.y() < 0 || uv.x() > w - 1 || uv.y() > h - 1) continue;
      anchors.push_back({uv, 1.0 / p_cam.z()});
    }
    if (static_cast<int>(stereo[r].size()) < options.min_neighbors) {
      stats.skip_reason =
          fmt::format("{} neighbour views (need {}) share >= {} points", stereo[r].size(),
                      options.min_neighbors, options.min_shared_points);
    } else if (anchors.size() < 3) {
      stats.skip_reason = fmt::format("{} sparse points in the image (need 3)", anchors.size());
    } else {
      std::vector<double> z;
      for (const DepthAnchor& a : anchors) z.push_back(1.0 / a.inverse_depth);
      std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
      median_depth[r] = z[z.size() / 2];
    }
    const DepthMap* reuse = nullptr;
    if (reuse_depth_maps != nullptr &&
        view.model_index < static_cast<int>(reuse_depth_maps->size())) {
      const DepthMap& m = (*reuse_depth_maps)[view.model_index];
      const SE3d delta = m.T_cam_world * view.T_cam_world.inverse();
      const double angle_deg =
          Eigen::AngleAxisd(delta.rotation().matrix()).angle() * 180.0 / 3.14159265358979323846;
      const bool same_view = m.width() == w && m.height() == h && !m.depth.empty() &&
                             delta.translation().norm() <= options.reuse_max_translation_m &&
                             angle_deg <= options.reuse_max_rotation_deg;
      if (same_view) reuse = &m;
    }
    if (stats.skip_reason.empty() && reuse != nullptr) {
      // The image and its pose are unchanged: its depth map from an earlier call still holds (new
      // neighbours would refine it, but not enough to pay for a new solve).
      maps[r] =
          DepthMap{reuse->depth.clone(), reuse->normal.clone(), reuse->camera, reuse->T_cam_world};
      stats.solved = true;
      stats.reused = true;
      stats.valid_fraction =
          static_cast<double>(cv::countNonZero(maps[r].depth)) / (static_cast<double>(w) * h);
    } else if (stats.skip_reason.empty()) {
      const std::vector<EdgePolyline> edges = ExtractEdgePolylines(view.grey, edge_options);
      DepthMesh mesh = BuildDepthMesh(w, h, anchors, edges, mesh_options);
      const Clock::time_point t1 = Clock::now();
      const double c1 = ThreadCpuSeconds();
      mesh_s[r] = Seconds(t0, t1);
      mesh_cpu[r] = c1 - c0;
      std::vector<NeighborView> neighbors;
      const SE3d T_ref_world = view.T_cam_world;
      for (int j : stereo[r]) {
        const SE3d T_other_ref = views[j].T_cam_world * T_ref_world.inverse();
        neighbors.push_back({&views[j].pyramid, views[j].camera, T_other_ref.rotation().matrix(),
                             T_other_ref.translation()});
      }
      const LinearMvsSummary s =
          SolveLinearMvs(view.pyramid, view.camera, neighbors, &mesh, mvs_options);
      solve_s[r] = Seconds(t1, Clock::now());
      const double c2 = ThreadCpuSeconds();
      solve_cpu[r] = c2 - c1;
      maps[r] = RasterizeDepthMesh(mesh, view.camera, view.T_cam_world, w, h);
      raster_cpu[r] = ThreadCpuSeconds() - c2;
      stats.solved = true;
      stats.num_vertices = static_cast<int>(mesh.mesh.vertices.size());
      stats.num_triangles = static_cast<int>(mesh.mesh.triangles.size());
      stats.num_constraint_edges = mesh.mesh.num_constraint_edges;
      stats.num_anchors = static_cast<int>(mesh.anchor_vertex.size());
      stats.initial_photo_rmse = s.initial_photo_rmse;
      stats.final_photo_rmse = s.final_photo_rmse;
      stats.valid_fraction =
          static_cast<double>(cv::countNonZero(maps[r].depth)) / (static_cast<double>(w) * h);
    }
    stats.seconds = Seconds(t0, Clock::now());
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(++done, n);
    }
  });
  result.timings.depth_s = Seconds(t_depth, Clock::now());
  for (int r = 0; r < n; ++r) {
    result.timings.mesh_s += mesh_s[r];
    result.timings.solve_s += solve_s[r];
    result.timings.mesh_cpu_s += mesh_cpu[r];
    result.timings.solve_cpu_s += solve_cpu[r];
    result.timings.raster_cpu_s += raster_cpu[r];
  }
  if (result.num_solved_images() == 0) {
    throw InputError("sparse model", 0,
                     fmt::format("no image has {} neighbour views sharing >= {} sparse points "
                                 "(images without overlap?)",
                                 options.min_neighbors, options.min_shared_points));
  }

  // Fusion.
  const Clock::time_point t_fusion = Clock::now();
  const double cpu_fusion = ProcessCpuSeconds();
  FusionOptions fusion_options{options.min_consistent_views, options.max_relative_depth_diff,
                               options.max_normal_angle_deg, options.fusion_pixel_step,
                               options.voxel_size_m,         threads};
  if (fusion_options.voxel_size_m == 0.0) {
    // One fused point per back-projected pixel footprint at the median depth.
    std::vector<double> depths;
    double f = 0.0;
    for (int r = 0; r < n; ++r) {
      if (median_depth[r] > 0.0) {
        depths.push_back(median_depth[r]);
        f += views[r].camera.fx;
      }
    }
    f /= depths.size();
    std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
    fusion_options.voxel_size_m = depths[depths.size() / 2] * options.fusion_pixel_step / f;
  }
  std::vector<cv::Mat> colours(n);
  for (int r = 0; r < n; ++r) colours[r] = views[r].colour;
  result.fused_points = FuseDepthMaps(maps, fusion, colours, fusion_options);
  result.timings.fusion_s = Seconds(t_fusion, Clock::now());
  result.timings.fusion_cpu_s = ProcessCpuSeconds() - cpu_fusion;
  if (options.keep_depth_maps) {
    result.depth_maps.resize(model.images.size());
    for (int r = 0; r < n; ++r) result.depth_maps[views[r].model_index] = std::move(maps[r]);
  }

  if (options.build_surface) {
    const Clock::time_point t_poisson = Clock::now();
    const double cpu_poisson = ProcessCpuSeconds();
    PointCloud cropped;
    const bool crop = !options.surface_region.isEmpty();
    if (crop) {
      for (std::size_t i = 0; i < result.fused_points.size(); ++i) {
        if (!options.surface_region.contains(result.fused_points.points[i])) continue;
        cropped.points.push_back(result.fused_points.points[i]);
        if (!result.fused_points.normals.empty()) {
          cropped.normals.push_back(result.fused_points.normals[i]);
        }
        if (!result.fused_points.colors.empty()) {
          cropped.colors.push_back(result.fused_points.colors[i]);
        }
      }
    }
    result.surface = PoissonSurface(crop ? cropped : result.fused_points,
                                    {options.poisson_depth, options.poisson_density_quantile,
                                     options.surface_max_distance_m, threads});
    result.timings.poisson_s = Seconds(t_poisson, Clock::now());
    result.timings.poisson_cpu_s = ProcessCpuSeconds() - cpu_poisson;
  }
  result.timings.total_s = Seconds(t_start, Clock::now());
  result.timings.cpu_s = ProcessCpuSeconds() - cpu_start;
  return result;
}

}  // namespace mavis::recon
