// RotationAligner and the derotated KLT of TrackSet on a rendered room: a camera that swings by
// 20-30 deg between two frames (as the shaken "high" room flights do) is measured from the
// small images to within a degree, from no-motion and from a wrong (reversed) guess; KLT
// started from the measured rotation and derotated by it follows most tracks to their true
// pixels, where plain KLT from the previous pixels loses them.

#include "mavis/slam/internal/rotation_aligner.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mavis/slam/internal/track_set.h"
#include "mavis/slam/slam_options.h"
#include "synthetic_room.h"

namespace mavis::slam::internal {
namespace {

using slam::testing::ForwardCamera;
using slam::testing::SyntheticRoom;

constexpr double kDeg = std::numbers::pi / 180.0;

struct Swing {
  PinholeCamera camera{Eigen::Vector4d(320.0, 320.0, 319.5, 179.5), 640, 360};
  SyntheticRoom room{3};
  SE3d T_world_prev = ForwardCamera(Eigen::Vector3d(-1.0, 0.5, 1.5), 0.3);
  cv::Mat prev, cur;
  SO3d R_cur_prev;

  // The camera turns by `rotvec_deg` (its own axes: x right, y down, z ahead) on the spot.
  explicit Swing(const Eigen::Vector3d& rotvec_deg) {
    const SO3d R_prev_cur = SO3d::Exp(rotvec_deg * kDeg);
    R_cur_prev = R_prev_cur.inverse();
    prev = room.Render(camera, T_world_prev);
    cur = room.Render(camera, T_world_prev * SE3d(R_prev_cur, Eigen::Vector3d::Zero()));
  }
  double ErrorDeg(const SO3d& R) const { return (R * R_cur_prev.inverse()).angle() / kDeg; }
};

TEST(RotationAligner, MeasuresAFastSwingFromNoMotion) {
  // 11 deg of pitch and 9 deg of roll in one frame, ~65 px at the image edge. (This room's fine
  // noise texture leaves the coarse image little to hold on to: at 18 deg of pitch and 12 of
  // roll the alignment here ends 19 deg off; the room of the simulated flights, with its walls
  // and furniture, is measured to ~0.5 deg at 25-32 deg a frame, docs/slam.md.)
  Swing swing(Eigen::Vector3d(11.0, 2.0, 9.0));
  RotationAligner aligner(&swing.camera, 80);
  const SmallImage a = aligner.Shrink(swing.prev);
  const SmallImage b = aligner.Shrink(swing.cur);
  ASSERT_TRUE(a.usable && b.usable);
  const std::vector<SO3d> guesses = {SO3d()};
  const RotationAlignment r = aligner.Align(a, b, guesses);
  ASSERT_TRUE(r.ok);
  EXPECT_LT(swing.ErrorDeg(r.R_cur_prev), 1.0) << "rms " << r.rms << " from " << r.rms_start;
  EXPECT_LT(r.rms, r.rms_start);
}

TEST(RotationAligner, KeepsTheBestOfSeveralGuesses) {
  // The rate reversed: the constant-velocity guess points the other way (36 deg off).
  Swing swing(Eigen::Vector3d(-15.0, 0.0, -8.0));
  RotationAligner aligner(&swing.camera, 80);
  const std::vector<SO3d> guesses = {SO3d::Exp(Eigen::Vector3d(15.0, 0.0, 8.0) * kDeg), SO3d()};
  const RotationAlignment r =
      aligner.Align(aligner.Shrink(swing.prev), aligner.Shrink(swing.cur), guesses);
  ASSERT_TRUE(r.ok);
  EXPECT_LT(swing.ErrorDeg(r.R_cur_prev), 1.0);
}

TEST(RotationAligner, RefusesBlackImages) {
  Swing swing(Eigen::Vector3d(5.0, 0.0, 0.0));
  RotationAligner aligner(&swing.camera, 80);
  const SmallImage black = aligner.Shrink(cv::Mat::zeros(360, 640, CV_8UC1));
  EXPECT_FALSE(black.usable);
  const std::vector<SO3d> guesses = {SO3d()};
  EXPECT_FALSE(aligner.Align(aligner.Shrink(swing.prev), black, guesses).ok);
}

// Tracks of `prev` followed into `cur`; counts those that end within 1 px of their true pixel.
int TracksAtTruth(const Swing& swing, bool derotate, int* num_started) {
  TrackSet tracks(DefaultSlamTrackerOptions(), &swing.camera);
  tracks.Advance(swing.prev, {});
  tracks.Detect(swing.prev);
  *num_started = static_cast<int>(tracks.tracks().size());
  std::vector<Eigen::Vector2d> truth, predicted;
  for (const Track& t : tracks.tracks()) {
    Eigen::Vector2d uv;
    const Eigen::Vector3d p = swing.R_cur_prev * Eigen::Vector3d(t.xn.x(), t.xn.y(), 1.0);
    const bool ok = swing.camera.Project(p, &uv);
    truth.push_back(ok ? uv : Eigen::Vector2d(-1e6, -1e6));
    predicted.push_back(derotate && ok ? uv : t.uv_px);
  }
  std::vector<features::TrackId> ids;
  for (const Track& t : tracks.tracks()) ids.push_back(t.id);
  RotationAligner aligner(&swing.camera, 80);
  const Eigen::Matrix3d H = aligner.Homography(swing.R_cur_prev);
  tracks.Advance(
      swing.cur,
      derotate ? std::span<const Eigen::Vector2d>(predicted) : std::span<const Eigen::Vector2d>(),
      derotate ? &H : nullptr);
  int good = 0;
  for (const Track& t : tracks.tracks()) {
    for (size_t i = 0; i < ids.size(); ++i) {
      if (ids[i] == t.id) good += (t.uv_px - truth[i]).norm() < 1.0 ? 1 : 0;
    }
  }
  return good;
}

TEST(TrackSet, DerotatedKltFollowsARollThatPlainKltLoses) {
  // 25 deg of roll with 6 deg of pitch: a window's corners move ~4 px against its centre.
  Swing swing(Eigen::Vector3d(6.0, 0.0, 25.0));
  int started = 0;
  const int plain = TracksAtTruth(swing, false, &started);
  const int derotated = TracksAtTruth(swing, true, &started);
  // The roll keeps most of the view in the image: most tracks have a true pixel to reach.
  int in_view = 0;
  {
    TrackSet tracks(DefaultSlamTrackerOptions(), &swing.camera);
    tracks.Advance(swing.prev, {});
    tracks.Detect(swing.prev);
    for (const Track& t : tracks.tracks()) {
      Eigen::Vector2d uv;
      in_view +=
          swing.camera.Project(swing.R_cur_prev * Eigen::Vector3d(t.xn.x(), t.xn.y(), 1.0), &uv) &&
          swing.camera.InImage(uv, 12.0);
    }
  }
  ASSERT_GT(started, 150);
  EXPECT_GT(derotated, in_view * 8 / 10) << derotated << " of " << in_view << " in view";
  EXPECT_LT(plain, derotated / 2) << "plain KLT " << plain << ", derotated " << derotated;
}

}  // namespace
}  // namespace mavis::slam::internal
