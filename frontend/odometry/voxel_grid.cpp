#include "pidloc/frontend/odometry/voxel_grid.h"

namespace pidloc::odometry {

void VoxelIndex::clear() {
  slots_.clear();
  mask_ = 0;
  size_ = 0;
}

void VoxelIndex::reserve(std::size_t count) {
  // At most half full: linear probing degrades quickly above that.
  std::size_t capacity = 16;
  while (capacity < 2 * count) capacity *= 2;
  if (capacity > slots_.size()) rehash(capacity);
}

std::int32_t VoxelIndex::findOrInsert(const Voxel& voxel, std::int32_t value) {
  if (2 * (size_ + 1) > slots_.size()) rehash(slots_.empty() ? 16 : 2 * slots_.size());
  for (std::size_t slot = hash(voxel) & mask_;; slot = (slot + 1) & mask_) {
    Entry& entry = slots_[slot];
    if (entry.value == kAbsent) {
      entry.voxel = voxel;
      entry.value = value;
      ++size_;
      return value;
    }
    if (entry.voxel == voxel) return entry.value;
  }
}

void VoxelIndex::rehash(std::size_t capacity) {
  std::vector<Entry> old;
  old.swap(slots_);
  slots_.assign(capacity, Entry{});
  mask_ = capacity - 1;
  size_ = 0;
  for (const Entry& entry : old) {
    if (entry.value != kAbsent) findOrInsert(entry.voxel, entry.value);
  }
}

}  // namespace pidloc::odometry
