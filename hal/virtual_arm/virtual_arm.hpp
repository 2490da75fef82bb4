// The virtual arm: N simulated CiA 402 drives (drive_node.hpp) sharing one CAN transport. The same object
// runs inside `arkin-arm` on SocketCAN and in-process on the loopback bus (tests, the demo).
// step() is allocation-free: drain the transport, let each node answer, send, then the nodes' timers.
#pragma once

#include <array>
#include <cstdint>
#include <functional>

#include "base/static_vector.hpp"
#include "hal/can/can_transport.hpp"
#include "hal/virtual_arm/arm_model.hpp"
#include "hal/virtual_arm/drive_node.hpp"

namespace arkin::hal {

class VirtualArm {
 public:
  VirtualArm(const ArmModel& model, CanTransport& bus);

  // Processes everything pending and the time-driven work at `now_ns` (CLOCK_MONOTONIC or simulated).
  void step(std::int64_t now_ns) noexcept;

  [[nodiscard]] std::size_t nodes() const noexcept { return count_; }
  [[nodiscard]] const DriveNode& node(std::size_t i) const noexcept { return nodes_[i]; }
  // Node with CAN id `id`, or nullptr.
  [[nodiscard]] const DriveNode* find(int id) const noexcept;
  [[nodiscard]] std::uint64_t send_failures() const noexcept { return send_failures_; }

  // The identifiers the arm listens to, for CAN_RAW_FILTER: NMT, SYNC, RPDO1 and SDO request per node,
  // and the heartbeat of any master (0x700..0x77F would include the drives' own; the master range used is
  // 0x700 + master id, see master_heartbeat_filter).
  [[nodiscard]] StaticVector<CanFilter, limits::kMaxFilters> filters(int master_node_id) const noexcept;

  // Called for every frame received (sent = false) and sent (sent = true); e.g. the --log writer.
  void set_frame_observer(std::function<void(const CanFrame&, bool sent)> observer) { observer_ = std::move(observer); }

  // One status line (no newline) into `out`; returns its length.
  std::size_t format_status(char* out, std::size_t capacity) const noexcept;

 private:
  void flush(Outbox& out) noexcept;

  CanTransport& bus_;
  std::size_t count_ = 0;
  std::array<DriveNode, limits::kMaxNodes> nodes_{};
  std::function<void(const CanFrame&, bool)> observer_;
  std::uint64_t send_failures_ = 0;
  std::uint64_t frames_in_ = 0, frames_out_ = 0;
};

}  // namespace arkin::hal
