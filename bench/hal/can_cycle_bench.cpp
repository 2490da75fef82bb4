// CAN cycle work for N drives on the in-process loopback bus: run_can_cycle() = drain the TPDOs/heartbeats,
// watchdogs, the command gate, RPDO encode + send, SYNC (+ heartbeat when due). The virtual arm answers
// between cycles, outside the timed region. Reports mean (Google Benchmark) and the worst cycle seen
// (counter max_us), plus the bus load of one cycle at 1 Mbit/s and 500 kbit/s for the configured period.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <memory>
#include <vector>

#include "hal/can/loopback_bus.hpp"
#include "hal/master/bring_up.hpp"
#include "hal/master/can_cycle.hpp"
#include "hal/virtual_arm/virtual_arm.hpp"

namespace {

using namespace arkin::hal;

std::int64_t now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

void BM_CanCycle(benchmark::State& state) {
  const auto nodes = static_cast<std::size_t>(state.range(0));
  constexpr std::int64_t kPeriod = 4'000'000;
  auto bus = std::make_unique<LoopbackBus>(2);
  const CanBusConfig config = default_bus_config(1, nodes, kPeriod);
  const auto mf = master_filters(config);
  (void)bus->endpoint(0).set_filters(mf.data(), mf.size());
  VirtualArm arm(default_arm_model(1, nodes), bus->endpoint(1));
  auto ws = std::make_unique<MasterWorkspace>();
  SteppedWaiter waiter(1'000'000'000, 1'000'000, [&](std::int64_t t) { arm.step(t); });
  const BringUpResult up = bring_up(config, *ws, bus->endpoint(0), waiter);
  if (!up.ok) {
    state.SkipWithError(up.error.c_str());
    return;
  }
  std::int64_t sim = waiter.now_ns();
  JointArray request{};
  double worst_ns = 0.0;
  std::vector<double> samples;
  samples.reserve(static_cast<std::size_t>(state.max_iterations));
  std::int64_t k = 0;
  for (auto _ : state) {
    sim += kPeriod;
    for (std::size_t j = 0; j < nodes; ++j) request[j] = 0.5 * std::sin(0.004 * static_cast<double>(k) + j);
    const std::int64_t t0 = now_ns();
    const CycleResult r = run_can_cycle(config, *ws, bus->endpoint(0), request, sim, sim);
    const std::int64_t t1 = now_ns();
    benchmark::DoNotOptimize(r);
    const double dt = static_cast<double>(t1 - t0);
    worst_ns = dt > worst_ns ? dt : worst_ns;
    samples.push_back(dt);
    state.SetIterationTime(dt * 1e-9);
    arm.step(sim);  // untimed: the drives' side
    ++k;
  }
  if (ws->safe_stop != SafeStopReason::kNone || ws->counters.tpdo_late != 0) {
    state.SkipWithError("the stream stopped or lost TPDOs during the benchmark");
  }
  const double bits = cycle_bits_on_wire(nodes);
  std::sort(samples.begin(), samples.end());
  auto pct = [&](double p) { return samples[static_cast<std::size_t>(p * static_cast<double>(samples.size() - 1))]; };
  state.counters["p50_us"] = pct(0.5) * 1e-3;
  state.counters["p99_us"] = pct(0.99) * 1e-3;
  state.counters["p999_us"] = pct(0.999) * 1e-3;
  state.counters["max_us"] = worst_ns * 1e-3;
  state.counters["frames_per_cycle"] = static_cast<double>(ws->counters.frames_sent + ws->counters.frames_received) /
                                       static_cast<double>(ws->counters.cycles);
  state.counters["bits_per_cycle"] = bits;
  state.counters["load_1M_pct_4ms"] = 100.0 * bits / (1e6 * 0.004);
  state.counters["load_500k_pct_4ms"] = 100.0 * bits / (5e5 * 0.004);
  state.counters["load_1M_pct_1ms"] = 100.0 * bits / (1e6 * 0.001);
}

BENCHMARK(BM_CanCycle)->Arg(6)->Arg(8)->UseManualTime()->Iterations(20000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
