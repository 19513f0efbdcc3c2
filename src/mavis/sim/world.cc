#include "mavis/sim/world.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <tuple>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mavis/base/errors.h"
#include "mavis/sim/delay_line.h"
#include "mavis/sim/embree_ray_caster.h"
#include "mavis/sim/flatness.h"
#include "mavis/sim/sample_clock.h"

namespace mavis::sim {
namespace {

// The floor ray starts this far above the vehicle's last height: more than a vehicle climbs or
// sinks in one physics step (5 m/s for 1 ms is 5 mm), less than the gap under any table.
constexpr double kFloorRayHeadroomM = 0.05;
// Pose history kept per vehicle, at least (longer when a camera window needs it).
constexpr Timestamp kMinHistoryNs = 1'000'000'000;
constexpr int kMaxSkippedHits = 64;
// A ray continued through a skipped surface restarts this far beyond it.
constexpr double kSkipStepM = 1e-5;
// EmbreeRayCaster::Visible ignores hits this close to either end.
constexpr double kVisibleToleranceM = 1e-4;

// The first hit along the ray whose mesh `skip` does not reject; the ray continues kSkipStepM
// behind each rejected surface, so a surface within that distance behind it is missed too.
template <typename Skip>
std::optional<RayHit> CastSkipping(const RayCaster& rays, const Eigen::Vector3d& origin,
                                   const Eigen::Vector3d& direction, double max_distance_m,
                                   const Skip& skip) {
  const double norm = direction.norm();
  if (!(norm > 0.0)) return std::nullopt;
  const Eigen::Vector3d u = direction / norm;
  double travelled = 0.0;
  for (int i = 0; i < kMaxSkippedHits; ++i) {
    const double remaining = max_distance_m - travelled;
    if (remaining <= 0.0) return std::nullopt;
    std::optional<RayHit> hit = rays.Cast(origin + travelled * u, u, remaining);
    if (!hit) return std::nullopt;
    if (!skip(hit->mesh_index)) {
      hit->distance_m += travelled;
      return hit;
    }
    travelled += hit->distance_m + kSkipStepM;
  }
  return std::nullopt;
}

// The height at (x, y) of the plane of the triangle that was hit, in double precision: the hit
// point of a single-precision ray caster moves by ~1e-8 m with the ray origin, and a floor that
// jitters that much would lift a resting vehicle off (and drop it back) every step.
double SurfaceHeight(const Scene& scene, const RayHit& hit, double x, double y) {
  const Mesh& mesh = scene.meshes[hit.mesh_index];
  const Eigen::Vector3i& tri = mesh.triangles[hit.triangle_index];
  const Eigen::Vector3d a = mesh.T_world_mesh * mesh.vertices[tri[0]].cast<double>();
  const Eigen::Vector3d b = mesh.T_world_mesh * mesh.vertices[tri[1]].cast<double>();
  const Eigen::Vector3d c = mesh.T_world_mesh * mesh.vertices[tri[2]].cast<double>();
  const Eigen::Vector3d n = (b - a).cross(c - a);
  if (std::abs(n.z()) < 1e-6 * n.norm()) return hit.point_world.z();  // (nearly) vertical
  return a.z() - (n.x() * (x - a.x()) + n.y() * (y - a.y())) / n.z();
}

// The scene's rays as the sensors of one vehicle see them: without the vehicle's own body mesh
// (a sonar inside the hull would otherwise read the hull). A surface touching the hull from
// outside (the floor under a landed vehicle) may be missed; the sonar reads below its minimum
// range there anyway.
class HidingRayCaster final : public RayCaster {
 public:
  HidingRayCaster(const RayCaster* base, int hidden_mesh) : base_(base), hidden_(hidden_mesh) {}

  std::optional<RayHit> Cast(const Eigen::Vector3d& origin_world,
                             const Eigen::Vector3d& direction_world,
                             double max_distance_m) const override {
    return CastSkipping(*base_, origin_world, direction_world, max_distance_m,
                        [this](int mesh) { return mesh == hidden_; });
  }

  bool Visible(const Eigen::Vector3d& a_world, const Eigen::Vector3d& b_world) const override {
    if (base_->Visible(a_world, b_world)) return true;
    const Eigen::Vector3d d = b_world - a_world;
    const double length = d.norm();
    if (length <= 2.0 * kVisibleToleranceM) return true;
    const Eigen::Vector3d u = d / length;
    return !Cast(a_world + kVisibleToleranceM * u, u, length - 2.0 * kVisibleToleranceM);
  }

