// The loop's CAN side: one CANopen bus of CiA 402 drives (one per joint), brought up at start-up and then
// driven one SYNC period at a time by cycle(). The frame loop hands joint targets over through a triple
// buffer; the cycle interpolates from where it was to the newest target over one frame period (the
// frames come at 30-60 Hz, the SYNC at 250 Hz), passes the result through the command gate and streams it
// (hal/master/can_cycle.hpp). It hands a snapshot of the bus back for the overlays.
//
// Threads: every method but the hand-over buffers runs on one thread — the CAN cycle thread in real
// time, or the frame thread in lockstep (simulated time). cycle() never allocates, never blocks.
// Units: rad, ns (CLOCK_MONOTONIC, or simulated).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "base/latency_histogram.hpp"
#include "base/triple_buffer.hpp"
#include "hal/can/can_transport.hpp"
#include "hal/master/bring_up.hpp"
#include "hal/master/bus_config.hpp"
#include "hal/master/can_cycle.hpp"
#include "hal/master/drive_file.hpp"

namespace arkin::hal {
class LockstepMasterPort;
class LoopbackBus;
class VirtualArm;
}  // namespace arkin::hal

namespace arkin::loop {

// Frame loop -> CAN: the newest joint targets.
struct JointTargets {
  hal::JointArray q{};         // rad, model DOF order
  std::int64_t stamp_ns = 0;   // capture time of the frame they answer
  std::uint64_t sequence = 0;  // frame sequence; 0 = nothing yet
  bool valid = false;          // false: hold where the arm is
};

struct CanNodeView {
  int id = 0;
  std::uint8_t drive_state = 0;  // cia402::DriveState
  bool heartbeat_lost = false;
  bool position_valid = false;
};

// CAN -> frame loop: what the bus looks like.
struct CanSnapshot {
  std::size_t nodes = 0;
  std::array<CanNodeView, hal::limits::kMaxNodes> node{};
  hal::JointArray measured{};   // rad, from the drives' TPDOs
  hal::JointArray commanded{};  // rad, last gated target sent
  bool measured_valid = false;
  bool streaming = false;
  hal::SafeStopReason safe_stop = hal::SafeStopReason::kNone;
  std::uint32_t gate_flags = 0;
  std::uint64_t cycles = 0;
  std::int64_t stamp_ns = 0;
};

struct CanLinkConfig {
  std::string interface = "loopback";     // "loopback": an in-process virtual arm; else a SocketCAN interface
  std::optional<hal::DriveSetup> drives;  // the arm's own drives; absent: the demo arm's on node_ids
  std::vector<int> node_ids;              // one per joint (without `drives`)
  hal::CanBusConfig timing;               // without `drives`: the bus timing (the scene's [can] keys)
  std::int64_t period_ns = 4'000'000;
  std::vector<hal::JointLimits> joint_limits;  // per joint; the gate uses these within the drives' envelope
  std::int64_t frame_period_ns = 16'666'667;   // expected target rate (interpolation span)
  // Simulated time on a SocketCAN interface: the peer is `arkin-arm --lockstep`, stepped by barrier frames
  // (hal/can/lockstep_barrier.hpp). On loopback the in-process arm is stepped directly either way.
  bool lockstep = false;
};

class CanLink {
 public:
  // Start-up: builds the bus configuration and opens the transport (and the in-process arm on loopback).
  // Null with `error` set when the configuration or the interface is unusable.
  static std::unique_ptr<CanLink> open(const CanLinkConfig& config, std::string& error);
  ~CanLink();
  CanLink(const CanLink&) = delete;
  CanLink& operator=(const CanLink&) = delete;

  // Start-up: NMT + CiA 402 bring-up. `simulated_start_ns` >= 0: on simulated time (loopback, or a bus opened
  // with `lockstep`),
  // returning the simulated time it ended at in `end_ns`; < 0: real time. False with `error` set.
  bool bring_up(std::int64_t simulated_start_ns, std::int64_t& end_ns, std::string& error);

  // One SYNC period at `now_ns`. `stop_requested`: quick-stop (gate decelerates, controlword quick stop).
  void cycle(std::int64_t now_ns, bool stop_requested) noexcept;
  // Lockstep: cycles at every period boundary up to `now_ns` (simulated time).
  void advance_to(std::int64_t now_ns, bool stop_requested) noexcept;
  // Handles what is still on the bus (the last SYNC's answers) without sending: before the final report.
  void drain(std::int64_t now_ns) noexcept;
  // True once a stop was requested and every joint is at rest (or the stop ran out of cycles).
  [[nodiscard]] bool stopped() const noexcept { return stopped_; }
  // The safe end, after the last cycle (start-up-like code: allocates): every drive disabled, its heartbeat
  // consumer off, NMT pre-operational (hal::shut_down). `simulated_now_ns` >= 0: on simulated time.
  hal::ShutDownResult shut_down(std::int64_t simulated_now_ns);
  // Bring-up's warnings and per-node times, for the run's log.
  [[nodiscard]] const hal::BringUpResult& bring_up_result() const noexcept { return bring_up_result_; }

  TripleBuffer<JointTargets>& targets() noexcept { return targets_; }
  TripleBuffer<CanSnapshot>& snapshots() noexcept { return snapshots_; }

  [[nodiscard]] const hal::CanBusConfig& bus_config() const noexcept { return bus_config_; }
  [[nodiscard]] const hal::MasterWorkspace& master() const noexcept { return *master_; }
  [[nodiscard]] const hal::CanTransport& transport() const noexcept { return *bus_; }
  [[nodiscard]] const StageCounter& cycle_work() const noexcept { return cycle_work_; }
  [[nodiscard]] bool loopback() const noexcept { return arm_ != nullptr; }
  [[nodiscard]] std::int64_t period_ns() const noexcept { return bus_config_.gate.period_ns; }
  [[nodiscard]] std::int64_t next_cycle_ns() const noexcept { return next_cycle_ns_; }

 private:
  CanLink() = default;
  void interpolate(std::int64_t now_ns) noexcept;
  void publish_snapshot(std::int64_t now_ns) noexcept;

  CanLinkConfig config_;
  hal::CanBusConfig bus_config_;
  std::unique_ptr<hal::MasterWorkspace> master_;
  std::unique_ptr<hal::LoopbackBus> loopback_;
  std::unique_ptr<hal::CanTransport> socket_;
  std::unique_ptr<hal::LockstepMasterPort> lockstep_port_;  // over socket_ in lockstep
  std::unique_ptr<hal::VirtualArm> arm_;
  hal::CanTransport* bus_ = nullptr;
  std::function<void(std::int64_t)> peer_;  // steps the in-process or lockstep arm; empty on SocketCAN in real time
  hal::BringUpResult bring_up_result_;

  TripleBuffer<JointTargets> targets_;
  TripleBuffer<CanSnapshot> snapshots_;

  // Interpolation from `from_` (at from_ns_) to the newest target over one frame period.
  hal::JointArray from_{}, to_{}, request_{};
  std::int64_t from_ns_ = 0, span_ns_ = 1, last_target_stamp_ns_ = 0, request_stamp_ns_ = 0;
  bool have_target_ = false;

  std::int64_t next_cycle_ns_ = 0;
  int stop_cycles_ = 0;
  bool stopped_ = false;
  StageCounter cycle_work_{"can_cycle", 0, {}, 0};
};

}  // namespace arkin::loop
