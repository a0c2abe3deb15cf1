#pragma once
// What every surface of the synthetic world is made of. The material decides the colour a
// camera sees (through the world's style), the reflectance the LiDAR returns, and what the
// consistency tests compare across sensors.

#include <cstdint>

namespace pidloc::sim {

enum class Material : std::uint8_t {
  kNone = 0,  // sky / no return
  kAsphalt,
  kLaneMarking,
  kSidewalk,
  kKerb,
  kGrass,
  kField,
  kSoil,
  kFacade,
  kWindow,
  kRoof,
  kTrunk,
  kFoliage,
  kHedge,
  kCarBody,
  kCarWindow,
  kPole,
  kCount
};

constexpr int kMaterialCount = static_cast<int>(Material::kCount);

// Mean LiDAR reflectance of each material in [0, 1] (KITTI's reflectance channel): road paint
// and car plates/bodies are bright, asphalt and glass dark, vegetation in between.
inline float lidarReflectance(Material m) {
  switch (m) {
    case Material::kAsphalt:
      return 0.18f;
    case Material::kLaneMarking:
      return 0.65f;
    case Material::kSidewalk:
      return 0.28f;
    case Material::kKerb:
      return 0.32f;
    case Material::kGrass:
      return 0.38f;
    case Material::kField:
      return 0.34f;
    case Material::kSoil:
      return 0.25f;
    case Material::kFacade:
      return 0.30f;
    case Material::kWindow:
      return 0.08f;
    case Material::kRoof:
      return 0.22f;
    case Material::kTrunk:
      return 0.27f;
    case Material::kFoliage:
      return 0.42f;
    case Material::kHedge:
      return 0.40f;
    case Material::kCarBody:
      return 0.55f;
    case Material::kCarWindow:
      return 0.10f;
    case Material::kPole:
      return 0.45f;
    default:
      return 0.0f;
  }
}

// Ground materials are those drawn into the ground raster rather than carried by geometry.
inline bool isGroundMaterial(Material m) {
  return m == Material::kAsphalt || m == Material::kLaneMarking || m == Material::kSidewalk ||
         m == Material::kGrass || m == Material::kField || m == Material::kSoil;
}

}  // namespace pidloc::sim
