#include "hal/cia402/drive_state.hpp"

namespace arkin::hal::cia402 {

const char* to_string(DriveState state) noexcept {
  switch (state) {
    case DriveState::kNotReadyToSwitchOn: return "not-ready";
    case DriveState::kSwitchOnDisabled: return "switch-on-disabled";
    case DriveState::kReadyToSwitchOn: return "ready-to-switch-on";
    case DriveState::kSwitchedOn: return "switched-on";
    case DriveState::kOperationEnabled: return "operation-enabled";
    case DriveState::kQuickStopActive: return "quick-stop";
    case DriveState::kFaultReactionActive: return "fault-reaction";
    case DriveState::kFault: return "fault";
    case DriveState::kUnknown: break;
  }
  return "unknown";
}

DriveState decode_statusword(std::uint16_t sw) noexcept {
  if ((sw & 0x4F) == 0x00) return DriveState::kNotReadyToSwitchOn;
  if ((sw & 0x4F) == 0x40) return DriveState::kSwitchOnDisabled;
  if ((sw & 0x6F) == 0x21) return DriveState::kReadyToSwitchOn;
  if ((sw & 0x6F) == 0x23) return DriveState::kSwitchedOn;
  if ((sw & 0x6F) == 0x27) return DriveState::kOperationEnabled;
  if ((sw & 0x6F) == 0x07) return DriveState::kQuickStopActive;
  if ((sw & 0x4F) == 0x0F) return DriveState::kFaultReactionActive;
  if ((sw & 0x4F) == 0x08) return DriveState::kFault;
  return DriveState::kUnknown;
}

std::uint16_t statusword_for(DriveState state) noexcept {
  constexpr std::uint16_t kRemote = 0x0200, kVoltage = 0x0010;
  switch (state) {
    case DriveState::kNotReadyToSwitchOn: return kRemote;
    case DriveState::kSwitchOnDisabled: return kRemote | 0x0040;
    case DriveState::kReadyToSwitchOn: return kRemote | 0x0021;
    case DriveState::kSwitchedOn: return kRemote | kVoltage | 0x0023;
    case DriveState::kOperationEnabled: return kRemote | kVoltage | 0x0027;
    case DriveState::kQuickStopActive: return kRemote | kVoltage | 0x0007;
    case DriveState::kFaultReactionActive: return kRemote | kVoltage | 0x000F;
    case DriveState::kFault: return kRemote | 0x0008;
    case DriveState::kUnknown: break;
  }
  return 0;
}

std::uint16_t next_command_to_enable(DriveState state) noexcept {
  switch (state) {
    case DriveState::kFault: return kCmdFaultReset;
    case DriveState::kSwitchOnDisabled: return kCmdShutdown;
    case DriveState::kReadyToSwitchOn: return kCmdSwitchOn;
    case DriveState::kSwitchedOn:
    case DriveState::kOperationEnabled: return kCmdEnableOperation;
    case DriveState::kQuickStopActive: return kCmdDisableVoltage;  // leave quick stop through switch-on-disabled
    default: return 0xFFFF;
  }
}

DriveState apply_controlword(DriveState state, std::uint16_t cw, bool fault_reset_edge) noexcept {
  if (state == DriveState::kFault) return fault_reset_edge ? DriveState::kSwitchOnDisabled : state;
  if (state == DriveState::kFaultReactionActive || state == DriveState::kNotReadyToSwitchOn) return state;
  const bool disable_voltage = (cw & 0x02) == 0;  // xxxx xx0x
  const bool quick_stop = (cw & 0x06) == 0x02;    // xxxx x01x
  const bool shutdown = (cw & 0x07) == 0x06;      // xxxx x110
  const bool switch_on = (cw & 0x0F) == 0x07;     // xxxx 0111
  const bool enable = (cw & 0x0F) == 0x0F;        // xxxx 1111
  switch (state) {
    case DriveState::kSwitchOnDisabled: return shutdown ? DriveState::kReadyToSwitchOn : state;
    case DriveState::kReadyToSwitchOn:
      if (disable_voltage || quick_stop) return DriveState::kSwitchOnDisabled;
      if (switch_on) return DriveState::kSwitchedOn;
      return state;
    case DriveState::kSwitchedOn:
      if (disable_voltage || quick_stop) return DriveState::kSwitchOnDisabled;
      if (shutdown) return DriveState::kReadyToSwitchOn;
      if (enable) return DriveState::kOperationEnabled;
      return state;
    case DriveState::kOperationEnabled:
      if (disable_voltage) return DriveState::kSwitchOnDisabled;
      if (quick_stop) return DriveState::kQuickStopActive;
      if (shutdown) return DriveState::kReadyToSwitchOn;
      if (switch_on) return DriveState::kSwitchedOn;
      return state;
    case DriveState::kQuickStopActive:
      if (disable_voltage) return DriveState::kSwitchOnDisabled;
      return state;
    default: return state;
  }
}

}  // namespace arkin::hal::cia402
