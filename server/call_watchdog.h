// Server-side deadlines on single reads and writes of a streaming call (docs/api.md "Limits and
// deadlines"): a handler arms a timer before a blocking Read or Write and disarms it after; if it
// fires first, the call is cancelled with the given status (DEADLINE_EXCEEDED and a message
// naming the flag), which the client receives, and the blocked Read / Write returns false. One
// thread serves every armed timer. Thread-safe.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "absl/time/time.h"
#include "grpcpp/server_context.h"

namespace shellsmooth::server {

class CallWatchdog {
 public:
  CallWatchdog();
  ~CallWatchdog();
  CallWatchdog(const CallWatchdog&) = delete;
  CallWatchdog& operator=(const CallWatchdog&) = delete;

  // Disarms on destruction; fired() says whether the timer cancelled the call.
  class Timer {
   public:
    Timer(CallWatchdog* watchdog, grpc::ServerContextBase* context, absl::Duration timeout,
          std::string message);
    ~Timer();
    Timer(const Timer&) = delete;
    Timer& operator=(const Timer&) = delete;
    bool fired() const;

   private:
    CallWatchdog* watchdog_;
    int64_t id_ = 0;
  };

  // Number of timers that cancelled their call (statistics, tests).
  int64_t fired_count() const;

 private:
  struct Armed {
    grpc::ServerContextBase* context;
    std::string message;
  };
  int64_t Arm(grpc::ServerContextBase* context, absl::Time deadline, std::string message);
  // True when the timer fired.
  bool Disarm(int64_t id);
  bool Fired(int64_t id) const;
  void Loop();

  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;
  int64_t next_id_ = 1;
  std::map<std::pair<absl::Time, int64_t>, Armed> timers_;
  std::map<int64_t, absl::Time> deadlines_;
  std::map<int64_t, bool> fired_;  // timers that fired and are not yet disarmed
  int64_t fired_count_ = 0;
  std::thread thread_;
};

}  // namespace shellsmooth::server
