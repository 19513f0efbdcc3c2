#pragma once

// A trajectory is a time-ordered list of poses T_world_x (x = body, camera or whatever frame the
// producer states). It is the common currency of io (TUM, EuRoC, KITTI files), eval (ATE/RPE)
// and the estimators' outputs.

#include <vector>

#include "mavis/base/timestamp.h"
#include "mavis/geometry/se3.h"

namespace mavis {

struct StampedPose {
  Timestamp t_ns = 0;
  SE3d T_world_x;
};

using Trajectory = std::vector<StampedPose>;

}  // namespace mavis
