#pragma once

// DroneEkf: the state estimator of a toy quadrotor flying on monocular SLAM (thesis ch. 4,
// thesis-notes 2.4-2.6, after tum_ardrone): one extended Kalman filter with a full 15x15
// covariance over
//
//   x = [p (3), v (3), roll, pitch, yaw, yaw rate | lambda, t_world_map (3), dyaw_map]
//
// world frame z up, body x forward, y left, z up, SI units. The last five states are the Sim3
// S_world_map that maps the scale-free SLAM map into the world, p_world = lambda R p_map + t,
// with R = Rz(dyaw_map) R0: R0 is fixed when the map frame is attached (a yaw for a
// gravity-aligned map, else the full rotation from the attitude at that moment) and dyaw_map, t
// and lambda are estimated with everything else.
//
// Prediction (ProcessModel):
//  - kCommandModel: the identified c1..c8 model of drone_model.h driven by the commands sent
//    (SetCommand), each taking effect command_delay_s after it was sent; RK4 for the mean,
//    F = I + A dt + A^2 dt^2 / 2 and a second-order discretisation of white process noise on
//    the accelerations, attitude rates and yaw acceleration (the model's errors).
//  - kImu: strapdown on IMU samples (AddImu): v' = R(roll, pitch, yaw) f - g e_z, Euler-angle
//    rates from the gyro; for vehicles or datasets without the command model.
//
// Updates (each a chi-square gated EKF update in Joseph form, reporting its NIS):
//  - navdata: heading-frame velocity (the body velocity rotated by -yaw, as AR.Drone navdata and
//    NavdataSample carry it), roll/pitch(/yaw) of the onboard attitude filter, sonar height above
//    the floor with floor steps: a jump faster than max_vertical_speed_mps, or a run of gated
//    heights that agree with each other, moves the floor offset instead of the height;
//  - SLAM pose T_map_body through S_world_map; only after InitialiseScale() (a SLAM pose before
//    that is kNotInitialised): the first pose after it attaches the map frame (t, dyaw_map with
//    their covariance and cross-covariances from the current estimate), later poses update.
//
// Delays: every measurement carries the time it was taken (t_ns) and the time it reached the
// filter (arrival_ns); the latency of each sensor is measured from these (latency()), and the
// kept history is sized from the largest latency seen (min_history_s..max_history_s). DelayPlan:
//  - kApplyOnArrival (plan A): applied at its arrival time, as if it were fresh (biased);
//  - kReplay (plan B): the filter rolls back to t_ns, applies it and replays the later
//    measurements: the same result, to rounding, as processing everything in time order;
//  - kFrameThenDeadReckon (plan C, the thesis' final scheme): navdata/height/attitude are cached;
//    a SLAM pose for frame time t_k applies the cached measurements up to t_k, then the pose, and
//    keeps that "vision state"; Estimate(now) copies it and dead-reckons to now: it predicts
//    through the navdata/velocity/attitude/height measurements cached after the frame and
//    applies each as a gated EKF update (state and covariance), so nothing received since the
//    frame is lost against plan B.
//
// Bad input never corrupts the state: non-finite values or sigmas -> kInvalidInput; an arrival
// time before the previous one ("time going backwards") -> kOutOfOrder; a measurement older than
// the history -> kTooOld; anything before Initialise() -> kNotInitialised.

#include <array>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/constants.h"
#include "mavis/base/timestamp.h"
#include "mavis/fusion/drone_model.h"
#include "mavis/fusion/filter_status.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/sim3.h"
#include "mavis/sensors/measurement.h"

namespace mavis::fusion {

enum class DelayPlan { kApplyOnArrival, kReplay, kFrameThenDeadReckon };
enum class ProcessModel { kCommandModel, kImu };
// Sensor streams whose latency is measured separately.
enum class SensorKind { kNavdata = 0, kVelocity, kHeight, kAttitude, kSlamPose };
inline constexpr int kNumSensorKinds = 5;

namespace ekf_index {
inline constexpr int kP = 0;  // 3
inline constexpr int kV = 3;  // 3
inline constexpr int kRoll = 6;
inline constexpr int kPitch = 7;
inline constexpr int kYaw = 8;
inline constexpr int kYawRate = 9;
inline constexpr int kScale = 10;
inline constexpr int kMapT = 11;  // 3
inline constexpr int kMapYaw = 14;
inline constexpr int kSize = 15;
}  // namespace ekf_index

using EkfVector = Eigen::Matrix<double, ekf_index::kSize, 1>;
using EkfMatrix = Eigen::Matrix<double, ekf_index::kSize, ekf_index::kSize>;

struct DroneEkfOptions {
  DroneModelParams model = ArDrone2DroneModel();
  ProcessModel process = ProcessModel::kCommandModel;
  DelayPlan plan = DelayPlan::kReplay;
  double gravity_mps2 = kStandardGravity;

