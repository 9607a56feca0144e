#include "server/geometry_cache.h"

#include <algorithm>

namespace shellsmooth::server {

std::shared_ptr<const PreparedGeometry> GeometryCache::Find(const std::string& hash) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = index_.find(hash);
  if (it == index_.end()) {
    ++stats_.misses;
    return nullptr;
  }
  ++stats_.hits;
  lru_.splice(lru_.begin(), lru_, it->second);
  return it->second->geometry;
}

bool GeometryCache::Contains(const std::string& hash) const {
  std::lock_guard<std::mutex> lock(mu_);
  return index_.contains(hash);
}

void GeometryCache::Insert(const std::string& hash,
                           std::shared_ptr<const PreparedGeometry> geometry, int64_t bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  if (auto it = index_.find(hash); it != index_.end()) {
    stats_.bytes -= it->second->bytes;
    lru_.erase(it->second);
    index_.erase(it);
  }
  if (bytes > max_bytes_) return;
  lru_.push_front(Entry{hash, std::move(geometry), bytes});
  index_[hash] = lru_.begin();
  stats_.bytes += bytes;
  ++stats_.insertions;
  while (stats_.bytes > max_bytes_ && !lru_.empty()) {
    stats_.bytes -= lru_.back().bytes;
    index_.erase(lru_.back().hash);
    lru_.pop_back();
    ++stats_.evictions;
  }
}

GeometryCacheStats GeometryCache::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  GeometryCacheStats s = stats_;
  s.entries = static_cast<int64_t>(lru_.size());
  return s;
}

int64_t EstimateGeometryBytes(const PreparedGeometry& geometry, int64_t content_bytes) {
  // Per facet point: tag, xyz, uv on its faces, index leaves (~96 bytes); per facet: corner
  // indices, 3D and uv tree nodes (~128 bytes).
  int64_t facets = 0;
  for (const BrepFace& face : geometry.brep.faces) facets += static_cast<int64_t>(face.facets.size());
  const int64_t structural =
      96 * static_cast<int64_t>(geometry.brep.points.size()) + 128 * facets;
  return std::max(content_bytes, structural);
}

}  // namespace shellsmooth::server
