#pragma once
// Voxel keys for hash maps: integer voxel coordinates (each within +-2^20) packed into 63 bits, and the
// hash that hash maps taking the low bits of a hash (tsl::robin_map: a power-of-two table) need for them.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

namespace slict {

inline constexpr int64_t kVoxelCoordLimit = int64_t{1} << 20;

/// (x, y, z) with each in [-2^20, 2^20) packed as x << 42 | y << 21 | z (21 bits each, offset by 2^20).
/// Coordinates outside that range wrap into it: callers check their range first where it matters.
inline uint64_t pack_voxel(int64_t x, int64_t y, int64_t z) {
  constexpr uint64_t kMask = (uint64_t{1} << 21) - 1;
  const auto u = [](int64_t v) { return static_cast<uint64_t>(v + kVoxelCoordLimit) & kMask; };
  return (u(x) << 42) | (u(y) << 21) | u(z);
}

/// The packed key of the voxel of edge 1 / inv_size holding p.
inline uint64_t voxel_key(const Eigen::Vector3d& p, double inv_size) {
  const auto c = [inv_size](double v) { return static_cast<int64_t>(std::floor(v * inv_size)); };
  return pack_voxel(c(p.x()), c(p.y()), c(p.z()));
}

/// splitmix64's finaliser: a packed key's low bits are z alone, so they must be mixed.
struct VoxelKeyHash {
  size_t operator()(uint64_t k) const {
    k ^= k >> 30;
    k *= 0xbf58476d1ce4e5b9ull;
    k ^= k >> 27;
    k *= 0x94d049bb133111ebull;
    k ^= k >> 31;
    return static_cast<size_t>(k);
  }
};

}  // namespace slict
