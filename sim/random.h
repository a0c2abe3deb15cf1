#pragma once
// Deterministic randomness for the simulator. Everything that must come out byte-identical for a
// seed is drawn either from a seeded std::mt19937_64 in a fixed order (world building) or from a
// counter-based hash of (seed, frame, ray) (sensor noise, so threads may run rays in any order).

#include <cstdint>
#include <random>

namespace pidloc::sim {

// SplitMix64's finaliser: a fast, well-mixed 64-bit hash.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline std::uint64_t hashKey(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0) {
  return mix64(mix64(mix64(a) ^ b) ^ c);
}

// Uniform in [0, 1) from a key.
inline double uniformFromKey(std::uint64_t key) {
  return (mix64(key) >> 11) * (1.0 / 9007199254740992.0);
}

// Standard normal from a key (Box-Muller on two derived uniforms).
inline double normalFromKey(std::uint64_t key) {
  const double u1 = uniformFromKey(key ^ 0x1234567ULL) + 1e-300;
  const double u2 = uniformFromKey(key ^ 0x89abcdefULL);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

// Smooth value noise in [0, 1] at a 2-D position (cell size 1), for textures.
inline float valueNoise(float x, float y, std::uint64_t seed) {
  const float fx = std::floor(x), fy = std::floor(y);
  const std::int64_t ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  auto corner = [&](std::int64_t dx, std::int64_t dy) {
    return float(uniformFromKey(hashKey(seed, std::uint64_t(ix + dx), std::uint64_t(iy + dy))));
  };
  float tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  const float a = corner(0, 0) + tx * (corner(1, 0) - corner(0, 0));
  const float b = corner(0, 1) + tx * (corner(1, 1) - corner(0, 1));
  return a + ty * (b - a);
}

// Three octaves of value noise, in [0, 1].
inline float fractalNoise(float x, float y, std::uint64_t seed) {
  return 0.57f * valueNoise(x, y, seed) + 0.29f * valueNoise(2.03f * x, 2.03f * y, seed + 1) +
         0.14f * valueNoise(4.1f * x, 4.1f * y, seed + 2);
}

}  // namespace pidloc::sim
