#pragma once

// Scenes, cameras, vehicles and exact stream comparisons shared by the World tests (header-only:
// world_test.cc is the one source of sim_world_test).

#include <algorithm>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mavis/cameras/pinhole_camera.h"
#include "mavis/sim/mesh_primitives.h"
#include "mavis/sim/procedural_texture.h"
#include "mavis/sim/scene_builder.h"
#include "mavis/sim/trajectory_generators.h"
#include "mavis/sim/world.h"

namespace mavis::sim::world_testing {

inline constexpr Timestamp kMs = 1'000'000;
inline constexpr Timestamp kS = 1'000'000'000;

// A 20 x 20 m textured floor at z = 0 with a 0.5 m step over x in [1, 3], y in [-2, 2]; with
// moving meshes "target" (a 0.4 x 0.4 x 0.6 box standing on its frame's origin) and "body"
// (a 0.3 x 0.3 x 0.1 box around its frame's origin) when asked.
inline Scene StepScene(bool moving_meshes = false) {
  SceneBuilder b("step_scene");
  const int floor = b.AddTexturedMaterial("floor", {.kind = TextureKind::kNoise,
                                                    .width_px = 256,
                                                    .height_px = 256,
                                                    .texels_per_metre = 64,
                                                    .seed = 3});
  const int step = b.AddTexturedMaterial("step", {.kind = TextureKind::kTiles,
                                                  .width_px = 128,
                                                  .height_px = 128,
                                                  .texels_per_metre = 64,
                                                  .seed = 4});
  const UvMapping uv{.texture_size_m = {4.0, 4.0}};
  b.AddMesh("floor", MakeQuad({20.0, 20.0}, uv), floor, SE3d());
  b.AddMesh("step", MakeBox({2.0, 4.0, 0.5}, uv), step,
            SE3d(SO3d(), Eigen::Vector3d(2.0, 0.0, 0.25)));
  if (moving_meshes) {
    Mesh target = MakeBox({0.4, 0.4, 0.6}, uv);
    TransformMesh(SE3d(SO3d(), Eigen::Vector3d(0.0, 0.0, 0.3)), &target);
    b.AddMesh("target", target, step, SE3d(), /*moving=*/true);
    b.AddMesh("body", MakeBox({0.3, 0.3, 0.1}, uv), step, SE3d(), /*moving=*/true);
  }
  return std::move(b).Build();
}

inline std::shared_ptr<const CameraModel> SmallPinhole() {
  return std::make_shared<PinholeCamera>(Eigen::Vector4d(110.0, 110.0, 79.5, 59.5), 160, 120);
}

// Camera looking straight down (optical z along -body z, image x along body x).
inline SE3d DownCamera() { return SE3d(SO3d::RotX(std::numbers::pi), Eigen::Vector3d::Zero()); }

inline CameraMount DownMount(const std::string& name = "cam0") {
  CameraMount mount;
  mount.name = name;
  mount.camera = SmallPinhole();
  mount.T_body_cam = DownCamera();
  mount.rate_hz = 20.0;
  return mount;
}

// Straight flight at constant velocity, yaw 0 (level: the thrust only balances gravity).
class LineTrajectory final : public ReferenceTrajectory {
 public:
  LineTrajectory(const Eigen::Vector3d& start, const Eigen::Vector3d& velocity, double duration_s)
      : start_(start), velocity_(velocity), duration_s_(duration_s) {}
  FlatOutput Evaluate(double t_s) const override {
    FlatOutput f;
    const double t = std::clamp(t_s, 0.0, duration_s_);
    f.p_world = start_ + t * velocity_;
    f.v_world = velocity_;
    return f;
  }
  double duration_s() const override { return duration_s_; }

