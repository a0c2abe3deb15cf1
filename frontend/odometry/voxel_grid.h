#pragma once
// Integer voxel coordinates and a flat open-addressing table from voxel to index. The table is
// the hot path of both downsampling (one insert per input point) and correspondence search
// (27 look-ups per source point per ICP iteration); std::unordered_map's node per entry costs a
// cache miss per probe, linear probing in one array mostly does not.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

namespace pidloc::odometry {

using Voxel = Eigen::Vector3i;

inline Voxel voxelOf(const Eigen::Vector3d& point, double inverse_voxel_size) {
  return Voxel(static_cast<int>(std::floor(point.x() * inverse_voxel_size)),
               static_cast<int>(std::floor(point.y() * inverse_voxel_size)),
               static_cast<int>(std::floor(point.z() * inverse_voxel_size)));
}

// Maps voxels to non-negative int32 values. No erase: callers that drop voxels rebuild the table
// (VoxelHashMap does it once per frame, which costs less than tombstones on every probe).
class VoxelIndex {
 public:
  static constexpr std::int32_t kAbsent = -1;

  void clear();
  // Prepares for `count` entries without rehashing.
  void reserve(std::size_t count);
  std::size_t size() const { return size_; }

  std::int32_t find(const Voxel& voxel) const {
    if (slots_.empty()) return kAbsent;
    for (std::size_t slot = hash(voxel) & mask_;; slot = (slot + 1) & mask_) {
      const Entry& entry = slots_[slot];
      if (entry.value == kAbsent) return kAbsent;
      if (entry.voxel == voxel) return entry.value;
    }
  }

  // The value stored for `voxel`; when there is none, stores `value` and returns it.
  std::int32_t findOrInsert(const Voxel& voxel, std::int32_t value);

 private:
  struct Entry {
    Voxel voxel;
    std::int32_t value = kAbsent;
  };
  // The spatial hash of Teschner et al. 2003, as KISS-ICP uses: large primes, xor.
  static std::size_t hash(const Voxel& v) {
    return static_cast<std::size_t>(static_cast<std::uint32_t>(v.x()) * 73856093u ^
                                    static_cast<std::uint32_t>(v.y()) * 19349669u ^
                                    static_cast<std::uint32_t>(v.z()) * 83492791u);
  }
  void rehash(std::size_t capacity);

  std::vector<Entry> slots_;
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
};

}  // namespace pidloc::odometry
