#pragma once

// The moving target's position from the certain dynamic map points (thesis notes 3.3, after the
// thesis fork's storeDynamicPoints): a robust centre (the medoid, the point with the least sum
// of distances to the others), a gate against the previous estimate (points farther are
// rejected and reported, so the map can set them false), exponential smoothing of the centre
// (0.9 previous + 0.1 new), and a constant-velocity Kalman filter per axis (state [p, v],
// Q = q [[dt^4/4, dt^3/2], [dt^3/2, dt^2]]) that gives the velocity and bridges frames without
// enough points. World frame of the points, metres, int64 ns time.
//
// The dynamic points lie on the surface the cameras see, so their medoid sits a radius in front
// of the target's centre. With `radius_m` > 0 and the camera centres that see each point, the
// measurement is instead the centre of a vertical cylinder of that radius fitted to the points
// (horizontal circle fit, robust), started a radius behind the medoid along the mean viewing
// direction; the KF then gates the measurement by its Mahalanobis distance (a jump of the fit to
// a wrong set of points is not followed; `max_gate_rejections` in a row reset the filter).

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"

namespace mavis::coslam {

struct TargetEstimatorOptions {
  int min_points = 11;       // thesis fork: at least 11 certain dynamic points
  double gate_m = 1.5;       // points farther than this from the previous estimate: rejected
  double smoothing = 0.9;    // weight of the previous smoothed centre
  double accel_noise = 0.3;  // q of the KF, (m/s^2)^2
  // The medoid jumps between the points of the set as it changes: tenths of a metre.
  double measurement_sigma_m = 0.2;
  // Without points for longer than this the estimate is dropped (and the gate reopens).
  double max_prediction_s = 1.0;
  // Radius of the target's (vertical) cylinder; 0: no surface correction (the medoid).
  double radius_m = 0.0;
  double circle_huber_m = 0.05;  // robust loss of the circle fit, metres of radial error
  // Chi-square gate (2 dof, horizontal) on the KF innovation; 0: off.
  double innovation_gate = 0.0;
  int max_gate_rejections = 10;  // consecutive gated measurements before the KF restarts
  // A new estimate (at the start, or after one was dropped) is reported only once this many
  // measurements in consecutive steps lay within gate_m of each other (mavis addition: a few
  // ghost points of wrong inter-camera matches, certain for a step or two, otherwise start a
  // track where no target is). 1: the first measurement starts it.
  int confirm_measurements = 3;

  void Check() const;  // throws InvalidOptions naming the field
};

struct TargetEstimate {
  bool valid = false;     // a KF state exists (measured now or predicted)
  bool measured = false;  // this update had enough points
  Timestamp t_ns = 0;
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();           // KF position
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();           // KF velocity, m/s
  Eigen::Vector3d p_smoothed_world = Eigen::Vector3d::Zero();  // exponential smoothing
  Eigen::Vector3d p_medoid_world = Eigen::Vector3d::Zero();    // this update's robust centre
  Eigen::Vector3d p_measured_world = Eigen::Vector3d::Zero();  // the KF's measurement (fit)
  bool gated = false;  // the measurement failed the innovation gate (not used)
  Eigen::Vector3d sigma_p_m = Eigen::Vector3d::Zero();  // KF position 1-sigma per axis
  int num_points = 0;                                   // used (inside the gate)
  std::vector<int> rejected_indices;                    // into the input points: outside the gate
};

// The index of the medoid of `points` (-1 when empty). O(n^2).
int MedoidIndex(std::span<const Eigen::Vector3d> points);

// The horizontal centre of a vertical cylinder of radius_m through `points` (robust
// Gauss-Newton on the radial errors, Huber huber_m) started from `initial`; z of `initial`.
// Returns `initial` when the fit does not converge or leaves it by more than 2 radii.
Eigen::Vector3d FitCylinderCentre(std::span<const Eigen::Vector3d> points,
                                  const Eigen::Vector3d& initial, double radius_m, double huber_m);

class TargetEstimator {
 public:
  explicit TargetEstimator(const TargetEstimatorOptions& options = {});

  // One time step with the certain dynamic points seen now. Time must increase (else
  // InputError).
  TargetEstimate Update(Timestamp t_ns, std::span<const Eigen::Vector3d> points_world);
  // The same with, per point, the centre of a camera that sees it now (the surface correction
  // needs the viewing directions; empty: none).
  TargetEstimate Update(Timestamp t_ns, std::span<const Eigen::Vector3d> points_world,
                        std::span<const Eigen::Vector3d> viewpoints_world);

  void Reset();
  const TargetEstimate& last() const { return last_; }

 private:
  TargetEstimatorOptions options_;
  bool has_state_ = false;
  Timestamp t_state_ns_ = 0;
  Timestamp t_measured_ns_ = 0;
  Eigen::Matrix<double, 3, 2> x_ = Eigen::Matrix<double, 3, 2>::Zero();  // per axis [p, v]
  Eigen::Matrix2d P_[3];
  Eigen::Vector3d smoothed_ = Eigen::Vector3d::Zero();
  int gate_rejections_ = 0;
  // A track not confirmed yet: its consecutive measurements so far and the newest of them.
  int tentative_count_ = 0;
  Eigen::Vector3d tentative_last_ = Eigen::Vector3d::Zero();
  TargetEstimate last_;
};

}  // namespace mavis::coslam
