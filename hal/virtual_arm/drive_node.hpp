// One simulated CiA 402 servo drive on CANopen: NMT slave, SDO server (expedited and segmented) over its
// object dictionary, PDO mapping (RPDO1/TPDO1; TPDO1 synchronous every n-th SYNC, acyclic synchronous or
// event-driven with inhibit time and event timer), heartbeat producer and consumer (of the master), EMCY
// producer (0x0000 when an error clears), and a motor that follows the target position in CSP under
// velocity/acceleration limits with lag and noise. A DrivePersonality (arm_model.hpp) makes it behave like
// a particular kind of real drive (slow transitions, fixed mapping, no boot-up, ...).
//
// Fault paths: following error beyond 0x6065 for longer than 0x6066 -> EMCY 0x8611 + fault; a target
// outside 0x607D -> EMCY 0x8612, the target is refused (the previous one kept); the master's heartbeat
// missing longer than 0x1016:01 -> EMCY 0x8130 + quick stop.
#pragma once

#include <array>
#include <cstdint>

#include "base/static_vector.hpp"
#include "hal/can/can_frame.hpp"
#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/sdo_protocol.hpp"
#include "hal/cia402/drive_state.hpp"
#include "hal/virtual_arm/arm_model.hpp"
#include "hal/virtual_arm/object_dictionary.hpp"

namespace arkin::hal {

using Outbox = StaticVector<CanFrame, 64>;

struct DriveCounters {
  std::uint64_t syncs = 0, rpdos = 0, tpdos = 0, sdo_requests = 0, sdo_aborts = 0, emcy_sent = 0;
  std::uint64_t sync_gaps = 0;  // SYNC counter not the expected next value (lost / out-of-order SYNC)
  std::uint64_t refused_targets = 0, bad_pdos = 0, heartbeat_timeouts = 0, following_errors = 0;
  std::uint64_t rpdo_timeouts = 0;  // 0x1400:05 deadline passed without an RPDO
  std::uint64_t tpdos_dropped = 0;  // lossy-tpdo personality: TPDOs deliberately not sent
  std::uint64_t sdo_segments = 0;   // segmented SDO frames served
};

// The drive's side of one segmented SDO transfer (CiA 301 §7.2.4.3.3..8), fixed storage.
struct SdoServerTransfer {
  enum class Mode : std::uint8_t { kIdle, kUpload, kDownload };
  Mode mode = Mode::kIdle;
  canopen::SdoAddress at;
  std::array<std::uint8_t, limits::kSdoSegmentedMax> bytes{};
  std::size_t size = 0;  // upload: bytes to send; download: indicated size (when size_indicated)
  std::size_t done = 0;  // bytes moved so far
  bool size_indicated = false;
  bool toggle = false;  // the toggle bit the next segment request must carry
  std::int64_t deadline_ns = 0;
};

class DriveNode {
 public:
  DriveNode() = default;
  DriveNode(int node_id, const DriveModel& model, const ArmModel& arm) noexcept;

  // A frame addressed to this node (NMT, SYNC, RPDO1, SDO request, master heartbeat). Replies go to `out`.
  void handle(const CanFrame& frame, std::int64_t now_ns, Outbox& out) noexcept;
  // Time-driven work: boot-up after power-on/reset, heartbeat production, master heartbeat consumption,
  // event-driven TPDOs, SDO timeouts, and the personality's delayed transitions / mode display.
  void tick(std::int64_t now_ns, Outbox& out) noexcept;

  [[nodiscard]] int id() const noexcept { return id_; }
  [[nodiscard]] canopen::NmtState nmt() const noexcept { return nmt_; }
  [[nodiscard]] cia402::DriveState state() const noexcept { return state_; }
  [[nodiscard]] std::int32_t position_counts() const noexcept;
  [[nodiscard]] std::int32_t target_counts() const noexcept { return latched_target_; }
  [[nodiscard]] std::uint16_t statusword() const noexcept;
  [[nodiscard]] const DriveCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::uint16_t last_error() const noexcept { return error_code_; }
  [[nodiscard]] const ObjectDictionary& dictionary() const noexcept { return od_; }
  [[nodiscard]] const DrivePersonality& personality() const noexcept { return model_.personality; }
  // Is this node one of the identifiers it listens to (for CAN_RAW_FILTER).
  [[nodiscard]] std::uint32_t master_heartbeat_id() const noexcept;

