#pragma once
// The deadline of the request a thread works for: set by the service around a call's work
// (service.cpp) and kept by the stores that may wait on something outside the daemon (a pool's
// database, pg_store.h), whose calls then end by it. Nested deadlines keep the earlier.
#include <algorithm>
#include <chrono>
#include <optional>

namespace metachron::server {

class CallDeadline {
 public:
  using Clock = std::chrono::steady_clock;
  explicit CallDeadline(Clock::time_point deadline) : previous_(current_) {
    current_ = previous_ ? std::min(*previous_, deadline) : deadline;
  }
  ~CallDeadline() { current_ = previous_; }
  CallDeadline(const CallDeadline&) = delete;
  CallDeadline& operator=(const CallDeadline&) = delete;

  // This thread's deadline; nullopt outside a request (the store's own patience applies).
  static std::optional<Clock::time_point> current() { return current_; }

 private:
  std::optional<Clock::time_point> previous_;
  static inline thread_local std::optional<Clock::time_point> current_;
};

}  // namespace metachron::server
