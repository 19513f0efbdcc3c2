// The scale figures of a toy-drone flight (pipelines/drone_flight_metrics.h) on a synthetic
// result: the map's true scale comes from the frames up to the landing, and the time to 2 % is
// counted from the scale's initialisation.

#include <cmath>

#include <gtest/gtest.h>

#include "mavis/pipelines/drone_flight.h"
#include "mavis/pipelines/drone_flight_metrics.h"

namespace mavis::pipelines {
namespace {

constexpr double kPathScale = 0.16;     // metres per map unit while the path is flown
constexpr double kLandingScale = 0.15;  // the map seen from near the floor

// 30 Hz frames on a 1 m circle for 20 s (the path), then a 5 s vertical descent (the landing),
// with the map scaled by kPathScale before the landing and kLandingScale during it; EKF samples
// at 25 Hz whose scale starts 3 % high and reaches the truth 4 s after its initialisation.
DroneFlightResult SyntheticFlight() {
  DroneFlightResult r;
  r.start_ns = 0;
  r.init_start_ns = 0;
  r.slam_init_ns = FromSeconds(0.1);
  r.scale_init_ns = FromSeconds(1.0);
  r.path_start_ns = FromSeconds(1.0);
  r.path_end_ns = FromSeconds(20.0);
  r.landing_start_ns = FromSeconds(20.0);
  r.simulated_s = 25.0;
  for (int k = 0; k < 25 * 30; ++k) {
    const double t = k / 30.0;
    DroneFrameRecord f;
    f.t_ns = FromSeconds(t);
    f.arrival_ns = f.t_ns + FromSeconds(0.075);
    f.processed = true;
    f.pose_valid = true;
    f.state = "TRACKING";
    const bool landing = t >= 20.0;
    f.p_true = landing ? Eigen::Vector3d(1.0, 0.0, 1.2 * (25.0 - t) / 5.0)
                       : Eigen::Vector3d(std::cos(0.3 * t), std::sin(0.3 * t), 1.2);
    f.p_map_body = f.p_true / (landing ? kLandingScale : kPathScale);
    r.frames.push_back(f);
  }
  for (int k = 0; k < 25 * 25; ++k) {
    const double t = k / 25.0;
    DroneFlightSample s;
    s.t_ns = FromSeconds(t);
    s.phase = t < 1.0 ? FlightPhase::kInitialise
                      : (t < 20.0 ? FlightPhase::kPath : FlightPhase::kLanding);
    if (t >= 1.0) {
      s.scale_known = true;
      s.scale = kPathScale * (1.0 + 0.03 * std::max(0.0, 1.0 - (t - 1.0) / 4.0));
    }
    r.samples.push_back(s);
  }
  return r;
}

TEST(DroneFlightMetrics, TrueScaleIsTheMapScaleUpToTheLanding) {
  const DroneFlightMetrics m = ComputeDroneFlightMetrics(SyntheticFlight(), DroneFlightOptions{});
  EXPECT_NEAR(m.true_scale, kPathScale, 1e-9);
  EXPECT_NEAR(m.final_scale_error, 0.0, 1e-9);
  // 3 % falling linearly to 0 over 4 s crosses 2 % at 4/3 s after the initialisation; the first
  // sample after that is at a multiple of 40 ms.
  EXPECT_NEAR(m.time_to_scale_2pct_after_init_s, 4.0 / 3.0, 0.041);
}

}  // namespace
}  // namespace mavis::pipelines
