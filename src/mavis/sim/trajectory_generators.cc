#include "mavis/sim/trajectory_generators.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "mavis/base/errors.h"
#include "mavis/base/rng.h"

namespace mavis::sim {

namespace {

constexpr double kPi = std::numbers::pi;

// A scalar and its first four time derivatives.
using Jet4 = std::array<double, 5>;
// A vector and its first four derivatives (with respect to time or to a curve parameter).
using VecJet4 = std::array<Eigen::Vector3d, 5>;

// The time warp sigma(t) of the curves: its rate rises from 0 to 1 over ramp_s with the
// smootherstep s(u) = 35u^4 - 84u^5 + 70u^6 - 20u^7 (zero 1st-3rd derivatives at both ends),
// stays 1, and falls back to 0 over the last ramp_s; held outside [0, duration_s].
Jet4 TimeWarp(double t, double duration, double ramp) {
  if (ramp <= 0.0) {
    if (t <= 0.0) return {0.0, 0.0, 0.0, 0.0, 0.0};
    if (t >= duration) return {duration, 0.0, 0.0, 0.0, 0.0};
    return {t, 1.0, 0.0, 0.0, 0.0};
  }
  auto s = [](double u) {
    return u * u * u * u * (35.0 - 84.0 * u + 70.0 * u * u - 20.0 * u * u * u);
  };
  auto ds = [](double u) { return 140.0 * u * u * u * (1.0 - u) * (1.0 - u) * (1.0 - u); };
  auto dds = [](double u) { return 420.0 * u * u * (1.0 - u) * (1.0 - u) * (1.0 - 2.0 * u); };
  auto ddds = [](double u) { return 840.0 * u * (1.0 - u) * (1.0 - 5.0 * u + 5.0 * u * u); };
  auto integral = [](double u) {
    const double u5 = u * u * u * u * u;
    return u5 * (7.0 - 14.0 * u + 10.0 * u * u - 2.5 * u * u * u);
  };
  const double total = duration - ramp;  // sigma at the end
  if (t <= 0.0) return {0.0, 0.0, 0.0, 0.0, 0.0};
  if (t >= duration) return {total, 0.0, 0.0, 0.0, 0.0};
  if (t < ramp) {
    const double u = t / ramp;
    return {ramp * integral(u), s(u), ds(u) / ramp, dds(u) / (ramp * ramp),
            ddds(u) / (ramp * ramp * ramp)};
  }
  if (t > duration - ramp) {
    const double u = (duration - t) / ramp;
    return {total - ramp * integral(u), s(u), -ds(u) / ramp, dds(u) / (ramp * ramp),
            -ddds(u) / (ramp * ramp * ramp)};
  }
  return {0.5 * ramp + (t - ramp), 1.0, 0.0, 0.0, 0.0};
}

// Chain rule (Faa di Bruno) for p(t) = c(theta(t)): c holds c and its theta derivatives, th the
// time derivatives of theta.
VecJet4 Compose(const VecJet4& c, const Jet4& th) {
  const double t1 = th[1], t2 = th[2], t3 = th[3], t4 = th[4];
  VecJet4 p;
  p[0] = c[0];
  p[1] = c[1] * t1;
  p[2] = c[2] * t1 * t1 + c[1] * t2;
  p[3] = c[3] * t1 * t1 * t1 + 3.0 * c[2] * t1 * t2 + c[1] * t3;
  p[4] = c[4] * t1 * t1 * t1 * t1 + 6.0 * c[3] * t1 * t1 * t2 +
         c[2] * (3.0 * t2 * t2 + 4.0 * t1 * t3) + c[1] * t4;
  return p;
}

// The heading of a horizontal vector q(theta) and its first two theta derivatives.
std::array<double, 3> PlanarAngle(const Eigen::Vector3d& q, const Eigen::Vector3d& dq,
                                  const Eigen::Vector3d& ddq) {
  const double d = q.x() * q.x() + q.y() * q.y();
  const double n = q.x() * dq.y() - q.y() * dq.x();
  const double dn = q.x() * ddq.y() - q.y() * ddq.x();
  const double dd = 2.0 * (q.x() * dq.x() + q.y() * dq.y());
  return {std::atan2(q.y(), q.x()), n / d, (dn * d - n * dd) / (d * d)};
}

FlatOutput FromJets(const VecJet4& p, double yaw, double yaw_rate, double yaw_acc) {
  FlatOutput out;
  out.p_world = p[0];
  out.v_world = p[1];
  out.a_world = p[2];
  out.jerk_world = p[3];
  out.snap_world = p[4];
  out.yaw_rad = yaw;
  out.yaw_rate_rad_s = yaw_rate;
  out.yaw_acc_rad_s2 = yaw_acc;
  return out;
}

void AddExcitation(const Excitation& e, double t, FlatOutput& out) {
  if (e.amplitude_m == 0.0 && e.yaw_amplitude_rad == 0.0) return;
  // d^n/dt^n A sin(w t + phi) = A w^n sin(w t + phi + n pi / 2).
  auto sine = [t](double amplitude, double hz, double phase, int order) {
    const double w = 2.0 * kPi * hz;
    return amplitude * std::pow(w, order) * std::sin(w * t + phase + 0.5 * kPi * order);
  };
  const std::array<double, 3> factors = {1.0, 1.31, 1.73};
  const std::array<double, 3> phases = {0.0, 1.1, 2.3};
  for (int axis = 0; axis < 3; ++axis) {
    const double hz = e.frequency_hz * factors[axis];
    out.p_world[axis] += sine(e.amplitude_m, hz, phases[axis], 0);
    out.v_world[axis] += sine(e.amplitude_m, hz, phases[axis], 1);
    out.a_world[axis] += sine(e.amplitude_m, hz, phases[axis], 2);
    out.jerk_world[axis] += sine(e.amplitude_m, hz, phases[axis], 3);
    out.snap_world[axis] += sine(e.amplitude_m, hz, phases[axis], 4);
  }
  const double yaw_hz = 0.87 * e.frequency_hz;
  out.yaw_rad += sine(e.yaw_amplitude_rad, yaw_hz, 0.4, 0);
  out.yaw_rate_rad_s += sine(e.yaw_amplitude_rad, yaw_hz, 0.4, 1);
  out.yaw_acc_rad_s2 += sine(e.yaw_amplitude_rad, yaw_hz, 0.4, 2);
}

// Yaw for the constant modes; the path-dependent modes are handled by the curves.
void ConstantYaw(const YawReference& yaw, double t, FlatOutput& out) {
  out.yaw_rad = yaw.yaw_rad;
  out.yaw_rate_rad_s = 0.0;
  out.yaw_acc_rad_s2 = 0.0;
  if (yaw.mode == YawMode::kConstantRate) {
    out.yaw_rad = yaw.yaw_rad + yaw.yaw_rate_rad_s * t;
    out.yaw_rate_rad_s = yaw.yaw_rate_rad_s;
  }
}

void CheckCurveTiming(double duration_s, double ramp_s) {
  MAVIS_CHECK_OPTION_GT(duration_s, 0.0);
  MAVIS_CHECK_OPTION_GE(ramp_s, 0.0);
  MAVIS_CHECK_OPTION_LE(2.0 * ramp_s, duration_s);
}

// Samples the polynomial's acceleration norm on a fine grid.
double PeakAcceleration(const PiecewisePolynomial& poly) {
  double peak = 0.0;
  const int n = std::max(200, 50 * poly.num_segments());
  for (int i = 0; i <= n; ++i) {
    const Eigen::VectorXd a = poly.Evaluate(poly.duration_s() * i / n, 2);
    peak = std::max(peak, a.head(3).norm());
  }
  return peak;
}

}  // namespace

void Excitation::Check() const {
  MAVIS_CHECK_OPTION_GE(amplitude_m, 0.0);
  MAVIS_CHECK_OPTION_GE(yaw_amplitude_rad, 0.0);
  MAVIS_CHECK_OPTION_GT(frequency_hz, 0.0);
}

void HoverOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(duration_s, 0.0);
  excitation.Check();
}

void CircleOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(radius_m, 0.0);
  MAVIS_CHECK_OPTION_GT(speed_mps, 0.0);
  CheckCurveTiming(duration_s, ramp_s);
  excitation.Check();
}

void FigureEightOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(half_width_m, 0.0);
  MAVIS_CHECK_OPTION_GT(half_depth_m, 0.0);
  MAVIS_CHECK_OPTION_GT(speed_mps, 0.0);
  CheckCurveTiming(duration_s, ramp_s);
  if (yaw.mode == YawMode::kFaceCenter) {
    throw InvalidOptions(
        "invalid option: yaw.mode = kFaceCenter, the figure-eight crosses its "
        "centre (use kTangent, kConstant or kConstantRate)");
  }
  excitation.Check();
}

void LawnmowerOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(row_length_m, 0.0);
  MAVIS_CHECK_OPTION_GT(row_spacing_m, 0.0);
  MAVIS_CHECK_OPTION_GE(num_rows, 1);
  MAVIS_CHECK_OPTION_GT(speed_mps, 0.0);
  excitation.Check();
}

void SmoothRandomOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(num_waypoints, 2);
  MAVIS_CHECK_OPTION_GE(min_step_m, 0.0);
  MAVIS_CHECK_OPTION_GT(speed_mps, 0.0);
  MAVIS_CHECK_OPTION_GT(min_segment_s, 0.0);
  MAVIS_CHECK_OPTION_GE(max_yaw_step_rad, 0.0);
  MAVIS_CHECK_OPTION_GT(max_acceleration_mps2, 0.0);
  for (int i = 0; i < 3; ++i) {
    if (!(box_min_world[i] < box_max_world[i])) {
      throw InvalidOptions(
          fmt::format("invalid option: box_min_world[{}] = {} must be below "
                      "box_max_world[{}] = {}",
                      i, box_min_world[i], i, box_max_world[i]));
    }
  }
  const double diagonal = (box_max_world - box_min_world).norm();
  MAVIS_CHECK_OPTION_LT(min_step_m, 0.5 * diagonal);
  excitation.Check();
}

