#pragma once

// FlowKalmanFilter: position and velocity of an optical-flow MAV from IMU, visual-odometry
// velocity and sonar height (thesis ch. 3): three AxisKalmanFilters, one per WORLD axis (x, y
// horizontal, z up; gravity along -z), driven by int64-ns timestamps.
//
//  - Prediction: each IMU sample carries the filter from its last time to the sample's time with
//    the sample's world acceleration a = R_world_body f_body - (0, 0, g), held constant over the
//    interval. IMU inputs that are not after the filter time are rejected (kOutOfOrder,
//    kDuplicateTime); non-finite ones too (kInvalidInput).
//  - VO velocity (in world: rotate a body/heading-frame velocity before), with its sigma and a
//    quality in [0, 1]: below min_velocity_quality nothing is applied and the filter coasts on the
//    IMU, its covariance growing as the integrated process noise. Otherwise the measured axes are
//    gated jointly by their Mahalanobis distance (chi-square, one dof per axis).
//  - Height above the floor (sonar range corrected by the tilt, or any height source): z is the
//    height above the floor at initialisation, the measurement is z - floor_offset. A chi-square
//    gate rejects spikes and floor steps; with rebase_after_rejections > 0 that many consecutive
//    rejected heights that agree with each other are taken as a floor step: floor_offset moves by
//    their innovation and the filter goes on without a jump in z.
//  - Position (e.g. a SLAM or motion-capture fix), gated like the velocity.
//  - Delayed measurements (time t_m before the filter time): the filter keeps the events of the
//    last max_delay_ns (IMU steps and accepted measurements, each with the state after it). A
//    late measurement rolls the filter back to t_m (splitting the IMU step that spans t_m, exact
//    since F and Q compose), is gated and applied there, and the later events are replayed: the
//    result is the same, to rounding, as if it had arrived in order (the thesis code's "plan B").
//    Replayed measurements keep their earlier gate decisions. Older than max_delay_ns: kTooOld.
//    A measurement slightly ahead of the last IMU input (up to max_extrapolation_ns) first
//    predicts with the last acceleration.

#include <array>
#include <deque>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/constants.h"
#include "mavis/base/timestamp.h"
#include "mavis/fusion/axis_kalman_filter.h"
#include "mavis/fusion/filter_status.h"
#include "mavis/geometry/so3.h"
#include "mavis/sensors/measurement.h"

namespace mavis::fusion {

// World-frame acceleration from a specific force in the body (IMU) frame:
// a_world = R_world_body f_body - (0, 0, g). At rest (f = +g along body z, level) it is zero.
Eigen::Vector3d WorldAcceleration(const Eigen::Vector3d& accel_body, const SO3d& R_world_body,
                                  double gravity_mps2 = kStandardGravity);

struct FlowKalmanFilterOptions {
  // x and y. The start defines the horizontal origin, so its position is known well.
  AxisKalmanFilterOptions horizontal = {.accel_noise_psd = 0.2, .initial_position_sigma_m = 0.01};
  // z: height above the floor at the start, until the sonar says more.
  AxisKalmanFilterOptions vertical = {.accel_noise_psd = 0.2, .initial_position_sigma_m = 0.1};
  double gravity_mps2 = kStandardGravity;

  double min_velocity_quality = 0.3;  // VO quality below this: coast on the IMU
  double velocity_gate_probability = 0.999;
  double position_gate_probability = 0.999;

  double sonar_sigma_m = 0.02;  // 1-sigma of a sonar range
  double min_sonar_range_m = 0.03;
  double max_sonar_range_m = 4.0;
  double max_sonar_tilt_rad = 0.6;  // beyond this the beam misses the floor below
  double height_gate_probability = 0.999;
  int rebase_after_rejections = 3;     // 0: never re-base, only gate
  double rebase_consistency_m = 0.05;  // max spread of the rejected innovations of a floor step

  Timestamp max_delay_ns = 300'000'000;         // history of IMU inputs kept for late measurements
  Timestamp max_extrapolation_ns = 50'000'000;  // measurement ahead of the last IMU input
  Timestamp coasting_after_ns = 200'000'000;    // without an accepted velocity: coasting