 private:
  const RayCaster* base_;
  int hidden_;
};

enum class SensorKind { kCamera, kImu, kSonar, kAltimeter, kNavdata, kGroundTruth };

// A measurement waiting in its sensor's delay line.
struct Pending {
  Measurement measurement;
  cv::Mat depth;
  cv::Mat colour;
};

struct Sensor {
  SensorKind kind;
  int index;  // WorldMeasurement::sensor_index
  std::string name;
  int camera;  // into SensorSuite::cameras, -1 for the others
  SampleClock clock;
  Timestamp window_ns;  // cameras: sampled once the world reaches t + w
  bool scheduled;       // false: cameras of a world that renders no images
  DelayLine<Pending> line;

  Timestamp ready_ns() const { return clock.next_ns() + window_ns; }
};

struct Vehicle {
  VehicleOptions options;
  std::unique_ptr<Quadrotor> quadrotor;
  std::unique_ptr<GroundRobot> ground_robot;
  Timestamp step_ns = 0;
  Timestamp next_grid_ns = 0;
  // T_world_body at the physics steps, for camera windows and other vehicles' mesh poses.
  std::deque<std::pair<Timestamp, SE3d>> history;
  double floor_ray_z = 0.0;  // height at the last physics step
  int mesh = -1;
  std::unique_ptr<HidingRayCaster> own_rays;  // null without a body mesh
  std::optional<ImuModel> imu;
  std::optional<RangeSensor> sonar;
  std::optional<Altimeter> altimeter;
  std::optional<NavdataModel> navdata;
  std::optional<GroundTruthSampler> ground_truth;
  std::vector<std::unique_ptr<CameraRenderer>> cameras;  // empty when not rendering
  std::vector<Sensor> sensors;

  bool kinematic() const { return options.kind == VehicleKind::kKinematic; }
  Timestamp time_ns() const { return quadrotor ? quadrotor->time_ns() : ground_robot->time_ns(); }
  SE3d current_pose() const {
    return quadrotor ? quadrotor->T_world_body() : ground_robot->T_world_body();
  }
};

// The index of the moving mesh `name`; InvalidOptions naming `owner` when it is missing,
// ambiguous or static.
int FindMovingMesh(const Scene& scene, const std::string& owner, const std::string& name) {
  int found = -1;
  int count = 0;
  std::vector<std::string> moving;
  for (int i = 0; i < static_cast<int>(scene.meshes.size()); ++i) {
    const Mesh& mesh = scene.meshes[i];
    if (mesh.moving) moving.push_back(mesh.name);
    if (mesh.name != name) continue;
    if (found < 0) found = i;
    ++count;
  }
  if (found < 0) {
    throw InvalidOptions(fmt::format(
        "{}: mesh '{}' is not in scene '{}' (its moving meshes: {})", owner, name, scene.name,
        moving.empty() ? "none" : fmt::format("{}", fmt::join(moving, ", "))));
  }
  if (count > 1) {
    throw InvalidOptions(
        fmt::format("{}: scene '{}' has {} meshes named '{}'", owner, scene.name, count, name));
  }
  if (!scene.meshes[found].moving) {
    throw InvalidOptions(
        fmt::format("{}: mesh '{}' of scene '{}' is not marked moving", owner, name, scene.name));
  }
  return found;
}

}  // namespace

struct World::Impl {
  Scene scene;
  WorldOptions options;
  std::unique_ptr<EmbreeRayCaster> rays;
  // The static meshes alone, for the floor under quadrotors; null when `rays` has no moving
  // mesh (then it serves). A separate caster, because skipping a moving surface by restarting
  // the ray behind it would also skip a static surface touching it (a hull resting on a step).
  std::unique_ptr<EmbreeRayCaster> static_rays;
  Scene ground;  // the scene of static_rays
  std::unique_ptr<GlRenderer> gl;
  std::vector<std::unique_ptr<Vehicle>> vehicles;
  std::vector<MovingTarget> targets;
  std::vector<int> target_meshes;
  bool has_attached_meshes = false;
  bool meshes_placed = false;
  Timestamp meshes_at_ns = 0;
  bool gl_dirty = false;
  bool has_static_mesh = false;
  double floor_ray_bottom_z = 0.0;
  Timestamp history_keep_ns = kMinHistoryNs;

