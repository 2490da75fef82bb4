// CANopen (CiA 301) communication object identifiers of the pre-defined connection set, and the
// NMT commands/states. Node ids are 1..127.
#pragma once

#include <cstdint>

namespace arkin::hal::canopen {

inline constexpr std::uint32_t kNmt = 0x000;
inline constexpr std::uint32_t kSync = 0x080;
inline constexpr std::uint32_t kEmcyBase = 0x080;       // + node
inline constexpr std::uint32_t kTpdo1Base = 0x180;      // + node, drive -> master
inline constexpr std::uint32_t kRpdo1Base = 0x200;      // + node, master -> drive
inline constexpr std::uint32_t kSdoTxBase = 0x580;      // + node, server (drive) -> client
inline constexpr std::uint32_t kSdoRxBase = 0x600;      // + node, client -> server
inline constexpr std::uint32_t kHeartbeatBase = 0x700;  // + node, NMT error control

inline constexpr std::uint32_t emcy_id(int node) {
  return kEmcyBase + static_cast<std::uint32_t>(node);
}
inline constexpr std::uint32_t tpdo1_id(int node) {
  return kTpdo1Base + static_cast<std::uint32_t>(node);
}
inline constexpr std::uint32_t rpdo1_id(int node) {
  return kRpdo1Base + static_cast<std::uint32_t>(node);
}
inline constexpr std::uint32_t sdo_tx_id(int node) {
  return kSdoTxBase + static_cast<std::uint32_t>(node);
}
inline constexpr std::uint32_t sdo_rx_id(int node) {
  return kSdoRxBase + static_cast<std::uint32_t>(node);
}
inline constexpr std::uint32_t heartbeat_id(int node) {
  return kHeartbeatBase + static_cast<std::uint32_t>(node);
}

// NMT command specifiers (byte 0 of the 0x000 frame; byte 1 = node id, 0 = all nodes).
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

// NMT states as a heartbeat reports them (byte 0 of 0x700+node).
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

const char* to_string(NmtState state) noexcept;

// EMCY error codes used here (CiA 301 / CiA 402).
inline constexpr std::uint16_t kEmcyNoError = 0x0000;         // error reset
inline constexpr std::uint16_t kEmcyHeartbeat = 0x8130;       // life guard / heartbeat error
inline constexpr std::uint16_t kEmcyFollowingError = 0x8611;  // CiA 402 following error
inline constexpr std::uint16_t kEmcyReferenceLimit = 0x8612;  // CiA 402 reference (target) limit
inline constexpr std::uint16_t kEmcyPdoLength = 0x8210;       // PDO not processed: length error
inline constexpr std::uint16_t kEmcyRpdoTimeout = 0x8250;     // RPDO deadline (0x140x:05) passed

// SYNC counter: CiA 301 counts 1..overflow (0x1019, 2..240) and wraps to 1.
inline constexpr std::uint8_t next_sync_counter(std::uint8_t counter, std::uint8_t overflow) {
  return counter >= overflow ? 1 : static_cast<std::uint8_t>(counter + 1);
}

}  // namespace arkin::hal::canopen
