#pragma once

// The metric world frame for a map built at an arbitrary scale (thesis notes 3.3,
// calibGlobal2Cam): first the scale, by least squares over all pairwise distances
// (|A_i - A_j| ~ s |B_i - B_j|), then rotation and translation by Kabsch on the scaled points
// (Umeyama without scale, reflection fixed). Two sources of correspondences:
//  - points known in both frames (fiducial marker centres triangulated in the map);
//  - the cameras' known start poses T_world_cam against their map poses T_map_cam. The scale
//    comes from the camera centres (two cameras are enough), the rotation from the centres plus
//    the tips of each camera's axes at the mean inter-camera distance, so that two cameras fix
//    the rotation about their baseline too.

#include <span>
#include <string>

#include <Eigen/Core>

#include "mavis/geometry/se3.h"
#include "mavis/geometry/sim3.h"

namespace mavis::coslam {

struct MetricAlignment {
  bool ok = false;
  std::string reason;  // when !ok
  Sim3d S_world_map;   // p_world = S_world_map * p_map
  double rms_m = 0.0;  // residual of the aligned correspondences, world metres
};

// points_map[i] <-> points_world[i]; at least 3 non-collinear points.
MetricAlignment AlignPointsByScaleAndKabsch(std::span<const Eigen::Vector3d> points_map,
                                            std::span<const Eigen::Vector3d> points_world);

// T_map_cam[i] <-> T_world_cam[i]; at least 2 cameras at distinct centres.
MetricAlignment AlignStartPoses(std::span<const SE3d> T_map_cam, std::span<const SE3d> T_world_cam);

}  // namespace mavis::coslam
