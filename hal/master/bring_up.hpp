// Start-up of the bus, before the first cycle (may allocate; every failure names the node and object), timed
// as CiA 301/402 drives need it: every wait is a poll against a deadline, and the master heartbeat runs from
// the first NMT command on.
//   NMT reset communication -> every node found (its boot-up message, or an SDO read of 0x1000 for drives
//   that send none) -> identity (0x1000, 0x1018) -> heartbeat producer (0x1017) and consumer of the master
//   (0x1016) -> PDO mappings read and compared, written only where they differ (RPDO1 = 0x6040 + 0x607A,
//   TPDO1 = 0x6041 + 0x6064, synchronous; a fixed mapping that matches is accepted) -> 0x60C2 interpolation
//   period -> 0x6502 has CSP -> 0x6060 = 8, polled in 0x6061 -> NMT start -> CiA 402: fault reset if needed,
//   0x607A = 0x6064, shutdown 0x06 -> switch on 0x07 -> enable operation 0x0F, each step written once and its
//   statusword polled until the drive got there -> gate initialised at the positions.
// Optional objects (0x1016, 0x1017, 0x1018:02, 0x60C2, 0x6502) are skipped when the drive's EDS lacks them or
// it aborts with 0x06020000 / 0x06090011; a warning says what that costs.
//
// A bring-up that fails part-way ends safely: shut_down() for every drive it had started or commanded.
// Recovery after a safe stop (heartbeat lost, EMCY, bus-off) is this same sequence: run bring_up() again.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hal/can/can_transport.hpp"
#include "hal/master/can_cycle.hpp"

namespace arkin::hal {

// How start-up code waits for replies: real time on a socket, or simulated time with the in-process arm
// stepped while "waiting".
class StartupWaiter {
 public:
  virtual ~StartupWaiter() = default;
  virtual std::int64_t now_ns() = 0;
  // Returns after at most max_ns, earlier when frames may be pending.
  virtual void wait(std::int64_t max_ns) = 0;
};

// Real time (CLOCK_MONOTONIC) on a transport that can block (SocketCAN).
class TransportWaiter final : public StartupWaiter {
 public:
  explicit TransportWaiter(CanTransport& bus) : bus_(bus) {}
  std::int64_t now_ns() override;
  void wait(std::int64_t max_ns) override { bus_.wait_readable(max_ns); }

 private:
  CanTransport& bus_;
};

// Simulated time: each wait advances the clock by `step_ns` and calls `peer` (e.g. VirtualArm::step).
class SteppedWaiter final : public StartupWaiter {
 public:
  SteppedWaiter(std::int64_t start_ns, std::int64_t step_ns, std::function<void(std::int64_t)> peer)
      : now_(start_ns), step_(step_ns), peer_(std::move(peer)) {}
  std::int64_t now_ns() override { return now_; }
  void wait(std::int64_t /*max_ns*/) override {
    now_ += step_;
    if (peer_) peer_(now_);
  }

 private:
  std::int64_t now_;
  std::int64_t step_;
  std::function<void(std::int64_t)> peer_;
};

// Real time, with an in-process peer (the loopback virtual arm) stepped while waiting.
class PeerStepWaiter final : public StartupWaiter {
 public:
  explicit PeerStepWaiter(std::function<void(std::int64_t)> peer) : peer_(std::move(peer)) {}
  std::int64_t now_ns() override;
  void wait(std::int64_t max_ns) override;

 private:
  std::function<void(std::int64_t)> peer_;
};

// How start-up and the safe end wait: simulated time from `simulated_now_ns` (>= 0) stepping `peer`, real time
// stepping it, or real time on the socket (`peer` empty).
std::unique_ptr<StartupWaiter> make_startup_waiter(std::int64_t simulated_now_ns,
                                                   const std::function<void(std::int64_t)>& peer, CanTransport& bus);

struct ShutDownResult {
  bool ok = true;
  std::vector<std::string> log;
};

struct NodeBringUpTime {
  int node = 0;
  std::int64_t configure_ns = 0;  // identity, heartbeats, PDO mapping, mode (before NMT start)
  std::int64_t enable_ns = 0;     // the CiA 402 sequence to operation enabled
};

struct BringUpResult {
  bool ok = false;
  std::string error;                    // what failed, naming the node and the object
  std::vector<std::string> log;         // one line per step (for --verbose and the tests)
  std::vector<std::string> warnings;    // what the bus lacks and what that costs (also in log)
  std::vector<NodeBringUpTime> timing;  // per node, in bus order
  ShutDownResult shut_down;             // after a failure: the safe end
};

BringUpResult bring_up(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, StartupWaiter& waiter);

// The safe end of a session, after the last cycle or a failed bring-up: every drive the master started or
// commanded is brought out of operation enabled (controlword 0x0006 shutdown; 0x0000 disable voltage from
// quick stop active), its consumer of the master heartbeat is switched off (0x1016:01 = 0, so the master's
// silence afterwards raises no EMCY 0x8130) and it is put in NMT pre-operational. The master heartbeat keeps
// going until then. Each wait is bounded (transition_timeout, sdo_timeout). Returns one line per drive;
// `ok` is false when a drive could not be confirmed out of operation enabled.
ShutDownResult shut_down(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, StartupWaiter& waiter);

// After the last cycle: the TPDOs still on their way (a starved drive may be many SYNCs behind), with the master
// heartbeat going, until none is missing, 2 s passed, or 200 ms brought none (those are lost, not late).
void await_late_tpdos(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, StartupWaiter& waiter);

// Receives and routes frames (master_handle_frame), sending the master heartbeat when due, until `done`
// returns true (true) or `timeout_ns` passed (false). Start-up and shutdown only.
bool pump_until(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, StartupWaiter& waiter,
                std::int64_t timeout_ns, const std::function<bool()>& done);

// Expedited SDO client used by bring_up (start-up only). Frames that are not the awaited reply are routed
// through master_handle_frame so heartbeats and EMCY are not lost meanwhile, and the master heartbeat
// goes on while it waits.
class SdoClient {
 public:
  SdoClient(const CanBusConfig& config, MasterWorkspace& ws, CanTransport& bus, StartupWaiter& waiter)
      : config_(config), ws_(ws), bus_(bus), waiter_(waiter) {}
  // Empty string on success; else "node 3: SDO write 0x1600:01 = 0x60400010: aborted 0x06040041 (...)".
  std::string download(int node, canopen::SdoAddress at, std::uint32_t value, int size);
  std::string upload(int node, canopen::SdoAddress at, std::uint32_t& value);
  std::uint32_t last_abort() const { return last_abort_; }
  // The last transfer was refused because the object or sub-index does not exist.
  bool last_was_absent() const {
    return last_abort_ == canopen::kAbortNoObject || last_abort_ == canopen::kAbortNoSubIndex;
  }

 private:
  std::string transfer(int node, const CanFrame& request, canopen::SdoAddress at, bool upload, std::uint32_t& value,
                       const std::string& what);
  const CanBusConfig& config_;
  MasterWorkspace& ws_;
  CanTransport& bus_;
  StartupWaiter& waiter_;
  std::uint32_t last_abort_ = 0;
};

// Sends an NMT command (node 0 = all). Start-up and shutdown.
Status send_nmt(CanTransport& bus, canopen::NmtCommand command, int node) noexcept;

}  // namespace arkin::hal
