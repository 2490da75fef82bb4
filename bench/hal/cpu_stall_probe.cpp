// How long this machine takes a running thread's CPU away. A thread pinned to one CPU at SCHED_FIFO spins on
// CLOCK_MONOTONIC and counts every gap between two consecutive readings above 10 us: nothing in the guest
// preempts it (no other realtime thread there), so a gap is an interrupt, the kernel, or the hypervisor running
// another vCPU or tenant. `--busy-cpu N` keeps another CPU busy meanwhile (a plain spinning thread), the way the
// loop's capture, sink and CAN threads do. The spinner runs in 100 ms windows with 20 ms pauses so the kernel's
// realtime throttling (95 % of each second) never stops it. cyclictest measures how late a sleeping thread
// wakes; this measures what a running one loses.
//
//   cpu_stall_probe [--seconds S] [--cpu C] [--busy-cpu N] [--priority P]
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <thread>

namespace {

std::int64_t now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 20.0;
  int cpu = 1, busy_cpu = -1, priority = 80;
  bool usage = (argc - 1) % 2 != 0;  // every option takes a value
  for (int i = 1; i + 1 < argc && !usage; i += 2) {
    if (std::strcmp(argv[i], "--seconds") == 0) {
      seconds = std::atof(argv[i + 1]);
    } else if (std::strcmp(argv[i], "--cpu") == 0) {
      cpu = std::atoi(argv[i + 1]);
    } else if (std::strcmp(argv[i], "--busy-cpu") == 0) {
      busy_cpu = std::atoi(argv[i + 1]);
    } else if (std::strcmp(argv[i], "--priority") == 0) {
      priority = std::atoi(argv[i + 1]);
    } else {
      usage = true;
    }
  }
  if (usage) {
    std::fprintf(stderr, "usage: cpu_stall_probe [--seconds S] [--cpu C] [--busy-cpu N] [--priority P]\n");
    return 2;
  }
  std::atomic<bool> done{false};
  std::thread busy;
  if (busy_cpu >= 0) {
    busy = std::thread([&] {
      if (!pin(busy_cpu)) std::fprintf(stderr, "cpu_stall_probe: cannot pin the busy thread to CPU %d\n", busy_cpu);
      volatile std::uint64_t sink = 0;
      while (!done.load(std::memory_order_relaxed)) sink = sink + 1;
    });
  }
  if (!pin(cpu)) std::fprintf(stderr, "cpu_stall_probe: cannot pin to CPU %d\n", cpu);
  sched_param param{};
  param.sched_priority = priority;
  const bool fifo = priority > 0 && pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;

  // From 10 us: a frame of a fraction of a millisecond (the renderer's) already feels gaps of a few tens of us.
  constexpr std::int64_t kThresholds[] = {10'000, 20'000, 50'000, 200'000, 500'000, 1'000'000, 2'000'000, 5'000'000};
  constexpr int kTiers = sizeof kThresholds / sizeof kThresholds[0];
  std::int64_t counts[kTiers] = {}, lost = 0, longest = 0, spun = 0;
  const std::int64_t end = now_ns() + static_cast<std::int64_t>(seconds * 1e9);
  while (now_ns() < end) {
    const std::int64_t window_end = now_ns() + 100'000'000;
    std::int64_t last = now_ns();
    const std::int64_t window_start = last;
    while (last < window_end) {
      const std::int64_t t = now_ns();
      const std::int64_t gap = t - last;
      last = t;
      if (gap <= kThresholds[0]) continue;
      lost += gap;
      if (gap > longest) longest = gap;
      for (int k = 0; k < kTiers; ++k) counts[k] += gap > kThresholds[k] ? 1 : 0;
    }
    spun += last - window_start;
    timespec pause{0, 20'000'000};
    nanosleep(&pause, nullptr);
  }
  done.store(true);
  if (busy.joinable()) busy.join();
  std::printf(
      "cpu %d%s, %s, %.1f s spun: gaps > 10 us %lld (%.0f per second, mean %.1f us), > 20 us %lld, > 50 us %lld, "
      "> 200 us %lld, > 500 us %lld, > 1 ms %lld, > 2 ms %lld, > 5 ms %lld; longest %.2f ms; %.3f %% of the time "
      "lost\n",
      cpu, fifo ? " SCHED_FIFO" : " (no SCHED_FIFO)",
      busy_cpu >= 0 ? ("CPU " + std::to_string(busy_cpu) + " busy").c_str() : "other CPUs idle", spun / 1e9,
      static_cast<long long>(counts[0]), spun > 0 ? static_cast<double>(counts[0]) / (spun / 1e9) : 0.0,
      counts[0] > 0 ? static_cast<double>(lost) / static_cast<double>(counts[0]) / 1e3 : 0.0,
      static_cast<long long>(counts[1]), static_cast<long long>(counts[2]), static_cast<long long>(counts[3]),
      static_cast<long long>(counts[4]), static_cast<long long>(counts[5]), static_cast<long long>(counts[6]),
      static_cast<long long>(counts[7]), longest / 1e6,
      spun > 0 ? 100.0 * static_cast<double>(lost) / static_cast<double>(spun) : 0.0);
  return 0;
}
