// A streaming session (what `arkin can-stream` runs): bring the drives up, then stream joint targets at the
// SYNC period through the gate from a realtime thread (absolute clock_nanosleep wake-ups), and report.
//
// With `simulated_time` the whole session runs in the calling thread on simulated time, stepping the peer
// (the in-process virtual arm) after every cycle: deterministic, for tests on the loopback bus.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "hal/can/can_transport.hpp"
#include "hal/master/bring_up.hpp"
#include "hal/master/can_cycle.hpp"
#include "hal/realtime/realtime_thread.hpp"
#include "hal/stream/target_csv.hpp"

namespace arkin::hal {

struct StreamOptions {
  std::int64_t hold_cycles = 0;            // no trajectory: hold the present position this many cycles
  std::int64_t settle_cycles = 100;        // after the trajectory: keep its last target this many cycles
  std::int64_t lead_in_max_cycles = 5000;  // move (gated) to the trajectory's first row before its clock starts
  std::int64_t stop_cycles = 25;           // after a safe stop: quick-stop cycles sent before giving up
  bool simulated_time = false;
  // Set (e.g. by a SIGINT/SIGTERM handler) to end the stream: quick stop, then the safe end. May be null.
  const std::atomic<bool>* stop_requested = nullptr;
  RealtimeRequest realtime;
  // Called on the cycle thread right before the first cycle / after the last (e.g. heap guard arm/read).
  std::function<void()> on_freeze;
  std::function<void()> on_unfreeze;
};

struct StreamReport {
  bool brought_up = false;
  BringUpResult bring_up;
  std::string realtime_message;
  std::uint64_t cycles = 0;
  std::uint64_t tpdo_lost = 0;  // never arrived (after the final drain)
  MasterCounters master;
  TransportCounters transport;
  BusStatus bus;
  std::int64_t period_min_ns = 0, period_max_ns = 0;
  double period_mean_ns = 0.0;
  std::uint64_t timer_overruns = 0;
  std::int64_t cycle_work_max_ns = 0;
  double final_tracking_error_rad = 0.0;  // max over joints |last target sent - measured|
  std::size_t joints = 0;
  JointArray final_targets{}, final_positions{};
  SafeStopReason safe_stop = SafeStopReason::kNone;
  int safe_stop_node = 0;
  std::uint16_t safe_stop_code = 0;
  std::uint64_t gate_clamped = 0, gate_non_finite = 0;
  std::uint32_t bits_per_cycle = 0;
  ShutDownResult shut_down;  // the safe end after the last cycle

  // A stop the operator asked for is a normal end; any other safe stop is not.
  [[nodiscard]] bool ok() const {
    return brought_up && (safe_stop == SafeStopReason::kNone || safe_stop == SafeStopReason::kOperatorStop);
  }
};

// One SYNC period with an in-process peer (the loopback virtual arm, stepped by the master's thread): the
// peer first runs up to `now_ns` (a real drive keeps its own time, and its heartbeats come, while the master is
// late), then the master's cycle, then the peer answers the SYNC.
CycleResult cycle_with_peer(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus,
                            const JointArray& request, std::int64_t request_stamp_ns, std::int64_t now_ns,
                            const std::function<void(std::int64_t)>& peer) noexcept;

// `trajectory` may be null (hold). `peer`: stepped after each cycle and during bring-up (loopback); empty
// on SocketCAN.
StreamReport run_stream(const CanBusConfig& config, CanTransport& bus, const TargetTrajectory* trajectory,
                        const StreamOptions& options, const std::function<void(std::int64_t)>& peer);

// Human-readable multi-line report and a one-object JSON (for tests and telemetry).
std::string format_report(const StreamReport& report);
std::string report_json(const StreamReport& report);

}  // namespace arkin::hal
