// The AR.Drone 2 of thesis ch. 4 flying in closed loop on its own forward monocular SLAM, the
// drone EKF (plan C) and the PID path follower in the room (scenarios/ardrone_hover.yaml and
// ardrone_square.yaml, shortened to keep each case within the test budget): take-off, the
// initialisation manoeuvre with the ML scale, the path, landing. The controller sees only the
// estimate. Targets of the issue, asserted on the true trajectory:
//  - hover: RMS distance to the hover point <= 5 cm (over 20 s instead of 60 s);
//  - square 2 x 2 m at 0.4 m/s: RMS distance to the reference <= 10 cm, max <= 25 cm;
//  - the scale within 2 % of the truth within 10 s of the manoeuvre (of the scale's
//    initialisation at its end) and staying there;
//  - every run completed (path finished, landed, no abort).
// The five-seed sweep with the full 60 s hover, the circle, the diamond, the ground-truth bound
// and the delay plans is scripts/drone_flight_sweep.sh (numbers in docs/drone_flight.md).

#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/pipelines/drone_flight.h"
#include "mavis/pipelines/drone_flight_metrics.h"
#include "mavis/pipelines/drone_flight_scenario.h"
#include "mavis/pipelines/run_folder.h"
#include "test_support.h"

namespace mavis::pipelines {
namespace {

namespace fs = std::filesystem;

fs::path ScenarioPath(const std::string& name) {
  return fs::path(MAVIS_SOURCE_DIR) / "scenarios" / name;
}

// Flies the scenario; nullopt-like skip when this machine cannot render.
bool Fly(const std::string& file, void (*edit)(DroneFlightOptions&), DroneFlightMetrics* out) {
  DroneFlightScenario s = LoadDroneFlightScenario(ScenarioPath(file));
  if (edit != nullptr) edit(s.flight);
  try {
    const DroneFlightResult r = RunDroneFlight(s.scenario, s.flight);
    *out = ComputeDroneFlightMetrics(r, s.flight);
    // The run folder, for a look at a failing flight (scripts/plot_drone_flight.py RUN).
    const fs::path run = mavis::testing::TestTempDir() / s.scenario.name;
    PrepareRunFolder(run, /*overwrite=*/true);
    WriteDroneFlightRun(run, r, *out, {});
    std::cout << "run folder " << run.string() << "\n";
  } catch (const InputError&) {
    throw;
  } catch (const UserError& e) {
    std::cout << "cannot render: " << e.what() << "\n";
    return false;
  }
  std::cout << FormatDroneFlightSummary(*out);
  return true;
}

void ExpectScaleTarget(const DroneFlightMetrics& m) {
  EXPECT_GT(m.true_scale, 0.0);
  EXPECT_LT(std::abs(m.final_scale_error), 0.02);
  EXPECT_GE(m.time_to_scale_2pct_after_init_s, 0.0) << "the scale never settled within 2 %";
  EXPECT_LE(m.time_to_scale_2pct_after_init_s, 10.0);
}

TEST(DroneFlightE2e, HoversWithinFiveCentimetres) {
  DroneFlightMetrics m;
  if (!Fly(
          "ardrone_hover.yaml", [](DroneFlightOptions& o) { o.path.hover_s = 20.0; }, &m)) {
    GTEST_SKIP() << "no OpenGL context on this machine";
  }
  ASSERT_TRUE(m.completed) << m.abort_reason;
  RecordProperty("rms_m", std::to_string(m.path_rms_m));
  EXPECT_LE(m.path_rms_m, 0.05);
  EXPECT_LE(m.estimate_rms_m, 0.05);
  ExpectScaleTarget(m);
}

TEST(DroneFlightE2e, FliesTheTwoMetreSquare) {
  DroneFlightMetrics m;
  if (!Fly("ardrone_square.yaml", nullptr, &m)) GTEST_SKIP() << "no OpenGL context on this machine";
  ASSERT_TRUE(m.completed) << m.abort_reason;
  RecordProperty("rms_m", std::to_string(m.path_rms_m));
  RecordProperty("max_m", std::to_string(m.path_max_m));
  EXPECT_LE(m.path_rms_m, 0.10);
  EXPECT_LE(m.path_max_m, 0.25);
  ExpectScaleTarget(m);
  // Tracked through the flight; the last frames come from a camera 1 cm above the floor after
  // touchdown, where one may be lost (measured: 1 at 52.97 s of 53.6, the vehicle at z = 8 mm).
  EXPECT_LE(m.frames_lost, 1);
}

}  // namespace
}  // namespace mavis::pipelines
