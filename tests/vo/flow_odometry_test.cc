// FlowOdometry on images of a textured floor (real pixels, real KLT) with known motion:
// velocity accuracy at 160x120, 320x240 and 640x480, gyro de-rotation and tilt, a distorted
// lens, the three translation solvers, the accelerometer fallback, and every status.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mavis/base/errors.h"
#include "mavis/cameras/pinhole_radtan_camera.h"
#include "mavis/vo/flow_odometry.h"
#include "synthetic_flight.h"

namespace mavis::vo {
namespace {

using testing::ConstantTwistMotion;
using ::testing::HasSubstr;
using testing::SyntheticFlight;
using testing::SyntheticFlightOptions;
using testing::SyntheticFloor;
using testing::SyntheticFrame;
using ::testing::ThrowsMessage;

const SyntheticFloor& Floor() {
  static const SyntheticFloor floor;
  return floor;
}

struct FlightRun {
  std::vector<FlowVelocity> results;
  std::vector<Eigen::Vector3d> truth;
  std::vector<double> errors;  // |v - v_true| / |v_true| of the frames with a velocity
  double mean_error = 0.0;
  double max_error = 0.0;
  double mean_horizontal_error = 0.0;  // |v_xy - v_true_xy| / |v_true|
};

// Flies n frames; `edit` may change a frame's inputs before FlowOdometry sees them.
FlightRun Fly(const SyntheticFlight& flight, FlowOdometry& odometry, int n,
              const std::function<void(int, SyntheticFrame&)>& edit = {}) {
  FlightRun run;
  for (int k = 0; k < n; ++k) {
    SyntheticFrame frame = flight.Frame(k);
    if (edit) edit(k, frame);
    run.results.push_back(odometry.Process(frame.Input()));
    run.truth.push_back(frame.v_heading_true);
    const FlowVelocity& r = run.results.back();
    if (r.has_velocity()) {
      const double e =
          (r.v_heading_body - frame.v_heading_true).norm() / frame.v_heading_true.norm();
      run.errors.push_back(e);
      run.max_error = std::max(run.max_error, e);
      run.mean_error += e;
      run.mean_horizontal_error +=
          (r.v_heading_body - frame.v_heading_true).head<2>().norm() / frame.v_heading_true.norm();
    }
  }
  if (!run.errors.empty()) {
    run.mean_error /= run.errors.size();
    run.mean_horizontal_error /= run.errors.size();
  }
  return run;
}

SyntheticFlightOptions Level(int width, int height, const Eigen::Vector3d& v_world) {
  SyntheticFlightOptions options;
  options.width = width;
  options.height = height;
  options.motion.p0 = Eigen::Vector3d(-0.3, 0.2, 1.0);
  options.motion.R0 = SO3d::RotZ(0.4);  // heading 0.4 rad: body and world axes differ
  options.motion.v_world = v_world;
  return options;
}

// Every frame after the first is kOk, the mean error over the flight is below mean_error and
// no frame's error exceeds max_error (fractions of the speed, 3D velocity).
void ExpectAccurate(const FlightRun& run, int n, double max_error, const std::string& what,
                    double mean_error = 0.02) {
  std::printf(
      "[ accuracy ] %s: mean %.2f %%, max %.2f %% of speed (horizontal mean %.2f %%) "
      "over %zu frames\n",
      what.c_str(), 100.0 * run.mean_error, 100.0 * run.max_error,
      100.0 * run.mean_horizontal_error, run.errors.size());
  if (std::getenv("VO_TEST_VERBOSE") != nullptr) {
    for (size_t k = 1; k < run.results.size(); ++k) {
      const FlowVelocity& r = run.results[k];
      std::printf(
          "  %2zu v %+.4f %+.4f %+.4f true %+.4f %+.4f %+.4f inl %d/%d rms %.3f px q %.2f\n", k,
          r.v_heading_body.x(), r.v_heading_body.y(), r.v_heading_body.z(), run.truth[k].x(),
          run.truth[k].y(), run.truth[k].z(), r.num_inliers, r.num_tracks, r.rms_residual_px,
          r.quality.score);
    }
  }
  EXPECT_EQ(run.results.front().status, FlowStatus::kFirstFrame) << what;
  for (int k = 1; k < n; ++k) {
    EXPECT_EQ(run.results[k].status, FlowStatus::kOk)
        << what << " frame " << k << ": " << run.results[k].message;
  }
  ASSERT_EQ(static_cast<int>(run.errors.size()), n - 1) << what;
  EXPECT_LT(run.mean_error, mean_error) << what;
  EXPECT_LT(run.max_error, max_error) << what;
  EXPECT_LT(run.mean_horizontal_error, 0.015) << what;
}

TEST(FlowOdometry, VelocityWithinTwoPercentAt160x120) {
  const SyntheticFlight flight(Floor(), Level(160, 120, Eigen::Vector3d(0.6, -0.3, 0.05)));
  FlowOdometry odometry(flight.calibration(), flight.odometry_options());
  const FlightRun run = Fly(flight, odometry, 30);
  ExpectAccurate(run, 30, 0.04, "160x120");
  for (size_t k = 1; k < run.results.size(); ++k) {
    const FlowVelocity& r = run.results[k];
    EXPECT_GE(r.num_inliers, 40) << k;
    EXPECT_GT(r.quality.score, 0.5) << k;
    // Body at z = 1 + 0.05 t (t from the first frame), camera 3 cm below, at the previous frame.
    EXPECT_NEAR(r.height_m, 0.97 + 0.05 * 0.02 * (k - 1), 0.01) << "camera height " << k;
    EXPECT_NEAR(r.v_heading_body.z(), 0.05, 0.02) << k;
    // The reported covariance is not overconfident (4 sigma per axis).
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(std::abs(r.v_heading_body(i) - run.truth[k](i)),
                4.0 * std::sqrt(r.cov_v_heading(i, i)) + 1e-3)
          << "frame " << k << " axis " << i;
    }
  }
  RecordProperty("mean_error_percent", std::to_string(100 * run.mean_error));
}

TEST(FlowOdometry, VelocityWithinTwoPercentAt320x240) {
  const SyntheticFlight flight(Floor(), Level(320, 240, Eigen::Vector3d(-0.4, 0.7, -0.1)));
  FlowOdometry odometry(flight.calibration(), flight.odometry_options());
  const FlightRun run = Fly(flight, odometry, 20);
  ExpectAccurate(run, 20, 0.04, "320x240");
}

TEST(FlowOdometry, WorksAt640x480) {
  const SyntheticFlight flight(Floor(), Level(640, 480, Eigen::Vector3d(0.8, 0.2, 0.0)));
  FlowOdometry odometry(flight.calibration(), flight.odometry_options());
  const FlightRun run = Fly(flight, odometry, 5);
  ExpectAccurate(run, 5, 0.04, "640x480");
}

SyntheticFlightOptions TiltedAndTurning() {
  SyntheticFlightOptions options = Level(160, 120, Eigen::Vector3d(0.5, 0.4, 0.0));
  // Rolled 10 deg and pitched -8 deg, turning at 0.4, -0.3, 0.6 rad/s: at 50 Hz the rotation
  // moves the image by 1-2 px per frame, as much as the translation does.
  options.motion.R0 =
      SO3d::RotZ(0.4) * SO3d::RotY(-8.0 * M_PI / 180) * SO3d::RotX(10.0 * M_PI / 180);
  options.motion.omega_body = Eigen::Vector3d(0.4, -0.3, 0.6);
  return options;
}

TEST(FlowOdometry, DerotatesWithTheGyroAndUsesTheTilt) {
  const SyntheticFlight flight(Floor(), TiltedAndTurning());
  FlowOdometry odometry(flight.calibration(), flight.odometry_options());
  const FlightRun run = Fly(flight, odometry, 30);
  ExpectAccurate(run, 30, 0.05, "tilted and turning");
  for (size_t k = 1; k < run.results.size(); ++k) {
    EXPECT_GT(run.results[k].mean_flow_px, 1.5 * run.results[k].mean_derotated_flow_px)
        << "the rotation is a large part of the raw flow";
  }

  // Without the gyro (a zero rate) the rotation passes for translation: the frames come out
  // wrong, or are refused because the known-rotation model fits too few tracks; none passes
  // as accurate.
  FlowOdometry no_gyro(flight.calibration(), flight.odometry_options());
  const FlightRun blind = Fly(flight, no_gyro, 30, [](int, SyntheticFrame& f) {
    for (ImuSample& s : f.imu) s.omega_body.setZero();
  });
  for (double e : blind.errors) EXPECT_GT(e, 0.1);

  // Ignoring the tilt (a level attitude) tilts the plane and the output frame.
  FlowOdometry no_tilt(flight.calibration(), flight.odometry_options());
  const FlightRun flat =
      Fly(flight, no_tilt, 30, [](int, SyntheticFrame& f) { f.R_world_body = SO3d(); });
  EXPECT_GT(flat.mean_error, 0.05);
}

TEST(FlowOdometry, UndistortsARadtanLens) {
  SyntheticFlightOptions options = Level(320, 240, Eigen::Vector3d(0.5, 0.5, 0.0));
  options.camera = std::make_shared<PinholeRadtanCamera>(
      Eigen::Vector4d(230, 231, 161.3, 118.2), Eigen::Vector4d(-0.28, 0.07, 2e-4, -1e-4), 320, 240);
  const SyntheticFlight flight(Floor(), options);
  FlowOdometry odometry(flight.calibration(), flight.odometry_options());
  const FlightRun run = Fly(flight, odometry, 12);
  ExpectAccurate(run, 12, 0.04, "radtan");
}

TEST(FlowOdometry, ComparesTheThreeTranslationSolvers) {
  // Method 1 from the correspondences and method 2 (differential flow) meet the 2 % target;
  // the textbook form from the homography's entries is noisier (its 8 free entries carry the
  // noise that the 3-unknown solve never lets in), which is why it is not the default.
  const SyntheticFlight flight(Floor(), TiltedAndTurning());
  struct Case {
    FlowMethod method;
    double mean_error, max_error;
  };
  const Case cases[] = {{FlowMethod::kPlanarPoints, 0.02, 0.05},
                        {FlowMethod::kDifferentialFlow, 0.02, 0.05},
                        {FlowMethod::kHomographyEntries, 0.035, 0.10}};
  double points_error = 0.0;
  for (const auto& [method, mean_error, max_error] : cases) {
    FlowOdometryOptions options = flight.odometry_options();
    options.method = method;
    FlowOdometry odometry(flight.calibration(), options);
    const FlightRun run = Fly(flight, odometry, 15);
    ExpectAccurate(run, 15, max_error, "method " + std::to_string(static_cast<int>(method)),
                   mean_error);
    if (method == FlowMethod::kPlanarPoints) points_error = run.mean_error;
    if (method == FlowMethod::kHomographyEntries) {
      EXPECT_GT(run.mean_error, points_error);
    }
  }
}

TEST(FlowOdometry, FallsBackToTheAccelerometerTilt) {
  // Constant velocity: the accelerometer reads gravity only, so its tilt is right.
  SyntheticFlightOptions options = Level(160, 120, Eigen::Vector3d(0.6, 0.3, 0.0));
  options.motion.R0 = SO3d::RotZ(0.4) * SO3d::RotX(0.12);
  const SyntheticFlight flight(Floor(), options);
  FlowOdometry odometry(flight.calibration(), flight.odometry_options());
  const FlightRun run =
      Fly(flight, odometry, 12, [](int, SyntheticFrame& f) { f.R_world_body.reset(); });
  ExpectAccurate(run, 12, 0.04, "accelerometer tilt");
  EXPECT_TRUE(run.results.back().attitude_from_accelerometer);
  FlowOdometryOptions strict = flight.odometry_options();
  strict.use_accelerometer_tilt = false;
  FlowOdometry refuses(flight.calibration(), strict);
  const FlightRun none =
      Fly(flight, refuses, 3, [](int, SyntheticFrame& f) { f.R_world_body.reset(); });
  EXPECT_EQ(none.results[1].status, FlowStatus::kBadInput);
  EXPECT_THAT(none.results[1].message, HasSubstr("no attitude given"));
}

TEST(FlowOdometry, DropsTracksOnAnIndependentlyMovingObject) {
  // A textured box fills a sixth of the image and slides 6 px per frame on its own.
  const SyntheticFlight flight(Floor(), TiltedAndTurning());
  FlowOdometryOptions options = flight.odometry_options();
  options.output_tracks = true;
  FlowOdometry odometry(flight.calibration(), options);
  const SyntheticFloor box({.extent_m = 1.0, .seed = 5});
  int outliers_seen = 0;
  const FlightRun run = Fly(flight, odometry, 20, [&](int k, SyntheticFrame& f) {
    box.texture()(cv::Rect(0, 0, 60, 50)).copyTo(f.frame.image(cv::Rect(20 + 3 * k, 20, 60, 50)));
  });
  ExpectAccurate(run, 20, 0.05, "moving box");
  for (size_t k = 1; k < run.results.size(); ++k) {
    const FlowVelocity& r = run.results[k];
    ASSERT_EQ(static_cast<int>(r.tracks.size()), r.num_tracks);
    for (const FlowTrack& t : r.tracks) {
      const bool on_box = t.uv_px.x() > 20 + 3 * k + 3 && t.uv_px.x() < 80 + 3 * k - 3 &&
                          t.uv_px.y() > 23 && t.uv_px.y() < 67;
      if (on_box && t.uv_prev_px.x() > 20 + 3 * (k - 1) + 3) {
        EXPECT_FALSE(t.inlier) << "frame " << k << " track " << t.id;
      }
      outliers_seen += !t.inlier;
    }
  }
  EXPECT_GT(outliers_seen, 20);
}

TEST(FlowOdometry, KeepsInliersAndRemovesOutliersFromTheTracker) {
  const SyntheticFlight flight(Floor(), TiltedAndTurning());
  FlowOdometryOptions options = flight.odometry_options();
  options.output_tracks = true;
  FlowOdometry odometry(flight.calibration(), options);
  const SyntheticFloor box({.extent_m = 1.0, .seed = 5});
  for (int k = 0; k < 8; ++k) {
    SyntheticFrame frame = flight.Frame(k);
    box.texture()(cv::Rect(0, 0, 60, 50))
        .copyTo(frame.frame.image(cv::Rect(20 + 3 * k, 20, 60, 50)));
    const FlowVelocity r = odometry.Process(frame.Input());
    std::map<features::TrackId, Eigen::Vector2d> alive;
    for (const features::FeatureTrack& t : odometry.tracker().tracks()) alive[t.id] = t.uv_px;
    for (const FlowTrack& t : r.tracks) {
      if (t.inlier) {
        ASSERT_EQ(alive.count(t.id), 1u) << "inlier " << t.id << " was dropped, frame " << k;
        EXPECT_EQ(alive.at(t.id), t.uv_px) << "the tracker holds this track's position";
      } else {
        EXPECT_EQ(alive.count(t.id), 0u) << "outlier " << t.id << " survived, frame " << k;
      }
    }
  }
}

TEST(FlowOdometry, IsDeterministic) {
  const SyntheticFlight flight(Floor(), TiltedAndTurning());
  FlowOdometry a(flight.calibration(), flight.odometry_options());
  FlowOdometry b(flight.calibration(), flight.odometry_options());
  const FlightRun ra = Fly(flight, a, 8);
  const FlightRun rb = Fly(flight, b, 8);
  for (size_t k = 0; k < ra.results.size(); ++k) {
    EXPECT_EQ(ra.results[k].v_heading_body, rb.results[k].v_heading_body);
    EXPECT_EQ(ra.results[k].num_inliers, rb.results[k].num_inliers);
  }
}

// ---- statuses ---------------------------------------------------------------------------

struct StatusFixture : public ::testing::Test {
  StatusFixture()
      : flight(Floor(), Level(160, 120, Eigen::Vector3d(0.5, 0.0, 0.0))),
        odometry(flight.calibration(), flight.odometry_options()) {}
  FlowVelocity Step(int k, const std::function<void(SyntheticFrame&)>& edit = {}) {
    SyntheticFrame frame = flight.Frame(k);
    if (edit) edit(frame);
    return odometry.Process(frame.Input());
  }
  SyntheticFlight flight;
  FlowOdometry odometry;
};

TEST_F(StatusFixture, BlankImagesAreLowTextureNotGarbage) {
  auto blank = [](SyntheticFrame& f) { f.frame.image.setTo(cv::Scalar(128)); };
  EXPECT_EQ(Step(0, blank).status, FlowStatus::kFirstFrame);
  const FlowVelocity r = Step(1, blank);
  EXPECT_EQ(r.status, FlowStatus::kLowTexture);
  EXPECT_THAT(r.message, HasSubstr("0 tracked features, need 12"));
  EXPECT_FALSE(r.has_velocity());
  EXPECT_EQ(r.v_heading_body, Eigen::Vector3d::Zero());
  EXPECT_EQ(r.quality.score, 0.0);
  // Texture returns: one frame to detect, then velocities.
  EXPECT_EQ(Step(2).status, FlowStatus::kLowTexture);
  EXPECT_EQ(Step(3).status, FlowStatus::kOk);
}

TEST_F(StatusFixture, NoSonarIsNoHeight) {
  auto nan_sonar = [](SyntheticFrame& f) {
    for (RangeSample& r : f.ranges) r.range_m = std::nan("");
  };
  Step(0, nan_sonar);
  const FlowVelocity r = Step(1, nan_sonar);
  EXPECT_EQ(r.status, FlowStatus::kNoHeight);
  EXPECT_THAT(r.message, HasSubstr("no sonar reading yet"));
  EXPECT_FALSE(r.has_velocity());
  EXPECT_GT(r.num_tracks, 30) << "tracking goes on without a scale";
  EXPECT_EQ(Step(2).status, FlowStatus::kOk) << "the next good reading restores the scale";
}

TEST_F(StatusFixture, HoldsTheHeightThroughDropoutsThenGivesUp) {
  for (int k = 0; k < 3; ++k) Step(k);
  auto dropout = [](SyntheticFrame& f) {
    for (RangeSample& r : f.ranges) r.valid = false;
  };
  // The last reading is at frame 2 (t = 1.04 s). Frame k needs the height at t_{k-1} =
  // 1 + 0.02 (k - 1) s: held up to 0.5 s, i.e. up to frame 28.
  for (int k = 3; k <= 27; ++k) EXPECT_EQ(Step(k, dropout).status, FlowStatus::kOk) << k;
  Step(28, dropout);  // at the limit
  EXPECT_EQ(Step(29, dropout).status, FlowStatus::kNoHeight);
  const FlowVelocity r = Step(30, dropout);
  EXPECT_EQ(r.status, FlowStatus::kNoHeight);
  EXPECT_THAT(r.message, HasSubstr("s old (limit 0.5 s)"));
  Step(31);  // its interval (1.60, 1.62] s holds no reading
  EXPECT_EQ(Step(32).status, FlowStatus::kOk) << "the reading at 1.64 s restores the scale";
}

TEST_F(StatusFixture, FlagsAHeldSonarSpikeButKeepsTheVelocity) {
  for (int k = 0; k < 6; ++k)
    EXPECT_EQ(Step(k).status, k == 0 ? FlowStatus::kFirstFrame : FlowStatus::kOk);
  // Frame 6 brings the reading at 1.12 s: a spike to 0.4 m (grass, a passing hand).
  const FlowVelocity spike = Step(6, [](SyntheticFrame& f) {
    for (RangeSample& r : f.ranges) r.range_m = 0.4;
  });
  EXPECT_EQ(spike.status, FlowStatus::kHeightStepRejected);
  EXPECT_TRUE(spike.has_velocity());
  EXPECT_NEAR(spike.height_m, 0.97, 0.01) << "scaled by the held height, not the spike";
  EXPECT_NEAR(spike.v_heading_body.x(), flight.Frame(6).v_heading_true.x(), 0.02);
  EXPECT_THAT(spike.message, HasSubstr("sonar jump pending"));
  EXPECT_EQ(Step(7).status, FlowStatus::kHeightStepRejected) << "no new reading yet";
  const FlowVelocity after = Step(8);  // the reading at 1.16 s is back at 1 m
  EXPECT_EQ(after.status, FlowStatus::kOk);
  EXPECT_EQ(odometry.sonar().floor_elevation_m(), 0.0);
}

TEST_F(StatusFixture, RejectsZeroAndNegativeDt) {
  Step(0);
  EXPECT_EQ(Step(1).status, FlowStatus::kOk);
  FlowVelocity same = Step(1);  // the same frame again: dt = 0
  EXPECT_EQ(same.status, FlowStatus::kBadInput);
  EXPECT_THAT(same.message, HasSubstr("is not after the previous frame"));
  EXPECT_THAT(same.message, HasSubstr("dt = 0 s"));
  EXPECT_EQ(Step(0).status, FlowStatus::kBadInput);  // back in time
  // Nothing was disturbed: the next frame measures (t1, t2] as usual.
  const FlowVelocity next = Step(2);
  EXPECT_EQ(next.status, FlowStatus::kOk) << next.message;
  EXPECT_NEAR(next.dt_s, 0.02, 1e-12);
  EXPECT_NEAR(next.v_heading_body.x(), flight.Frame(2).v_heading_true.x(), 0.02);
}

TEST_F(StatusFixture, RejectsNonFiniteAttitudeAndGyro) {
  FlowOdometryOptions options = flight.odometry_options();
  options.max_gyro_gap_s = 0.012;  // bridges one lost 200 Hz sample, not a whole frame's
  FlowOdometry strict(flight.calibration(), options);
  auto step = [&](int k, const std::function<void(SyntheticFrame&)>& edit) {
    SyntheticFrame frame = flight.Frame(k);
    edit(frame);
    return strict.Process(frame.Input());
  };
  auto none = [](SyntheticFrame&) {};
  step(0, none);
  FlowVelocity r = step(1, [](SyntheticFrame& f) {
    f.R_world_body = SO3d(Eigen::Quaterniond(std::nan(""), 0, 0, 1));
  });
  EXPECT_EQ(r.status, FlowStatus::kBadInput);
  EXPECT_THAT(r.message, HasSubstr("attitude R_world_body is not finite"));
  r = step(2, [](SyntheticFrame& f) {
    for (ImuSample& s : f.imu) s.omega_body.x() = std::numeric_limits<double>::infinity();
  });
  EXPECT_EQ(r.status, FlowStatus::kBadInput);
  EXPECT_EQ(r.num_rejected_imu, 4);
  EXPECT_THAT(r.message, HasSubstr("gyro samples leave a gap of 20.0 ms"));
  // The next interval still misses its first 5 ms (the last good sample is at 1.02 s).
  r = step(3, none);
  EXPECT_THAT(r.message, HasSubstr("gyro samples leave a gap of 25.0 ms"));
  // One bad sample of four is bridged.
  r = step(4, [](SyntheticFrame& f) { f.imu[1].omega_body.y() = std::nan(""); });
  EXPECT_EQ(r.status, FlowStatus::kOk) << r.message;
  EXPECT_EQ(r.num_rejected_imu, 1);
  SyntheticFrame frame = flight.Frame(5);
  FlowOdometryInput input = frame.Input();
  input.gyro_bias = Eigen::Vector3d(0, std::nan(""), 0);
  r = strict.Process(input);
  EXPECT_EQ(r.status, FlowStatus::kBadInput);
  EXPECT_THAT(r.message, HasSubstr("gyro bias is not finite"));
  EXPECT_EQ(step(6, none).status, FlowStatus::kOk);
}

TEST_F(StatusFixture, RejectsUnusableImages) {
  Step(0);
  FlowVelocity r = Step(1, [](SyntheticFrame& f) { f.frame.image = cv::Mat(); });
  EXPECT_EQ(r.status, FlowStatus::kBadInput);
  EXPECT_THAT(r.message, HasSubstr("empty image"));
  r = Step(1, [](SyntheticFrame& f) { f.frame.image = cv::Mat(120, 160, CV_8UC3); });
  EXPECT_THAT(r.message, HasSubstr("need 8-bit grey"));
  r = Step(1, [](SyntheticFrame& f) { f.frame.image = cv::Mat(240, 320, CV_8UC1, cv::Scalar(1)); });
  EXPECT_THAT(r.message, HasSubstr("image is 320x240, the camera is calibrated for 160x120"));
  EXPECT_EQ(Step(2).status, FlowStatus::kOk) << "the skipped frames left no trace";
}

TEST_F(StatusFixture, RestartsAfterALongGap) {
  Step(0);
  Step(1);
  const FlowVelocity r = Step(40);  // 0.78 s later
  EXPECT_EQ(r.status, FlowStatus::kFirstFrame);
  EXPECT_THAT(r.message, HasSubstr("restarted after a gap of 0.780 s"));
  EXPECT_EQ(Step(41).status, FlowStatus::kOk);
}

TEST(FlowOdometry, CrossesAFloorStepWithAContinuousAltitude) {
  // Flying along world x at 1 m/s, 1.2 m up, over the edge of a 0.3 m platform at x = 0.
  SyntheticFlightOptions options;
  options.frame_rate_hz = 25.0;
  options.motion.p0 = Eigen::Vector3d(-0.9, 0.0, 1.2);
  options.motion.v_world = Eigen::Vector3d(1.0, 0.0, 0.0);
  options.floor.step_x_m = 0.0;
  options.floor.step_height_m = 0.3;
  const SyntheticFlight flight(Floor(), options);
  FlowOdometry odometry(flight.calibration(), flight.odometry_options());
  const FlightRun run = Fly(flight, odometry, 45);  // x from -0.9 to 0.86 m
  double floor_steps = 0.0;
  bool saw_pending = false;
  for (int k = 0; k < 45; ++k) {
    const FlowVelocity& r = run.results[k];
    const double x = -0.9 + 0.04 * k;
    floor_steps += r.floor_step_m;
    saw_pending |= r.status == FlowStatus::kHeightStepRejected;
    if (k > 0) {
      EXPECT_NEAR(r.altitude_m, 1.2, 0.03) << "frame " << k;
    }
    // Away from the edge (the footprint is +-0.5 m along x) the velocity is accurate.
    if (k > 0 && (x < -0.55 || x > 0.6)) {
      ASSERT_EQ(r.status, FlowStatus::kOk) << "frame " << k << ": " << r.message;
      EXPECT_LT((r.v_heading_body - run.truth[k]).norm(), 0.02) << "frame " << k;
      EXPECT_NEAR(r.height_m, x < 0 ? 1.17 : 0.87, 0.02) << "frame " << k;
    }
  }
  EXPECT_TRUE(saw_pending);
  EXPECT_NEAR(floor_steps, 0.3, 0.02);
  EXPECT_NEAR(odometry.sonar().floor_elevation_m(), 0.3, 0.02);
}

TEST(FlowOdometry, RejectsBadOptionsAndCalibration) {
  CameraCalibration calibration;
  EXPECT_THAT([&] { FlowOdometry{calibration}; },
              ThrowsMessage<InvalidOptions>(HasSubstr("camera calibration 'cam0' has no camera")));
  calibration.camera = testing::TestPinhole(160, 120);
  FlowOdometryOptions options;
  options.min_inlier_ratio = 1.5;
  EXPECT_THAT([&] { FlowOdometry(calibration, options); },
              ThrowsMessage<InvalidOptions>(HasSubstr("min_inlier_ratio = 1.5, must be <= 1")));
  EXPECT_EQ(ToString(FlowStatus::kHeightStepRejected), "height_step_rejected");
}

}  // namespace
}  // namespace mavis::vo
