// The health of the CAN controller/bus as told by error frames (linux/can/error.h), and transport counters.
#pragma once

#include <cstdint>

#include "hal/can/can_frame.hpp"

namespace arkin::hal {

struct BusStatus {
  bool bus_off = false;                   // controller left the bus (CAN_ERR_BUSOFF); nothing is sent until restart
  bool error_passive = false;             // TX or RX error counter > 127
  bool error_warning = false;             // TX or RX error counter > 95
  bool restarted = false;                 // controller restarted after bus-off (CAN_ERR_RESTARTED)
  std::uint32_t controller_problems = 0;  // CAN_ERR_CRTL frames (overflow, passive, warning, ...)
  std::uint32_t lost_arbitration = 0;     // CAN_ERR_LOSTARB frames
  std::uint32_t protocol_violations = 0;  // CAN_ERR_PROT frames
  std::uint32_t no_ack = 0;               // CAN_ERR_ACK frames
  std::uint32_t tx_timeouts = 0;          // CAN_ERR_TX_TIMEOUT frames
  std::uint8_t tx_error_counter = 0;      // from the error frame's data[6], when the driver reports it
  std::uint8_t rx_error_counter = 0;      // data[7]
};

// Applies one error frame (flags has CanFrame::kError; id = CAN_ERR_* class bits) to `status`.
void apply_error_frame(const CanFrame& frame, BusStatus& status) noexcept;

// Counters every transport keeps. Written by the transport's owner thread only.
struct TransportCounters {
  std::uint64_t sent = 0;
  std::uint64_t received = 0;        // data frames handed to the caller
  std::uint64_t error_frames = 0;    // error frames decoded into BusStatus
  std::uint64_t send_retries = 0;    // immediate re-tries after EAGAIN / ENOBUFS
  std::uint64_t enobufs = 0;         // ENOBUFS answers (device queue full)
  std::uint64_t eagain = 0;          // EAGAIN answers (socket send buffer full)
  std::uint64_t send_failures = 0;   // sends given up after kSendRetries
  std::uint64_t receive_errors = 0;  // recvmsg failures other than "nothing pending", truncated frames
};

}  // namespace arkin::hal