HoverTrajectory::HoverTrajectory(const HoverOptions& options) : options_(options) {
  options_.Check();
}

FlatOutput HoverTrajectory::Evaluate(double t_s) const {
  FlatOutput out;
  out.p_world = options_.position_world;
  out.yaw_rad = options_.yaw_rad;
  AddExcitation(options_.excitation, std::clamp(t_s, 0.0, options_.duration_s), out);
  return out;
}

CircleTrajectory::CircleTrajectory(const CircleOptions& options) : options_(options) {
  options_.Check();
}

FlatOutput CircleTrajectory::Evaluate(double t_s) const {
  const CircleOptions& o = options_;
  const double dir = o.clockwise ? -1.0 : 1.0;
  const double rate = o.speed_mps / o.radius_m;  // rad/s of theta at cruise
  Jet4 th = TimeWarp(t_s, o.duration_s, o.ramp_s);
  for (double& d : th) d *= rate;
  // c(theta) = centre + r (cos phi, sin phi, 0) with phi = start + dir theta.
  const double phi = o.start_angle_rad + dir * th[0];
  const double c = std::cos(phi);
  const double s = std::sin(phi);
  VecJet4 curve;
  curve[0] = o.center_world + o.radius_m * Eigen::Vector3d(c, s, 0.0);
  curve[1] = o.radius_m * dir * Eigen::Vector3d(-s, c, 0.0);
  curve[2] = o.radius_m * Eigen::Vector3d(-c, -s, 0.0);
  curve[3] = o.radius_m * dir * Eigen::Vector3d(s, -c, 0.0);
  curve[4] = o.radius_m * Eigen::Vector3d(c, s, 0.0);
  const VecJet4 p = Compose(curve, th);
  FlatOutput out = FromJets(p, 0.0, 0.0, 0.0);
  if (o.yaw.mode == YawMode::kTangent || o.yaw.mode == YawMode::kFaceCenter) {
    // The tangent heading is phi + dir pi/2, the inward one phi + pi; both turn at dir theta.
    const double offset = o.yaw.mode == YawMode::kTangent ? dir * 0.5 * kPi : kPi;
    out.yaw_rad = std::remainder(phi + offset + o.yaw.yaw_rad, 2.0 * kPi);
    out.yaw_rate_rad_s = dir * th[1];
    out.yaw_acc_rad_s2 = dir * th[2];
  } else {
    ConstantYaw(o.yaw, t_s, out);
  }
  AddExcitation(o.excitation, std::clamp(t_s, 0.0, o.duration_s), out);
  return out;
}