  void AddVehicle(const VehicleOptions& vehicle_options, int mesh);
  void AdvanceVehicle(Vehicle& v, Timestamp t_ns);
  void AdvanceAll(Timestamp t_ns) {
    for (auto& v : vehicles) AdvanceVehicle(*v, t_ns);
  }
  KinematicState KinematicAt(const Vehicle& v, Timestamp t_ns) const;
  // The body state at t_ns, which must be the vehicle's current time (dynamic vehicles).
  KinematicState BodyState(const Vehicle& v, Timestamp t_ns) const;
  // T_world_body at t_ns <= the vehicle's time: exact for kinematic vehicles and at the current
  // time, else interpolated between physics steps.
  SE3d PoseAt(const Vehicle& v, Timestamp t_ns) const;
  double FloorUnder(const Vehicle& v, double x, double y) const;
  void PlaceMovingMeshes(Timestamp t_ns);
  const RayCaster& RaysOf(const Vehicle& v) const {
    return v.own_rays ? static_cast<const RayCaster&>(*v.own_rays) : *rays;
  }
  void TakeSample(Vehicle& v, Sensor& s);
  void RenderFrame(Vehicle& v, const Sensor& s, Timestamp t_ns, Pending* out);
};

void World::Impl::AddVehicle(const VehicleOptions& vo, int mesh) {
  const Timestamp start = options.start_ns;
  auto v = std::make_unique<Vehicle>();
  Vehicle* vp = v.get();
  v->options = vo;
  v->mesh = mesh;
  if (mesh >= 0) v->own_rays = std::make_unique<HidingRayCaster>(rays.get(), mesh);
  switch (vo.kind) {
    case VehicleKind::kQuadrotor: {
      QuadrotorOptions qo = vo.quadrotor_options;
      qo.start_ns = start;
      v->quadrotor = std::make_unique<Quadrotor>(vo.quadrotor, qo);
      v->step_ns = qo.step_ns;
      // The constructor seated a grounded vehicle on floor_height_m; the scene's floor is found
      // from the height it was placed at.
      v->floor_ray_z = qo.T_world_body_initial.translation().z();
      if (has_static_mesh) {
        v->quadrotor->SetFloor([this, vp](double x, double y) { return FloorUnder(*vp, x, y); });
      }
      v->floor_ray_z = v->quadrotor->T_world_body().translation().z();
      if (vo.reference) {
        v->quadrotor->SendCommand(start, TrajectoryCommand{vo.reference, vo.reference_start_ns});
      }
      break;
    }
    case VehicleKind::kGroundRobot: {
      GroundRobotOptions go = vo.ground_robot_options;
      go.start_ns = start;
      v->ground_robot = std::make_unique<GroundRobot>(vo.ground_robot, go);
      v->step_ns = go.step_ns;
      break;
    }
    case VehicleKind::kKinematic:
      break;
  }
  if (!v->kinematic()) {
    v->history.emplace_back(start, v->current_pose());
    v->next_grid_ns = start + v->step_ns;
  }

  const SensorSuite& suite = vo.sensors;
  auto add = [&](SensorKind kind, const std::string& name, int camera, double rate_hz,
                 double latency_s, Timestamp window_ns, bool scheduled) {
    v->sensors.push_back(Sensor{kind, static_cast<int>(v->sensors.size()), name, camera,
                                SampleClock(rate_hz, start), window_ns, scheduled,
                                DelayLine<Pending>(FromSeconds(latency_s))});
  };
  for (int i = 0; i < static_cast<int>(suite.cameras.size()); ++i) {
    const CameraMount& mount = suite.cameras[i];
    add(SensorKind::kCamera, mount.name, i, mount.rate_hz, mount.latency_s, mount.window_ns(),
        options.render_images);
    history_keep_ns = std::max(history_keep_ns, 2 * mount.window_ns() + 2 * v->step_ns);
  }
  if (suite.imu) {
    v->imu.emplace(*suite.imu);
    add(SensorKind::kImu, "imu0", -1, suite.imu->rate_hz, suite.imu->latency_s, 0, true);
  }
  if (suite.sonar) {
    v->sonar.emplace(*suite.sonar);
    add(SensorKind::kSonar, "sonar0", -1, suite.sonar->rate_hz, suite.sonar->latency_s, 0, true);
  }
  if (suite.altimeter) {
    v->altimeter.emplace(*suite.altimeter);
    add(SensorKind::kAltimeter, "altimeter0", -1, suite.altimeter->rate_hz,
        suite.altimeter->latency_s, 0, true);
  }
  if (suite.navdata) {
    v->navdata.emplace(*suite.navdata);
    add(SensorKind::kNavdata, "navdata0", -1, suite.navdata->rate_hz, suite.navdata->latency_s, 0,
        true);
  }
  if (suite.ground_truth) {
    v->ground_truth.emplace(*suite.ground_truth);
    add(SensorKind::kGroundTruth, "state_groundtruth_estimate0", -1, suite.ground_truth->rate_hz,
        0.0, 0, true);
  }
  vehicles.push_back(std::move(v));
}

void World::Impl::AdvanceVehicle(Vehicle& v, Timestamp t_ns) {
  if (v.kinematic()) return;
  // Whole physics steps one by one, to record the pose history and the floor ray's height; the
  // flight is the same as one AdvanceTo (the grid does not depend on the calls).
  while (v.next_grid_ns <= t_ns) {
    if (v.quadrotor) {
      v.quadrotor->AdvanceTo(v.next_grid_ns);
    } else {
      v.ground_robot->AdvanceTo(v.next_grid_ns);
    }
    const SE3d pose = v.current_pose();
    v.history.emplace_back(v.next_grid_ns, pose);
    v.floor_ray_z = pose.translation().z();
    v.next_grid_ns += v.step_ns;
    const Timestamp keep_from = v.next_grid_ns - history_keep_ns;
    while (v.history.size() > 2 && v.history[1].first < keep_from) v.history.pop_front();
  }
  if (t_ns > v.time_ns()) {
    if (v.quadrotor) {
      v.quadrotor->AdvanceTo(t_ns);
    } else {
      v.ground_robot->AdvanceTo(t_ns);
    }
  }
}

KinematicState World::Impl::KinematicAt(const Vehicle& v, Timestamp t_ns) const {
  const ReferenceTrajectory& reference = *v.options.reference;
  const double t_s =
      std::clamp(ToSeconds(t_ns - v.options.reference_start_ns), 0.0, reference.duration_s());
  return StateFromTrajectory(reference, t_s, t_ns, v.options.quadrotor_options.gravity_mps2);
}

KinematicState World::Impl::BodyState(const Vehicle& v, Timestamp t_ns) const {
  if (v.kinematic()) return KinematicAt(v, t_ns);
  MAVIS_CHECK(v.time_ns() == t_ns, "vehicle '{}' is at {} ns, not {} ns", v.options.name,
              v.time_ns(), t_ns);
  return v.quadrotor ? v.quadrotor->kinematics() : v.ground_robot->kinematics();
}

SE3d World::Impl::PoseAt(const Vehicle& v, Timestamp t_ns) const {
  if (v.kinematic()) return KinematicAt(v, t_ns).T_world_body;
  const Timestamp now = v.time_ns();
  MAVIS_CHECK(t_ns <= now, "pose of vehicle '{}' at {} ns asked at {} ns", v.options.name, t_ns,
              now);
  if (t_ns == now) return v.current_pose();
  const auto& h = v.history;
  if (t_ns >= h.back().first) {
    // Between the last physics step and the (partial-step) current state.
    const double alpha =
        static_cast<double>(t_ns - h.back().first) / static_cast<double>(now - h.back().first);
    return SE3d::Interpolate(h.back().second, v.current_pose(), alpha);
  }
  if (t_ns <= h.front().first) return h.front().second;
  const auto after = std::upper_bound(
      h.begin(), h.end(), t_ns,
      [](Timestamp t, const std::pair<Timestamp, SE3d>& entry) { return t < entry.first; });
  const auto& b = *after;
  const auto& a = *(after - 1);
  const double alpha = static_cast<double>(t_ns - a.first) / static_cast<double>(b.first - a.first);
  return SE3d::Interpolate(a.second, b.second, alpha);
}

double World::Impl::FloorUnder(const Vehicle& v, double x, double y) const {
  const Eigen::Vector3d origin(x, y, v.floor_ray_z + kFloorRayHeadroomM);
  const double reach = origin.z() - floor_ray_bottom_z;
  if (reach > 0.0) {
    const RayCaster& ground_rays = static_rays ? *static_rays : *rays;
    if (const auto hit = ground_rays.Cast(origin, -Eigen::Vector3d::UnitZ(), reach)) {
      return SurfaceHeight(static_rays ? ground : scene, *hit, x, y);
    }
  }
  return v.options.quadrotor_options.floor_height_m;
}

void World::Impl::PlaceMovingMeshes(Timestamp t_ns) {
  if (!has_attached_meshes || (meshes_placed && meshes_at_ns == t_ns)) return;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    scene.meshes[target_meshes[i]].T_world_mesh = targets[i].PoseAt(t_ns);
  }
  for (const auto& v : vehicles) {
    if (v->mesh >= 0)
      scene.meshes[v->mesh].T_world_mesh = PoseAt(*v, t_ns) * v->options.T_body_mesh;
  }
  rays->UpdateMovingMeshes(scene);
  gl_dirty = true;
  meshes_placed = true;
  meshes_at_ns = t_ns;
}

