#pragma once

// GroundTruthSampler: EuRoC-style ground truth (state_groundtruth_estimate0) of a frame on the
// vehicle: pose T_world_frame, velocity of the frame's origin in world, and the IMU biases when
// an ImuModel is given (in the IMU frame, as EuRoC). Set T_body_frame = T_body_imu for the
// truth of the IMU frame (EuRoC's body frame is its IMU).

#include "mavis/geometry/se3.h"
#include "mavis/sensors/measurement.h"
#include "mavis/sim/imu_model.h"
#include "mavis/sim/kinematic_state.h"

namespace mavis::sim {

struct GroundTruthOptions {
  double rate_hz = 200.0;
  SE3d T_body_frame = SE3d();

  void Check() const;
};

class GroundTruthSampler {
 public:
  explicit GroundTruthSampler(const GroundTruthOptions& options = {});

  GroundTruthSample Sample(const KinematicState& body, const ImuModel* imu = nullptr) const;
  const GroundTruthOptions& options() const { return options_; }

 private:
  GroundTruthOptions options_;
};

}  // namespace mavis::sim