FigureEightTrajectory::FigureEightTrajectory(const FigureEightOptions& options)
    : options_(options) {
  options_.Check();
  // Rate of theta for the requested mean speed: one loop is the lemniscate's perimeter.
  const int n = 4096;
  double perimeter = 0.0;
  for (int i = 0; i < n; ++i) {
    const double theta = 2.0 * kPi * (i + 0.5) / n;
    perimeter += std::hypot(options_.half_width_m * std::cos(theta),
                            options_.half_depth_m * std::cos(2.0 * theta)) *
                 (2.0 * kPi / n);
  }
  rate_ = 2.0 * kPi * options_.speed_mps / perimeter;
}

FlatOutput FigureEightTrajectory::Evaluate(double t_s) const {
  const FigureEightOptions& o = options_;
  Jet4 th = TimeWarp(t_s, o.duration_s, o.ramp_s);
  for (double& d : th) d *= rate_;
  // c(theta) = centre + (a sin theta, (b / 2) sin 2 theta, 0).
  const double a = o.half_width_m;
  const double b = 0.5 * o.half_depth_m;
  const double s1 = std::sin(th[0]), c1 = std::cos(th[0]);
  const double s2 = std::sin(2.0 * th[0]), c2 = std::cos(2.0 * th[0]);
  VecJet4 curve;
  curve[0] = o.center_world + Eigen::Vector3d(a * s1, b * s2, 0.0);
  curve[1] = Eigen::Vector3d(a * c1, 2.0 * b * c2, 0.0);
  curve[2] = Eigen::Vector3d(-a * s1, -4.0 * b * s2, 0.0);
  curve[3] = Eigen::Vector3d(-a * c1, -8.0 * b * c2, 0.0);
  curve[4] = Eigen::Vector3d(a * s1, 16.0 * b * s2, 0.0);
  const VecJet4 p = Compose(curve, th);
  FlatOutput out = FromJets(p, 0.0, 0.0, 0.0);
  if (o.yaw.mode == YawMode::kTangent) {
    const auto [psi, dpsi, ddpsi] = PlanarAngle(curve[1], curve[2], curve[3]);
    out.yaw_rad = std::remainder(psi + o.yaw.yaw_rad, 2.0 * kPi);
    out.yaw_rate_rad_s = dpsi * th[1];
    out.yaw_acc_rad_s2 = ddpsi * th[1] * th[1] + dpsi * th[2];
  } else {
    ConstantYaw(o.yaw, t_s, out);
  }
  AddExcitation(o.excitation, std::clamp(t_s, 0.0, o.duration_s), out);
  return out;
}

PolynomialTrajectory::PolynomialTrajectory(PiecewisePolynomial polynomial, double yaw_rad,
                                           Excitation excitation)
    : polynomial_(std::move(polynomial)), yaw_rad_(yaw_rad), excitation_(excitation) {
  MAVIS_CHECK(polynomial_.num_dims() == 3 || polynomial_.num_dims() == 4,
              "polynomial reference with {} dimensions", polynomial_.num_dims());
  excitation_.Check();
}

