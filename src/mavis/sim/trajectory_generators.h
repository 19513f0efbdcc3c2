#pragma once

// Open-loop reference trajectories for datasets and closed-loop flights, as smooth functions of
// time in the flat outputs (reference_trajectory.h): hover, circle, figure-eight, lawnmower and a
// seeded smooth random flight. Curves speed up from rest and slow down to rest over ramp_s with a
// 7th-order time warp, so position is C^4 (snap continuous) everywhere; the polynomial ones are
// minimum-snap. Each can carry a small sinusoidal excitation (for IMU/scale observability).
// World frame z up, metres, seconds, radians.

#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "mavis/sim/min_snap.h"
#include "mavis/sim/reference_trajectory.h"

namespace mavis::sim {

// Sines added to the reference: x at frequency_hz, y, z and yaw at 1.31, 1.73 and 0.87 times it
// (incommensurate, so every direction is excited). Zero amplitudes = no excitation.
struct Excitation {
  double amplitude_m = 0.0;
  double yaw_amplitude_rad = 0.0;
  double frequency_hz = 0.5;

  void Check() const;
};

enum class YawMode {
  kConstant,      // yaw_rad throughout
  kConstantRate,  // yaw_rad + yaw_rate_rad_s * t
  kTangent,       // body x along the path's horizontal tangent (circle, figure-eight)
  kFaceCenter,    // body x towards the centre (circle only)
};

struct YawReference {
  YawMode mode = YawMode::kConstant;
  double yaw_rad = 0.0;         // the yaw (constant modes) or an offset to the path heading
  double yaw_rate_rad_s = 0.0;  // kConstantRate
};

struct HoverOptions {
  Eigen::Vector3d position_world = Eigen::Vector3d(0.0, 0.0, 1.0);
  double yaw_rad = 0.0;
  double duration_s = 10.0;
  Excitation excitation = {};

  void Check() const;
};

struct CircleOptions {
  Eigen::Vector3d center_world = Eigen::Vector3d(0.0, 0.0, 1.5);
  double radius_m = 1.5;
  double speed_mps = 1.0;  // cruise speed, between the ramps
  double duration_s = 30.0;
  double ramp_s = 2.0;           // from rest to cruise and back; 0 = cruise from t = 0
  bool clockwise = false;        // seen from above
  double start_angle_rad = 0.0;  // polar angle of the start point around the centre
  YawReference yaw{.mode = YawMode::kTangent};
  Excitation excitation = {};

  void Check() const;
};

// Gerono lemniscate x = a sin(theta), y = b sin(theta) cos(theta) around the centre; one loop
// per 2 pi of theta, flown at a mean speed of speed_mps between the ramps.
struct FigureEightOptions {
  Eigen::Vector3d center_world = Eigen::Vector3d(0.0, 0.0, 1.5);
  double half_width_m = 2.0;  // a, along world x
  double half_depth_m = 1.0;  // b, half the crossing width along world y is b / 2
  double speed_mps = 1.0;
  double duration_s = 30.0;
  double ramp_s = 2.0;
  YawReference yaw{.mode = YawMode::kTangent};
  Excitation excitation = {};

  void Check() const;
};

// Rows along world +x (alternating direction), stepping along +y, joined by half-circle turns of
// diameter row_spacing_m; flown as one minimum-snap polynomial through points sampled along
// that path, so rows are straight to within a few millimetres and turns are smooth.
struct LawnmowerOptions {
  Eigen::Vector3d start_world = Eigen::Vector3d(0.0, 0.0, 1.5);  // start of the first row
  double row_length_m = 4.0;
  double row_spacing_m = 1.0;
  int num_rows = 4;
  double speed_mps = 0.5;
  double yaw_rad = 0.0;  // constant heading (a survey camera looks down)
  Excitation excitation = {};

  void Check() const;
};

// Minimum-snap through seeded random waypoints inside a box, with random yaw changes; segment
// times from the nominal speed, stretched (all together) until the peak acceleration is below
// max_acceleration_mps2.
struct SmoothRandomOptions {
  Eigen::Vector3d box_min_world = Eigen::Vector3d(-2.0, -2.0, 0.8);
  Eigen::Vector3d box_max_world = Eigen::Vector3d(2.0, 2.0, 2.0);
  int num_waypoints = 10;   // including start and end
  double min_step_m = 0.5;  // between successive waypoints
  double speed_mps = 1.0;
  double min_segment_s = 1.0;
  double max_yaw_step_rad = 1.0;  // yaw change between waypoints, uniform in [-max, max]
  double max_acceleration_mps2 = 3.0;
  std::uint64_t seed = 1;
  Excitation excitation = {};

  void Check() const;
};

class HoverTrajectory final : public ReferenceTrajectory {
 public:
  explicit HoverTrajectory(const HoverOptions& options);
  FlatOutput Evaluate(double t_s) const override;
  double duration_s() const override { return options_.duration_s; }

 private:
  HoverOptions options_;
};

class CircleTrajectory final : public ReferenceTrajectory {
 public:
  explicit CircleTrajectory(const CircleOptions& options);
  FlatOutput Evaluate(double t_s) const override;
  double duration_s() const override { return options_.duration_s; }

 private:
  CircleOptions options_;
};

class FigureEightTrajectory final : public ReferenceTrajectory {
 public:
  explicit FigureEightTrajectory(const FigureEightOptions& options);
  FlatOutput Evaluate(double t_s) const override;
  double duration_s() const override { return options_.duration_s; }
  double angular_rate_rad_s() const { return rate_; }  // of theta at cruise

 private:
  FigureEightOptions options_;
  double rate_ = 0.0;
};

// A minimum-snap polynomial in (x, y, z, yaw) as a reference (the lawnmower and the smooth random
// flight are these).
class PolynomialTrajectory final : public ReferenceTrajectory {
 public:
  // polynomial: 3 dims (yaw constant = yaw_rad) or 4 dims (yaw is the 4th).
  PolynomialTrajectory(PiecewisePolynomial polynomial, double yaw_rad, Excitation excitation);
  FlatOutput Evaluate(double t_s) const override;
  double duration_s() const override { return polynomial_.duration_s(); }
  const PiecewisePolynomial& polynomial() const { return polynomial_; }

 private:
  PiecewisePolynomial polynomial_;
  double yaw_rad_ = 0.0;
  Excitation excitation_;
};

PolynomialTrajectory MakeLawnmower(const LawnmowerOptions& options);
PolynomialTrajectory MakeSmoothRandom(const SmoothRandomOptions& options);

}  // namespace mavis::sim
