#include "mavis/fusion/drone_ekf.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "drone_truth.h"
#include "mavis/base/errors.h"
#include "mavis/fusion/consistency.h"

namespace mavis::fusion {
namespace {

using testing::DroneTruth;

constexpr Timestamp kMs = 1'000'000;

// A flight of the model with navdata at 200 Hz and SLAM poses at 30 Hz, each arriving with its
// latency; the filter gets every event in arrival order.
struct Scenario {
  double duration_s = 12.0;
  double navdata_latency_s = 0.005;
  double slam_latency_s = 0.075;
  double slam_rate_hz = 30.0;
  Sim3d S_world_map = Sim3d(2.0, SO3d::RotZ(0.5), Eigen::Vector3d(1.0, -2.0, 0.3));
  double initial_scale = 2.2;
  double initial_scale_sigma = 0.2;
  bool process_noise = false;
  std::uint64_t seed = 1;
};

struct Event {
  Timestamp t_ns = 0;        // measurement (or send) time
  Timestamp arrival_ns = 0;  // when the filter gets it
  int kind = 0;              // 0 command, 1 navdata, 2 SLAM
  DroneCommand command;
  NavdataSample navdata;
  SE3d T_map_body;
};

struct Flight {
  std::vector<DroneModelState> truth_ms;  // truth at every millisecond
  std::vector<Event> events;              // by arrival
  DroneModelState x0 = DroneModelState::Zero();
};

Flight MakeFlight(const DroneEkfOptions& o, const Scenario& sc) {
  Flight f;
  f.x0 << 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3, 0.0;
  DroneTruth truth(o, f.x0, sc.process_noise, sc.seed);
  Rng nav_rng(sc.seed * 11 + 1), slam_rng(sc.seed * 11 + 2);
  const Timestamp end = FromSeconds(sc.duration_s);
  std::vector<Event> events;
  for (Timestamp t = 0; t <= end; t += 40 * kMs) {
    Event e;
    e.t_ns = e.arrival_ns = t;
    e.command = testing::ExcitationCommand(ToSeconds(t));
    truth.Send(t, e.command);
    events.push_back(e);
  }
  int frame = 1;
  for (Timestamp t = 0; t <= end; t += kMs) {
    truth.AdvanceTo(t);
    f.truth_ms.push_back(truth.x());
    if (t > 0 && t % (5 * kMs) == 0) {
      Event e;
      e.kind = 1;
      e.t_ns = t;
      e.arrival_ns = t + FromSeconds(sc.navdata_latency_s);
      e.navdata = testing::NavdataOf(truth.x(), t, nav_rng, o.navdata_velocity_sigma_mps,
                                     o.attitude_sigma_rad, o.yaw_sigma_rad, o.height_sigma_m);
      events.push_back(e);
    }
    if (t == static_cast<Timestamp>(std::llround(frame * 1000.0 / sc.slam_rate_hz)) * kMs) {
      ++frame;
      Event e;
      e.kind = 2;
      e.t_ns = t;
      e.arrival_ns = t + FromSeconds(sc.slam_latency_s);
      e.T_map_body = testing::SlamPoseOf(truth.x(), sc.S_world_map, slam_rng,
                                         o.slam_position_sigma_m, o.slam_attitude_sigma_rad);
      events.push_back(e);
    }
  }
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    return a.arrival_ns != b.arrival_ns ? a.arrival_ns < b.arrival_ns : a.kind < b.kind;
  });
  f.events = std::move(events);
  return f;
}

void Feed(DroneEkf& ekf, const Event& e, const Scenario& sc, bool zero_latency) {
  const Timestamp arrival = zero_latency ? e.t_ns : e.arrival_ns;
  if (e.kind == 0) {
    ASSERT_EQ(ekf.SetCommand(e.t_ns, e.command), FilterStatus::kAccepted);
  } else if (e.kind == 1) {
    // A navdata part may be gated now and then (0.1 % at the 99.9 % gate).
    const EkfUpdateResult r = ekf.AddNavdata(e.navdata, arrival);
    EXPECT_TRUE(r.status == FilterStatus::kAccepted || r.status == FilterStatus::kRejectedByGate)
        << r.reason;
  } else {
    if (!ekf.scale_known()) {
      ASSERT_EQ(ekf.InitialiseScale(sc.initial_scale, sc.initial_scale_sigma),
                FilterStatus::kAccepted);
    }
    const EkfUpdateResult r =
        ekf.AddSlamPose({.t_ns = e.t_ns, .arrival_ns = arrival, .T_map_body = e.T_map_body});
    // The seeded noise has one pose just beyond the 99.9 % gate (NIS 22.8 > 22.5).
    EXPECT_TRUE(r.status == FilterStatus::kAccepted || r.status == FilterStatus::kRejectedByGate)
        << r.reason;
  }
}

