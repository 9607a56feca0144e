// Wall-clock time of a piece of work on the steady clock, in seconds.
#pragma once

#include <chrono>

namespace shellsmooth {

using SteadyClock = std::chrono::steady_clock;

// Seconds from `start` to now.
inline double SecondsSince(SteadyClock::time_point start) {
  return std::chrono::duration<double>(SteadyClock::now() - start).count();
}

// Seconds from `a` to `b`.
inline double SecondsBetween(SteadyClock::time_point a, SteadyClock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Starts on construction; Seconds() is the time since then.
class Stopwatch {
 public:
  Stopwatch() : start_(SteadyClock::now()) {}
  double Seconds() const { return SecondsSince(start_); }
  SteadyClock::time_point start() const { return start_; }

 private:
  SteadyClock::time_point start_;
};

}  // namespace shellsmooth