  // Process noise, power spectral densities of continuous white noise (command model).
  double accel_xy_psd = 0.3;        // (m/s^2)^2/Hz on vx', vy': model error
  double accel_z_psd = 0.1;         // (m/s^2)^2/Hz on vz'
  double attitude_rate_psd = 0.02;  // (rad/s)^2/Hz on roll', pitch'
  double yaw_rate_psd = 1e-4;       // (rad/s)^2/Hz on yaw'
  double yaw_accel_psd = 0.2;       // (rad/s^2)^2/Hz on the yaw rate'
  // IMU process model: accelerometer and gyro white noise, (m/s^2)^2/Hz and (rad/s)^2/Hz.
  double imu_accel_psd = 4e-3;
  double imu_gyro_psd = 1e-5;
  // Drift of the SLAM map against the world (0: a rigid map), per second.
  double scale_random_walk_psd = 0.0;  // 1/s (relative: times lambda^2)
  double map_position_random_walk_psd = 0.0;
  double map_yaw_random_walk_psd = 0.0;

  // Measurement noise (1 sigma) when the measurement does not give its own.
  double navdata_velocity_sigma_mps = 0.08;
  double attitude_sigma_rad = 0.01;  // roll, pitch of the onboard filter
  double yaw_sigma_rad = 0.05;
  bool use_navdata_yaw = true;
  double height_sigma_m = 0.03;
  double slam_position_sigma_m = 0.02;  // metric; divided by lambda for the map units
  double slam_attitude_sigma_rad = 0.02;
  // The SLAM map's z axis is along gravity (the SLAM aligned it, e.g. with the IMU at its
  // initialisation): R0 is the yaw at attachment only. Otherwise R0 takes the full rotation at
  // that instant, and the tilt error of the attitude estimate then stays in the map frame.
  bool slam_map_gravity_aligned = true;

  double gate_probability = 0.999;  // chi-square gate of every update
  // Floor steps of the height: a jump faster than this is a step at once...
  double max_vertical_speed_mps = 2.5;
  // ...and so are this many consecutive gated heights within floor_step_consistency_m.
  int floor_step_after_rejections = 3;
  double floor_step_consistency_m = 0.05;

  // Initial covariance (1 sigma).
  double initial_position_sigma_m = 0.01;
  double initial_velocity_sigma_mps = 0.1;
  double initial_attitude_sigma_rad = 0.02;
  double initial_yaw_sigma_rad = 0.01;
  double initial_yaw_rate_sigma_rad_s = 0.05;

  double max_step_s = 0.005;  // prediction sub-step
  // History of states and inputs kept for late measurements: 1.5 x the largest latency seen,
  // within these bounds. The lower bound covers a toy drone's video latency before the first
  // frame has shown it; a stream later than that loses its first measurement (kTooOld), after
  // which the history has grown to its latency.
  double min_history_s = 0.25;
  double max_history_s = 1.0;

