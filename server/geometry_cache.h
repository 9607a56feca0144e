// LRU cache of initialised geometries (PreparedGeometry: indexes + parametrisations) keyed by
// the hex SHA-256 of the geometry content, bounded by a byte budget. Entries are immutable and
// shared: a job holding an entry keeps it alive even after eviction. Thread-safe.
#pragma once

#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>

#include "absl/container/flat_hash_map.h"
#include "core/geometry/prepared_geometry.h"

namespace shellsmooth::server {

struct GeometryCacheStats {
  int64_t hits = 0;
  int64_t misses = 0;
  int64_t insertions = 0;
  int64_t evictions = 0;
  int64_t entries = 0;
  int64_t bytes = 0;
};

class GeometryCache {
 public:
  // `max_bytes` <= 0 disables caching (every lookup misses, nothing is kept).
  explicit GeometryCache(int64_t max_bytes) : max_bytes_(max_bytes) {}

  // The entry for `hash` (marked most recently used) or null; counts a hit or a miss.
  std::shared_ptr<const PreparedGeometry> Find(const std::string& hash);
  // True when `hash` is held (no statistics, no LRU update).
  bool Contains(const std::string& hash) const;
  // Inserts (or replaces) an entry costing `bytes`; evicts least recently used entries until
  // the budget holds. An entry larger than the whole budget is not kept.
  void Insert(const std::string& hash, std::shared_ptr<const PreparedGeometry> geometry,
              int64_t bytes);
  GeometryCacheStats stats() const;

 private:
  struct Entry {
    std::string hash;
    std::shared_ptr<const PreparedGeometry> geometry;
    int64_t bytes = 0;
  };
  const int64_t max_bytes_;
  mutable std::mutex mu_;
  std::list<Entry> lru_;  // front = most recently used
  absl::flat_hash_map<std::string, std::list<Entry>::iterator> index_;
  GeometryCacheStats stats_;
};

// Estimated memory of an initialised geometry, bytes: the facet points, facets, per-point uv
// and the index nodes grow linearly with the B-rep size; `content_bytes` (the uploaded file
// size) is a proxy of the same order, so the estimate is max(content_bytes, structural count).
int64_t EstimateGeometryBytes(const PreparedGeometry& geometry, int64_t content_bytes);

}  // namespace shellsmooth::server