void World::Impl::RenderFrame(Vehicle& v, const Sensor& s, Timestamp t_ns, Pending* out) {
  PlaceMovingMeshes(t_ns);
  if (gl_dirty) {
    gl->UpdateMovingMeshes(scene);
    gl_dirty = false;
  }
  const CameraMount& mount = v.options.sensors.cameras[s.camera];
  CameraRenderer& renderer = *v.cameras[s.camera];
  RenderedFrame frame;
  if (s.window_ns == 0) {
    frame = renderer.Render(PoseAt(v, t_ns) * mount.T_body_cam, t_ns, mount.outputs);
  } else {
    const CameraPoseFunction T_world_cam_at = [this, &v, &mount](Timestamp t) {
      return PoseAt(v, t) * mount.T_body_cam;
    };
    frame = renderer.Render(T_world_cam_at, t_ns, mount.outputs);
  }
  ImageFrame image;
  image.t_ns = t_ns;
  image.camera_index = s.camera;
  image.image = mount.outputs.grey ? frame.grey : frame.colour;
  if (mount.outputs.grey && mount.outputs.colour) out->colour = frame.colour;
  out->depth = frame.depth;
  out->measurement = std::move(image);
}

void World::Impl::TakeSample(Vehicle& v, Sensor& s) {
  const Timestamp t = s.clock.next_ns();
  Pending pending;
  switch (s.kind) {
    case SensorKind::kCamera:
      RenderFrame(v, s, t, &pending);
      break;
    case SensorKind::kImu:
      pending.measurement = v.imu->Sample(BodyState(v, t));
      break;
    case SensorKind::kSonar:
      PlaceMovingMeshes(t);
      pending.measurement = v.sonar->Sample(BodyState(v, t), RaysOf(v));
      break;
    case SensorKind::kAltimeter:
      pending.measurement = v.altimeter->Sample(BodyState(v, t));
      break;
    case SensorKind::kNavdata:
      PlaceMovingMeshes(t);
      pending.measurement = v.navdata->Sample(BodyState(v, t), &RaysOf(v));
      break;
    case SensorKind::kGroundTruth:
      pending.measurement = v.ground_truth->Sample(BodyState(v, t), v.imu ? &*v.imu : nullptr);
      break;
  }
  s.line.Push(t, std::move(pending));
  s.clock.Advance();
}