  void Check() const;
};

// Tuned for the `ardrone2` simulator preset and its navdata model (the defaults above).
DroneEkfOptions ArDrone2EkfOptions();

// A pose of the body in the SLAM map (T_map_cam * T_cam_body), with the times of section
// "Delays". Sigmas <= 0: the options' values.
// A world position (m) and the SLAM body position in the map (map units) at the same earlier
// instant, e.g. the mean of a rest period; sigma_m is the world position's 1-sigma per axis.
struct MapAnchor {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_map = Eigen::Vector3d::Zero();
  double sigma_m = 0.02;
};

struct SlamPoseMeasurement {
  Timestamp t_ns = 0;        // frame (exposure) time
  Timestamp arrival_ns = 0;  // when the pose reached the filter
  SE3d T_map_body;
  double position_sigma_m = -1.0;
  double attitude_sigma_rad = -1.0;
};

// The outcome of one part of a measurement.
struct EkfPartResult {
  FilterStatus status = FilterStatus::kInvalidInput;
  int dof = 0;
  double nis = 0.0;  // normalised innovation squared against the state it was applied to
};

struct EkfUpdateResult {
  FilterStatus status = FilterStatus::kInvalidInput;  // kAccepted when every part was
  EkfPartResult velocity, attitude, height, slam;
  double latency_s = 0.0;     // arrival minus measurement time
  bool floor_step = false;    // the height moved the floor offset
  bool map_attached = false;  // this SLAM pose attached the map frame
  bool deferred = false;      // plan C: cached until the next SLAM frame
  std::string reason;         // set when not kAccepted, or for a floor step / map attach
};

struct LatencyStats {
  int count = 0;
  double mean_s = 0.0;
  double max_s = 0.0;
  double last_s = 0.0;
};

struct DroneEstimate {
  Timestamp t_ns = 0;
  EkfVector x = EkfVector::Zero();
  EkfMatrix P = EkfMatrix::Zero();
  bool scale_known = false;
  bool map_attached = false;
  double floor_offset_m = 0.0;
  SO3d R_w0_map;  // the fixed part R0 of the map rotation

  Eigen::Vector3d p_world() const { return x.segment<3>(ekf_index::kP); }
  Eigen::Vector3d v_world() const { return x.segment<3>(ekf_index::kV); }
  Eigen::Vector3d roll_pitch_yaw() const { return x.segment<3>(ekf_index::kRoll); }
  double yaw_rate() const { return x(ekf_index::kYawRate); }
  SO3d R_world_body() const;
  double scale() const { return x(ekf_index::kScale); }
  double scale_sigma() const;
  Sim3d S_world_map() const;  // identity scale/rotation until attached
  Eigen::Matrix3d position_covariance() const { return P.block<3, 3>(0, 0); }
  // NEES of position and velocity (6 dof) against the truth.
  double PositionVelocityNees(const Eigen::Vector3d& p_true, const Eigen::Vector3d& v_true) const;
  // NEES of roll, pitch, yaw (3 dof), the yaw error wrapped.
  double AttitudeNees(const Eigen::Vector3d& rpy_true) const;
};

class DroneEkf {
 public:
  explicit DroneEkf(const DroneEkfOptions& options = {});

  // Starts at t_ns; clears history, inputs, latency statistics and the scale/map.
  void Initialise(Timestamp t_ns, const Eigen::Vector3d& p_world, const Eigen::Vector3d& v_world,
                  const Eigen::Vector3d& roll_pitch_yaw_rad);
  // Position p_world (x, y), height from the navdata altitude, velocity and attitude from it.
  void InitialiseFromNavdata(const NavdataSample& navdata, const Eigen::Vector2d& xy_world = {});

  // A command sent at sent_ns (the inputs of kCommandModel). Sent times must not decrease.
  FilterStatus SetCommand(Timestamp sent_ns, const DroneCommand& command);
  // An IMU sample (the inputs of kImu), taken to arrive at once. Times must increase.
  FilterStatus AddImu(const ImuSample& imu);

  EkfUpdateResult AddNavdata(const NavdataSample& navdata, Timestamp arrival_ns);
  EkfUpdateResult AddVelocity(Timestamp t_ns, Timestamp arrival_ns,
                              const Eigen::Vector2d& v_heading, double sigma_mps = -1.0);
  EkfUpdateResult AddHeight(Timestamp t_ns, Timestamp arrival_ns, double height_m,
                            double sigma_m = -1.0);
  EkfUpdateResult AddAttitude(Timestamp t_ns, Timestamp arrival_ns, double roll_rad,
                              double pitch_rad, double yaw_rad, bool has_yaw,
                              double sigma_rad = -1.0);
  EkfUpdateResult AddSlamPose(const SlamPoseMeasurement& pose);

  // The map scale (metres per map unit) and its 1-sigma, e.g. from ScaleEstimator. Only before
  // the map is attached; kInvalidInput for a non-positive or non-finite value, or after it.
  // With an anchor (a world position and the SLAM position of the same instant, both earlier),
  // the map is attached where the anchor puts it instead of at the current estimate: the
  // navdata dead reckoning drifts between the anchor and the attachment, and attaching at the
  // current estimate would freeze that drift into the map offset for good.
  FilterStatus InitialiseScale(double scale, double sigma,
                               const std::optional<MapAnchor>& anchor = std::nullopt);

