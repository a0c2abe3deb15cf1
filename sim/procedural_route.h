#pragma once
// A drive for when no real trajectory is at hand: straight stretches, turns at junctions, stops,
// at urban speeds, written as KITTI camera-0 poses (x right, y down, z forward) at 10 Hz.

#include <cstddef>
#include <cstdint>

#include "pidloc/io/trajectory.h"

namespace pidloc::sim {

Trajectory proceduralRoute(std::size_t frames, std::uint64_t seed);

}  // namespace pidloc::sim
