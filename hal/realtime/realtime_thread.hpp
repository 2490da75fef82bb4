// Realtime setup of the calling thread (SCHED_FIFO, mlockall, CPU affinity) where the OS permits, with
// one clear message otherwise, and a periodic timer on absolute CLOCK_MONOTONIC deadlines
// (clock_nanosleep(TIMER_ABSTIME): no drift, a late wake-up does not shift the following ones).
#pragma once

#include <cstdint>
#include <string>

namespace arkin::hal {

struct RealtimeRequest {
  int priority = 90;        // SCHED_FIFO priority (1..99); 0 = leave the scheduler alone
  int cpu = -1;             // pin to this CPU; -1 = no pinning
  bool lock_memory = true;  // mlockall(MCL_CURRENT | MCL_FUTURE): no page faults in the loop
};

struct RealtimeResult {
  bool fifo = false;
  bool memory_locked = false;
  bool pinned = false;
  std::string message;  // one line: what was granted and what was not (and why)
};

// Start-up, on the thread that will run the loop.
RealtimeResult make_thread_realtime(const RealtimeRequest& request);

std::int64_t monotonic_now_ns() noexcept;
std::int64_t realtime_now_ns() noexcept;

class PeriodicTimer {
 public:
  explicit PeriodicTimer(std::int64_t period_ns) noexcept : period_ns_(period_ns) {}
  // The first wait() returns at first_wake_ns.
  void start(std::int64_t first_wake_ns) noexcept { next_ns_ = first_wake_ns; }
  // Sleeps until the next deadline; returns the time it woke (monotonic ns). When a deadline was missed by
  // more than a period, the missed ones are skipped (counted in overruns()), never run back to back.
  std::int64_t wait() noexcept;
  [[nodiscard]] std::uint64_t overruns() const noexcept { return overruns_; }
  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] std::int64_t deadline_ns() const noexcept { return next_ns_; }

 private:
  std::int64_t period_ns_;
  std::int64_t next_ns_ = 0;
  std::uint64_t overruns_ = 0;
};

}  // namespace arkin::hal
