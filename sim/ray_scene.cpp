#include "pidloc/sim/ray_scene.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace pidloc::sim {
namespace {
Eigen::Vector3f onFootprint(const Eigen::Vector2f& centre, float c, float s, float along,
                            float across, float z) {
  return {centre.x() + c * along - s * across, centre.y() + s * along + c * across, z};
}
}  // namespace

std::uint32_t MeshBuilder::addObject(const SceneObject& object) {
  objects_.push_back(object);
  return static_cast<std::uint32_t>(objects_.size() - 1);
}

void MeshBuilder::addTriangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                              const Eigen::Vector3f& c, std::uint32_t object) {
  const std::uint32_t first = static_cast<std::uint32_t>(vertices_.size() / 3);
  for (const Eigen::Vector3f* v : {&a, &b, &c})
    vertices_.insert(vertices_.end(), {v->x(), v->y(), v->z()});
  indices_.insert(indices_.end(), {first, first + 1, first + 2});
  triangle_objects_.push_back(object);
}

void MeshBuilder::addQuad(const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                          const Eigen::Vector3f& c, const Eigen::Vector3f& d,
                          std::uint32_t object) {
  addTriangle(a, b, c, object);
  addTriangle(a, c, d, object);
}

void MeshBuilder::addBox(const Eigen::Vector2f& centre, float yaw, float length, float width,
                         float z0, float z1, std::uint32_t object, bool with_top) {
  const float c = std::cos(yaw), s = std::sin(yaw), l = 0.5f * length, w = 0.5f * width;
  Eigen::Vector3f lo[4], hi[4];
  const float corners[4][2] = {{l, w}, {-l, w}, {-l, -w}, {l, -w}};
  for (int i = 0; i < 4; ++i) {
    lo[i] = onFootprint(centre, c, s, corners[i][0], corners[i][1], z0);
    hi[i] = onFootprint(centre, c, s, corners[i][0], corners[i][1], z1);
  }
  for (int i = 0; i < 4; ++i) addQuad(lo[i], lo[(i + 1) % 4], hi[(i + 1) % 4], hi[i], object);
  if (with_top) addQuad(hi[0], hi[1], hi[2], hi[3], object);
}

void MeshBuilder::addGableRoof(const Eigen::Vector2f& centre, float yaw, float length, float width,
                               float z0, float rise, std::uint32_t object) {
  const float c = std::cos(yaw), s = std::sin(yaw), l = 0.5f * length, w = 0.5f * width;
  const Eigen::Vector3f a = onFootprint(centre, c, s, l, w, z0),
                        b = onFootprint(centre, c, s, -l, w, z0);
  const Eigen::Vector3f d = onFootprint(centre, c, s, l, -w, z0),
                        e = onFootprint(centre, c, s, -l, -w, z0);
  const Eigen::Vector3f ridge_front = onFootprint(centre, c, s, l, 0, z0 + rise);
  const Eigen::Vector3f ridge_back = onFootprint(centre, c, s, -l, 0, z0 + rise);
  addQuad(a, ridge_front, ridge_back, b, object);
  addQuad(d, e, ridge_back, ridge_front, object);
  addTriangle(a, d, ridge_front, object);
  addTriangle(b, ridge_back, e, object);
}

void MeshBuilder::addPrism(const Eigen::Vector2f& centre, float radius, float z0, float z1,
                           int sides, std::uint32_t object) {
  for (int i = 0; i < sides; ++i) {
    const float a0 = 2.0f * float(M_PI) * i / sides, a1 = 2.0f * float(M_PI) * (i + 1) / sides;
    const Eigen::Vector3f p0(centre.x() + radius * std::cos(a0), centre.y() + radius * std::sin(a0),
                             z0);
    const Eigen::Vector3f p1(centre.x() + radius * std::cos(a1), centre.y() + radius * std::sin(a1),
                             z0);
    addQuad(p0, p1, p1 + Eigen::Vector3f(0, 0, z1 - z0), p0 + Eigen::Vector3f(0, 0, z1 - z0),
            object);
  }
}

void MeshBuilder::addCone(const Eigen::Vector2f& centre, float radius, float z0, float z1,
                          int sides, std::uint32_t object) {
  const Eigen::Vector3f apex(centre.x(), centre.y(), z1);
  for (int i = 0; i < sides; ++i) {
    const float a0 = 2.0f * float(M_PI) * i / sides, a1 = 2.0f * float(M_PI) * (i + 1) / sides;
    const Eigen::Vector3f p0(centre.x() + radius * std::cos(a0), centre.y() + radius * std::sin(a0),
                             z0);
    const Eigen::Vector3f p1(centre.x() + radius * std::cos(a1), centre.y() + radius * std::sin(a1),
                             z0);
    addTriangle(p0, p1, apex, object);
    addTriangle(p1, p0, Eigen::Vector3f(centre.x(), centre.y(), z0), object);
  }
}

