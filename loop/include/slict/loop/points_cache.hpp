#pragma once
// Keyframe point sets (body frame, downsampled by a voxel size) held in memory up to a bound; the others are
// made again on demand from their keyframe's cloud, which a loader reads back (the loop server's keyframe
// store). The downsampling is deterministic, so a point set made again equals the one dropped, and so does every
// registration done with it. Without a loader (the default) every point set stays in memory.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <span>
#include <unordered_map>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/loop/cloud_ops.hpp"

namespace slict::loop {

/// The body-frame points of keyframes by fleet key (loop_closer.hpp fleet_key()), as they were first given, in
/// the order of `keys`: one call per batch.
using PointsLoader = std::function<Result<std::vector<Points>>(std::span<const uint64_t> keys)>;

class PointsCache {
 public:
  explicit PointsCache(double voxel_size) : voxel_size_(voxel_size) {}
  double voxel_size() const { return voxel_size_; }
  PointsCache(PointsCache&& o) noexcept;
  PointsCache& operator=(PointsCache&& o) noexcept;

  /// From now on at most `max_in_memory` point sets stay in memory (0: all), the others are dropped and made
  /// again from `loader`. Drops what is over the bound now.
  void bound(PointsLoader loader, size_t max_in_memory);
  /// Entry size() for keyframe `key`: its points already downsampled by the voxel size (in memory, the most
  /// recently used).
  void add(uint64_t key, Points points);
  /// The point sets of `indices`, the dropped ones made again from one loader call. Thread-safe.
  Result<std::vector<std::shared_ptr<const Points>>> get(std::span<const size_t> indices) const;
  Result<std::shared_ptr<const Points>> get(size_t index) const;

  size_t size() const { return keys_.size(); }
  size_t in_memory() const;
  uint64_t reloaded() const;  // point sets made again from the loader

 private:
  void use(size_t index) const;  // as the most recently used; drops the least recently used over the bound
  double voxel_size_;
  std::vector<uint64_t> keys_;
  mutable std::vector<std::shared_ptr<const Points>> points_;  // null: dropped
  PointsLoader loader_;
  size_t max_ = 0;
  mutable std::list<size_t> recent_;  // indices in memory, most recently used first (only with a bound)
  mutable std::unordered_map<size_t, std::list<size_t>::iterator> recent_at_;
  mutable uint64_t reloaded_ = 0;
  mutable std::unique_ptr<std::mutex> mutex_ = std::make_unique<std::mutex>();
};

}  // namespace slict::loop
