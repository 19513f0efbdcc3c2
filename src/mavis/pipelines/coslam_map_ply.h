#pragma once

// The CoSLAM map as an ASCII PLY point cloud with colours by map-point state (static blue,
// uncertain grey, dynamic red; false points left out), followed by every certain dynamic point
// of a run (red), so that the target's path shows. Written by `mavis follow` and `mavis coslam`.

#include <span>
#include <string>

#include <Eigen/Core>

#include "mavis/coslam/co_slam_frame.h"

namespace mavis::pipelines {

std::string FormatCoSlamMapPly(std::span<const coslam::MapPointSummary> map,
                               std::span<const Eigen::Vector3d> dynamic_points);

}  // namespace mavis::pipelines
