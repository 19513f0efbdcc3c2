// Writes the data behind docs/figures/fusion_control.png into the folder given as argument:
//   kf_coast.csv    t, true and estimated x velocity, its sigma, position error and sigma, of a
//                   FlowKalmanFilter on a random-acceleration flight with a biased IMU, VO
//                   quality low in [4, 7) s
//   floor_step.csv  t, sonar height, estimated z with and without re-basing, floor offset,
//                   hovering at 1 m over a 0.3 m box in [2, 4) s
//   pid.csv         t, first-order plant under P (simulated, analytic) and saturated PI without
//                   and with anti-windup
//   square.csv      t, reference and position (x, y) and tilt of the point-mass quadrotor flying
//                   a 1 m square with the cascaded controller and the waypoint sequencer
// Then: /usr/bin/python3 tests/control/plot_fusion_control.py <folder>
// docs/figures/fusion_control.png

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>

#include <fmt/format.h>

#include "mavis/base/rng.h"
#include "mavis/control/missions.h"
#include "mavis/control/pid.h"
#include "mavis/control/waypoint_sequencer.h"
#include "mavis/fusion/flow_kalman_filter.h"
#include "point_mass_model.h"

namespace {

using namespace mavis;

constexpr Timestamp kMs = 1'000'000;

void WriteCoasting(const std::filesystem::path& path) {
  fusion::FlowKalmanFilterOptions o;
  o.horizontal.accel_noise_psd = 0.01;
  fusion::FlowKalmanFilter f(o);
  f.Initialise(0, Eigen::Vector3d(0.0, 0.0, 1.0));
  Rng rng(7);
  double p = 0.0, v = 0.0, a = 0.0;
  std::ofstream out(path);
  out << "t_s,v_true,v_est,v_sigma,p_error,p_sigma,coasting\n";
  for (Timestamp t = 5 * kMs; t <= 10'000 * kMs; t += 5 * kMs) {
    // Smooth random acceleration (first-order Gauss-Markov), 1 ms sub-steps.
    for (int s = 0; s < 5; ++s) {
      a += -a * 0.001 / 0.5 + rng.Gaussian(0.0, 0.05);
      p += v * 0.001 + 0.5 * a * 1e-6;
      v += a * 0.001;
    }
    // IMU noise 0.05 m/s^2 per sample and a 0.03 m/s^2 bias (a 0.2 deg attitude error), which
    // the filter's process noise covers.
    f.Predict(t, Eigen::Vector3d(a + 0.03 + rng.Gaussian(0.0, 0.05), 0.0, 0.0));
    if (t % (35 * kMs) == 0) {
      fusion::VelocityMeasurement m;
      m.t_ns = t;
      m.v_world = Eigen::Vector3d(v + rng.Gaussian(0.0, 0.03), 0.0, 0.0);
      m.sigma_mps = Eigen::Vector3d::Constant(0.03);
      m.quality = t >= 4000 * kMs && t < 7000 * kMs ? 0.1 : 0.9;
      f.UpdateVelocity(m);
    }
    const fusion::FlowFilterEstimate e = f.Estimate();
    out << fmt::format("{:.3f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{}\n", ToSeconds(t), v,
                       e.v_world.x(), std::sqrt(e.velocity_covariance(0, 0)), e.p_world.x() - p,
                       std::sqrt(e.position_covariance(0, 0)), e.coasting ? 1 : 0);
  }
}

void WriteFloorStep(const std::filesystem::path& path) {
  fusion::FlowKalmanFilterOptions with_o;
  fusion::FlowKalmanFilterOptions without_o;
  without_o.rebase_after_rejections = 0;
  fusion::FlowKalmanFilter with(with_o), without(without_o);
  with.Initialise(0, Eigen::Vector3d(0.0, 0.0, 1.0));
  without.Initialise(0, Eigen::Vector3d(0.0, 0.0, 1.0));
  Rng rng(5);
  std::ofstream out(path);
  out << "t_s,sonar_m,z_rebase,z_gate_only,floor_offset\n";
  double sonar = 1.0;
  for (Timestamp t = 5 * kMs; t <= 6000 * kMs; t += 5 * kMs) {
    const Eigen::Vector3d a(0.0, 0.0, rng.Gaussian(0.0, 0.05));
    with.Predict(t, a);
    without.Predict(t, a);
    if (t % (35 * kMs) == 0) {
      fusion::VelocityMeasurement m;
      m.t_ns = t;
      m.v_world = rng.Gaussian3(0.03);
      m.sigma_mps = Eigen::Vector3d::Constant(0.03);
      with.UpdateVelocity(m);
      without.UpdateVelocity(m);
    }
    if (t % (50 * kMs) == 0) {
      const double floor = t >= 2000 * kMs && t < 4000 * kMs ? 0.3 : 0.0;
      sonar = 1.0 - floor + rng.Gaussian(0.0, 0.01);
      with.UpdateHeight(t, sonar, 0.01);
      without.UpdateHeight(t, sonar, 0.01);
    }
    out << fmt::format("{:.3f},{:.4f},{:.4f},{:.4f},{:.4f}\n", ToSeconds(t), sonar,
                       with.Estimate().p_world.z(), without.Estimate().p_world.z(),
                       with.floor_offset_m());
  }
}

void WritePid(const std::filesystem::path& path) {
  const double tau = 0.5, gain = 2.0, dt = 0.001;
  auto plant = [&](double y, double u) {
    const double a = std::exp(-dt / tau);
    return a * y + gain * (1.0 - a) * u;
  };
  control::PidOptions p_only;
  p_only.kp = 3.0;
  control::PidOptions pi;
  pi.kp = 2.0;
  pi.ki = 4.0;
  pi.output_min = -0.6;
  pi.output_max = 0.6;
  control::PidOptions pi_none = pi, pi_cond = pi, pi_back = pi;
  pi_none.anti_windup = control::AntiWindup::kNone;
  pi_back.anti_windup = control::AntiWindup::kBackCalculation;
  pi_back.tracking_time_s = 0.05;
  control::Pid c_p(p_only), c_none(pi_none), c_cond(pi_cond), c_back(pi_back);
  double y_p = 0.0, y_none = 0.0, y_cond = 0.0, y_back = 0.0;
  std::ofstream out(path);
  out << "t_s,p_sim,p_analytic,pi_no_antiwindup,pi_conditional,pi_back_calculation\n";
  const double kk = gain * p_only.kp;
  for (int k = 0; k <= 4000; ++k) {
    const double t = k * dt;
    const double analytic = kk / (1.0 + kk) * (1.0 - std::exp(-(1.0 + kk) * t / tau));
    out << fmt::format("{:.3f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f}\n", t, y_p, analytic, y_none,
                       y_cond, y_back);
    y_p = plant(y_p, c_p.Update(1.0, y_p, dt).output);
    y_none = plant(y_none, c_none.Update(1.0, y_none, dt).output);
    y_cond = plant(y_cond, c_cond.Update(1.0, y_cond, dt).output);
    y_back = plant(y_back, c_back.Update(1.0, y_back, dt).output);
  }
}

void WriteSquare(const std::filesystem::path& path) {
  control::SquareMissionOptions square;
  square.center_world = Eigen::Vector3d(0.0, 0.0, 1.0);
  square.side_m = 1.0;
  control::WaypointSequencerOptions so;
  so.default_acceptance_radius_m = 0.05;
  so.default_hold_time_s = 0.5;
  control::WaypointSequencer seq(control::SquareMission(square), so);
  control::testing::PointMassQuadrotor vehicle({}, Eigen::Vector3d(-0.5, -0.5, 1.0));
  control::CascadedPositionController controller;
  std::ofstream out(path);
  out << "t_s,ref_x,ref_y,x,y,tilt_deg\n";
  for (int k = 0; k * 0.02 <= 14.0; ++k) {
    const double t = k * 0.02;
    vehicle.AdvanceTo(t);
    const control::VehicleState s = vehicle.State();
    seq.Update(s.t_ns, s.p_world, s.v_world);
    vehicle.Send(t, controller.Update(s, seq.reference()).command);
    out << fmt::format("{:.2f},{:.3f},{:.3f},{:.4f},{:.4f},{:.3f}\n", t,
                       seq.reference().p_world.x(), seq.reference().p_world.y(), s.p_world.x(),
                       s.p_world.y(), vehicle.tilt_rad() * 180.0 / std::numbers::pi);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fusion_control_figure_data <output folder>\n";
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  WriteCoasting(dir / "kf_coast.csv");
  WriteFloorStep(dir / "floor_step.csv");
  WritePid(dir / "pid.csv");
  WriteSquare(dir / "square.csv");
  return 0;
}
