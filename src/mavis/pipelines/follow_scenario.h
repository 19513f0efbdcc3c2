#pragma once

// The `flight:` section of a target-following scenario (follow.h), marked by
// `estimator: coslam`. Every other key is optional (defaults: FollowOptions); unknown keys, wrong
// types, NaN/inf and bad values throw InputError naming file:line. The format:
//
//   flight:
//     estimator: coslam          # collaborative SLAM + orbit controllers
//     robots: [robot1, robot2]   # default: every ground robot with a camera
//     target: target             # default: the first target
//     controller_input: estimate # or truth: the ground-truth bound
//     settle_s: 15               # metrics after this time
//     min_target_points: 10      # target error on steps with more dynamic points than this
//     pose_timeout_s: 1
//     orbit: {set_range_m: 1.8, spacing_deg: 40, nominal_speed_mps: 0.25, max_speed_mps: 0.35,
//             min_speed_mps: 0.15, half_fov_deg: 25, direction: ccw}
//     coslam: {seed: 1, target_min_points: 3, max_missing_frames: 3,
//              target_radius_m: 0.3,          # surface correction of the target (0: medoid)
//              target_innovation_gate: 13.8,  # chi-square gate of the target KF (0: off)
//              refind_radius_px: 10,          # re-finding map points by projection (0: off)
//              active_frames: 250}            # unseen static points dropped after (0: never)
//     events:
//       - {type: camera_stop, robot: robot2, start_s: 20}   # no frames from then on

#include <filesystem>
#include <string>

#include "mavis/pipelines/follow.h"
#include "mavis/pipelines/sim_export.h"
#include "mavis/sim/scenario.h"

namespace mavis::pipelines {

struct FollowScenario {
  sim::Scenario scenario;
  FollowOptions follow;
};

// True when the file's flight section says `estimator: coslam` (false for files that cannot be
// read: the loader reports them).
bool IsFollowScenario(const std::filesystem::path& path);

// A file without the section runs with the defaults.
FollowScenario LoadFollowScenario(const std::filesystem::path& path,
                                  const ScenarioOverrides& overrides = {});
FollowOptions ParseFollowSection(const std::string& text, const std::filesystem::path& path);

}  // namespace mavis::pipelines