World::World(Scene scene, WorldOptions options) : impl_(std::make_unique<Impl>()) {
  options.Check();
  Impl& w = *impl_;
  w.scene = std::move(scene);
  w.options = std::move(options);
  const Timestamp start = w.options.start_ns;

  // Moving meshes: each one rides with at most one owner.
  std::map<int, std::string> owners;
  auto claim = [&](const std::string& owner, const std::string& mesh_name) {
    const int mesh = FindMovingMesh(w.scene, owner, mesh_name);
    const auto [it, inserted] = owners.emplace(mesh, owner);
    if (!inserted) {
      throw InvalidOptions(
          fmt::format("mesh '{}' is used by both {} and {}", mesh_name, it->second, owner));
    }
    return mesh;
  };
  for (const TargetOptions& target : w.options.targets) {
    w.target_meshes.push_back(claim(fmt::format("target '{}'", target.name), target.mesh));
    w.targets.emplace_back(target.motion);
  }
  std::vector<int> vehicle_meshes;
  for (const VehicleOptions& vehicle : w.options.vehicles) {
    vehicle_meshes.push_back(
        vehicle.mesh.empty() ? -1 : claim(fmt::format("vehicle '{}'", vehicle.name), vehicle.mesh));
  }
  w.has_attached_meshes = !owners.empty();

  w.rays = std::make_unique<EmbreeRayCaster>(w.scene);
  Eigen::AlignedBox3d static_bounds;
  for (const Mesh& mesh : w.scene.meshes) {
    if (mesh.moving) continue;
    for (const Eigen::Vector3f& p : mesh.vertices) {
      static_bounds.extend(mesh.T_world_mesh * p.cast<double>());
    }
  }
  w.has_static_mesh = !static_bounds.isEmpty();
  if (w.has_static_mesh) w.floor_ray_bottom_z = static_bounds.min().z() - 1.0;
  const bool has_moving_mesh = std::any_of(w.scene.meshes.begin(), w.scene.meshes.end(),
                                           [](const Mesh& mesh) { return mesh.moving; });
  const bool has_quadrotor =
      std::any_of(w.options.vehicles.begin(), w.options.vehicles.end(),
                  [](const VehicleOptions& v) { return v.kind == VehicleKind::kQuadrotor; });
  if (w.has_static_mesh && has_moving_mesh && has_quadrotor) {
    Scene& ground = w.ground;
    ground.name = w.scene.name;
    ground.materials = {Material{.name = "ground"}};
    for (const Mesh& mesh : w.scene.meshes) {
      if (mesh.moving) continue;
      Mesh copy;
      copy.name = mesh.name;
      copy.vertices = mesh.vertices;
      copy.triangles = mesh.triangles;
      copy.T_world_mesh = mesh.T_world_mesh;
      ground.meshes.push_back(std::move(copy));
    }
    w.static_rays = std::make_unique<EmbreeRayCaster>(ground);
  }

  for (std::size_t i = 0; i < w.options.vehicles.size(); ++i) {
    w.AddVehicle(w.options.vehicles[i], vehicle_meshes[i]);
  }
  w.PlaceMovingMeshes(start);

  bool any_camera = false;
  for (const auto& v : w.vehicles) any_camera |= !v->options.sensors.cameras.empty();
  if (w.options.render_images && any_camera) {
    std::string error;
    w.gl = GlRenderer::Create(w.scene, w.options.renderer, &error);
    if (!w.gl) {
      throw UserError(fmt::format(
          "cannot render camera images: {} (render_images = false runs without them)", error));
    }
    w.gl_dirty = false;  // uploaded with the poses at start
    for (const auto& v : w.vehicles) {
      for (const CameraMount& mount : v->options.sensors.cameras) {
        v->cameras.push_back(
            std::make_unique<CameraRenderer>(w.gl.get(), mount.camera, mount.render));
      }
    }
  }
  now_ns_ = start;
}

