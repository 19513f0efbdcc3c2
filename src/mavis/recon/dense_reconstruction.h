#pragma once

// Dense reconstruction from a SparseModel: the fast linear triangle-mesh multi-view stereo of the
// thesis (docs/mvs.md). Per reference image an edge-constrained Delaunay mesh with one inverse
// depth per vertex is solved by a few linear (Gauss-Newton) steps against 2-4 neighbour views;
// the per-image meshes are rasterised to depth maps, filtered by cross-view consistency, fused
// into an oriented point cloud and meshed by screened Poisson reconstruction.

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "mavis/geometry/point_cloud.h"
#include "mavis/geometry/sparse_model.h"
#include "mavis/geometry/triangle_mesh.h"
#include "mavis/recon/depth_maps.h"

namespace mavis::recon {

struct DenseOptions {
  // Images are resized by this factor before stereo (intrinsics scaled alike); 1 = as given.
  double image_scale = 1.0;

  // Neighbour selection for each reference image.
  int min_neighbors = 2;
  int max_neighbors = 4;
  double min_triangulation_angle_deg = 3.0;  // a neighbour's baseline angle at the scene
  double max_view_angle_deg = 50.0;          // angle between the optical axes
  int min_shared_points = 10;                // sparse points seen by both images

  // Mesh construction: image line segments (LSD) become constraint polylines.
  double edge_sample_spacing_px = 8.0;  // spacing of vertices along edge polylines
  double min_edge_length_px = 20.0;     // shorter segments are dropped
  int max_edge_segments = 400;          // the longest ones are kept
  double border_spacing_px = 40.0;      // image-border vertex spacing
  double grid_spacing_px = 24.0;        // fill vertices in empty regions (0: none)

  // Energy and solver.
  int pyramid_levels = 2;       // coarse to fine: level L works on the image downscaled 2^L
  int iterations = 4;           // Gauss-Newton steps per level
  int fine_iterations = 3;      // steps at full resolution; < 0: `iterations` (3: as accurate
                                // as 4 on the structure bench, 10 % less solve time)
  double sample_step_px = 2.0;  // photo-consistency samples on this pixel grid in each triangle
  double photo_weight = 1.0;    // per sample, on intensities in [0, 1]
  double anchor_weight = 4.0;   // per sparse point, on inverse depth relative to its value
  double smooth_weight = 0.3;   // hinge term on unconstrained interior edges
  double edge_smooth_factor = 0.05;  // hinge weight multiplier on edges snapped to image edges
  double huber_intensity = 0.1;      // robust photometric loss threshold
  double max_photo_residual =
      0.25;  // triangles with a larger RMS error after the solve are dropped
  double max_grazing_angle_deg = 80.0;  // triangles seen more obliquely are dropped
  double min_texture_gradient = 0.004;  // mean |grad I| (per pixel, I in [0, 1]) to keep a triangle

  // Fusion.
  int min_consistent_views = 2;           // other depth maps that agree (>= 1)
  int fusion_check_views = 6;             // depth maps each point is checked against
  double max_relative_depth_diff = 0.01;  // |z_i - z_j| / z_j for agreement
  double max_normal_angle_deg = 60.0;     // oriented point vs viewing ray at the reference
  int fusion_pixel_step = 2;              // back-project every n-th pixel
  double voxel_size_m = 0.0;  // voxel merging of the fused cloud; 0: the pixel footprint at the
                              // median depth times fusion_pixel_step

  // Poisson surface.
  bool build_surface = true;
  int poisson_depth = 9;
  double poisson_density_quantile = 0.05;  // trim vertices with density below this quantile
  double surface_max_distance_m = 0.0;     // > 0: also trim vertices farther from the cloud
  // Only fused points inside this box are meshed (all are returned): Poisson's octree spans its
  // input, so ground seen far away by a high view would coarsen the surface of the object.
  // Empty (the default): no crop.
  Eigen::AlignedBox3d surface_region;

  // A depth map passed for reuse is fused as it is while its pose stays this close to the
  // image's (known-pose SfM refines the pose priors a little on every run).
  double reuse_max_translation_m = 0.01;
  double reuse_max_rotation_deg = 0.1;

  int num_threads = 2;           // 0: all hardware threads
  bool keep_depth_maps = false;  // DenseResult::depth_maps (diagnostics, evaluation)

  void Check() const;  // throws InvalidOptions naming the field
};

// What happened to one reference image.
struct DepthMeshStats {
  std::uint32_t image_id = 0;
  bool solved = false;      // false: no usable neighbours or too few vertices
  std::string skip_reason;  // when !solved
  int num_neighbors = 0;
  int num_vertices = 0;
  int num_triangles = 0;
  int num_constraint_edges = 0;
  int num_anchors = 0;
  bool reused = false;              // the depth map came from reuse_depth_maps
  double initial_photo_rmse = 0.0;  // intensity units [0, 1], at the finest level
  double final_photo_rmse = 0.0;
  double valid_fraction = 0.0;  // pixels with a depth after bad-triangle removal
  double seconds = 0.0;
};

struct DenseTimings {
  double mesh_s = 0.0;     // edges + constrained Delaunay (summed over images)
  double solve_s = 0.0;    // linear MVS (summed over images)
  double depth_s = 0.0;    // wall: meshing + solve + rasterisation of all images
  double fusion_s = 0.0;   // wall
  double poisson_s = 0.0;  // wall
  double total_s = 0.0;    // wall
  double cpu_s = 0.0;      // process CPU time during the call (all threads)
  // CPU seconds per stage, summed over the images (thread CPU time: meaningful on a loaded
  // machine where the wall times are not).
  double prepare_cpu_s = 0.0;  // undistortion, resizing, pyramids
  double mesh_cpu_s = 0.0;     // edges + constrained Delaunay
  double solve_cpu_s = 0.0;    // linear MVS
  double raster_cpu_s = 0.0;   // depth maps
  double fusion_cpu_s = 0.0;   // process CPU time of fusion
  double poisson_cpu_s = 0.0;  // process CPU time of Poisson and trimming
};

struct DenseResult {
  PointCloud fused_points;             // world frame, normals and colours set
  TriangleMesh surface;                // empty unless options.build_surface
  std::vector<DepthMeshStats> images;  // one per model.images entry, same order
  // When options.keep_depth_maps: one per model.images entry (empty where not solved).
  std::vector<DepthMap> depth_maps;
  DenseTimings timings;
  int num_solved_images() const;
};

// images[i] belongs to model.images[i] (CV_8UC1 or CV_8UC3 BGR; empty for unregistered images).
// Throws InputError when fewer than two registered images with pixels are given or the image
// sizes disagree with their cameras; images that share no view are reported per image.
// reuse_depth_maps (indexed like model.images, e.g. an earlier result's depth_maps): an image
// whose entry has its size and (within reuse_max_*) its pose is not solved again, its map (with
// its own pose) is fused as it is; the
// active-modeling loop reconstructs the same images again and again as new ones arrive.
DenseResult ReconstructDense(const SparseModel& model, const std::vector<cv::Mat>& images,
                             const DenseOptions& options,
                             const std::function<void(int done, int total)>& progress = {},
                             const std::vector<DepthMap>* reuse_depth_maps = nullptr);

}  // namespace mavis::recon
