#include "server/call_watchdog.h"

#include "grpc/grpc.h"

namespace shellsmooth::server {

CallWatchdog::CallWatchdog() : thread_([this] { Loop(); }) {}

CallWatchdog::~CallWatchdog() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

CallWatchdog::Timer::Timer(CallWatchdog* watchdog, grpc::ServerContextBase* context,
                           absl::Duration timeout, std::string message)
    : watchdog_(timeout > absl::ZeroDuration() && timeout != absl::InfiniteDuration()
                    ? watchdog
                    : nullptr) {
  if (watchdog_ != nullptr) id_ = watchdog_->Arm(context, absl::Now() + timeout, std::move(message));
}

CallWatchdog::Timer::~Timer() {
  if (watchdog_ != nullptr) watchdog_->Disarm(id_);
}

bool CallWatchdog::Timer::fired() const { return watchdog_ != nullptr && watchdog_->Fired(id_); }

int64_t CallWatchdog::Arm(grpc::ServerContextBase* context, absl::Time deadline,
                          std::string message) {
  std::lock_guard<std::mutex> lock(mu_);
  const int64_t id = next_id_++;
  timers_.emplace(std::make_pair(deadline, id), Armed{context, std::move(message)});
  deadlines_[id] = deadline;
  cv_.notify_all();
  return id;
}

bool CallWatchdog::Disarm(int64_t id) {
  std::lock_guard<std::mutex> lock(mu_);
  auto d = deadlines_.find(id);
  if (d != deadlines_.end()) {
    timers_.erase(std::make_pair(d->second, id));
    deadlines_.erase(d);
  }
  auto f = fired_.find(id);
  if (f == fired_.end()) return false;
  fired_.erase(f);
  return true;
}

bool CallWatchdog::Fired(int64_t id) const {
  std::lock_guard<std::mutex> lock(mu_);
  return fired_.count(id) > 0;
}

int64_t CallWatchdog::fired_count() const {
  std::lock_guard<std::mutex> lock(mu_);
  return fired_count_;
}

void CallWatchdog::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stopping_) {
    if (timers_.empty()) {
      cv_.wait(lock);
      continue;
    }
    auto first = timers_.begin();
    const absl::Time now = absl::Now();
    if (first->first.first > now) {
      cv_.wait_for(lock, absl::ToChronoNanoseconds(first->first.first - now));
      continue;
    }
    // Cancelled under the lock: the handler cannot disarm (and return, destroying the context)
    // until this is done.
    const int64_t id = first->first.second;
    grpc_call_cancel_with_status(first->second.context->c_call(), GRPC_STATUS_DEADLINE_EXCEEDED,
                                 first->second.message.c_str(), nullptr);
    fired_[id] = true;
    ++fired_count_;
    deadlines_.erase(id);
    timers_.erase(first);
  }
}

}  // namespace shellsmooth::server