World::~World() = default;

void World::SendCommand(int vehicle, VehicleCommand command) {
  MAVIS_CHECK(vehicle >= 0 && vehicle < num_vehicles(), "vehicle {} of {}", vehicle,
              num_vehicles());
  Vehicle& v = *impl_->vehicles[vehicle];
  const std::string& name = v.options.name;
  switch (v.options.kind) {
    case VehicleKind::kQuadrotor:
      if (auto* c = std::get_if<QuadrotorCommand>(&command)) {
        v.quadrotor->SendCommand(now_ns_, std::move(*c));
        return;
      }
      throw InvalidOptions(fmt::format(
          "vehicle '{}' is a quadrotor: it takes a QuadrotorCommand, not a UnicycleCommand", name));
    case VehicleKind::kGroundRobot:
      if (auto* c = std::get_if<UnicycleCommand>(&command)) {
        v.ground_robot->SendCommand(now_ns_, *c);
        return;
      }
      throw InvalidOptions(fmt::format(
          "vehicle '{}' is a ground robot: it takes a UnicycleCommand, not a QuadrotorCommand",
          name));
    case VehicleKind::kKinematic:
      break;
  }
  throw InvalidOptions(fmt::format(
      "vehicle '{}' is a kinematic vehicle: it follows its reference and takes no commands", name));
}