  void Check() const;
};

// A velocity of the body in the world frame, e.g. VO velocity rotated to the world.
struct VelocityMeasurement {
  Timestamp t_ns = 0;
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();            // m/s
  Eigen::Vector3d sigma_mps = Eigen::Vector3d::Constant(0.05);  // 1-sigma per axis
  double quality = 1.0;                                         // in [0, 1]
  bool horizontal_only = false;                                 // z not measured
};

// What one input did.
struct FusionResult {
  FilterStatus status = FilterStatus::kInvalidInput;
  std::array<bool, 3> measured{};          // which axes (x, y, z) the input concerned
  std::array<AxisUpdateResult, 3> axes{};  // per measured axis, against the mapped state
  double nis = 0.0;                        // joint normalised innovation squared
  double delay_s = 0.0;                    // filter time minus measurement time (>= 0)
  bool rebased = false;                    // a floor step moved floor_offset_m
  std::string reason;                      // set when the status is not kAccepted, or rebased
};

struct FlowFilterEstimate {
  Timestamp t_ns = 0;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  // zero without bias states
  // The axes are independent filters, so these are diagonal.
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d velocity_covariance = Eigen::Matrix3d::Zero();
  bool coasting = true;  // no velocity accepted within coasting_after_ns
  double floor_offset_m = 0.0;
};

class FlowKalmanFilter {
 public:
  explicit FlowKalmanFilter(const FlowKalmanFilterOptions& options = {});

  // Starts (or restarts) at t_ns with the initial covariance of the options.
  void Initialise(Timestamp t_ns, const Eigen::Vector3d& p_world,
                  const Eigen::Vector3d& v_world = Eigen::Vector3d::Zero());

  FusionResult Predict(Timestamp t_ns, const Eigen::Vector3d& a_world);
  FusionResult PredictImu(const ImuSample& imu, const SO3d& R_world_body);

  FusionResult UpdateVelocity(const VelocityMeasurement& measurement);
  FusionResult UpdatePosition(Timestamp t_ns, const Eigen::Vector3d& p_world,
                              const Eigen::Vector3d& sigma_m);
  // Height of the body above the floor below it, m.
  FusionResult UpdateHeight(Timestamp t_ns, double height_m, double sigma_m);
  // Downward sonar along body -z over a flat floor: height = range cos(tilt), with the attitude
  // at the sample time. A dropout, a range outside the limits or too much tilt: kInvalidInput.
  FusionResult UpdateSonar(const RangeSample& range, const SO3d& R_world_body);

  bool initialised() const { return initialised_; }
  Timestamp t_ns() const { return t_ns_; }
  FlowFilterEstimate Estimate() const;
  const AxisKalmanFilter& axis(int i) const { return axes_.at(i); }
  double floor_offset_m() const { return floor_offset_m_; }
  const FlowKalmanFilterOptions& options() const { return options_; }

 private:
  enum class Kind { kPosition, kVelocity };
  struct AxisSnapshot {
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  };
  using Snapshot = std::array<AxisSnapshot, 3>;
  // An IMU step (t_begin_ns, t_ns] with its acceleration, or an accepted measurement at t_ns.
  struct Event {
    Timestamp t_ns = 0;
    bool is_prediction = true;
    Timestamp t_begin_ns = 0;
    Eigen::Vector3d a_world = Eigen::Vector3d::Zero();
    Kind kind = Kind::kPosition;
    std::array<bool, 3> measured{};
    Eigen::Vector3d z = Eigen::Vector3d::Zero();
    Eigen::Vector3d variance = Eigen::Vector3d::Zero();
    Snapshot after;  // the filter state after the event
  };

  // Common path of every measurement: time checks, roll-back, joint gate, update, replay.
  FusionResult Apply(Timestamp t_ns, Kind kind, const Eigen::Vector3d& z,
                     const Eigen::Vector3d& variance, const std::array<bool, 3>& measured,
                     const std::array<double, 3>& gate_by_dof, bool apply_when_gated = false);
  Snapshot Save() const;
  void Restore(const Snapshot& snapshot);
  void Run(const Event& event);

  FlowKalmanFilterOptions options_;
  std::array<AxisKalmanFilter, 3> axes_;
  // Chi-square thresholds by degrees of freedom (index dof - 1).
  std::array<double, 3> velocity_gates_{};
  std::array<double, 3> position_gates_{};
  std::array<double, 3> height_gates_{};
  bool initialised_ = false;
  Timestamp t_ns_ = 0;
  Timestamp last_velocity_ns_ = 0;
  bool has_velocity_ = false;
  Eigen::Vector3d last_accel_world_ = Eigen::Vector3d::Zero();
  std::deque<Event> history_;  // time-ordered, within max_delay_ns of t_ns_
  Snapshot base_;              // the state before history_.front(), at base_t_ns_
  Timestamp base_t_ns_ = 0;
  double floor_offset_m_ = 0.0;
  std::vector<double> rejected_height_innovations_;
};

}  // namespace mavis::fusion