void MeshBuilder::addCrown(const Eigen::Vector3f& centre, float rxy, float rz,
                           std::uint32_t object) {
  // An octahedron subdivided once and pushed onto the ellipsoid: 32 triangles, round enough for
  // a LiDAR at 0.17 degrees and a camera at 1 px per 1.4 cm at 10 m.
  const Eigen::Vector3f axes[6] = {{1, 0, 0},  {0, 1, 0}, {-1, 0, 0},
                                   {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const int faces[8][3] = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4},
                           {1, 0, 5}, {2, 1, 5}, {3, 2, 5}, {0, 3, 5}};
  auto place = [&](const Eigen::Vector3f& unit) {
    const Eigen::Vector3f n = unit.normalized();
    return Eigen::Vector3f(centre.x() + rxy * n.x(), centre.y() + rxy * n.y(),
                           centre.z() + rz * n.z());
  };
  for (const auto& f : faces) {
    const Eigen::Vector3f a = axes[f[0]], b = axes[f[1]], c = axes[f[2]];
    const Eigen::Vector3f ab = a + b, bc = b + c, ca = c + a;
    addTriangle(place(a), place(ab), place(ca), object);
    addTriangle(place(ab), place(b), place(bc), object);
    addTriangle(place(ca), place(bc), place(c), object);
    addTriangle(place(ab), place(bc), place(ca), object);
  }
}

RayScene::RayScene(MeshBuilder&& mesh)
    : objects_(std::move(mesh.objects_)), triangle_objects_(std::move(mesh.triangle_objects_)) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw std::runtime_error("Embree: cannot create a device");
  scene_ = rtcNewScene(device_);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  if (!triangle_objects_.empty()) {
    RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    const std::size_t vertex_count = mesh.vertices_.size() / 3;
    float* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertex_count));
    std::copy(mesh.vertices_.begin(), mesh.vertices_.end(), vertices);
    unsigned* indices = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), triangle_objects_.size()));
    std::copy(mesh.indices_.begin(), mesh.indices_.end(), indices);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene_, geometry);
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(scene_);
  const RTCError error = rtcGetDeviceError(device_);
  if (error != RTC_ERROR_NONE)
    throw std::runtime_error("Embree: scene build failed, error " + std::to_string(int(error)));
}

RayScene::~RayScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

RayHit RayScene::makeHit(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t,
                         unsigned prim, const Eigen::Vector3f& ng) const {
  RayHit hit;
  hit.hit = true;
  hit.distance = t;
  hit.point = origin + t * direction;
  Eigen::Vector3f n = ng.normalized();
  if (n.dot(direction) > 0.0f) n = -n;
  hit.normal = n;
  hit.object = triangle_objects_[prim];
  return hit;
}

RayHit RayScene::intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                           float t_near, float t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = origin.x();
  rh.ray.org_y = origin.y();
  rh.ray.org_z = origin.z();
  rh.ray.dir_x = direction.x();
  rh.ray.dir_y = direction.y();
  rh.ray.dir_z = direction.z();
  rh.ray.tnear = t_near;
  rh.ray.tfar = t_far;
  rh.ray.time = 0.0f;
  rh.ray.mask = ~0u;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return {};
  return makeHit(origin, direction, rh.ray.tfar, rh.hit.primID,
                 {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z});
}

void RayScene::intersect16(const Eigen::Vector3f* origins, const Eigen::Vector3f* directions,
                           int count, float t_near, float t_far, RayHit* hits) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (int i = 0; i < 16; ++i) {
    const bool active = i < count;
    valid[i] = active ? -1 : 0;
    const Eigen::Vector3f o = active ? origins[i] : Eigen::Vector3f::Zero();
    const Eigen::Vector3f d = active ? directions[i] : Eigen::Vector3f::UnitZ();
    rh.ray.org_x[i] = o.x();
    rh.ray.org_y[i] = o.y();
    rh.ray.org_z[i] = o.z();
    rh.ray.dir_x[i] = d.x();
    rh.ray.dir_y[i] = d.y();
    rh.ray.dir_z[i] = d.z();
    rh.ray.tnear[i] = t_near;
    rh.ray.tfar[i] = t_far;
    rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = ~0u;
    rh.ray.id[i] = i;
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect16(valid, scene_, &context, &rh);
  for (int i = 0; i < count; ++i) {
    if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
      hits[i] = RayHit{};
      continue;
    }
    hits[i] = makeHit(origins[i], directions[i], rh.ray.tfar[i], rh.hit.primID[i],
                      {rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]});
  }
}

bool RayScene::occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                        float t_near, float t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = origin.x();
  ray.org_y = origin.y();
  ray.org_z = origin.z();
  ray.dir_x = direction.x();
  ray.dir_y = direction.y();
  ray.dir_z = direction.z();
  ray.tnear = t_near;
  ray.tfar = t_far;
  ray.time = 0.0f;
  ray.mask = ~0u;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(scene_, &context, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar to -inf on an occlusion
}

}  // namespace pidloc::sim
