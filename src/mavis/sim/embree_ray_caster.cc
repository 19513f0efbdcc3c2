#include "mavis/sim/embree_ray_caster.h"

#include <cmath>
#include <limits>

#include <embree3/rtcore.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"
#include "mavis/sim/scene_builder.h"

namespace mavis::sim {
namespace {

void EmbreeError(void* /*user*/, RTCError code, const char* message) {
  spdlog::error("embree error {}: {}", static_cast<int>(code), message ? message : "");
}

// A triangle geometry holding `mesh` (in its own frame, or moved into the world by T).
RTCGeometry MakeTriangles(RTCDevice device, const Mesh& mesh, const SE3d* T_world_mesh) {
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                               RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                               mesh.vertices.size()));
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f v = T_world_mesh
                                  ? (*T_world_mesh * mesh.vertices[i].cast<double>()).cast<float>()
                                  : mesh.vertices[i];
    vertices[3 * i + 0] = v.x();
    vertices[3 * i + 1] = v.y();
    vertices[3 * i + 2] = v.z();
  }
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), mesh.triangles.size()));
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) indices[3 * i + k] = static_cast<unsigned>(mesh.triangles[i][k]);
  }
  rtcCommitGeometry(geometry);
  return geometry;
}

void SetInstanceTransform(RTCGeometry instance, const SE3d& T_world_mesh) {
  const Eigen::Matrix<float, 3, 4> m = T_world_mesh.matrix3x4().cast<float>();  // column-major
  rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, m.data());
  rtcCommitGeometry(instance);
}

}  // namespace

struct EmbreeRayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<RTCScene> children;
  std::vector<int> geometry_to_mesh;       // top-level geomID -> mesh index
  std::vector<unsigned> mesh_to_instance;  // mesh index -> instance geomID (moving meshes)
  // What the hit normal needs: vertices and triangles per mesh (frame M), current poses.
  std::vector<std::vector<Eigen::Vector3f>> vertices;
  std::vector<std::vector<Eigen::Vector3i>> triangles;
  std::vector<SE3d> poses;
  std::vector<bool> moving;
};

