#include "firmware_like/loop/can_link.hpp"

#include <algorithm>
#include <cmath>

#include "base/clock.hpp"
#include "hal/can/lockstep_barrier.hpp"
#include "hal/can/loopback_bus.hpp"
#include "hal/can/socketcan_transport.hpp"
#include "hal/cia402/drive_state.hpp"
#include "hal/master/bring_up.hpp"
#include "hal/stream/stream_session.hpp"
#include "hal/virtual_arm/arm_model.hpp"
#include "hal/virtual_arm/bus_arm.hpp"
#include "hal/virtual_arm/virtual_arm.hpp"

namespace arkin::loop {

namespace {

// A stop runs at most this many SYNC periods (2 s at 4 ms) before the link reports stopped anyway.
constexpr int kMaxStopCycles = 500;

}  // namespace

CanLink::~CanLink() = default;

std::unique_ptr<CanLink> CanLink::open(const CanLinkConfig& config, std::string& error) {
  if (!config.drives && (config.node_ids.empty() || config.node_ids.size() > hal::limits::kMaxNodes)) {
    error = "can.nodes: expected 1.." + std::to_string(hal::limits::kMaxNodes) + " node ids, got " +
            std::to_string(config.node_ids.size());
    return nullptr;
  }
  if (!config.drives && config.joint_limits.size() != config.node_ids.size()) {
    error = "can.nodes: " + std::to_string(config.node_ids.size()) + " nodes for " +
            std::to_string(config.joint_limits.size()) + " joints (one node per joint)";
    return nullptr;
  }
  if (!config.drives && hal::needs_drive_file(config.interface)) {
    error = "can.interface \"" + config.interface +
            "\" is a real bus: give the arm's drives ([[can.drive]] or drives = \"FILE\", docs/CAN.md)";
    return nullptr;
  }
  std::unique_ptr<CanLink> link(new CanLink());
  link->config_ = config;
  hal::DriveSetup setup = config.drives ? *config.drives : hal::demo_drive_setup(config.node_ids, config.period_ns);
  if (!config.drives) hal::copy_bus_timing(config.timing, setup.bus);
  setup.bus.gate.period_ns = config.period_ns;
  // The model's limits within the drives' (the file's, or the demo arm's envelope).
  if (std::string e = hal::finish_drive_setup(setup, &config.joint_limits); !e.empty()) {
    error = e;
    return nullptr;
  }
  hal::CanBusConfig& bus = link->bus_config_;
  bus = setup.bus;
  // A target is stale after three frame periods without a new one (at least the gate's default 50 ms), so
  // a 15 fps camera does not make the arm hold between frames; stopping waits four times as long.
  bus.gate.stale_hold_ns = std::max(bus.gate.stale_hold_ns, 3 * config.frame_period_ns);
  bus.gate.stale_stop_ns = std::max(bus.gate.stale_stop_ns, 4 * bus.gate.stale_hold_ns);
  if (std::string e = hal::validate(bus); !e.empty()) {
    error = "can: " + e;
    return nullptr;
  }
  link->master_ = std::make_unique<hal::MasterWorkspace>();
  const auto filters = hal::master_filters(bus);
  if (config.interface == "loopback") {
    link->loopback_ = std::make_unique<hal::LoopbackBus>(2);
    (void)link->loopback_->endpoint(0).set_filters(filters.data(), filters.size());
    hal::ArmModel arm =
        config.drives ? hal::arm_model_for(bus) : hal::default_arm_model(bus.drives[0].node_id, bus.nodes);
    for (std::size_t j = 0; j < bus.nodes; ++j) arm.node_ids[j] = bus.drives[j].node_id;
    link->arm_ = std::make_unique<hal::VirtualArm>(arm, link->loopback_->endpoint(1));
    link->bus_ = &link->loopback_->endpoint(0);
    hal::VirtualArm* stepped = link->arm_.get();
    link->peer_ = [stepped](std::int64_t t) { stepped->step(t); };
  } else {
    hal::SocketCanOptions options;
    options.interface_name = config.interface;
    options.filters = filters;
    if (config.lockstep && !options.filters.push_back({hal::kLockstepEchoId | hal::kFilterExtendedFlag, 0x1FFFFFFF})) {
      error = "can: no room for the lockstep echo in the receive filters";
      return nullptr;
    }
    options.receive_buffer_bytes = 1 << 20;
    std::unique_ptr<hal::SocketCanTransport> socket = hal::SocketCanTransport::open(options, error);
    if (!socket) {
      return nullptr;
    }
    link->socket_ = std::move(socket);
    link->bus_ = link->socket_.get();
    if (config.lockstep) {
      link->lockstep_port_ = std::make_unique<hal::LockstepMasterPort>(*link->socket_);
      link->bus_ = link->lockstep_port_.get();
      hal::LockstepMasterPort* port = link->lockstep_port_.get();
      link->peer_ = [port](std::int64_t t) { port->step_peer(t); };
    }
  }
  return link;
}

bool CanLink::bring_up(std::int64_t simulated_start_ns, std::int64_t& end_ns, std::string& error) {
  if (simulated_start_ns >= 0 && !peer_) {
    error =
        "lockstep (simulated time) needs a peer on simulated time: can.interface = \"loopback\", or a bus "
        "opened for lockstep";
    return false;
  }
  // Nothing goes to the drives before a lockstep arm has answered the probe.
  if (lockstep_port_ && !lockstep_port_->probe()) {
    error = "lockstep on " + config_.interface +
            ": no lockstep echo within 2 s. Lockstep on a bus runs on simulated time and needs `arkin-arm "
            "--lockstep` on it; real drives keep the wall clock (run without --lockstep)";
    return false;
  }
  const std::unique_ptr<hal::StartupWaiter> waiter = hal::make_startup_waiter(simulated_start_ns, peer_, *bus_);
  bring_up_result_ = hal::bring_up(bus_config_, *master_, *bus_, *waiter);
  end_ns = waiter->now_ns();
  if (lockstep_port_ && lockstep_port_->lost()) {
    error = "lockstep on " + config_.interface + ": the lockstep arm stopped answering during bring-up";
    return false;
  }
  if (!bring_up_result_.ok) {
    error = "CAN bring-up on " + config_.interface + ": " + bring_up_result_.error;
    for (const std::string& line : bring_up_result_.shut_down.log) error += "\n  safe end: " + line;
    return false;
  }
  for (std::size_t j = 0; j < bus_config_.nodes; ++j) {
    from_[j] = to_[j] = request_[j] = master_->gated[j];
  }
  next_cycle_ns_ = end_ns + bus_config_.gate.period_ns;
  publish_snapshot(end_ns);
  return true;
}

hal::ShutDownResult CanLink::shut_down(std::int64_t simulated_now_ns) {
  const std::unique_ptr<hal::StartupWaiter> waiter = hal::make_startup_waiter(simulated_now_ns, peer_, *bus_);
  // The last SYNC's answers first (a late TPDO is not lost), with the master heartbeat still going.
  hal::await_late_tpdos(bus_config_, *master_, *bus_, *waiter);
  hal::ShutDownResult result = hal::shut_down(bus_config_, *master_, *bus_, *waiter);
  publish_snapshot(waiter->now_ns());
  return result;
}

void CanLink::interpolate(std::int64_t now_ns) noexcept {
  const std::size_t n = bus_config_.nodes;
  if (targets_.acquire()) {
    const JointTargets& t = targets_.read_slot();
    if (t.valid) {
      // Start the new ramp where the last one is now, so the request never jumps.
      for (std::size_t j = 0; j < n; ++j) from_[j] = request_[j];
      from_ns_ = now_ns;
      const std::int64_t gap = have_target_ ? t.stamp_ns - last_target_stamp_ns_ : config_.frame_period_ns;
      span_ns_ = std::clamp<std::int64_t>(gap, bus_config_.gate.period_ns, 100'000'000);
      to_ = t.q;
      last_target_stamp_ns_ = t.stamp_ns;
      request_stamp_ns_ = t.stamp_ns;
      have_target_ = true;
    } else {
      // No target (base lost, nothing solved yet): hold where the arm is commanded now.
      for (std::size_t j = 0; j < n; ++j) from_[j] = to_[j] = request_[j] = master_->gated[j];
      from_ns_ = now_ns;
      request_stamp_ns_ = t.stamp_ns;
      have_target_ = false;
    }
  }
  if (!have_target_) {
    // Holding: a fresh stamp keeps the gate from treating the hold as a stale stream.
    request_stamp_ns_ = now_ns;
    return;
  }
  const double alpha = std::clamp(static_cast<double>(now_ns - from_ns_) / static_cast<double>(span_ns_), 0.0, 1.0);
  for (std::size_t j = 0; j < n; ++j) request_[j] = from_[j] + alpha * (to_[j] - from_[j]);
}

void CanLink::cycle(std::int64_t now_ns, bool stop_requested) noexcept {
  const std::int64_t start = monotonic_ns();
  if (stop_requested) {
    hal::master_safe_stop(*master_, hal::SafeStopReason::kOperatorStop, 0, 0);
  }
  interpolate(now_ns);
  (void)hal::cycle_with_peer(bus_config_, *master_, *bus_, request_, request_stamp_ns_, now_ns, peer_);
  if (master_->safe_stop != hal::SafeStopReason::kNone && !stopped_) {
    bool at_rest = true;
    for (std::size_t j = 0; j < bus_config_.nodes; ++j) at_rest = at_rest && master_->gate.velocity[j] == 0.0;
    ++stop_cycles_;
    // A few more cycles at rest so the drives see the quick stop before the program goes.
    stopped_ = stop_requested && ((at_rest && stop_cycles_ > 10) || stop_cycles_ >= kMaxStopCycles);
  }
  publish_snapshot(now_ns);
  cycle_work_.record(monotonic_ns() - start);
}

void CanLink::advance_to(std::int64_t now_ns, bool stop_requested) noexcept {
  // Bounded: at most one frame period's worth of cycles (plus one) per call.
  for (int k = 0; k < 1000 && next_cycle_ns_ <= now_ns; ++k) {
    cycle(next_cycle_ns_, stop_requested);
    next_cycle_ns_ += bus_config_.gate.period_ns;
  }
}

void CanLink::drain(std::int64_t now_ns) noexcept {
  if (peer_) peer_(now_ns);
  hal::CanFrame frame;
  for (std::size_t k = 0; k < hal::limits::kDrainPerCycle && bus_->receive(frame); ++k) {
    hal::master_handle_frame(bus_config_, *master_, frame, now_ns);
  }
}

void CanLink::publish_snapshot(std::int64_t now_ns) noexcept {
  CanSnapshot& s = snapshots_.write_slot();
  const hal::MasterWorkspace& ws = *master_;
  s.nodes = bus_config_.nodes;
  s.measured_valid = true;
  for (std::size_t j = 0; j < bus_config_.nodes; ++j) {
    const hal::NodeRuntime& n = ws.nodes[j];
    s.node[j].id = n.id;
    s.node[j].drive_state = static_cast<std::uint8_t>(hal::cia402::decode_statusword(n.statusword));
    s.node[j].heartbeat_lost = n.heartbeat_lost;
    s.node[j].position_valid = n.position_valid;
    s.measured[j] = hal::measured_position(bus_config_, ws, j);
    s.commanded[j] = ws.gated[j];
    s.measured_valid = s.measured_valid && n.position_valid;
  }
  s.streaming = ws.streaming;
  s.safe_stop = ws.safe_stop;
  s.gate_flags = ws.last_gate_flags;
  s.cycles = ws.counters.cycles;
  s.stamp_ns = now_ns;
  snapshots_.publish();
}

}  // namespace arkin::loop
