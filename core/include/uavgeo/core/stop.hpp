// A request to stop long work early, checked between epochs of a mission and
// between trials of a campaign. A signal handler sets it, so it is one
// lock-free atomic: std::stop_source::request_stop may take locks to run its
// callbacks, which a handler must not do, and it cannot say *why* work stopped
// (the exit status of SPEC §10 is 128 + the signal's number).
#pragma once

#include <atomic>

namespace uavgeo {

class StopToken;

class StopSource {
 public:
  StopSource() = default;
  StopSource(const StopSource&) = delete;
  StopSource& operator=(const StopSource&) = delete;

  // The first non-zero `reason` wins (a signal number, or any positive code).
  // Async-signal-safe.
  void request_stop(int reason) noexcept {
    int expected = 0;
    reason_.compare_exchange_strong(expected, reason, std::memory_order_relaxed);
  }
  // 0 until a stop is requested.
  int reason() const noexcept { return reason_.load(std::memory_order_relaxed); }
  void reset() noexcept { reason_.store(0, std::memory_order_relaxed); }

  StopToken token() const noexcept;

 private:
  static_assert(std::atomic<int>::is_always_lock_free, "a signal handler may only touch lock-free atomics");
  std::atomic<int> reason_{0};
};

// A view of a StopSource; a default token never stops.
class StopToken {
 public:
  StopToken() = default;
  explicit StopToken(const StopSource& source) noexcept : source_(&source) {}

  bool stop_requested() const noexcept { return reason() != 0; }
  int reason() const noexcept { return source_ == nullptr ? 0 : source_->reason(); }

 private:
  const StopSource* source_ = nullptr;
};

inline StopToken StopSource::token() const noexcept { return StopToken(*this); }

}  // namespace uavgeo
