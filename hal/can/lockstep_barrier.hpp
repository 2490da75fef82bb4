// Lockstep over a real CAN interface: simulated time shared by the master and `arkin-arm --lockstep`.
//
// In lockstep the master steps its peer at simulated times (the `peer` of bring_up.hpp and cycle_with_peer):
// in-process, that is VirtualArm::step(t). Across a bus the step is a barrier: the master sends a barrier frame
// carrying t after its own frames; the arm, which reads frames in bus order, steps its drives to t with exactly
// the frames sent before the barrier, sends its answers, then echoes the barrier. The master takes the frames
// that arrived before the echo as the answers of that step, and nothing else, so both sides see the same frames
// at the same simulated times as in-process: the run is deterministic and equals the loopback run.
//
// The barrier and its echo are 29-bit frames: CANopen (CiA 301) uses 11-bit identifiers only, so they never
// collide with a drive's traffic. Real drives keep the wall clock and never echo: the first step then times out
// and lockstep is refused with a clear error (lost()).
#pragma once

#include <array>
#include <cstdint>

#include "hal/can/can_transport.hpp"
#include "hal/limits.hpp"

namespace arkin::hal {

inline constexpr std::uint32_t kLockstepBarrierId = 0x0A4C5001;  // master -> arm, payload: t (int64 LE, ns)
inline constexpr std::uint32_t kLockstepEchoId = 0x0A4C5002;     // arm -> master, the same payload
// A filter entry that lets one 29-bit identifier through a SocketCAN CAN_RAW_FILTER (socketcan_transport.cpp).
inline constexpr std::uint32_t kFilterExtendedFlag = 0x80000000u;

CanFrame make_lockstep_frame(std::uint32_t id, std::int64_t t_ns) noexcept;
// True when `frame` is the barrier (or echo) `id`; its time in t_ns.
bool is_lockstep_frame(const CanFrame& frame, std::uint32_t id, std::int64_t& t_ns) noexcept;

// The master's side: a transport over `inner` whose step(t) is the remote peer's step.
class LockstepMasterPort final : public CanTransport {
 public:
  // step_timeout_ns: how long (wall clock) one step waits for its echo before the peer counts as lost. Lockstep has
  // no deadline: the default outlasts a loaded host's stalls (seconds in an emulated guest).
  explicit LockstepMasterPort(CanTransport& inner, std::int64_t step_timeout_ns = 20'000'000'000) noexcept
      : inner_(inner), step_timeout_ns_(step_timeout_ns) {}

  // Before anything else is sent: is a lockstep arm there? A barrier at a negative time (this port's own) is echoed
  // without a step and resets the arm's drives, re-sent every 100 ms (an arm that binds its socket late still
  // answers). False (and lost) when no echo comes within timeout_ns.
  bool probe(std::int64_t timeout_ns = 2'000'000'000) noexcept;
  // Sends the barrier for t and waits for its echo, keeping the frames before it for receive(). Once a step
  // has timed out the peer is lost: later steps return at once (the master then sees silent drives).
  void step_peer(std::int64_t t_ns) noexcept;
  [[nodiscard]] bool lost() const noexcept { return lost_; }
  [[nodiscard]] std::uint64_t steps() const noexcept { return steps_; }
  // Frames dropped because more than limits::kRxQueue answered one step (counted, never blocking).
  [[nodiscard]] std::uint64_t overflows() const noexcept { return overflows_; }

  Status send(const CanFrame& frame) noexcept override;
  Status send_batch(const CanFrame* frames, std::size_t count, std::size_t& sent) noexcept override;
  // Only the frames of completed steps: what arrives later belongs to the next step.
  bool receive(CanFrame& out) noexcept override;
  void wait_readable(std::int64_t /*timeout_ns*/) noexcept override {}
  [[nodiscard]] const TransportCounters& counters() const noexcept override { return counters_; }
  [[nodiscard]] const BusStatus& bus_status() const noexcept override { return inner_.bus_status(); }
  [[nodiscard]] int max_payload() const noexcept override { return inner_.max_payload(); }

 private:
  void sync_counters() noexcept;
  // Sends the barrier for t (re-tried on a full queue until `deadline`); false when it could not go out.
  bool send_barrier(std::int64_t t_ns, std::int64_t deadline) noexcept;
  // Waits for the echo of t until `deadline`, keeping the frames before it; true when it came.
  bool await_echo(std::int64_t t_ns, std::int64_t deadline) noexcept;

  CanTransport& inner_;
  std::int64_t step_timeout_ns_;
  std::array<CanFrame, limits::kRxQueue> pending_{};
  std::size_t head_ = 0, count_ = 0;
  bool lost_ = false;
  std::uint64_t steps_ = 0, overflows_ = 0;
  std::uint64_t delivered_ = 0, barriers_sent_ = 0, echoes_taken_ = 0;
  TransportCounters counters_;
};

// The arm's side: a transport over `inner` that hands out frames up to the next barrier only.
class LockstepArmPort final : public CanTransport {
 public:
  explicit LockstepArmPort(CanTransport& inner) noexcept : inner_(inner) {}

  // Reads what is pending up to the next barrier; true (and its time) once one is there. Step the arm to t_ns,
  // then call echo(t_ns); t_ns < 0 is a master's probe: reset the drives (a new run starts) and echo it without
  // a step.
  bool next_barrier(std::int64_t& t_ns) noexcept;
  Status echo(std::int64_t t_ns) noexcept;
  [[nodiscard]] std::uint64_t overflows() const noexcept { return overflows_; }

  Status send(const CanFrame& frame) noexcept override { return inner_.send(frame); }
  Status send_batch(const CanFrame* frames, std::size_t count, std::size_t& sent) noexcept override {
    return inner_.send_batch(frames, count, sent);
  }
  // The frames before the barrier found by next_barrier().
  bool receive(CanFrame& out) noexcept override;
  void wait_readable(std::int64_t timeout_ns) noexcept override { inner_.wait_readable(timeout_ns); }
  [[nodiscard]] const TransportCounters& counters() const noexcept override { return inner_.counters(); }
  [[nodiscard]] const BusStatus& bus_status() const noexcept override { return inner_.bus_status(); }
  [[nodiscard]] int max_payload() const noexcept override { return inner_.max_payload(); }

 private:
  CanTransport& inner_;
  std::array<CanFrame, limits::kRxQueue> before_{};  // frames before the barrier, in bus order
  std::size_t head_ = 0, count_ = 0;
  bool have_barrier_ = false;
  std::int64_t barrier_t_ = 0;
  std::uint64_t overflows_ = 0;
};

}  // namespace arkin::hal
