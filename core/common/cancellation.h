// Cooperative cancellation, passed into long-running core calls (never global).
#pragma once

#include <atomic>

namespace shellsmooth {

// A flag that another thread (a gRPC handler, a signal thread, a deadline timer) sets and the
// core polls between units of work. Cheap to poll. Thread-safe.
class CancellationToken {
 public:
  void Cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool IsCancelled() const { return cancelled_.load(std::memory_order_relaxed); }

 private:
  std::atomic<bool> cancelled_{false};
};

// True when `token` is non-null and cancelled: lets core functions take an optional token.
inline bool IsCancelled(const CancellationToken* token) {
  return token != nullptr && token->IsCancelled();
}

}  // namespace shellsmooth
