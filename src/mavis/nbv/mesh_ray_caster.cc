#include "mavis/nbv/mesh_ray_caster.h"

#include <limits>

#include <embree3/rtcore.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"

namespace mavis::nbv {
namespace {

void EmbreeError(void* /*user*/, RTCError code, const char* message) {
  spdlog::error("embree error {}: {}", static_cast<int>(code), message ? message : "");
}

}  // namespace

struct MeshRayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

MeshRayCaster::MeshRayCaster(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  MAVIS_CHECK(mesh.IsConsistent(), "inconsistent mesh given to MeshRayCaster");
  impl_->device = rtcNewDevice("threads=1");
  MAVIS_CHECK(impl_->device != nullptr, "rtcNewDevice failed (error {})",
              static_cast<int>(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(impl_->device, EmbreeError, nullptr);
  impl_->scene = rtcNewScene(impl_->device);
  if (!mesh.triangles.empty()) {
    RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), mesh.vertices.size()));
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
      for (int k = 0; k < 3; ++k) vertices[3 * i + k] = static_cast<float>(mesh.vertices[i][k]);
    }
    auto* indices = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), mesh.triangles.size()));
    for (size_t i = 0; i < mesh.triangles.size(); ++i) {
      for (int k = 0; k < 3; ++k) indices[3 * i + k] = static_cast<unsigned>(mesh.triangles[i][k]);
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(impl_->scene, geometry);
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(impl_->scene);
}

MeshRayCaster::~MeshRayCaster() {
  if (impl_->scene != nullptr) rtcReleaseScene(impl_->scene);
  if (impl_->device != nullptr) rtcReleaseDevice(impl_->device);
}

std::optional<MeshHit> MeshRayCaster::Cast(const Eigen::Vector3d& origin_world,
                                           const Eigen::Vector3d& direction_world,
                                           double max_distance_m) const {
  const double norm = direction_world.norm();
  if (!(norm > 0.0) || !(max_distance_m > 0.0)) return std::nullopt;
  const Eigen::Vector3d d = direction_world / norm;
  RTCRayHit query{};
  query.ray.org_x = static_cast<float>(origin_world.x());
  query.ray.org_y = static_cast<float>(origin_world.y());
  query.ray.org_z = static_cast<float>(origin_world.z());
  query.ray.dir_x = static_cast<float>(d.x());
  query.ray.dir_y = static_cast<float>(d.y());
  query.ray.dir_z = static_cast<float>(d.z());
  query.ray.tnear = 0.0f;
  query.ray.tfar = static_cast<float>(max_distance_m);
  query.ray.mask = 0xFFFFFFFFu;
  query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  query.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcIntersect1(impl_->scene, &context, &query);
  if (query.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return MeshHit{.distance_m = query.ray.tfar,
                 .triangle_index = static_cast<int>(query.hit.primID)};
}

bool MeshRayCaster::Visible(const Eigen::Vector3d& a_world, const Eigen::Vector3d& b_world,
                            double end_tolerance_m) const {
  const Eigen::Vector3d ab = b_world - a_world;
  const double length = ab.norm();
  if (length <= 2.0 * end_tolerance_m) return true;
  const Eigen::Vector3d d = ab / length;
  RTCRay ray{};
  ray.org_x = static_cast<float>(a_world.x());
  ray.org_y = static_cast<float>(a_world.y());
  ray.org_z = static_cast<float>(a_world.z());
  ray.dir_x = static_cast<float>(d.x());
  ray.dir_y = static_cast<float>(d.y());
  ray.dir_z = static_cast<float>(d.z());
  ray.tnear = static_cast<float>(end_tolerance_m);
  ray.tfar = static_cast<float>(length - end_tolerance_m);
  ray.mask = 0xFFFFFFFFu;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcOccluded1(impl_->scene, &context, &ray);
  // Embree marks an occluded ray by setting tfar to -inf.
  return ray.tfar >= 0.0f;
}

}  // namespace mavis::nbv