DroneEkf StartFilter(DroneEkfOptions o, DelayPlan plan, const Flight& f) {
  o.plan = plan;
  DroneEkf ekf(o);
  ekf.Initialise(0, f.x0.head<3>(), f.x0.segment<3>(3), f.x0.segment<3>(6));
  return ekf;
}

// The filter fed every event that has arrived by now_ns, in arrival order.
DroneEkf RunUntil(const DroneEkfOptions& o, DelayPlan plan, const Flight& f, const Scenario& sc,
                  Timestamp now_ns) {
  DroneEkf ekf = StartFilter(o, plan, f);
  for (const Event& e : f.events) {
    if (e.arrival_ns > now_ns) break;
    Feed(ekf, e, sc, false);
  }
  return ekf;
}

// The same events, processed in measurement-time order without delay: the reference.
DroneEkf BatchUntil(const DroneEkfOptions& o, const Flight& f, const Scenario& sc,
                    Timestamp now_ns) {
  std::vector<Event> events;
  for (const Event& e : f.events) {
    if (e.arrival_ns <= now_ns) events.push_back(e);
  }
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    return a.t_ns != b.t_ns ? a.t_ns < b.t_ns : a.kind < b.kind;
  });
  DroneEkf ekf = StartFilter(o, DelayPlan::kReplay, f);
  for (const Event& e : events) Feed(ekf, e, sc, true);
  return ekf;
}

// RMS position error against the truth over the flight, sampling Estimate(now) at 10 Hz after
// the first 3 s.
double PositionRms(const DroneEkfOptions& o, DelayPlan plan, const Flight& f, const Scenario& sc) {
  DroneEkf ekf = StartFilter(o, plan, f);
  std::size_t next = 0;
  double sum = 0.0;
  int n = 0;
  for (Timestamp now = 3000 * kMs; now <= FromSeconds(sc.duration_s); now += 100 * kMs) {
    while (next < f.events.size() && f.events[next].arrival_ns <= now) {
      Feed(ekf, f.events[next++], sc, false);
    }
    const DroneEstimate est = ekf.Estimate(now);
    const Eigen::Vector3d p_true = f.truth_ms[static_cast<std::size_t>(now / kMs)].head<3>();
    sum += (est.p_world() - p_true).squaredNorm();
    ++n;
  }
  return std::sqrt(sum / n);
}

TEST(DroneEkf, PredictionMatchesTheAnalyticVelocityDecay) {
  // Level, no command: v' = -c1 v, so v = v0 exp(-c1 t), x = v0 (1 - exp(-c1 t)) / c1.
  DroneEkf ekf;
  ekf.Initialise(0, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1.0, -0.5, 0.0),
                 Eigen::Vector3d::Zero());
  const double c1 = ekf.options().model.c1;
  for (const double t : {0.5, 2.0, 5.0}) {
    const DroneEstimate e = ekf.Estimate(FromSeconds(t));
    const double decay = std::exp(-c1 * t);
    EXPECT_NEAR(e.v_world().x(), decay, 1e-9);
    EXPECT_NEAR(e.v_world().y(), -0.5 * decay, 1e-9);
    EXPECT_NEAR(e.p_world().x(), (1.0 - decay) / c1, 1e-9);
    EXPECT_NEAR(e.p_world().y(), -0.5 * (1.0 - decay) / c1, 1e-9);
    EXPECT_NEAR(e.p_world().z(), 1.0, 1e-12);
  }
}

