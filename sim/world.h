#pragma once
// One synthetic world: its style, its ground, its objects as a ray-castable scene, and what a
// surface looks like where a ray meets it. Every sensor renders from this one object.

#include <Eigen/Core>
#include <cstdint>
#include <memory>

#include "pidloc/sim/drive_path.h"
#include "pidloc/sim/ground_map.h"
#include "pidloc/sim/ray_scene.h"
#include "pidloc/sim/world_style.h"

namespace pidloc::sim {

struct Surface {
  Material material = Material::kNone;
  Eigen::Vector3f albedo = Eigen::Vector3f::Zero();
};

struct WorldStats {
  int buildings = 0, identical_rows = 0, trees = 0, tree_rows = 0, hedges = 0, cars = 0, poles = 0;
  std::size_t triangles = 0;
};

class World {
 public:
  // Lays the road along `path` and places buildings, trees, hedges, parked cars and poles beside
  // it; `layout_seed` decides where, `style` how they look.
  World(const DrivePath& path, const WorldStyle& style, std::uint64_t layout_seed,
        const GroundMapConfig& ground = {});

  const WorldStyle& style() const { return style_; }
  const GroundMap& ground() const { return ground_; }
  const RayScene& scene() const { return *scene_; }
  const WorldStats& stats() const { return stats_; }

  // The material and colour at a hit, from the ground raster (terrain) or the object's pattern.
  Surface surfaceAt(const RayHit& hit) const;

 private:
  void placeObjects(const DrivePath& path, std::uint64_t layout_seed, MeshBuilder* mesh);

  WorldStyle style_;
  GroundMap ground_;
  std::unique_ptr<RayScene> scene_;
  WorldStats stats_;
};

}  // namespace pidloc::sim
