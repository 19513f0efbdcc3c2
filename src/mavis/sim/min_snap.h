#pragma once

// Minimum-snap piecewise polynomials (Mellinger & Kumar 2011; Richter, Bry & Roy 2013) through
// waypoints at fixed segment durations. Each segment is a degree-7 polynomial per dimension; the
// solution minimises the integral of the squared 4th derivative, which (Euler-Lagrange) makes
// derivatives 1..6 continuous at the interior waypoints; the trajectory starts and ends at rest
// (velocity, acceleration and jerk zero). Dimensions are independent (x, y, z, yaw, ...).

#include <vector>

#include <Eigen/Core>

namespace mavis::sim {

class PiecewisePolynomial {
 public:
  PiecewisePolynomial() = default;
  // coefficients[i] is dims x (degree + 1), coefficients in the normalised segment time
  // tau = (t - t_i) / durations[i] in [0, 1], lowest order first.
  PiecewisePolynomial(std::vector<Eigen::MatrixXd> coefficients, std::vector<double> durations_s);

  // The derivative of the given order (0 = value) at t_s; t_s is clamped to [0, duration_s()],
  // so the ends are held (with zero derivatives when they are at rest).
  Eigen::VectorXd Evaluate(double t_s, int order = 0) const;

  int num_segments() const { return static_cast<int>(durations_s_.size()); }
  int num_dims() const;
  double duration_s() const { return knots_s_.empty() ? 0.0 : knots_s_.back(); }
  // Segment start times, plus the end time: num_segments() + 1 values.
  const std::vector<double>& knot_times_s() const { return knots_s_; }

 private:
  std::vector<Eigen::MatrixXd> coefficients_;
  std::vector<double> durations_s_;
  std::vector<double> knots_s_;
};

// waypoints: dims x (num_segments + 1), one column per waypoint. durations_s: one positive
// duration per segment. MAVIS_CHECK on fewer than 2 waypoints or a size mismatch.
PiecewisePolynomial SolveMinSnap(const Eigen::MatrixXd& waypoints,
                                 const std::vector<double>& durations_s);

// Segment durations for a nominal speed: distance / speed over the first three dimensions
// (positions), at least min_duration_s; the first and last segments get twice that, since they
// start or end at rest.
std::vector<double> AllocateSegmentDurations(const Eigen::MatrixXd& waypoints, double speed_mps,
                                             double min_duration_s);

}  // namespace mavis::sim
