// The server's one memory budget (--memory-budget, docs/api.md "Memory and admission"): every
// byte the server holds on behalf of a call or a job is reserved here before it is allocated —
// upload bytes in flight, the peak of decoding, queued and running jobs (estimated from the
// decoded model), retained results (capped by --max-retained-bytes) and the geometry cache
// (capped by --geometry-cache-bytes). A reservation that does not fit is refused with
// RESOURCE_EXHAUSTED naming the budget: TooLargeError when it could not fit even on an idle
// server (or exceeds the tenant's share of it), ServerBusyError when it only has to wait.
// Thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include "absl/strings/string_view.h"

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace shellsmooth::server {

enum class MemoryUse { kUpload, kDecode, kJob, kResult, kCache };
inline constexpr int kMemoryUses = 5;
// "uploads", "decoding", "jobs", "results", "geometry cache".
absl::string_view MemoryUseName(MemoryUse use);

struct MemoryLimits {
  int64_t total = int64_t{1} << 30;    // --memory-budget (what reservations may add up to)
  int64_t results = int64_t{1} << 28;  // --max-retained-bytes: cap of kResult
  int64_t cache = int64_t{1} << 28;    // --geometry-cache-bytes: cap of kCache
  // Fraction of the total and of each cap that one tenant may hold (1: no per-tenant limit).
  double tenant_share = 1.0;
  // The --memory-budget `total` was drawn from (it keeps gRPC's share and headroom for the
  // process out), for messages; 0: `total`.
  int64_t configured_total = 0;
};

class MemoryBudget {
 public:
  // Bytes held for one purpose; released when destroyed. Move-only.
  class Reservation {
   public:
    Reservation() = default;
    Reservation(Reservation&& other) noexcept;
    Reservation& operator=(Reservation&& other) noexcept;
    Reservation(const Reservation&) = delete;
    Reservation& operator=(const Reservation&) = delete;
    ~Reservation() { Release(); }

    // Grows or shrinks to `bytes`; growing may fail like Reserve (the reservation is then
    // unchanged). `what` names the purpose in the message ("this upload", "job jobs/...").
    absl::Status Resize(int64_t bytes, absl::string_view what);
    // Grows by `delta` bytes (Resize(bytes() + delta)).
    absl::Status Grow(int64_t delta, absl::string_view what) { return Resize(bytes_ + delta, what); }
    void Release();
    // Moves the bytes to another use (decoding → jobs) without releasing them; the target's cap
    // does not apply (only kJob / kDecode / kUpload are converted).
    void Convert(MemoryUse use);
    int64_t bytes() const { return bytes_; }
    MemoryUse use() const { return use_; }
    bool active() const { return budget_ != nullptr; }

   private:
    friend class MemoryBudget;
    Reservation(MemoryBudget* budget, MemoryUse use, std::string tenant)
        : budget_(budget), use_(use), tenant_(std::move(tenant)) {}
    MemoryBudget* budget_ = nullptr;
    MemoryUse use_ = MemoryUse::kUpload;
    std::string tenant_;
    int64_t bytes_ = 0;
  };

  explicit MemoryBudget(const MemoryLimits& limits) : limits_(limits) {}

  // Reserves `bytes` for `use` on behalf of `tenant`. Errors: TooLargeError when `bytes`
  // exceeds what the use may ever hold (the total, the results / cache cap, or the tenant's
  // share of it), ServerBusyError when it would fit on an idle server; the message names the
  // flag, the sizes and what is in use.
  absl::StatusOr<Reservation> Reserve(MemoryUse use, const std::string& tenant, int64_t bytes,
                                      absl::string_view what);
  // An empty reservation to Grow later (uploads grow chunk by chunk).
  Reservation Empty(MemoryUse use, const std::string& tenant) {
    return Reservation(this, use, tenant);
  }

  // Called (outside the lock) when a reservation of `use` for `tenant` lacks `bytes`: frees
  // what it can (the geometry cache evicts) and returns the bytes released.
  using Reclaimer = std::function<int64_t(MemoryUse use, const std::string& tenant, int64_t bytes)>;
  void SetReclaimer(Reclaimer reclaimer);

  // Largest reservation `use` may ever hold for one tenant (TooLarge above it).
  int64_t Capacity(MemoryUse use, bool multi_tenant_share) const;
  int64_t used() const;
  int64_t used(MemoryUse use) const;
  int64_t tenant_used(const std::string& tenant) const;
  const MemoryLimits& limits() const { return limits_; }
  // Marks the budget as shared by several tenants (tenant_share applies).
  void SetMultiTenant(bool multi) {
    std::lock_guard<std::mutex> lock(mu_);
    multi_tenant_ = multi;
  }
  // "uploads 1.2 MiB, decoding 0 B, ..." for messages.
  std::string Summary() const;

 private:
  // Growth of a reservation by `delta` > 0; the status on failure.
  absl::Status Take(MemoryUse use, const std::string& tenant, int64_t delta, int64_t new_size,
                    absl::string_view what);
  void Give(MemoryUse use, const std::string& tenant, int64_t delta);
  void Move(MemoryUse from, MemoryUse to, const std::string& tenant, int64_t bytes);
  std::string SummaryLocked() const;
  std::string CapDescriptionLocked(MemoryUse use) const;
  int64_t CapLocked(MemoryUse use) const;

  const MemoryLimits limits_;
  mutable std::mutex mu_;
  bool multi_tenant_ = false;
  int64_t used_ = 0;
  int64_t by_use_[kMemoryUses] = {0, 0, 0, 0, 0};
  // Per tenant: [use] bytes and the total.
  struct TenantUse {
    int64_t total = 0;
    int64_t by_use[kMemoryUses] = {0, 0, 0, 0, 0};
  };
  std::map<std::string, TenantUse> tenants_;
  Reclaimer reclaimer_;
};

}  // namespace shellsmooth::server
