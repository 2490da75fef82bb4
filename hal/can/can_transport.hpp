// The CAN transport interface: SocketCAN (socketcan_transport.hpp) and the in-process loopback bus
// (loopback_bus.hpp) implement it, so the CANopen master and the virtual arm run on either.
//
// send() and receive() never block, never allocate and never sleep: they are called from the CAN cycle.
#pragma once

#include <cstddef>
#include <cstdint>

#include "base/status.hpp"
#include "hal/can/bus_status.hpp"
#include "hal/can/can_frame.hpp"

namespace arkin::hal {

class CanTransport {
 public:
  virtual ~CanTransport() = default;

  // Queues one frame. A full queue is re-tried at most limits::kSendRetries times at once (no sleep);
  // then kCapacityExceeded. Counted in counters().
  virtual Status send(const CanFrame& frame) noexcept = 0;
  // Queues frames[0..count) in order (one syscall where the transport can batch); `sent` = how many went
  // out. Stops at the first frame that fails and returns its status.
  virtual Status send_batch(const CanFrame* frames, std::size_t count, std::size_t& sent) noexcept {
    for (sent = 0; sent < count; ++sent) {
      const Status s = send(frames[sent]);
      if (!s) return s;
    }
    return Status::ok();
  }
  // Takes the next pending data frame; false when none is pending. Error frames are consumed here and
  // decoded into bus_status() (never returned).
  virtual bool receive(CanFrame& out) noexcept = 0;
  // Waits up to timeout_ns for something to receive (start-up code and the arm's loop; not the cycle).
  virtual void wait_readable(std::int64_t timeout_ns) noexcept = 0;

  [[nodiscard]] virtual const TransportCounters& counters() const noexcept = 0;
  [[nodiscard]] virtual const BusStatus& bus_status() const noexcept = 0;
  // Largest payload send() accepts: 8 (classic) or 64 (CAN FD where the interface's MTU allows it).
  [[nodiscard]] virtual int max_payload() const noexcept = 0;
};

}  // namespace arkin::hal