 private:
  Eigen::Vector3d start_, velocity_;
  double duration_s_;
};

inline VehicleOptions AirborneQuadrotor(const Eigen::Vector3d& p, double yaw = 0.0) {
  VehicleOptions v;
  v.kind = VehicleKind::kQuadrotor;
  v.quadrotor_options.T_world_body_initial = SE3d(SO3d::RotZ(yaw), p);
  v.quadrotor_options.start_on_ground = false;
  return v;
}

inline VehicleOptions Kinematic(std::shared_ptr<const ReferenceTrajectory> reference,
                                const std::string& name = "mav0") {
  VehicleOptions v;
  v.name = name;
  v.kind = VehicleKind::kKinematic;
  v.reference = std::move(reference);
  return v;
}

inline std::shared_ptr<const ReferenceTrajectory> Hover(const Eigen::Vector3d& p) {
  return std::make_shared<HoverTrajectory>(HoverOptions{.position_world = p, .duration_s = 100.0});
}

inline WorldOptions NoImages(std::vector<VehicleOptions> vehicles) {
  WorldOptions options;
  options.render_images = false;
  options.vehicles = std::move(vehicles);
  return options;
}

// The renderer the world would create, or null with the reason.
inline std::unique_ptr<GlRenderer> TryRenderer(const Scene& scene, std::string* error) {
  return GlRenderer::Create(scene, GlRendererOptions{}, error);
}

// Every bit of a stream, for exact comparisons (doubles in hex, images byte by byte).
template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};

inline void AppendMat(const cv::Mat& m, std::string* out) {
  if (m.empty()) {
    out->append(" -");
    return;
  }
  out->append(fmt::format(" {}x{}x{}:", m.rows, m.cols, m.type()));
  for (int r = 0; r < m.rows; ++r) {
    out->append(reinterpret_cast<const char*>(m.ptr(r)), m.cols * m.elemSize());
  }
}

inline std::string Hex(const Eigen::Vector3d& v) {
  return fmt::format("{:a} {:a} {:a}", v.x(), v.y(), v.z());
}

inline std::string Hex(const SE3d& T) {
  const Eigen::Quaterniond q = T.rotation().quaternion();
  return fmt::format("{} {:a} {:a} {:a} {:a}", Hex(T.translation()), q.w(), q.x(), q.y(), q.z());
}

// The measurement alone (not who delivered it when).
inline std::string Payload(const WorldMeasurement& m) {
  std::string out;
  std::visit(Overloaded{
                 [&](const ImageFrame& f) {
                   out += fmt::format("image {} {}", f.t_ns, f.camera_index);
                   AppendMat(f.image, &out);
                 },
                 [&](const ImuSample& s) {
                   out += fmt::format("imu {} {} {}", s.t_ns, Hex(s.omega_body), Hex(s.accel_body));
                 },
                 [&](const RangeSample& s) {
                   out += fmt::format("range {} {:a} {}", s.t_ns, s.range_m, s.valid);
                 },
                 [&](const AltitudeSample& s) {
                   out += fmt::format("altitude {} {:a}", s.t_ns, s.altitude_m);
                 },
                 [&](const NavdataSample& s) {
                   out += fmt::format("navdata {} {} {} {:a}", s.t_ns, Hex(s.v_body),
                                      Hex(s.rpy_rad), s.altitude_m);
                 },
                 [&](const PositionSample& s) {
                   out += fmt::format("position {} {}", s.t_ns, Hex(s.p_world_sensor));
                 },
                 [&](const GroundTruthSample& s) {
                   out += fmt::format("truth {} {} {} {} {}", s.t_ns, Hex(s.T_world_body),
                                      Hex(s.v_world_body), Hex(s.gyro_bias), Hex(s.accel_bias));
                 },
             },
             m.measurement);
  AppendMat(m.depth, &out);
  AppendMat(m.colour, &out);
  return out;
}

inline std::string Bytes(const std::vector<WorldMeasurement>& stream) {
  std::string out;
  for (const WorldMeasurement& m : stream) {
    out += fmt::format("{} {} {} {} {}\n", m.vehicle, m.sensor_index, m.sensor, m.arrival_ns,
                       Payload(m));
  }
  return out;
}

inline std::vector<WorldMeasurement> OfSensor(const std::vector<WorldMeasurement>& stream,
                                              const std::string& sensor) {
  std::vector<WorldMeasurement> out;
  for (const WorldMeasurement& m : stream) {
    if (m.sensor == sensor) out.push_back(m);
  }
  return out;
}

inline void Append(std::vector<WorldMeasurement> more, std::vector<WorldMeasurement>* stream) {
  stream->insert(stream->end(), std::make_move_iterator(more.begin()),
                 std::make_move_iterator(more.end()));
}

inline double MeanAbsDifference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  return cv::mean(diff)[0];
}

inline bool Identical(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  std::string sa, sb;
  AppendMat(a, &sa);
  AppendMat(b, &sb);
  return sa == sb;
}

}  // namespace mavis::sim::world_testing
