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

// Keeps the CPUs out of idle states slower to leave than `max_us` while it lives (Linux PM QoS:
// /dev/cpu_dma_latency, as cyclictest does for its own measurement). An idle CPU that halts wakes late and,
// in a VM, lets the host hand the core to someone else and cool our caches; the cost is the power an idle
// core would save. Needs root (or write access to the device); otherwise message() says so and nothing
// changes. The request ends when the object is destroyed.
class CpuWakeupLatencyHold {
 public:
  explicit CpuWakeupLatencyHold(std::int32_t max_us);
  ~CpuWakeupLatencyHold();
  CpuWakeupLatencyHold(const CpuWakeupLatencyHold&) = delete;
  CpuWakeupLatencyHold& operator=(const CpuWakeupLatencyHold&) = delete;
  [[nodiscard]] bool held() const noexcept { return fd_ >= 0; }
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

 private:
  int fd_ = -1;
  std::string message_;
};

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
