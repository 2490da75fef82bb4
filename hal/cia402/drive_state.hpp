// CiA 402 (IEC 61800-7-201) power drive state machine: statusword (0x6041) decoding, controlword (0x6040)
// commands, and the step the master takes next to reach "operation enabled".
#pragma once

#include <cstdint>

namespace arkin::hal::cia402 {

// Object dictionary indices used by the master and the virtual drive.
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kModesOfOperation = 0x6060;
inline constexpr std::uint16_t kModesOfOperationDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActual = 0x6064;
inline constexpr std::uint16_t kFollowingErrorWindow = 0x6065;
inline constexpr std::uint16_t kFollowingErrorTimeout = 0x6066;
inline constexpr std::uint16_t kVelocityActual = 0x606C;  // counts/s
inline constexpr std::uint16_t kTargetPosition = 0x607A;
inline constexpr std::uint16_t kSoftwarePositionLimit = 0x607D;  // :01 min, :02 max (counts)
inline constexpr std::uint16_t kInterpolationPeriod = 0x60C2;    // :01 value, :02 index (10^index s)
inline constexpr std::uint16_t kSupportedDriveModes = 0x6502;    // bit per mode; bit 7 = CSP
inline constexpr std::int8_t kModeCyclicSynchronousPosition = 8;
inline constexpr std::uint32_t kSupportedModeCsp = 1u << 7;

enum class DriveState : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,
};

const char* to_string(DriveState state) noexcept;

DriveState decode_statusword(std::uint16_t statusword) noexcept;
// The statusword a drive reports in `state` (bits 0..6 per the standard; bit 9 remote, bit 4 voltage).
std::uint16_t statusword_for(DriveState state) noexcept;

inline constexpr std::uint16_t kStatusTargetReached = 1u << 10;
inline constexpr std::uint16_t kStatusInternalLimit = 1u << 11;
inline constexpr std::uint16_t kStatusFollowingError = 1u << 13;

// Controlword commands (bits 7, 3..0).
inline constexpr std::uint16_t kCmdShutdown = 0x0006;
inline constexpr std::uint16_t kCmdSwitchOn = 0x0007;
inline constexpr std::uint16_t kCmdEnableOperation = 0x000F;
inline constexpr std::uint16_t kCmdDisableVoltage = 0x0000;
inline constexpr std::uint16_t kCmdQuickStop = 0x0002;
inline constexpr std::uint16_t kCmdFaultReset = 0x0080;

// The controlword that moves a drive in `state` one step toward operation enabled (fault: fault reset).
// kOperationEnabled: enable operation (keep). Returns 0xFFFF for states that resolve by themselves
// (not ready to switch on, fault reaction active) or unknown.
std::uint16_t next_command_to_enable(DriveState state) noexcept;

// Device side: the state after a controlword write in `state`. `fault_reset_edge` is true when bit 7 went
// 0 -> 1 with this write.
DriveState apply_controlword(DriveState state, std::uint16_t controlword, bool fault_reset_edge) noexcept;

}  // namespace arkin::hal::cia402
