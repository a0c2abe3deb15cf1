#include "pidloc/sim/world.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "pidloc/sim/random.h"

namespace pidloc::sim {
namespace {

// Where the street is: centreline samples every metre with their direction.
struct StreetPoint {
  Eigen::Vector2f position, tangent, left;
};

std::vector<StreetPoint> streetPoints(const DrivePath& path, float lane_width) {
  std::vector<StreetPoint> points;
  Eigen::Vector2f last(1e9f, 1e9f);
  for (const Pose3& pose : path.imu_poses) {
    Eigen::Vector2f t(float(pose.linear()(0, 0)), float(pose.linear()(1, 0)));
    if (t.norm() < 1e-3f) continue;
    t.normalize();
    const Eigen::Vector2f left(-t.y(), t.x());
    const Eigen::Vector2f p = pose.translation().head<2>().cast<float>() + 0.5f * lane_width * left;
    if ((p - last).norm() < 1.0f) continue;
    points.push_back({p, t, left});
    last = p;
  }
  return points;
}

// Footprints already taken, on a 0.5 m grid over the world.
class Occupancy {
 public:
  Occupancy(const GroundMap& ground) : ground_(ground) {
    origin_ = ground.minCorner().cast<float>();
    const Eigen::Vector2d size = ground.maxCorner() - ground.minCorner();
    grid_ = cv::Mat(int(size.y() / kCell) + 1, int(size.x() / kCell) + 1, CV_8U, cv::Scalar(0));
  }

  // True, and the footprint marked as taken, when every point of the (length x width) rectangle
  // is at least `min_road` and at most `max_road` from a road centreline and nothing is there.
  bool tryPlace(const Eigen::Vector2f& centre, float yaw, float length, float width, float min_road,
                float max_road = 1e9f, float clearance = 0.5f) {
    const float c = std::cos(yaw), s = std::sin(yaw);
    std::vector<Eigen::Vector2f> samples;
    for (float u = -0.5f * length; u <= 0.5f * length + 1e-3f; u += 0.5f)
      for (float v = -0.5f * width; v <= 0.5f * width + 1e-3f; v += 0.5f)
        samples.push_back(centre + Eigen::Vector2f(c * u - s * v, s * u + c * v));
    for (const Eigen::Vector2f& p : samples) {
      const float d = ground_.roadDistance(p);
      if (d < min_road || d > max_road || taken(p)) return false;
    }
    std::vector<cv::Point> polygon;
    const float l = 0.5f * length + clearance, w = 0.5f * width + clearance;
    for (const auto& [u, v] : {std::pair{l, w}, {-l, w}, {-l, -w}, {l, -w}}) {
      const Eigen::Vector2f p = centre + Eigen::Vector2f(c * u - s * v, s * u + c * v);
      polygon.emplace_back(int((p.x() - origin_.x()) / kCell),
                           int(grid_.rows - 1 - (p.y() - origin_.y()) / kCell));
    }
    cv::fillConvexPoly(grid_, polygon, cv::Scalar(1));
    return true;
  }

 private:
  bool taken(const Eigen::Vector2f& p) const {
    const int col = int((p.x() - origin_.x()) / kCell),
              row = int(grid_.rows - 1 - (p.y() - origin_.y()) / kCell);
    if (col < 0 || row < 0 || col >= grid_.cols || row >= grid_.rows)
      return true;  // outside the world
    return grid_.at<uchar>(row, col) != 0;
  }
  static constexpr float kCell = 0.5f;
  const GroundMap& ground_;
  Eigen::Vector2f origin_;
  cv::Mat grid_;
};

class Placer {
 public:
  Placer(const WorldStyle& style, const GroundMap& ground, std::uint64_t seed, MeshBuilder* mesh,
         WorldStats* stats)
      : style_(style),
        ground_(ground),
        rng_(seed),
        mesh_(mesh),
        stats_(stats),
        occupancy_(ground) {}

  float uniform(float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(rng_); }
  bool chance(float p) { return uniform(0.0f, 1.0f) < p; }
  template <typename T>
  const T& pick(const std::vector<T>& v) {
    return v[std::uniform_int_distribution<std::size_t>(0, v.size() - 1)(rng_)];
  }
  Occupancy& occupancy() { return occupancy_; }

