#include "server/geometry_cache.h"

#include <algorithm>

namespace shellsmooth::server {

std::shared_ptr<const PreparedGeometry> GeometryCache::Find(const std::string& tenant,
                                                            const std::string& hash) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = index_.find(Key(tenant, hash));
  if (it == index_.end()) {
    ++stats_.misses;
    return nullptr;
  }
  ++stats_.hits;
  lru_.splice(lru_.begin(), lru_, it->second);
  return it->second->geometry;
}

bool GeometryCache::Contains(const std::string& tenant, const std::string& hash) const {
  std::lock_guard<std::mutex> lock(mu_);
  return index_.count(Key(tenant, hash)) > 0;
}

void GeometryCache::EraseLocked(std::list<Entry>::iterator it) {
  stats_.bytes -= it->bytes;
  auto t = tenant_bytes_.find(it->tenant);
  if (t != tenant_bytes_.end() && (t->second -= it->bytes) <= 0) tenant_bytes_.erase(t);
  index_.erase(Key(it->tenant, it->hash));
  lru_.erase(it);
}

bool GeometryCache::EvictOneLocked(const std::string& tenant, bool others_over_share,
                                   bool idle_only, int64_t* freed) {
  const int64_t cap = budget_->limits().cache;
  // The tenants holding entries, the requesting one included.
  const int64_t holders = static_cast<int64_t>(tenant_bytes_.size()) +
                          (tenant_bytes_.count(tenant) > 0 ? 0 : 1);
  const int64_t fair_share = cap / holders;
  for (auto it = std::prev(lru_.end(), lru_.empty() ? 0 : 1); !lru_.empty(); --it) {
    const bool mine = it->tenant == tenant;
    const bool over_share = tenant_bytes_[it->tenant] > fair_share;
    const bool idle = it->geometry.use_count() == 1;
    if ((mine || (others_over_share && over_share)) && (!idle_only || idle)) {
      if (freed != nullptr && idle) *freed += it->bytes;
      EraseLocked(it);
      ++stats_.evictions;
      return true;
    }
    if (it == lru_.begin()) break;
  }
  return false;
}

void GeometryCache::Insert(const std::string& tenant, const std::string& hash,
                           std::shared_ptr<const PreparedGeometry> geometry, int64_t bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  if (auto it = index_.find(Key(tenant, hash)); it != index_.end()) EraseLocked(it->second);
  if (bytes > budget_->limits().cache) return;
  // Make room in the cache's cap: the tenant's own entries first, then tenants over their share.
  for (;;) {
    absl::StatusOr<MemoryBudget::Reservation> reserved =
        budget_->Reserve(MemoryUse::kCache, tenant, bytes, "a geometry cache entry");
    if (reserved.ok()) {
      // The entry's pointer shares ownership with its reservation: the bytes stay booked until
      // the last holder (the cache or a job) lets go.
      struct Holder {
        std::shared_ptr<const PreparedGeometry> geometry;
        MemoryBudget::Reservation reservation;
      };
      auto holder = std::make_shared<Holder>(Holder{std::move(geometry), std::move(*reserved)});
      std::shared_ptr<const PreparedGeometry> aliased(holder, holder->geometry.get());
      lru_.push_front(Entry{tenant, hash, std::move(aliased), bytes});
      index_[Key(tenant, hash)] = lru_.begin();
      tenant_bytes_[tenant] += bytes;
      stats_.bytes += bytes;
      ++stats_.insertions;
      return;
    }
    if (!EvictOneLocked(tenant, /*others_over_share=*/true, /*idle_only=*/false, nullptr)) return;
  }
}

int64_t GeometryCache::Reclaim(const std::string& tenant, int64_t bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  int64_t freed = 0;
  while (freed < bytes) {
    if (!EvictOneLocked(tenant, /*others_over_share=*/true, /*idle_only=*/true, &freed)) break;
  }
  return freed;
}

GeometryCacheStats GeometryCache::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  GeometryCacheStats s = stats_;
  s.entries = static_cast<int64_t>(lru_.size());
  return s;
}

int64_t GeometryCache::tenant_bytes(const std::string& tenant) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = tenant_bytes_.find(tenant);
  return it == tenant_bytes_.end() ? 0 : it->second;
}

}  // namespace shellsmooth::server
