#include "mavis/sim/ground_truth_sampler.h"

#include "mavis/base/errors.h"

namespace mavis::sim {

void GroundTruthOptions::Check() const { MAVIS_CHECK_OPTION_GT(rate_hz, 0.0); }

GroundTruthSampler::GroundTruthSampler(const GroundTruthOptions& options) : options_(options) {
  options_.Check();
}

GroundTruthSample GroundTruthSampler::Sample(const KinematicState& body,
                                             const ImuModel* imu) const {
  const KinematicState at_frame = AttachedFrame(body, options_.T_body_frame);
  GroundTruthSample sample;
  sample.t_ns = body.t_ns;
  sample.T_world_body = at_frame.T_world_body;
  sample.v_world_body = at_frame.v_world;
  if (imu != nullptr) {
    sample.gyro_bias = imu->gyro_bias();
    sample.accel_bias = imu->accel_bias();
  }
  return sample;
}

}  // namespace mavis::sim