  struct House {
    float length, depth, height, setback;
    bool gable;
    Eigen::Vector3f facade, roof;
  };
  House drawHouse() {
    return {uniform(style_.length_min, style_.length_max),
            uniform(style_.depth_min, style_.depth_max),
            uniform(style_.height_min, style_.height_max),
            uniform(style_.setback_min, style_.setback_max),
            chance(style_.gable_probability),
            pick(style_.facades),
            pick(style_.roofs)};
  }

  bool building(const Eigen::Vector2f& front, const Eigen::Vector2f& tangent,
                const Eigen::Vector2f& outward, const House& h) {
    const Eigen::Vector2f centre = front + outward * (h.setback + 0.5f * h.depth);
    const float yaw = std::atan2(tangent.y(), tangent.x());
    if (!occupancy_.tryPlace(centre, yaw, h.length, h.depth, ground_.sidewalkEdge() + 0.5f))
      return false;
    const float base = lowestGround(centre, yaw, h.length, h.depth) - 0.3f;
    SceneObject walls{Material::kFacade, h.facade, base + 0.3f, style_.window_spacing};
    const std::uint32_t wall_id = mesh_->addObject(walls);
    SceneObject roof{Material::kRoof, h.roof, base, 0.5f};
    const std::uint32_t roof_id = mesh_->addObject(roof);
    const float top = base + 0.3f + h.height;
    mesh_->addBox(centre, yaw, h.length, h.depth, base, top, wall_id, /*with_top=*/false);
    addFacadeRelief(centre, yaw, h.length, h.depth, base + 0.3f, top, wall_id);
    if (h.gable) {
      mesh_->addGableRoof(centre, yaw, h.length + 0.6f, h.depth + 0.6f, top, 0.35f * h.depth,
                          roof_id);
    } else {
      mesh_->addBox(centre, yaw, h.length + 0.4f, h.depth + 0.4f, top - 0.05f, top + 0.35f,
                    roof_id);
    }
    ++stats_->buildings;
    return true;
  }

  // Pilasters between window bays and a sill under every window: real facades are not flat, and
  // a LiDAR needs that relief to see motion along a street of walls (flat walls leave the
  // longitudinal direction unobserved, and ICP then under-estimates the motion). Bays sit where
  // World::surfaceAt draws the windows: pilasters at whole multiples of the window spacing
  // along the wall, windows between them.
  void addFacadeRelief(const Eigen::Vector2f& centre, float yaw, float length, float depth,
                       float floor0, float top, std::uint32_t wall) {
    const float spacing = style_.window_spacing;
    const Eigen::Vector2f along(std::cos(yaw), std::sin(yaw)),
        across(-std::sin(yaw), std::cos(yaw));
    struct Face {
      Eigen::Vector2f normal;
      float half_extent, offset;
    };
    const Face faces[4] = {{across, 0.5f * length, 0.5f * depth},
                           {-across, 0.5f * length, 0.5f * depth},
                           {along, 0.5f * depth, 0.5f * length},
                           {-along, 0.5f * depth, 0.5f * length}};
    for (const Face& f : faces) {
      const Eigen::Vector2f n = f.normal, t(-n.y(), n.x());  // t as surfaceAt's "along"
      const Eigen::Vector2f face_centre = centre + f.offset * n;
      const float a_centre = t.dot(face_centre);
      const float a0 = a_centre - f.half_extent + 0.4f, a1 = a_centre + f.half_extent - 0.4f;
      const float face_yaw = std::atan2(t.y(), t.x());
      for (int k = int(std::ceil(a0 / spacing)); k <= int(std::floor(a1 / spacing)); ++k) {
        const Eigen::Vector2f at = face_centre + (k * spacing - a_centre) * t + 0.05f * n;
        mesh_->addBox(at, face_yaw, 0.3f, 0.1f, floor0 - 0.3f, top, wall);
        const float window = k * spacing + 0.5f * spacing;  // the bay's window centre
        if (window > a1) continue;
        const Eigen::Vector2f sill = face_centre + (window - a_centre) * t + 0.06f * n;
        for (float floor = floor0; floor + 3.0f <= top + 0.01f; floor += 3.0f) {
          const float z = floor + 0.35f * 3.0f;
          if (z - floor0 < 0.8f) continue;
          mesh_->addBox(sill, face_yaw, 0.4f * spacing + 0.2f, 0.12f, z - 0.08f, z, wall);
        }
      }
    }
  }

