#include "server/memory_budget.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "server/byte_size.h"
#include "server/status_mapping.h"

namespace shellsmooth::server {

absl::string_view MemoryUseName(MemoryUse use) {
  switch (use) {
    case MemoryUse::kUpload: return "uploads";
    case MemoryUse::kDecode: return "decoding";
    case MemoryUse::kJob: return "jobs";
    case MemoryUse::kResult: return "results";
    case MemoryUse::kCache: return "geometry cache";
  }
  return "?";
}

namespace {

// The flag that sets the budget `use` is held to.
absl::string_view LimitFlag(MemoryUse use) {
  switch (use) {
    case MemoryUse::kResult: return "--max-retained-bytes";
    case MemoryUse::kCache: return "--geometry-cache-bytes";
    default: return "--memory-budget";
  }
}

}  // namespace

MemoryBudget::Reservation::Reservation(Reservation&& other) noexcept
    : budget_(other.budget_), use_(other.use_), tenant_(std::move(other.tenant_)),
      bytes_(other.bytes_) {
  other.budget_ = nullptr;
  other.bytes_ = 0;
}

MemoryBudget::Reservation& MemoryBudget::Reservation::operator=(Reservation&& other) noexcept {
  if (this != &other) {
    Release();
    budget_ = other.budget_;
    use_ = other.use_;
    tenant_ = std::move(other.tenant_);
    bytes_ = other.bytes_;
    other.budget_ = nullptr;
    other.bytes_ = 0;
  }
  return *this;
}

absl::Status MemoryBudget::Reservation::Resize(int64_t bytes, absl::string_view what) {
  if (budget_ == nullptr) return absl::InternalError("resize of an inactive memory reservation");
  bytes = std::max<int64_t>(bytes, 0);
  if (bytes > bytes_) {
    absl::Status taken = budget_->Take(use_, tenant_, bytes - bytes_, bytes, what);
    if (!taken.ok()) return taken;
  } else if (bytes < bytes_) {
    budget_->Give(use_, tenant_, bytes_ - bytes);
  }
  bytes_ = bytes;
  return absl::OkStatus();
}

void MemoryBudget::Reservation::Convert(MemoryUse use) {
  if (budget_ != nullptr && bytes_ > 0 && use != use_) budget_->Move(use_, use, tenant_, bytes_);
  use_ = use;
}

void MemoryBudget::Reservation::Release() {
  if (budget_ != nullptr && bytes_ > 0) budget_->Give(use_, tenant_, bytes_);
  bytes_ = 0;
  budget_ = nullptr;
}

absl::StatusOr<MemoryBudget::Reservation> MemoryBudget::Reserve(MemoryUse use,
                                                               const std::string& tenant,
                                                               int64_t bytes,
                                                               absl::string_view what) {
  Reservation reservation(this, use, tenant);
  if (bytes > 0) {
    absl::Status taken = reservation.Resize(bytes, what);
    if (!taken.ok()) return taken;
  }
  return reservation;
}

void MemoryBudget::SetReclaimer(Reclaimer reclaimer) {
  std::lock_guard<std::mutex> lock(mu_);
  reclaimer_ = std::move(reclaimer);
}

int64_t MemoryBudget::CapLocked(MemoryUse use) const {
  switch (use) {
    case MemoryUse::kResult: return std::min(limits_.results, limits_.total);
    case MemoryUse::kCache: return std::min(limits_.cache, limits_.total);
    default: return limits_.total;
  }
}

int64_t MemoryBudget::Capacity(MemoryUse use, bool multi_tenant_share) const {
  std::lock_guard<std::mutex> lock(mu_);
  const int64_t cap = CapLocked(use);
  if (!multi_tenant_share) return cap;
  return static_cast<int64_t>(std::floor(static_cast<double>(cap) * limits_.tenant_share));
}

absl::Status MemoryBudget::Take(MemoryUse use, const std::string& tenant, int64_t delta,
                                int64_t new_size, absl::string_view what) {
  const int u = static_cast<int>(use);
  for (int attempt = 0; attempt < 2; ++attempt) {
    Reclaimer reclaimer;
    int64_t missing = 0;
    {
      std::lock_guard<std::mutex> lock(mu_);
      const double share = multi_tenant_ ? limits_.tenant_share : 1.0;
      const int64_t cap = CapLocked(use);
      const int64_t tenant_cap = static_cast<int64_t>(std::floor(static_cast<double>(cap) * share));
      const int64_t tenant_total_cap =
          static_cast<int64_t>(std::floor(static_cast<double>(limits_.total) * share));
      const TenantUse& mine = tenants_[tenant];
      if (new_size > tenant_cap) {
        const bool shared = tenant_cap < cap;
        const std::string of = CapDescriptionLocked(use);
        return TooLargeError(
            absl::StrCat(
                "memory budget: ", what, " needs ", FormatBytes(new_size), " of ",
                MemoryUseName(use), ", more than ", shared ? "a tenant's share of " : "",
                "the server's ", LimitFlag(use), " of ", of,
                shared ? absl::StrCat(" (", FormatBytes(tenant_cap), ", --tenant-share)") : "",
                ": too large for this server (send a smaller input, or use a server with more "
                "memory)"),
            LimitFlag(use), new_size, tenant_cap);
      }
      const bool fits_total = used_ + delta <= limits_.total;
      const bool fits_use = by_use_[u] + delta <= cap;
      const bool fits_tenant =
          mine.by_use[u] + delta <= tenant_cap && mine.total + delta <= tenant_total_cap;
      if (fits_total && fits_use && fits_tenant) {
        used_ += delta;
        by_use_[u] += delta;
        TenantUse& t = tenants_[tenant];
        t.total += delta;
        t.by_use[u] += delta;
        return absl::OkStatus();
      }
      if (attempt == 1 || !reclaimer_) {
        const std::string whose = !fits_tenant ? "this tenant's share of " : "";
        return ServerBusyError(
            absl::StrCat("memory budget momentarily exceeded: ", what, " needs ",
                         FormatBytes(delta), " more of ", MemoryUseName(use), " but ", whose,
                         "the server's ", LimitFlag(use), " (", CapDescriptionLocked(use),
                         ") is in use (",
                         SummaryLocked(), "); retry later"),
            LimitFlag(use));
      }
      reclaimer = reclaimer_;
      missing = std::max<int64_t>(
          {int64_t{0}, used_ + delta - limits_.total, by_use_[u] + delta - cap});
      if (missing == 0) missing = delta;
    }
    // The geometry cache gives back what it can (never for its own insertions: they make room
    // for themselves).
    if (use == MemoryUse::kCache || reclaimer(use, tenant, missing) <= 0) {
      std::lock_guard<std::mutex> lock(mu_);
      return ServerBusyError(
          absl::StrCat("memory budget momentarily exceeded: ", what, " needs ",
                       FormatBytes(delta), " more of ", MemoryUseName(use),
                       " but the server's ", LimitFlag(use), " (", CapDescriptionLocked(use),
                       ") is in use (", SummaryLocked(), "); retry later"),
          LimitFlag(use));
    }
  }
  return absl::InternalError("unreachable");
}

void MemoryBudget::Give(MemoryUse use, const std::string& tenant, int64_t delta) {
  std::lock_guard<std::mutex> lock(mu_);
  const int u = static_cast<int>(use);
  used_ -= delta;
  by_use_[u] -= delta;
  auto it = tenants_.find(tenant);
  if (it == tenants_.end()) return;
  it->second.total -= delta;
  it->second.by_use[u] -= delta;
  if (it->second.total == 0) tenants_.erase(it);
}

void MemoryBudget::Move(MemoryUse from, MemoryUse to, const std::string& tenant, int64_t bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  by_use_[static_cast<int>(from)] -= bytes;
  by_use_[static_cast<int>(to)] += bytes;
  TenantUse& t = tenants_[tenant];
  t.by_use[static_cast<int>(from)] -= bytes;
  t.by_use[static_cast<int>(to)] += bytes;
}

int64_t MemoryBudget::used() const {
  std::lock_guard<std::mutex> lock(mu_);
  return used_;
}

int64_t MemoryBudget::used(MemoryUse use) const {
  std::lock_guard<std::mutex> lock(mu_);
  return by_use_[static_cast<int>(use)];
}

int64_t MemoryBudget::tenant_used(const std::string& tenant) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = tenants_.find(tenant);
  return it == tenants_.end() ? 0 : it->second.total;
}

std::string MemoryBudget::CapDescriptionLocked(MemoryUse use) const {
  const int64_t cap = CapLocked(use);
  const bool working = use != MemoryUse::kResult && use != MemoryUse::kCache;
  if (working && limits_.configured_total > limits_.total) {
    return absl::StrCat(FormatBytes(limits_.configured_total), " (", FormatBytes(cap),
                        " of it for uploads, decoding, jobs, results and the cache)");
  }
  return FormatBytes(cap);
}

std::string MemoryBudget::Summary() const {
  std::lock_guard<std::mutex> lock(mu_);
  return SummaryLocked();
}

std::string MemoryBudget::SummaryLocked() const {
  std::string out = absl::StrCat(FormatBytes(used_), " of ", FormatBytes(limits_.total), ":");
  for (int u = 0; u < kMemoryUses; ++u) {
    absl::StrAppend(&out, u == 0 ? " " : ", ", MemoryUseName(static_cast<MemoryUse>(u)), " ",
                    FormatBytes(by_use_[u]));
  }
  return out;
}

}  // namespace shellsmooth::server