FlatOutput PolynomialTrajectory::Evaluate(double t_s) const {
  VecJet4 p;
  std::array<double, 3> yaw = {yaw_rad_, 0.0, 0.0};
  for (int order = 0; order <= 4; ++order) {
    const Eigen::VectorXd value = polynomial_.Evaluate(t_s, order);
    p[order] = value.head<3>();
    if (polynomial_.num_dims() == 4 && order <= 2) yaw[order] = value[3];
  }
  FlatOutput out = FromJets(p, yaw[0], yaw[1], yaw[2]);
  AddExcitation(excitation_, std::clamp(t_s, 0.0, duration_s()), out);
  return out;
}

PolynomialTrajectory MakeLawnmower(const LawnmowerOptions& options) {
  options.Check();
  const double radius = 0.5 * options.row_spacing_m;
  const int row_points = std::max(2, static_cast<int>(std::ceil(options.row_length_m / radius)));
  constexpr int kTurnPoints = 5;  // interior points of each half circle (every 30 degrees)
  std::vector<Eigen::Vector3d> points;
  for (int row = 0; row < options.num_rows; ++row) {
    const bool forward = row % 2 == 0;
    const double y = options.start_world.y() + row * options.row_spacing_m;
    for (int i = 0; i <= row_points; ++i) {
      const double f = static_cast<double>(i) / row_points;
      const double x = options.row_length_m * (forward ? f : 1.0 - f);
      points.emplace_back(options.start_world.x() + x, y, options.start_world.z());
    }
    if (row + 1 == options.num_rows) break;
    // Half circle around (row end, y + r), from angle -pi/2 to pi/2 (forward rows turn left
    // around the far end, backward rows around the near end).
    const double cx = options.start_world.x() + (forward ? options.row_length_m : 0.0);
    for (int k = 1; k <= kTurnPoints; ++k) {
      const double angle = -0.5 * kPi + kPi * k / (kTurnPoints + 1);
      const double dx = radius * std::cos(angle) * (forward ? 1.0 : -1.0);
      points.emplace_back(cx + dx, y + radius + radius * std::sin(angle), options.start_world.z());
    }
  }
  Eigen::MatrixXd waypoints(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) waypoints.col(i) = points[i];
  const std::vector<double> durations =
      AllocateSegmentDurations(waypoints, options.speed_mps, 1e-3);
  return PolynomialTrajectory(SolveMinSnap(waypoints, durations), options.yaw_rad,
                              options.excitation);
}

PolynomialTrajectory MakeSmoothRandom(const SmoothRandomOptions& options) {
  options.Check();
  Rng rng(options.seed);
  auto random_point = [&] {
    Eigen::Vector3d p;
    for (int i = 0; i < 3; ++i)
      p[i] = rng.Uniform(options.box_min_world[i], options.box_max_world[i]);
    return p;
  };
  Eigen::MatrixXd waypoints(4, options.num_waypoints);
  waypoints.col(0) << random_point(), 0.0;
  for (int i = 1; i < options.num_waypoints; ++i) {
    // Rejection keeps segments long enough to be flown at speed; the bound in Check() makes
    // acceptance likely, and the cap keeps a pathological seed finite.
    Eigen::Vector3d p = random_point();
    for (int tries = 0;
         tries < 1000 && (p - waypoints.col(i - 1).head<3>()).norm() < options.min_step_m;
         ++tries) {
      p = random_point();
    }
    const double yaw =
        waypoints(3, i - 1) + rng.Uniform(-options.max_yaw_step_rad, options.max_yaw_step_rad);
    waypoints.col(i) << p, yaw;
  }
  std::vector<double> durations =
      AllocateSegmentDurations(waypoints, options.speed_mps, options.min_segment_s);
  PiecewisePolynomial poly = SolveMinSnap(waypoints, durations);
  // Stretching every segment by k scales accelerations by 1 / k^2 (the min-snap solution is
  // invariant under uniform time scaling), so one rescale meets the limit.
  const double peak = PeakAcceleration(poly);
  if (peak > options.max_acceleration_mps2) {
    const double k = std::sqrt(peak / options.max_acceleration_mps2) * 1.001;
    for (double& d : durations) d *= k;
    poly = SolveMinSnap(waypoints, durations);
  }
  return PolynomialTrajectory(std::move(poly), 0.0, options.excitation);
}

}  // namespace mavis::sim