  bool tree(const Eigen::Vector2f& p, float min_road) {
    const float height = uniform(style_.tree_height_min, style_.tree_height_max);
    const bool conifer = chance(style_.conifer_probability);
    const float crown = conifer ? uniform(1.2f, 2.2f) : uniform(1.6f, 3.2f);
    // The trunk must be clear of the road; the crown may hang over the sidewalk.
    if (!occupancy_.tryPlace(p, 0.0f, 0.8f, 0.8f, min_road, 1e9f, 1.0f)) return false;
    const float base = ground_.heightAt(p) - 0.2f;
    const std::uint32_t trunk = mesh_->addObject({Material::kTrunk, style_.trunk, base, 0.0f});
    const std::uint32_t leaves = mesh_->addObject(
        {Material::kFoliage, conifer ? style_.conifer : style_.foliage, base, 0.0f});
    const float crown_base = base + 0.2f + height * (conifer ? 0.25f : 0.45f);
    mesh_->addPrism(p, 0.18f, base, crown_base + 0.5f, 6, trunk);
    if (conifer) {
      mesh_->addCone(p, crown, crown_base, base + 0.2f + height, 10, leaves);
    } else {
      const float rz = 0.5f * (base + 0.2f + height - crown_base);
      mesh_->addCrown({p.x(), p.y(), crown_base + rz}, crown, rz, leaves);
    }
    ++stats_->trees;
    return true;
  }

  bool hedge(const Eigen::Vector2f& centre, float yaw, float length) {
    if (!occupancy_.tryPlace(centre, yaw, length, 0.8f, ground_.sidewalkEdge() + 0.2f))
      return false;
    const float base = ground_.heightAt(centre) - 0.2f;
    const std::uint32_t id = mesh_->addObject({Material::kHedge, style_.hedge, base, 0.0f});
    mesh_->addBox(centre, yaw, length, 0.8f, base, base + 0.2f + uniform(0.9f, 1.7f), id);
    ++stats_->hedges;
    return true;
  }

  bool car(const Eigen::Vector2f& centre, float yaw) {
    // Wholly in the parking strip of this street and of any street nearby.
    if (!occupancy_.tryPlace(centre, yaw, 4.4f, 1.8f, ground_.laneEdge() + 0.15f,
                             ground_.roadEdge() + 0.1f, 0.3f)) {
      return false;
    }
    const float base = ground_.heightAt(centre);
    const std::uint32_t body =
        mesh_->addObject({Material::kCarBody, pick(style_.cars), base, 0.0f});
    const std::uint32_t glass =
        mesh_->addObject({Material::kCarWindow, {0.08f, 0.1f, 0.12f}, base, 0.0f});
    mesh_->addBox(centre, yaw, 4.4f, 1.8f, base + 0.25f, base + 0.95f, body);
    const Eigen::Vector2f back = centre - 0.3f * Eigen::Vector2f(std::cos(yaw), std::sin(yaw));
    mesh_->addBox(back, yaw, 2.3f, 1.6f, base + 0.95f, base + 1.45f, glass);
    ++stats_->cars;
    return true;
  }

  // A 1 m kerb stone along the road edge, 15 cm high; only where no other road comes closer
  // (junctions stay open).
  void kerb(const Eigen::Vector2f& centre, const Eigen::Vector2f& tangent, std::uint32_t object) {
    const float inner = ground_.roadEdge(), outer = ground_.kerbEdge();
    for (float along : {-0.5f, 0.0f, 0.5f}) {
      const float d = ground_.roadDistance(centre + along * tangent);
      if (d < inner - 0.05f || d > outer + 0.05f) return;
    }
    const float base = ground_.heightAt(centre) - 0.05f;
    mesh_->addBox(centre, std::atan2(tangent.y(), tangent.x()), 1.02f, outer - inner, base,
                  base + 0.2f, object);
  }