TEST(DroneEkf, SteadyTiltFliesAtConstantVelocity) {
  // A held pitch command u: pitch = c4 u and v = c2 sin(c4 u) in the model; from that steady
  // state the position grows linearly, and velocity measurements of it keep it there.
  DroneEkf ekf;
  const DroneModelParams& c = ekf.options().model;
  const double u = 0.2;
  const double v = c.c2 * std::sin(c.c4 * u);
  ekf.Initialise(0, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(v, 0, 0),
                 Eigen::Vector3d(0, c.c4 * u, 0));
  ASSERT_EQ(ekf.SetCommand(-FromSeconds(c.command_delay_s), {.pitch = u}), FilterStatus::kAccepted);
  for (int k = 1; k <= 1000; ++k) {
    const Timestamp t = k * 5 * kMs;
    const EkfUpdateResult r = ekf.AddVelocity(t, t, Eigen::Vector2d(v, 0.0));
    ASSERT_EQ(r.status, FilterStatus::kAccepted);
  }
  const DroneEstimate e = ekf.Estimate(FromSeconds(5.0));
  EXPECT_NEAR(e.p_world().x(), 5.0 * v, 1e-6);
  EXPECT_NEAR(e.v_world().x(), v, 1e-9);
  EXPECT_NEAR(e.roll_pitch_yaw().y(), c.c4 * u, 1e-9);
}

TEST(DroneEkf, ModelJacobianMatchesNumericalDifferences) {
  const DroneModelParams c = ArDrone2DroneModel();
  DroneModelState x;
  x << 0.1, -0.2, 1.0, 0.4, -0.3, 0.1, 0.15, -0.1, 0.7, 0.2;
  const DroneModelJacobian A = DroneModelStateJacobian(x, c);
  const DroneCommand u{.roll = 0.1, .pitch = -0.2, .yaw_rate = 0.3, .gaz = -0.2};
  for (int j = 0; j < 10; ++j) {
    DroneModelState xp = x, xm = x;
    xp(j) += 1e-6;
    xm(j) -= 1e-6;
    const DroneModelState col =
        (DroneModelDerivative(xp, u, c) - DroneModelDerivative(xm, u, c)) / 2e-6;
    EXPECT_LT((col - A.col(j)).norm(), 1e-6) << "column " << j;
  }
}

