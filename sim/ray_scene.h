#pragma once
// The synthetic world as Embree 3 triangle meshes: one place where every sensor casts its rays.
// Each triangle knows the object it belongs to, so a hit tells the material and the object's
// shading parameters without a second lookup structure.

#include <embree3/rtcore.h>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "pidloc/sim/materials.h"

namespace pidloc::sim {

// Per-object appearance, indexed by object id. Colours are linear RGB in [0, 1].
struct SceneObject {
  Material material = Material::kNone;
  Eigen::Vector3f colour = Eigen::Vector3f::Constant(0.5f);
  float base_z = 0.0f;   // ground height at the object (facade window rows start there)
  float pattern = 0.0f;  // window spacing (facades), stripe spacing (roofs), 0 = plain
  bool terrain = false;  // colour and material come from the ground raster
};

struct RayHit {
  bool hit = false;
  float distance = 0.0f;
  Eigen::Vector3f point = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  // unit, facing the ray
  std::uint32_t object = 0;
};

// Accumulates triangles with the object each belongs to.
class MeshBuilder {
 public:
  std::uint32_t addObject(const SceneObject& object);
  void addTriangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                   std::uint32_t object);
  void addQuad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
               const Eigen::Vector3f& d, std::uint32_t object);
  // An upright box: footprint centre (x, y), yaw, length along the heading, width, from z0 to z1.
  void addBox(const Eigen::Vector2f& centre, float yaw, float length, float width, float z0,
              float z1, std::uint32_t object, bool with_top = true);
  // A gable roof over a length x width footprint at height z0 rising to z0 + rise, ridge along the
  // length.
  void addGableRoof(const Eigen::Vector2f& centre, float yaw, float length, float width, float z0,
                    float rise, std::uint32_t object);
  // An n-sided prism (trunks, poles) and an ellipsoid-like crown made of a subdivided octahedron.
  void addPrism(const Eigen::Vector2f& centre, float radius, float z0, float z1, int sides,
                std::uint32_t object);
  void addCrown(const Eigen::Vector3f& centre, float radius_xy, float radius_z,
                std::uint32_t object);
  void addCone(const Eigen::Vector2f& centre, float radius, float z0, float z1, int sides,
               std::uint32_t object);

  const std::vector<SceneObject>& objects() const { return objects_; }
  std::size_t triangleCount() const { return triangle_objects_.size(); }

 private:
  friend class RayScene;
  std::vector<SceneObject> objects_;
  std::vector<float> vertices_;         // x y z, 3 floats each
  std::vector<std::uint32_t> indices_;  // 3 per triangle
  std::vector<std::uint32_t> triangle_objects_;
};

class RayScene {
 public:
  explicit RayScene(MeshBuilder&& mesh);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // Closest hit along origin + t * direction (direction unit), t in [t_near, t_far].
  RayHit intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near,
                   float t_far) const;
  // Closest hits of 16 rays at once (Embree's packet path), for coherent camera and LiDAR rays.
  void intersect16(const Eigen::Vector3f* origins, const Eigen::Vector3f* directions, int count,
                   float t_near, float t_far, RayHit* hits) const;
  bool occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t_near,
                float t_far) const;

  const SceneObject& object(std::uint32_t id) const { return objects_[id]; }
  std::size_t triangleCount() const { return triangle_objects_.size(); }

 private:
  RayHit makeHit(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float t,
                 unsigned prim, const Eigen::Vector3f& ng) const;

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<SceneObject> objects_;
  std::vector<std::uint32_t> triangle_objects_;
};

}  // namespace pidloc::sim