  // The estimate at now_ns (predicted from the last state; plan C: dead-reckoned from the last
  // vision state). A time before the filter's state gives the state itself.
  DroneEstimate Estimate(Timestamp now_ns) const;
  // The state the filter holds (plan A/B: after the last measurement; plan C: the vision state).
  DroneEstimate State() const;

  bool initialised() const { return initialised_; }
  bool scale_known() const { return scale_known_; }
  const LatencyStats& latency(SensorKind kind) const {
    return latency_[static_cast<std::size_t>(kind)];
  }
  double history_window_s() const;
  std::size_t history_size() const { return history_.size() + cache_.size(); }
  const DroneEkfOptions& options() const { return options_; }

  // Internal state of one filter copy (public for the update functions of
  // internal/drone_ekf_updates.h).
  struct Core {
    Timestamp t_ns = 0;
    EkfVector x = EkfVector::Zero();
    EkfMatrix P = EkfMatrix::Zero();
    double floor_offset_m = 0.0;
    bool map_attached = false;
    SO3d R_w0_map;
  };
  struct Observation {
    SensorKind kind = SensorKind::kNavdata;
    bool has_velocity = false;
    Eigen::Vector2d v_heading = Eigen::Vector2d::Zero();
    double velocity_sigma = 0.0;
    bool has_attitude = false;
    bool has_yaw = false;
    Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
    double roll_pitch_sigma = 0.0;
    double yaw_sigma = 0.0;
    bool has_height = false;
    double height_m = 0.0;
    double height_sigma = 0.0;
    bool has_slam = false;
    SE3d T_map_body;
    double slam_position_sigma_m = 0.0;
    double slam_attitude_sigma = 0.0;
  };
  struct Input {
    Timestamp effective_ns = 0;
    DroneCommand command;
    ImuSample imu;
  };

 private:
  struct Event {
    Timestamp t_ns = 0;  // the time it is applied at (measurement or arrival time)
    Observation obs;
    // Decisions of the first application, repeated on replay.
    std::array<bool, 4> accepted{};  // velocity, attitude, height, slam
    double floor_offset_after = 0.0;
    Core after;
  };

  EkfUpdateResult Process(Timestamp t_ns, Timestamp arrival_ns, Observation obs);
  // Applies obs to core at core.t_ns (first application: gates, floor steps, map attach).
  EkfUpdateResult ApplyFirst(Core& core, const Observation& obs, Event* record);
  void Replay(Core& core, const Event& event) const;
  void PredictTo(Core& core, Timestamp t_ns) const;
  void Step(Core& core, const Input* input, double dt_s) const;
  const Input* InputAt(Timestamp t_ns) const;
  void PruneInputs(Timestamp oldest_state_ns);
  void PruneHistory(Timestamp now_ns);
  void FoldCacheUpTo(Timestamp t_ns, bool inclusive);
  void RecordLatency(SensorKind kind, double latency_s);
  Timestamp OldestStateTime() const;

  DroneEkfOptions options_;
  std::array<double, 7> gates_{};  // chi-square threshold by dof (index dof)
  bool initialised_ = false;
  bool scale_known_ = false;
  double scale_ = 1.0;
  double scale_sigma_ = 0.0;
  std::optional<MapAnchor> anchor_;  // from InitialiseScale
  Core core_;                        // plans A and B: current state; plan C: the vision state
  Core base_;                        // plan B: state before history_.front()
  std::deque<Event> history_;        // plan B: applied events by time
  std::deque<Event> cache_;          // plan C: measurements after the vision state, by time
  std::deque<Input> inputs_;         // by effective time
  Timestamp last_arrival_ns_ = 0;
  bool has_arrival_ = false;
  Timestamp last_command_sent_ns_ = 0;
  bool has_command_ = false;
  Timestamp last_imu_ns_ = 0;
  bool has_imu_ = false;
  std::array<LatencyStats, kNumSensorKinds> latency_{};
  // Floor-step detection (first applications only).
  bool has_last_height_ = false;
  Timestamp last_height_ns_ = 0;
  double last_height_m_ = 0.0;
  std::vector<double> rejected_height_innovations_;
};

const char* ToString(DelayPlan plan);

}  // namespace mavis::fusion
