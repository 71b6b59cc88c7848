#include "slict/loop/points_cache.hpp"

#include <string>

namespace slict::loop {

PointsCache::PointsCache(PointsCache&& o) noexcept = default;
PointsCache& PointsCache::operator=(PointsCache&& o) noexcept = default;

void PointsCache::bound(PointsLoader loader, size_t max_in_memory) {
  std::lock_guard<std::mutex> lock(*mutex_);
  loader_ = std::move(loader);
  max_ = loader_ ? max_in_memory : 0;
  recent_.clear();
  recent_at_.clear();
  if (max_ == 0) return;
  for (size_t i = points_.size(); i-- > 0;) {  // the newest are the most recently used
    if (points_[i]) use(i);
  }
}

void PointsCache::use(size_t index) const {
  if (max_ == 0) return;
  if (const auto it = recent_at_.find(index); it != recent_at_.end()) recent_.erase(it->second);
  recent_.push_front(index);
  recent_at_[index] = recent_.begin();
  while (recent_.size() > max_) {
    points_[recent_.back()].reset();
    recent_at_.erase(recent_.back());
    recent_.pop_back();
  }
}

void PointsCache::add(uint64_t key, Points points) {
  std::lock_guard<std::mutex> lock(*mutex_);
  keys_.push_back(key);
  points_.push_back(std::make_shared<const Points>(std::move(points)));
  use(points_.size() - 1);
}

Result<std::vector<std::shared_ptr<const Points>>> PointsCache::get(std::span<const size_t> indices) const {
  std::lock_guard<std::mutex> lock(*mutex_);
  std::vector<std::shared_ptr<const Points>> out(indices.size());
  std::vector<size_t> missing;  // positions in `indices`
  std::vector<uint64_t> keys;
  for (size_t k = 0; k < indices.size(); ++k) {
    if (indices[k] >= points_.size()) {
      return make_error(ErrorCode::kInvalidArgument, "point set " + std::to_string(indices[k]) + " of " +
                                                         std::to_string(points_.size()));
    }
    out[k] = points_[indices[k]];
    if (!out[k]) {
      missing.push_back(k);
      keys.push_back(keys_[indices[k]]);
    }
  }
  if (!missing.empty()) {
    if (!loader_) return make_error(ErrorCode::kNotFound, "point sets were dropped and there is no loader");
    SLICT_ASSIGN_OR_RETURN(std::vector<Points> loaded, loader_(keys));
    if (loaded.size() != keys.size()) {
      return make_error(ErrorCode::kFailed, "the loader gave " + std::to_string(loaded.size()) + " clouds for " +
                                                std::to_string(keys.size()) + " keyframes");
    }
    for (size_t m = 0; m < missing.size(); ++m) {
      out[missing[m]] = std::make_shared<const Points>(voxel_downsample(loaded[m], voxel_size_));
      points_[indices[missing[m]]] = out[missing[m]];
    }
    reloaded_ += missing.size();
  }
  // Held by `out` until the caller is done, whatever the bound drops meanwhile.
  for (const size_t i : indices) use(i);
  return out;
}

Result<std::shared_ptr<const Points>> PointsCache::get(size_t index) const {
  SLICT_ASSIGN_OR_RETURN(auto one, get(std::span<const size_t>(&index, 1)));
  return std::move(one.front());
}

size_t PointsCache::in_memory() const {
  std::lock_guard<std::mutex> lock(*mutex_);
  size_t n = 0;
  for (const auto& p : points_) {
    if (p) ++n;
  }
  return n;
}

uint64_t PointsCache::reloaded() const {
  std::lock_guard<std::mutex> lock(*mutex_);
  return reloaded_;
}

}  // namespace slict::loop
