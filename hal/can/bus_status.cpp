#include "hal/can/bus_status.hpp"

#include <linux/can.h>
#include <linux/can/error.h>

namespace arkin::hal {

void apply_error_frame(const CanFrame& frame, BusStatus& status) noexcept {
  const std::uint32_t cls = frame.id & CAN_ERR_MASK;
  if (cls & CAN_ERR_LOSTARB) ++status.lost_arbitration;
  if (cls & CAN_ERR_PROT) ++status.protocol_violations;
  if (cls & CAN_ERR_ACK) ++status.no_ack;
  if (cls & CAN_ERR_TX_TIMEOUT) ++status.tx_timeouts;
  if (cls & CAN_ERR_CRTL) {
    ++status.controller_problems;
    const std::uint8_t detail = frame.data[1];
    if (detail & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) status.error_passive = true;
    if (detail & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) status.error_warning = true;
    if (detail & CAN_ERR_CRTL_ACTIVE) {  // back to error-active: the counters fell again
      status.error_passive = false;
      status.error_warning = false;
    }
  }
  if (cls & CAN_ERR_BUSOFF) {
    status.bus_off = true;
    status.restarted = false;
  }
  if (cls & CAN_ERR_RESTARTED) {
    status.bus_off = false;
    status.restarted = true;
  }
  if (cls & CAN_ERR_CNT) {
    status.tx_error_counter = frame.data[6];
    status.rx_error_counter = frame.data[7];
  }
}

}  // namespace arkin::hal
