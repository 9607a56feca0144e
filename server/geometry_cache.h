// LRU cache of initialised geometries (PreparedGeometry: indexes + parametrisations) keyed by
// tenant and the geometry's key (server/upload.h GeometryKey: the hex SHA-256 of a faceted
// geometry's content; of a CAD model's content hash and facet deflection, so the same bytes
// tessellated with another deflection are another entry): a tenant finds only the geometries it
// uploaded. Every entry is reserved in the server's memory budget (MemoryUse::kCache, capped by
// --geometry-cache-bytes); a reservation lives as long as anyone holds the entry, so a job that
// keeps an evicted geometry keeps it counted. Eviction is fair between tenants: an insertion
// evicts the inserting tenant's own least recently used entries first, and another tenant's
// only while that tenant holds more than its fair share (the cap divided by the tenants holding
// entries). Thread-safe.
#pragma once

#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "absl/container/flat_hash_map.h"
#include "core/geometry/prepared_geometry.h"
#include "server/memory_budget.h"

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
  // `budget` must outlive the cache; its kCache cap bounds the cache (0 disables caching).
  explicit GeometryCache(MemoryBudget* budget) : budget_(budget) {}

  // The entry for (tenant, hash) (marked most recently used) or null; counts a hit or a miss.
  std::shared_ptr<const PreparedGeometry> Find(const std::string& tenant, const std::string& hash);
  bool Contains(const std::string& tenant, const std::string& hash) const;
  // Inserts (or replaces) an entry costing `bytes`, evicting as above until the budget holds
  // it; an entry that cannot be held is not kept (the caller keeps its geometry either way).
  void Insert(const std::string& tenant, const std::string& hash,
              std::shared_ptr<const PreparedGeometry> geometry, int64_t bytes);
  // Under memory pressure (the budget's reclaimer): evicts entries no job holds, `tenant`'s
  // first, then those of tenants above their fair share, until `bytes` are freed; returns the
  // bytes freed.
  int64_t Reclaim(const std::string& tenant, int64_t bytes);
  GeometryCacheStats stats() const;
  // Bytes of `tenant`'s entries.
  int64_t tenant_bytes(const std::string& tenant) const;

 private:
  struct Entry {
    std::string tenant;
    std::string hash;
    std::shared_ptr<const PreparedGeometry> geometry;  // aliases the holder of the reservation
    int64_t bytes = 0;
  };
  using Key = std::pair<std::string, std::string>;  // (tenant, hash)
  // Evicts the least recently used entry of `tenant` ("" and any_tenant: of any tenant above
  // its fair share); false when there is none. `idle_only`: only entries no job holds.
  bool EvictOneLocked(const std::string& tenant, bool others_over_share, bool idle_only,
                      int64_t* freed);
  void EraseLocked(std::list<Entry>::iterator it);

  MemoryBudget* const budget_;
  mutable std::mutex mu_;
  std::list<Entry> lru_;  // front = most recently used
  std::map<Key, std::list<Entry>::iterator> index_;
  std::map<std::string, int64_t> tenant_bytes_;
  GeometryCacheStats stats_;
};

}  // namespace shellsmooth::server