  bool pole(const Eigen::Vector2f& p, const Eigen::Vector2f& inward) {
    if (!occupancy_.tryPlace(p, 0.0f, 0.4f, 0.4f, ground_.kerbEdge(), 1e9f, 0.3f)) return false;
    const float base = ground_.heightAt(p) - 0.1f;
    const std::uint32_t id = mesh_->addObject({Material::kPole, {0.55f, 0.56f, 0.58f}, base, 0.0f});
    const float height = uniform(6.0f, 8.5f);
    mesh_->addPrism(p, 0.09f, base, base + height, 6, id);
    const Eigen::Vector2f arm = p + 0.9f * inward;
    mesh_->addBox(arm, std::atan2(inward.y(), inward.x()), 1.8f, 0.15f, base + height - 0.2f,
                  base + height, id);
    ++stats_->poles;
    return true;
  }

 private:
  float lowestGround(const Eigen::Vector2f& c, float yaw, float l, float w) const {
    float lowest = ground_.heightAt(c);
    for (float u : {-0.5f * l, 0.5f * l})
      for (float v : {-0.5f * w, 0.5f * w})
        lowest = std::min(
            lowest, ground_.heightAt(c + Eigen::Vector2f(std::cos(yaw) * u - std::sin(yaw) * v,
                                                         std::sin(yaw) * u + std::cos(yaw) * v)));
    return lowest;
  }

