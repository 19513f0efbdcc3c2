#pragma once

// Fusion of per-image depth maps into one oriented point cloud: a pixel's point is kept when at
// least `min_consistent_views` other depth maps see the same surface there (relative depth
// difference below a bound), then points are merged on a voxel grid.

#include <vector>

#include <opencv2/core.hpp>

#include "mavis/geometry/point_cloud.h"
#include "mavis/recon/depth_maps.h"

namespace mavis::recon {

struct FusionOptions {
  int min_consistent_views = 2;
  double max_relative_depth_diff = 0.01;
  double max_normal_angle_deg = 60.0;  // between the surface normal and the viewing ray
  int pixel_step = 2;
  double voxel_size_m = 0.0;  // 0: no merging
  int num_threads = 1;
  void Check() const;
};

struct FusionSummary {
  long long num_candidates = 0;  // pixels with a depth that were tested
  long long num_consistent = 0;  // passed the cross-view test
};

// maps[i] is checked against maps[j] for j in check_views[i]. colours[i]: CV_8UC3 BGR or
// CV_8UC1 image of maps[i]'s size, or empty (grey points). Points, normals and colours in world.
PointCloud FuseDepthMaps(const std::vector<DepthMap>& maps,
                         const std::vector<std::vector<int>>& check_views,
                         const std::vector<cv::Mat>& colours, const FusionOptions& options,
                         FusionSummary* summary = nullptr);

// Averages the points (and normals, colours) falling in the same voxel.
PointCloud VoxelDownsample(const PointCloud& cloud, double voxel_size_m);

}  // namespace mavis::recon