EmbreeRayCaster::EmbreeRayCaster(const Scene& scene) : impl_(std::make_unique<Impl>()) {
  CheckScene(scene);
  Impl& m = *impl_;
  // One build thread: the BVH, and with it which of two coincident triangles is hit, is then
  // the same on every machine.
  m.device = rtcNewDevice("threads=1");
  MAVIS_CHECK(m.device != nullptr, "rtcNewDevice failed (error {})",
              static_cast<int>(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(m.device, EmbreeError, nullptr);
  m.top = rtcNewScene(m.device);
  const int n = static_cast<int>(scene.meshes.size());
  m.mesh_to_instance.assign(n, RTC_INVALID_GEOMETRY_ID);
  for (int i = 0; i < n; ++i) {
    const Mesh& mesh = scene.meshes[i];
    m.vertices.push_back(mesh.vertices);
    m.triangles.push_back(mesh.triangles);
    m.poses.push_back(mesh.T_world_mesh);
    m.moving.push_back(mesh.moving);
    if (mesh.triangles.empty()) continue;
    unsigned id = 0;
    if (mesh.moving) {
      RTCScene child = rtcNewScene(m.device);
      RTCGeometry triangles = MakeTriangles(m.device, mesh, nullptr);
      rtcAttachGeometry(child, triangles);
      rtcReleaseGeometry(triangles);
      rtcCommitScene(child);
      m.children.push_back(child);
      RTCGeometry instance = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(instance, child);
      SetInstanceTransform(instance, mesh.T_world_mesh);
      id = rtcAttachGeometry(m.top, instance);
      rtcReleaseGeometry(instance);
      m.mesh_to_instance[i] = id;
    } else {
      RTCGeometry triangles = MakeTriangles(m.device, mesh, &mesh.T_world_mesh);
      id = rtcAttachGeometry(m.top, triangles);
      rtcReleaseGeometry(triangles);
    }
    if (m.geometry_to_mesh.size() <= id) m.geometry_to_mesh.resize(id + 1, -1);
    m.geometry_to_mesh[id] = i;
  }
  rtcCommitScene(m.top);
}

EmbreeRayCaster::~EmbreeRayCaster() {
  rtcReleaseScene(impl_->top);
  for (RTCScene child : impl_->children) rtcReleaseScene(child);
  rtcReleaseDevice(impl_->device);
}

void EmbreeRayCaster::SetMeshPose(int mesh_index, const SE3d& T_world_mesh) {
  Impl& m = *impl_;
  MAVIS_CHECK(
      mesh_index >= 0 && mesh_index < static_cast<int>(m.poses.size()) && m.moving[mesh_index],
      "mesh {} was not marked moving", mesh_index);
  m.poses[mesh_index] = T_world_mesh;
  const unsigned id = m.mesh_to_instance[mesh_index];
  if (id == RTC_INVALID_GEOMETRY_ID) return;  // no triangles
  SetInstanceTransform(rtcGetGeometry(m.top, id), T_world_mesh);
  rtcCommitScene(m.top);
}

void EmbreeRayCaster::UpdateMovingMeshes(const Scene& scene) {
  Impl& m = *impl_;
  MAVIS_CHECK(scene.meshes.size() == m.poses.size(), "scene has {} meshes, the caster {}",
              scene.meshes.size(), m.poses.size());
  bool changed = false;
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    if (!m.moving[i]) continue;
    const SE3d& T = scene.meshes[i].T_world_mesh;
    if (T.matrix() == m.poses[i].matrix()) continue;
    m.poses[i] = T;
    const unsigned id = m.mesh_to_instance[i];
    if (id != RTC_INVALID_GEOMETRY_ID) {
      SetInstanceTransform(rtcGetGeometry(m.top, id), T);
      changed = true;
    }
  }
  if (changed) rtcCommitScene(m.top);
}

std::optional<RayHit> EmbreeRayCaster::Cast(const Eigen::Vector3d& origin_world,
                                            const Eigen::Vector3d& direction_world,
                                            double max_distance_m) const {
  const double norm = direction_world.norm();
  MAVIS_CHECK(norm > 0.0 && std::isfinite(norm), "ray direction must be non-zero and finite");
  const Eigen::Vector3d d = direction_world / norm;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin_world.x());
  rh.ray.org_y = static_cast<float>(origin_world.y());
  rh.ray.org_z = static_cast<float>(origin_world.z());
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = static_cast<float>(max_distance_m);
  rh.ray.mask = 0xffffffffu;
  rh.ray.time = 0.0f;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->top, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  const Impl& m = *impl_;
  const unsigned top_id =
      rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID ? rh.hit.instID[0] : rh.hit.geomID;
  RayHit hit;
  hit.mesh_index = m.geometry_to_mesh[top_id];
  hit.triangle_index = static_cast<int>(rh.hit.primID);
  hit.distance_m = rh.ray.tfar;
  hit.point_world = origin_world + hit.distance_m * d;
  // The normal from the triangle itself, in the world at the mesh's current pose.
  const Eigen::Vector3i& t = m.triangles[hit.mesh_index][hit.triangle_index];
  const auto& v = m.vertices[hit.mesh_index];
  const Eigen::Vector3d a = v[t[0]].cast<double>();
  const Eigen::Vector3d n_mesh = (v[t[1]].cast<double>() - a).cross(v[t[2]].cast<double>() - a);
  Eigen::Vector3d n = m.poses[hit.mesh_index].rotation() * n_mesh.normalized();
  if (n.dot(d) > 0.0) n = -n;
  hit.normal_world = n;
  return hit;
}

bool EmbreeRayCaster::Visible(const Eigen::Vector3d& a_world,
                              const Eigen::Vector3d& b_world) const {
  const Eigen::Vector3d ab = b_world - a_world;
  const double length = ab.norm();
  if (length <= 2e-4) return true;
  const Eigen::Vector3d d = ab / length;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = static_cast<float>(a_world.x());
  ray.org_y = static_cast<float>(a_world.y());
  ray.org_z = static_cast<float>(a_world.z());
  ray.dir_x = static_cast<float>(d.x());
  ray.dir_y = static_cast<float>(d.y());
  ray.dir_z = static_cast<float>(d.z());
  ray.tnear = 1e-4f;
  ray.tfar = static_cast<float>(length - 1e-4);
  ray.mask = 0xffffffffu;
  ray.time = 0.0f;
  ray.flags = 0;
  rtcOccluded1(impl_->top, &context, &ray);
  // Embree sets tfar to -inf when the ray is occluded.
  return ray.tfar >= 0.0f;
}

cv::Mat EmbreeRayCaster::CastDepthImage(const CameraModel& camera, const SE3d& T_world_cam,
                                        double max_distance_m) const {
  cv::Mat depth(camera.height(), camera.width(), CV_32FC1, cv::Scalar(0));
  const Eigen::Matrix3d R = T_world_cam.rotation().matrix();
  for (int v = 0; v < camera.height(); ++v) {
    for (int u = 0; u < camera.width(); ++u) {
      Eigen::Vector3d ray_cam;
      if (!camera.Unproject(Eigen::Vector2d(u, v), &ray_cam)) continue;
      const Eigen::Vector3d unit_cam = ray_cam.normalized();
      const auto hit = Cast(T_world_cam.translation(), R * unit_cam, max_distance_m);
      if (hit) depth.at<float>(v, u) = static_cast<float>(hit->distance_m * unit_cam.z());
    }
  }
  return depth;
}

}  // namespace mavis::sim