  const WorldStyle& style_;
  const GroundMap& ground_;
  std::mt19937_64 rng_;
  MeshBuilder* mesh_;
  WorldStats* stats_;
  Occupancy occupancy_;
};

}  // namespace

World::World(const DrivePath& path, const WorldStyle& style, std::uint64_t layout_seed,
             const GroundMapConfig& ground)
    : style_(style), ground_(path, style, layout_seed, ground) {
  MeshBuilder mesh;
  ground_.addTerrain(&mesh);
  placeObjects(path, layout_seed, &mesh);
  stats_.triangles = mesh.triangleCount();
  scene_ = std::make_unique<RayScene>(std::move(mesh));
}

void World::placeObjects(const DrivePath& path, std::uint64_t layout_seed, MeshBuilder* mesh) {
  const std::vector<StreetPoint> street = streetPoints(path, style_.lane_width);
  if (street.size() < 2) return;
  Placer placer(style_, ground_, hashKey(layout_seed, 0x6f626a656374ULL), mesh, &stats_);
  const int n = static_cast<int>(street.size());
  const float sidewalk_edge = ground_.sidewalkEdge();

  // Kerb stones along both road edges: one object, so a LiDAR sees the step all along.
  const std::uint32_t kerb = mesh->addObject({Material::kKerb, style_.kerb, 0.0f, 0.0f});
  for (int side : {-1, 1}) {
    for (const StreetPoint& s : street) {
      placer.kerb(
          s.position + float(side) * s.left * (0.5f * (ground_.roadEdge() + ground_.kerbEdge())),
          s.tangent, kerb);
    }
  }

  // Street furniture first, closest to the road: parked cars, then poles and tree rows.
  for (int side : {-1, 1}) {
    int i = int(placer.uniform(0, 5));
    while (i < n) {
      const int stretch = int(placer.uniform(40, 100));
      const bool parking = placer.chance(style_.parked_car_probability);
      const bool tree_row = placer.chance(style_.tree_row_probability);
      const int tree_step = std::max(2, int(std::lround(style_.tree_spacing)));
      const int tree_phase = int(placer.uniform(0, float(tree_step)));
      const int trees_before = stats_.trees;
      for (int k = i; k < std::min(n, i + stretch); ++k) {
        const StreetPoint& s = street[k];
        const Eigen::Vector2f out = float(side) * s.left;
        if (parking && (k - i) % 6 == 0 && placer.chance(0.7f)) {
          const float yaw = std::atan2(s.tangent.y(), s.tangent.x());
          placer.car(s.position + out * (ground_.laneEdge() + 0.5f * style_.parking_width), yaw);
        }
        if (tree_row && (k - i) % tree_step == tree_phase) {
          placer.tree(s.position + out * (sidewalk_edge - 0.7f), ground_.kerbEdge() + 0.4f);
        }
        if (k % std::max(5, int(style_.pole_spacing)) == 0) {
          placer.pole(s.position + out * (ground_.kerbEdge() + 0.4f), -out);
        }
      }
      if (tree_row && stats_.trees - trees_before >= 4) ++stats_.tree_rows;
      i += stretch;
    }
  }

  // Buildings along both sides: ordinary stretches, runs of identical houses, open fields.
  for (int side : {-1, 1}) {
    int i = int(placer.uniform(0, 8));
    while (i < n) {
      const float stretch_type = placer.uniform(0.0f, 1.0f);
      if (stretch_type < style_.open_field_probability) {
        i += int(placer.uniform(30, 90));
        continue;
      }
      const bool identical =
          stretch_type < style_.open_field_probability + style_.identical_row_probability;
      Placer::House house = placer.drawHouse();
      const int count = identical ? int(placer.uniform(4, 10)) : 1;
      const float gap = placer.uniform(2.0f, 6.0f);
      int placed = 0;
      for (int h = 0; h < count && i < n; ++h) {
        if (!identical) house = placer.drawHouse();
        const int mid = std::min(n - 1, i + int(0.5f * house.length));
        const StreetPoint& s = street[mid];
        const Eigen::Vector2f out = float(side) * s.left;
        if (!identical && placer.chance(1.0f - style_.building_frontage)) {
          i += int(house.length + gap);
          continue;
        }
        if (placer.building(s.position + out * sidewalk_edge, s.tangent, out, house)) {
          ++placed;
          i += int(house.length + gap);
        } else {
          i += 2;
        }
      }
      if (identical && placed >= 3) ++stats_.identical_rows;
      if (!identical) i += int(placer.uniform(0, 4));
    }
  }

  // Hedges along the lot fronts and trees scattered behind, where there is room.
  for (int side : {-1, 1}) {
    for (int k = int(placer.uniform(0, 20)); k < n; k += int(placer.uniform(15, 40))) {
      if (!placer.chance(style_.hedge_probability)) continue;
      const StreetPoint& s = street[k];
      const Eigen::Vector2f out = float(side) * s.left;
      placer.hedge(s.position + out * (sidewalk_edge + 0.7f),
                   std::atan2(s.tangent.y(), s.tangent.x()), placer.uniform(5, 14));
    }
    for (int k = 0; k < n; k += 6) {
      if (!placer.chance(0.35f)) continue;
      const StreetPoint& s = street[k];
      const Eigen::Vector2f out = float(side) * s.left;
      placer.tree(s.position + out * (sidewalk_edge + placer.uniform(4.0f, 35.0f)) +
                      s.tangent * placer.uniform(-3, 3),
                  sidewalk_edge + 1.0f);
    }
  }
}

Surface World::surfaceAt(const RayHit& hit) const {
  if (!hit.hit) return {};
  const SceneObject& object = scene_->object(hit.object);
  const Eigen::Vector2f xy = hit.point.head<2>();
  if (object.terrain) {
    Surface surface;
    ground_.surfaceAt(xy, &surface.material, &surface.albedo);
    return surface;
  }
  const Eigen::Vector3f& p = hit.point;
  const float grain = valueNoise(3.0f * p.x() + p.z(), 3.0f * p.y() - p.z(), hit.object);
  switch (object.material) {
    case Material::kFacade: {
      if (std::abs(hit.normal.z()) < 0.3f && object.pattern > 0.0f) {
        const float along = -hit.normal.y() * p.x() + hit.normal.x() * p.y();
        const float up = p.z() - object.base_z;
        const float u = along / object.pattern - std::floor(along / object.pattern);
        const float v = up / 3.0f - std::floor(up / 3.0f);
        if (up > 0.8f && u > 0.3f && u < 0.7f && v > 0.35f && v < 0.8f) {
          return {Material::kWindow, Eigen::Vector3f(0.1f, 0.12f, 0.16f) * (0.8f + 0.4f * grain)};
        }
      }
      return {Material::kFacade, object.colour * (0.92f + 0.16f * grain)};
    }
    case Material::kRoof: {
      const float stripe =
          std::fmod(std::abs(p.x() + p.y()), object.pattern) < 0.5f * object.pattern ? 0.93f
                                                                                     : 1.03f;
      return {Material::kRoof, object.colour * stripe * (0.9f + 0.2f * grain)};
    }
    case Material::kFoliage:
    case Material::kHedge:
      return {object.material, object.colour * (0.7f + 0.6f * grain)};
    default:
      return {object.material, object.colour};
  }
}

}  // namespace pidloc::sim