 private:
  void build_dictionary(const ArmModel& arm) noexcept;
  void preset_pdos() noexcept;
  void reset_communication() noexcept;
  void serve_sdo(const CanFrame& frame, std::int64_t now_ns, Outbox& out) noexcept;
  void serve_segmented(const CanFrame& frame, std::int64_t now_ns, Outbox& out) noexcept;
  void refresh_process_values() noexcept;
  std::uint32_t write_object(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::int64_t now_ns,
                             Outbox& out) noexcept;
  std::uint32_t write_string(const OdEntry& entry, const std::uint8_t* bytes, std::size_t size) noexcept;
  std::uint32_t check_mapping(std::uint16_t map_index, std::uint8_t count) noexcept;
  void write_controlword(std::uint16_t cw, std::int64_t now_ns, Outbox& out) noexcept;
  void command_transition(std::uint16_t cw, bool fault_reset_edge, std::int64_t now_ns, Outbox& out) noexcept;
  void enter_state(cia402::DriveState next, Outbox& out) noexcept;
  void enter_fault(std::uint16_t code, Outbox& out) noexcept;
  void receive_rpdo(const CanFrame& frame, std::int64_t now_ns, Outbox& out) noexcept;
  void on_sync(std::int64_t now_ns, Outbox& out) noexcept;
  [[nodiscard]] CanFrame build_tpdo() const noexcept;
  void send_tpdo(const CanFrame& tpdo, std::int64_t now_ns, Outbox& out) noexcept;
  void event_driven_tpdo(std::int64_t now_ns, Outbox& out) noexcept;
  void move_motor(double dt) noexcept;
  void emergency(std::uint16_t code, std::uint8_t error_register, Outbox& out) noexcept;
  double interpolation_period_s() noexcept;
  [[nodiscard]] bool rpdo_enabled() noexcept;
  [[nodiscard]] bool tpdo_enabled() noexcept;

  int id_ = 0;
  DriveModel model_;
  ObjectDictionary od_;
  canopen::NmtState nmt_ = canopen::NmtState::kBootUp;
  bool boot_pending_ = true;  // send the boot-up message on the next tick
  cia402::DriveState state_ = cia402::DriveState::kSwitchOnDisabled;
  std::uint16_t last_controlword_ = 0;
  double position_ = 0.0;  // counts (true motor position, before noise)
  double velocity_ = 0.0;  // counts/s
  std::int32_t latched_target_ = 0;
  bool limit_active_ = false;
  std::int64_t following_since_ns_ = -1;
  std::int64_t last_sync_ns_ = 0;
  double measured_sync_period_s_ = 0.004;  // used when 0x60C2 does not exist
  int last_sync_counter_ = -1;
  std::int64_t next_heartbeat_ns_ = 0;
  std::int64_t master_heartbeat_ns_ = 0;
  bool master_heartbeat_seen_ = false;
  std::uint16_t error_code_ = 0;
  std::uint32_t noise_state_ = 1;
  std::int32_t noise_ = 0;
  bool emcy_clear_pending_ = false;  // EMCY 0x0000 after the boot that cleared an active error
  // Personality: a commanded transition in progress, and the controlword written meanwhile.
  bool transition_pending_ = false;
  cia402::DriveState pending_state_ = cia402::DriveState::kSwitchOnDisabled;
  std::int64_t transition_due_ns_ = 0;
  bool controlword_latched_ = false, latched_fault_reset_edge_ = false;
  std::uint16_t latched_controlword_ = 0;
  bool commutated_ = false;  // the first enable since power-on / reset node has completed
  bool mode_display_pending_ = false;
  std::uint32_t pending_mode_display_ = 0;
  std::int64_t mode_display_due_ns_ = 0;
  // TPDO1 transmission state.
  bool rpdo_seen_ = false, rpdo_timeout_reported_ = false;
  std::int64_t last_rpdo_ns_ = 0;
  std::uint32_t syncs_since_tpdo_ = 0;
  bool tpdo_sent_ = false;  // last_tpdo_ holds the payload last produced
  CanFrame last_tpdo_;
  std::int64_t last_tpdo_ns_ = 0;
  std::uint64_t tpdos_produced_ = 0;  // sent + dropped, for lossy-tpdo
  SdoServerTransfer sdo_;
  DriveCounters counters_;
};

}  // namespace arkin::hal