TEST(DroneEkf, PlanBReplayEqualsTheInOrderFilter) {
  const DroneEkfOptions o;
  const Scenario sc;
  const Flight f = MakeFlight(o, sc);
  for (const Timestamp now : {FromSeconds(5.0), FromSeconds(9.37)}) {
    const DroneEstimate b = RunUntil(o, DelayPlan::kReplay, f, sc, now).Estimate(now);
    const DroneEstimate batch = BatchUntil(o, f, sc, now).Estimate(now);
    EXPECT_LT((b.x - batch.x).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((b.P - batch.P).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(DroneEkf, PlanCIsCloseToTheInOrderFilterAndPlanAIsBiased) {
  const DroneEkfOptions o;
  const Scenario sc;
  const Flight f = MakeFlight(o, sc);
  const Timestamp now = FromSeconds(9.37);
  const DroneEstimate c = RunUntil(o, DelayPlan::kFrameThenDeadReckon, f, sc, now).Estimate(now);
  const DroneEstimate batch = BatchUntil(o, f, sc, now).Estimate(now);
  EXPECT_LT((c.p_world() - batch.p_world()).norm(), 0.02);
  const double rms_a = PositionRms(o, DelayPlan::kApplyOnArrival, f, sc);
  const double rms_b = PositionRms(o, DelayPlan::kReplay, f, sc);
  const double rms_c = PositionRms(o, DelayPlan::kFrameThenDeadReckon, f, sc);
  RecordProperty("rms_a_m", std::to_string(rms_a));
  RecordProperty("rms_b_m", std::to_string(rms_b));
  RecordProperty("rms_c_m", std::to_string(rms_c));
  EXPECT_LT(rms_b, 0.03);  // measured 0.021 (SLAM sigma 2 cm per axis at 30 Hz)
  EXPECT_LT(rms_c, 1.5 * rms_b);
  EXPECT_GT(rms_a, 2.0 * rms_c);
}

TEST(DroneEkf, PlanCDeadReckoningReappliesTheMeasurementsSinceTheFrame) {
  // The vision state plus the navdata cached after the frame, applied as updates, is the same
  // sequence of updates as the in-order filter: plan C's estimate must match it, covariance too
  // (dead reckoning that only predicted, or overwrote the velocity, would drift from it).
  const DroneEkfOptions o;
  Scenario sc;
  sc.slam_latency_s = 0.2;
  const Flight f = MakeFlight(o, sc);
  for (const Timestamp now : {FromSeconds(5.0), FromSeconds(9.37)}) {
    const DroneEstimate c = RunUntil(o, DelayPlan::kFrameThenDeadReckon, f, sc, now).Estimate(now);
    const DroneEstimate batch = BatchUntil(o, f, sc, now).Estimate(now);
    EXPECT_LT((c.x - batch.x).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((c.P - batch.P).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(DroneEkf, MeasuresEachSensorsLatencyFromItsStamps) {
  const DroneEkfOptions o;
  Scenario sc;
  sc.slam_latency_s = 0.2;
  const Flight f = MakeFlight(o, sc);
  const DroneEkf ekf = RunUntil(o, DelayPlan::kReplay, f, sc, FromSeconds(3.0));
  EXPECT_NEAR(ekf.latency(SensorKind::kSlamPose).mean_s, 0.2, 1e-9);
  EXPECT_NEAR(ekf.latency(SensorKind::kNavdata).max_s, 0.005, 1e-9);
  EXPECT_NEAR(ekf.history_window_s(), 1.5 * 0.2 + 2.0 * o.max_step_s, 1e-9);
}

TEST(DroneEkf, RecoversTheMapScaleAndFrame) {
  const DroneEkfOptions o;
  Scenario sc;
  sc.duration_s = 20.0;
  sc.initial_scale = 2.3;  // 15 % off
  sc.initial_scale_sigma = 0.3;
  const Flight f = MakeFlight(o, sc);
  const DroneEstimate e = RunUntil(o, DelayPlan::kReplay, f, sc, FromSeconds(20.0)).State();
  ASSERT_TRUE(e.map_attached);
  EXPECT_NEAR(e.scale(), 2.0, 0.01 * 2.0);
  EXPECT_LT(std::abs(e.scale() - 2.0), 3.0 * e.scale_sigma());
  const Sim3d S = e.S_world_map();
  EXPECT_LT((S.translation() - sc.S_world_map.translation()).norm(), 0.05);
  EXPECT_LT((S.rotation().inverse() * sc.S_world_map.rotation()).Log().norm(), 0.02);
}

// Navdata whose velocity reads 3 cm/s high in x until the first SLAM pose at 8 s: the dead
// reckoning drifts ~0.2 m. Attached at the current estimate, the map carries that drift for
// good; anchored at 1 s (the estimate and the SLAM position of that instant), it does not.
TEST(DroneEkf, AnAnchoredMapDoesNotInheritTheDeadReckoningDrift) {
  const DroneEkfOptions o;
  Scenario sc;
  sc.duration_s = 14.0;
  sc.initial_scale = 2.0;  // the true scale: only the offset is at stake
  sc.initial_scale_sigma = 0.02;
  const Flight f = MakeFlight(o, sc);
  const Timestamp first_pose_ns = FromSeconds(8.0), anchor_ns = FromSeconds(1.0);
  const auto run = [&](bool anchored) {
    DroneEkf ekf = StartFilter(o, DelayPlan::kReplay, f);
    std::optional<MapAnchor> anchor;
    for (Event e : f.events) {
      if (e.kind == 1 && e.t_ns < first_pose_ns) e.navdata.v_body.x() += 0.03;
      if (e.kind == 2 && e.t_ns < first_pose_ns) continue;
      if (anchored && !anchor && e.arrival_ns >= anchor_ns) {
        const Eigen::Vector3d p_true = f.truth_ms[e.arrival_ns / kMs].head<3>();
        anchor = MapAnchor{.p_world = ekf.Estimate(e.arrival_ns).p_world(),
                           .p_map = sc.S_world_map.inverse() * p_true,
                           .sigma_m = 0.02};
      }
      if (e.kind == 2 && !ekf.scale_known()) {
        EXPECT_EQ(ekf.InitialiseScale(sc.initial_scale, sc.initial_scale_sigma, anchor),
                  FilterStatus::kAccepted);
      }
      Feed(ekf, e, sc, false);
    }
    const Timestamp end = FromSeconds(sc.duration_s);
    return (ekf.Estimate(end).p_world() - f.truth_ms[end / kMs].head<3>()).norm();
  };
  const double free_error = run(false);
  const double anchored_error = run(true);
  EXPECT_GT(free_error, 0.1) << "the biased navdata should have drifted the dead reckoning";
  EXPECT_LT(anchored_error, 0.04);
}

TEST(DroneEkf, NeesIsChiSquareOverMonteCarloRuns) {
  // Truth from the filter's own model with process noise of its PSDs: the NEES of position and
  // velocity, averaged over the runs, must lie in the two-sided 95 % interval.
  const DroneEkfOptions o;
  constexpr int kRuns = 25;
  const std::vector<double> times_s = {2.0, 4.0, 6.0};
  std::vector<double> anees(times_s.size(), 0.0);
  double anis_slam = 0.0;
  int num_slam = 0;
  for (int run = 0; run < kRuns; ++run) {
    Scenario sc;
    sc.duration_s = 6.0;
    sc.process_noise = true;
    sc.seed = 100 + run;
    Rng rng(900 + run);
    sc.initial_scale_sigma = 0.1;
    sc.initial_scale = 2.0 + rng.Gaussian(0.0, sc.initial_scale_sigma);
    const Flight f = MakeFlight(o, sc);
    // The initial estimate is off by a draw of its own covariance.
    DroneEkf ekf(o);
    Eigen::Vector3d p0 = f.x0.head<3>() + rng.Gaussian3(o.initial_position_sigma_m);
    Eigen::Vector3d v0 = f.x0.segment<3>(3) + rng.Gaussian3(o.initial_velocity_sigma_mps);
    Eigen::Vector3d a0 = f.x0.segment<3>(6);
    a0.head<2>() += Eigen::Vector2d(rng.Gaussian(0, o.initial_attitude_sigma_rad),
                                    rng.Gaussian(0, o.initial_attitude_sigma_rad));
    a0(2) += rng.Gaussian(0, o.initial_yaw_sigma_rad);
    ekf.Initialise(0, p0, v0, a0);
    std::size_t next = 0;
    for (std::size_t k = 0; k < times_s.size(); ++k) {
      const Timestamp now = FromSeconds(times_s[k]);
      while (next < f.events.size() && f.events[next].arrival_ns <= now) {
        const Event& e = f.events[next++];
        if (e.kind == 2) {
          if (!ekf.scale_known()) ekf.InitialiseScale(sc.initial_scale, sc.initial_scale_sigma);
          const EkfUpdateResult r = ekf.AddSlamPose(
              {.t_ns = e.t_ns, .arrival_ns = e.arrival_ns, .T_map_body = e.T_map_body});
          if (r.status == FilterStatus::kAccepted && !r.map_attached) {
            anis_slam += r.slam.nis;
            ++num_slam;
          }
        } else {
          Feed(ekf, e, sc, false);
        }
      }
      const DroneEstimate est = ekf.Estimate(now);
      const DroneModelState& x = f.truth_ms[static_cast<std::size_t>(now / kMs)];
      anees[k] += est.PositionVelocityNees(x.head<3>(), x.segment<3>(3)) / kRuns;
    }
  }
  const ChiSquareInterval bounds = AverageChiSquareBounds(6, kRuns, 0.95);
  for (std::size_t k = 0; k < times_s.size(); ++k) {
    EXPECT_GT(anees[k], bounds.lower) << "t " << times_s[k];
    EXPECT_LT(anees[k], bounds.upper) << "t " << times_s[k];
  }
  anis_slam /= num_slam;
  const ChiSquareInterval nis_bounds = AverageChiSquareBounds(6, num_slam, 0.95);
  EXPECT_GT(anis_slam, nis_bounds.lower);
  EXPECT_LT(anis_slam, nis_bounds.upper);
}

TEST(DroneEkf, FloorStepMovesTheFloorNotTheDrone) {
  DroneEkf ekf;
  ekf.Initialise(0, Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  ekf.SetCommand(-FromSeconds(0.1), {});
  for (int k = 1; k <= 400; ++k) {
    const Timestamp t = k * 5 * kMs;
    // A 0.3 m box under the drone from 1 s on: the sonar reads 0.7 m.
    const double h = k < 200 ? 1.0 : 0.7;
    const EkfUpdateResult r = ekf.AddHeight(t, t, h);
    if (k == 200) {
      EXPECT_TRUE(r.floor_step) << r.reason;
    }
  }
  const DroneEstimate e = ekf.Estimate(FromSeconds(2.0));
  EXPECT_NEAR(e.p_world().z(), 1.0, 0.02);
  EXPECT_NEAR(e.floor_offset_m, 0.3, 0.02);
}

TEST(DroneEkf, BadInputNeverCorruptsTheState) {
  DroneEkf ekf;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ekf.AddHeight(0, 0, 1.0).status, FilterStatus::kNotInitialised);
  ekf.Initialise(0, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  ASSERT_EQ(ekf.AddHeight(10 * kMs, 12 * kMs, 1.0).status, FilterStatus::kAccepted);
  const DroneEstimate before = ekf.State();

  EXPECT_EQ(ekf.AddHeight(20 * kMs, 20 * kMs, nan).status, FilterStatus::kInvalidInput);
  EXPECT_EQ(ekf.AddVelocity(20 * kMs, 20 * kMs, Eigen::Vector2d(nan, 0)).status,
            FilterStatus::kInvalidInput);
  EXPECT_EQ(ekf.AddHeight(20 * kMs, 20 * kMs, 1.0, -nan).status, FilterStatus::kInvalidInput);
  // Time going backwards (arrival before the previous arrival), and measured after arrival.
  EXPECT_EQ(ekf.AddHeight(5 * kMs, 8 * kMs, 1.0).status, FilterStatus::kOutOfOrder);
  EXPECT_EQ(ekf.AddHeight(30 * kMs, 25 * kMs, 1.0).status, FilterStatus::kInvalidInput);
  // A SLAM pose before the scale is known.
  const EkfUpdateResult slam =
      ekf.AddSlamPose({.t_ns = 20 * kMs, .arrival_ns = 30 * kMs, .T_map_body = SE3d()});
  EXPECT_EQ(slam.status, FilterStatus::kNotInitialised);
  EXPECT_NE(slam.reason.find("scale"), std::string::npos);
  EXPECT_EQ(ekf.InitialiseScale(-1.0, 0.1), FilterStatus::kInvalidInput);
  EXPECT_EQ(ekf.InitialiseScale(nan, 0.1), FilterStatus::kInvalidInput);
  EXPECT_EQ(ekf.SetCommand(0, {.roll = nan}), FilterStatus::kInvalidInput);

  const DroneEstimate after = ekf.State();
  EXPECT_EQ(after.t_ns, before.t_ns);
  EXPECT_EQ(after.x, before.x);
  EXPECT_EQ(after.P, before.P);
  EXPECT_FALSE(ekf.scale_known());
  // Older than the oldest state kept: kTooOld.
  ASSERT_EQ(ekf.AddHeight(2000 * kMs, 2000 * kMs, 1.0).status, FilterStatus::kAccepted);
  EXPECT_EQ(ekf.AddHeight(5 * kMs, 2001 * kMs, 1.0).status, FilterStatus::kTooOld);
}

TEST(DroneEkf, OptionsAreChecked) {
  DroneEkfOptions o;
  o.accel_xy_psd = -1.0;
  EXPECT_THROW(DroneEkf{o}, InvalidOptions);
  o = {};
  o.model.c1 = 0.0;
  EXPECT_THROW(DroneEkf{o}, InvalidOptions);
  EXPECT_NO_THROW(DroneEkf{ArDrone2EkfOptions()});
  DroneEkfOptions r;
  r.model = ArDrone2ReconfigureDroneModel();
  EXPECT_NO_THROW(DroneEkf{r});
  EXPECT_NEAR(r.model.c4, 24.0 * std::numbers::pi / 180.0, 1e-12);
}

}  // namespace
}  // namespace mavis::fusion