std::vector<WorldMeasurement> World::StepTo(Timestamp t_ns) {
  MAVIS_CHECK(t_ns >= now_ns_, "cannot step back from {} ns to {} ns", now_ns_, t_ns);
  Impl& w = *impl_;
  for (;;) {
    // The earliest ready sample; ties go to the lower (vehicle, sensor index).
    Vehicle* next_vehicle = nullptr;
    Sensor* next = nullptr;
    Timestamp next_ready = std::numeric_limits<Timestamp>::max();
    for (auto& v : w.vehicles) {
      for (Sensor& s : v->sensors) {
        if (s.scheduled && s.ready_ns() < next_ready) {
          next_ready = s.ready_ns();
          next = &s;
          next_vehicle = v.get();
        }
      }
    }
    if (next == nullptr || next_ready > t_ns) break;
    w.AdvanceAll(next_ready);
    w.TakeSample(*next_vehicle, *next);
  }
  w.AdvanceAll(t_ns);
  now_ns_ = t_ns;

  std::vector<WorldMeasurement> delivered;
  for (int vi = 0; vi < num_vehicles(); ++vi) {
    for (Sensor& s : w.vehicles[vi]->sensors) {
      while (auto ready = s.line.PopOldest(t_ns)) {
        WorldMeasurement m;
        m.vehicle = vi;
        m.sensor_index = s.index;
        m.sensor = s.name;
        m.arrival_ns = ready->first;
        m.measurement = std::move(ready->second.measurement);
        m.depth = std::move(ready->second.depth);
        m.colour = std::move(ready->second.colour);
        delivered.push_back(std::move(m));
      }
    }
  }
  auto key = [](const WorldMeasurement& m) {
    return std::make_tuple(m.arrival_ns, m.vehicle, m.sensor_index, TimestampOf(m.measurement));
  };
  std::stable_sort(
      delivered.begin(), delivered.end(),
      [&](const WorldMeasurement& a, const WorldMeasurement& b) { return key(a) < key(b); });
  return delivered;
}

int World::num_vehicles() const { return static_cast<int>(impl_->vehicles.size()); }
int World::num_targets() const { return static_cast<int>(impl_->targets.size()); }

int World::VehicleIndex(std::string_view name) const {
  std::vector<std::string> names;
  for (int i = 0; i < num_vehicles(); ++i) {
    if (impl_->vehicles[i]->options.name == name) return i;
    names.push_back(impl_->vehicles[i]->options.name);
  }
  throw InvalidOptions(
      fmt::format("no vehicle named '{}' (the vehicles: {})", name,
                  names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "))));
}

const VehicleOptions& World::vehicle_options(int vehicle) const {
  MAVIS_CHECK(vehicle >= 0 && vehicle < num_vehicles(), "vehicle {} of {}", vehicle,
              num_vehicles());
  return impl_->vehicles[vehicle]->options;
}

std::vector<std::string> World::SensorNames(int vehicle) const {
  MAVIS_CHECK(vehicle >= 0 && vehicle < num_vehicles(), "vehicle {} of {}", vehicle,
              num_vehicles());
  std::vector<std::string> names;
  for (const Sensor& s : impl_->vehicles[vehicle]->sensors) names.push_back(s.name);
  return names;
}

KinematicState World::VehicleState(int vehicle) const {
  MAVIS_CHECK(vehicle >= 0 && vehicle < num_vehicles(), "vehicle {} of {}", vehicle,
              num_vehicles());
  return impl_->BodyState(*impl_->vehicles[vehicle], now_ns_);
}

const Quadrotor* World::quadrotor(int vehicle) const {
  MAVIS_CHECK(vehicle >= 0 && vehicle < num_vehicles(), "vehicle {} of {}", vehicle,
              num_vehicles());
  return impl_->vehicles[vehicle]->quadrotor.get();
}

const GroundRobot* World::ground_robot(int vehicle) const {
  MAVIS_CHECK(vehicle >= 0 && vehicle < num_vehicles(), "vehicle {} of {}", vehicle,
              num_vehicles());
  return impl_->vehicles[vehicle]->ground_robot.get();
}

const TargetOptions& World::target_options(int target) const {
  MAVIS_CHECK(target >= 0 && target < num_targets(), "target {} of {}", target, num_targets());
  return impl_->options.targets[target];
}

SE3d World::TargetPose(int target, Timestamp t_ns) const {
  MAVIS_CHECK(target >= 0 && target < num_targets(), "target {} of {}", target, num_targets());
  return impl_->targets[target].PoseAt(t_ns);
}

Eigen::Vector3d World::TargetVelocity(int target, Timestamp t_ns) const {
  MAVIS_CHECK(target >= 0 && target < num_targets(), "target {} of {}", target, num_targets());
  return impl_->targets[target].VelocityAt(t_ns);
}

const Scene& World::scene() const { return impl_->scene; }
const RayCaster& World::ray_caster() const { return *impl_->rays; }

}  // namespace mavis::sim
