#include "hal/realtime/realtime_thread.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "base/clock.hpp"

namespace arkin::hal {

RealtimeResult make_thread_realtime(const RealtimeRequest& request) {
  RealtimeResult r;
  std::string denied;
  bool permission = false;  // a refusal for lack of privilege (EPERM), not a wrong request
#if defined(ARKIN_SANITIZER)
  // Sanitizers reserve terabytes of shadow memory: locking it all would exhaust the machine.
  const bool lock_memory = false;
  if (request.lock_memory) denied += " mlockall (skipped in sanitizer builds)";
#else
  const bool lock_memory = request.lock_memory;
#endif
  if (lock_memory) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
    } else {
      permission = permission || errno == EPERM || errno == ENOMEM;
      denied += std::string(" mlockall (") + std::strerror(errno) + ")";
    }
  }
  if (request.priority > 0) {
    sched_param p{};
    p.sched_priority = request.priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    if (rc == 0) {
      r.fifo = true;
    } else {
      permission = permission || rc == EPERM;
      denied += std::string(" SCHED_FIFO ") + std::to_string(request.priority) + " (" + std::strerror(rc) + ")";
    }
  }
  if (request.cpu >= CPU_SETSIZE) {
    denied += " affinity to CPU " + std::to_string(request.cpu) + " (no such CPU)";
  } else if (request.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(request.cpu, &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (rc == 0) {
      r.pinned = true;
    } else {
      permission = permission || rc == EPERM;
      denied += " affinity to CPU " + std::to_string(request.cpu) +
                (rc == EINVAL ? " (not a CPU of this machine)" : " (" + std::string(std::strerror(rc)) + ")");
    }
  }
  if (denied.empty()) {
    r.message = "realtime: granted (SCHED_FIFO " + std::to_string(request.priority) +
                (r.memory_locked ? ", memory locked" : "") + (r.pinned ? ", pinned" : "") + ")";
  } else {
    // The capabilities are the advice only where a permission was refused (as root, an unknown CPU is not one).
    r.message = "realtime: not permitted here:" + denied + "; running best-effort" +
                (permission ? " (grant CAP_SYS_NICE/CAP_IPC_LOCK or run as root for realtime)" : "");
  }
  return r;
}

CpuWakeupLatencyHold::CpuWakeupLatencyHold(std::int32_t max_us) {
  const int fd = ::open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    message_ = std::string("CPU wake-up latency: not held (/dev/cpu_dma_latency: ") + std::strerror(errno) + ")";
    return;
  }
  if (::write(fd, &max_us, sizeof max_us) != static_cast<ssize_t>(sizeof max_us)) {
    message_ = std::string("CPU wake-up latency: not held (write: ") + std::strerror(errno) + ")";
    ::close(fd);
    return;
  }
  fd_ = fd;
  message_ = "CPU wake-up latency: held at " + std::to_string(max_us) + " us";
}

CpuWakeupLatencyHold::~CpuWakeupLatencyHold() {
  if (fd_ >= 0) ::close(fd_);  // closing ends the request
}

std::int64_t monotonic_now_ns() noexcept {
  return arkin::monotonic_ns();
}

std::int64_t realtime_now_ns() noexcept {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

std::int64_t PeriodicTimer::wait() noexcept {
  timespec ts{static_cast<time_t>(next_ns_ / 1'000'000'000), static_cast<long>(next_ns_ % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
  const std::int64_t woke = monotonic_now_ns();
  next_ns_ += period_ns_;
  if (woke > next_ns_) {  // more than a whole period late: skip, do not burst
    const std::int64_t missed = (woke - next_ns_) / period_ns_ + 1;
    overruns_ += static_cast<std::uint64_t>(missed);
    next_ns_ += missed * period_ns_;
  }
  return woke;
}

}  // namespace arkin::hal
