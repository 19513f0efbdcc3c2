// Writes the data of the docs/vo.md figure: one 320x240 frame of a tilted, turning flight over
// the synthetic floor (with a textured box sliding across the image, which the floor plane does not
// explain), and the tracks FlowOdometry used, with the gyro-derotated start points and the inlier
// flags. Usage: vo_figure <output folder>; then tests/vo/plot_vo_flow.py <folder> <png>.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <opencv2/imgcodecs.hpp>

#include "mavis/vo/flow_odometry.h"
#include "synthetic_flight.h"

using namespace mavis;
using namespace mavis::vo;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: vo_figure <output folder>\n");
    return 2;
  }
  const std::filesystem::path out(argv[1]);
  std::filesystem::create_directories(out);
  const testing::SyntheticFloor floor;
  const testing::SyntheticFloor box_texture({.extent_m = 2.0, .seed = 77});
  testing::SyntheticFlightOptions options;
  options.width = 320;
  options.height = 240;
  options.motion.p0 = Eigen::Vector3d(0.2, -0.1, 1.1);
  options.motion.R0 = SO3d::RotZ(0.3) * SO3d::RotY(-0.12) * SO3d::RotX(0.15);
  options.motion.v_world = Eigen::Vector3d(0.7, 0.25, 0.0);
  options.motion.omega_body = Eigen::Vector3d(0.5, -0.4, 0.8);
  const testing::SyntheticFlight flight(floor, options);
  FlowOdometryOptions vo_options = flight.odometry_options();
  vo_options.output_tracks = true;
  FlowOdometry odometry(flight.calibration(), vo_options);
  constexpr int kFrames = 6;
  FlowVelocity last;
  testing::SyntheticFrame frame;
  for (int k = 0; k < kFrames; ++k) {
    frame = flight.Frame(k);
    // A 120x110 px box, textured, sliding 6 px per frame to the right in the image.
    const cv::Mat patch = box_texture.texture()(cv::Rect(100, 100, 120, 110));
    patch.copyTo(frame.frame.image(cv::Rect(160 + 6 * k, 20, 120, 110)));
    last = odometry.Process(frame.Input());
  }
  cv::imwrite((out / "vo_flow_frame.png").string(), frame.frame.image);
  std::ofstream tracks(out / "vo_flow_tracks.csv");
  tracks << "u_prev,v_prev,u,v,u_derotated,v_derotated,inlier\n";
  for (const FlowTrack& t : last.tracks) {
    tracks << t.uv_prev_px.x() << ',' << t.uv_prev_px.y() << ',' << t.uv_px.x() << ','
           << t.uv_px.y() << ',' << t.uv_derotated_px.x() << ',' << t.uv_derotated_px.y() << ','
           << (t.inlier ? 1 : 0) << '\n';
  }
  std::ofstream summary(out / "vo_flow_summary.csv");
  summary << "status,vx,vy,vz,vx_true,vy_true,vz_true,inliers,tracks,quality,height_m\n"
          << ToString(last.status) << ',' << last.v_heading_body.x() << ','
          << last.v_heading_body.y() << ',' << last.v_heading_body.z() << ','
          << frame.v_heading_true.x() << ',' << frame.v_heading_true.y() << ','
          << frame.v_heading_true.z() << ',' << last.num_inliers << ',' << last.num_tracks << ','
          << last.quality.score << ',' << last.height_m << '\n';
  std::printf("status %s, v = (%.3f, %.3f, %.3f), true (%.3f, %.3f, %.3f), %d/%d inliers\n",
              std::string(ToString(last.status)).c_str(), last.v_heading_body.x(),
              last.v_heading_body.y(), last.v_heading_body.z(), frame.v_heading_true.x(),
              frame.v_heading_true.y(), frame.v_heading_true.z(), last.num_inliers,
              last.num_tracks);
  return last.has_velocity() ? 0 : 1;
}
