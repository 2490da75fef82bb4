#include "hal/virtual_arm/drive_node.hpp"

#include <algorithm>
#include <cmath>

#include "hal/canopen/sdo_protocol.hpp"

namespace arkin::hal {

namespace {

using canopen::NmtState;
using cia402::DriveState;
using RW = OdEntry::Access;

constexpr std::uint32_t kPdoDisabled = 0x80000000u;
constexpr char kDeviceName[] = "arkin-arm";
constexpr char kHardwareVersion[] = "virtual CiA 402 drive";
constexpr char kSoftwareVersion[] = "arkin-arm 1.1";
constexpr std::uint8_t kDriveLabelCapacity = 32;
constexpr std::int64_t kSdoServerTimeoutNs = 1'000'000'000;  // a segmented transfer left idle is aborted

bool same_payload(const CanFrame& a, const CanFrame& b) noexcept {
  if (a.id != b.id || a.len != b.len) return false;
  for (std::size_t i = 0; i < a.len; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

}  // namespace

DriveNode::DriveNode(int node_id, const DriveModel& model, const ArmModel& arm) noexcept
    : id_(node_id), model_(model), position_(model.initial_counts), latched_target_(model.initial_counts) {
  noise_state_ = 0x9E3779B9u ^ static_cast<std::uint32_t>(node_id * 7919);
  build_dictionary(arm);
}

void DriveNode::build_dictionary(const ArmModel& arm) noexcept {
  using T = OdType;
  using K = OdObject::Kind;
  ObjectDictionary& od = od_;
  const bool full = !model_.personality.minimal_od;
  od.add(0x1000, 0, "Device type", T::kUnsigned32, RW::kConst, 0x00020192);  // CiA 402 device, servo drive
  od.add(0x1001, 0, "Error register", T::kUnsigned8, RW::kReadOnly, 0);
  if (full) {
    od.add_string(0x1008, 0, "Manufacturer device name", RW::kConst, kDeviceName, sizeof(kDeviceName) - 1);
    od.add_string(0x1009, 0, "Manufacturer hardware version", RW::kConst, kHardwareVersion,
                  sizeof(kHardwareVersion) - 1);
    od.add_string(0x100A, 0, "Manufacturer software version", RW::kConst, kSoftwareVersion,
                  sizeof(kSoftwareVersion) - 1);
    od.add_object(0x1016, K::kArray, "Consumer heartbeat time");
    od.add(0x1016, 0, "Highest sub-index supported", T::kUnsigned8, RW::kConst, 1);
    // (master node << 16) | time ms; 0 = off
    od.add(0x1016, 1, "Consumer heartbeat time 1", T::kUnsigned32, RW::kReadWrite, 0);
  }
  od.add(0x1017, 0, "Producer heartbeat time", T::kUnsigned16, RW::kReadWrite, 0);  // ms
  od.add_object(0x1018, K::kRecord, "Identity object");
  od.add(0x1018, 0, "Highest sub-index supported", T::kUnsigned8, RW::kConst, full ? 4 : 1);
  od.add(0x1018, 1, "Vendor-ID", T::kUnsigned32, RW::kConst, arm.vendor_id);
  if (full) {
    od.add(0x1018, 2, "Product code", T::kUnsigned32, RW::kConst, arm.product_code);
    od.add(0x1018, 3, "Revision number", T::kUnsigned32, RW::kConst, arm.revision);
    od.add(0x1018, 4, "Serial number", T::kUnsigned32, RW::kConst, 0x5A000000u | static_cast<std::uint32_t>(id_));
  }
  // Fixed mapping: the PDO COB-IDs and mappings cannot be written (CiA 301 allows read-only mapping).
  const bool fixed = model_.personality.fixed_mapping != DrivePersonality::FixedMapping::kNone;
  const RW mapping = fixed ? RW::kReadOnly : RW::kReadWrite;
  od.add_object(0x1400, K::kRecord, "RPDO1 communication parameter");
  od.add(0x1400, 0, "Highest sub-index supported", T::kUnsigned8, RW::kConst, 5);
  od.add(0x1400, 1, "COB-ID used by RPDO", T::kUnsigned32, mapping, kPdoDisabled | canopen::rpdo1_id(id_));
  od.add(0x1400, 2, "Transmission type", T::kUnsigned8, RW::kReadWrite, 0xFF);
  // RPDO deadline monitoring (ms, 0 = off); an RPDO has no inhibit time (sub 3), CiA 301.
  od.add(0x1400, 5, "Event timer", T::kUnsigned16, RW::kReadWrite, 0);
  od.add_object(0x1600, K::kRecord, "RPDO1 mapping parameter");
  od.add(0x1600, 0, "Number of mapped objects", T::kUnsigned8, mapping, 0);
  static constexpr const char* kMapped[] = {"Mapped object 1", "Mapped object 2", "Mapped object 3", "Mapped object 4"};
  for (std::uint8_t s = 1; s <= 4; ++s) od.add(0x1600, s, kMapped[s - 1], T::kUnsigned32, mapping, 0);
  od.add_object(0x1800, K::kRecord, "TPDO1 communication parameter");
  od.add(0x1800, 0, "Highest sub-index supported", T::kUnsigned8, RW::kConst, 5);
  od.add(0x1800, 1, "COB-ID used by TPDO", T::kUnsigned32, mapping, kPdoDisabled | canopen::tpdo1_id(id_));
  od.add(0x1800, 2, "Transmission type", T::kUnsigned8, RW::kReadWrite, 0xFF);
  od.add(0x1800, 3, "Inhibit time", T::kUnsigned16, RW::kReadWrite, 0);  // 100 us units, event-driven only
  od.add(0x1800, 5, "Event timer", T::kUnsigned16, RW::kReadWrite, 0);   // ms, event-driven only; 0 = off
  od.add_object(0x1A00, K::kRecord, "TPDO1 mapping parameter");
  od.add(0x1A00, 0, "Number of mapped objects", T::kUnsigned8, mapping, 0);
  for (std::uint8_t s = 1; s <= 4; ++s) od.add(0x1A00, s, kMapped[s - 1], T::kUnsigned32, mapping, 0);
  od.add_string(0x2001, 0, "Drive label", RW::kReadWrite, "", kDriveLabelCapacity);  // free text for the user
  od.add(0x603F, 0, "Error code", T::kUnsigned16, RW::kReadOnly, 0);
  od.add(cia402::kControlword, 0, "Controlword", T::kUnsigned16, RW::kReadWrite, 0, true);
  od.add(cia402::kStatusword, 0, "Statusword", T::kUnsigned16, RW::kReadOnly, 0, true);
  od.add(cia402::kModesOfOperation, 0, "Modes of operation", T::kInteger8, RW::kReadWrite, 0, true);
  od.add(cia402::kModesOfOperationDisplay, 0, "Modes of operation display", T::kInteger8, RW::kReadOnly, 0, true);
  od.add(cia402::kPositionActual, 0, "Position actual value", T::kInteger32, RW::kReadOnly, 0, true);
  od.add(cia402::kFollowingErrorWindow, 0, "Following error window", T::kUnsigned32, RW::kReadWrite,
         model_.following_window);
  od.add(cia402::kFollowingErrorTimeout, 0, "Following error time out", T::kUnsigned16, RW::kReadWrite,
         model_.following_timeout_ms);
  od.add(cia402::kVelocityActual, 0, "Velocity actual value", T::kInteger32, RW::kReadOnly, 0, true);
  od.add(cia402::kTargetPosition, 0, "Target position", T::kInteger32, RW::kReadWrite,
         static_cast<std::uint32_t>(latched_target_), true);
  od.add_object(cia402::kSoftwarePositionLimit, K::kArray, "Software position limit");
  od.add(cia402::kSoftwarePositionLimit, 0, "Highest sub-index supported", T::kUnsigned8, RW::kConst, 2);
  od.add(cia402::kSoftwarePositionLimit, 1, "Min position limit", T::kInteger32, RW::kReadWrite,
         static_cast<std::uint32_t>(model_.min_counts));
  od.add(cia402::kSoftwarePositionLimit, 2, "Max position limit", T::kInteger32, RW::kReadWrite,
         static_cast<std::uint32_t>(model_.max_counts));
  if (full) {
    od.add_object(cia402::kInterpolationPeriod, K::kRecord, "Interpolation time period");
    od.add(cia402::kInterpolationPeriod, 0, "Highest sub-index supported", T::kUnsigned8, RW::kConst, 2);
    od.add(cia402::kInterpolationPeriod, 1, "Interpolation time period value", T::kUnsigned8, RW::kReadWrite, 4);
    od.add(cia402::kInterpolationPeriod, 2, "Interpolation time index", T::kInteger8, RW::kReadWrite,
           static_cast<std::uint8_t>(-3));
    od.add(cia402::kSupportedDriveModes, 0, "Supported drive modes", T::kUnsigned32, RW::kReadOnly,
           cia402::kSupportedModeCsp);
  }
  preset_pdos();
}

// Fixed mapping: what the drive's firmware maps, valid (and synchronous) from power-on and after a reset.
void DriveNode::preset_pdos() noexcept {
  const DrivePersonality::FixedMapping fixed = model_.personality.fixed_mapping;
  if (fixed == DrivePersonality::FixedMapping::kNone) return;
  od_.set(0x1400, 1, canopen::rpdo1_id(id_));
  od_.set(0x1400, 2, 1);
  od_.set(0x1600, 0, 2);
  od_.set(0x1600, 1, 0x60400010);
  od_.set(0x1600, 2, 0x607A0020);
  od_.set(0x1800, 1, canopen::tpdo1_id(id_));
  od_.set(0x1800, 2, 1);
  od_.set(0x1A00, 0, 2);
  od_.set(0x1A00, 1, 0x60410010);
  od_.set(0x1A00, 2, fixed == DrivePersonality::FixedMapping::kMasters ? 0x60640020u : 0x606C0020u);
}

std::uint32_t DriveNode::master_heartbeat_id() const noexcept {
  return canopen::kHeartbeatBase + ((od_.get(0x1016, 1) >> 16) & 0x7F);
}

void DriveNode::reset_communication() noexcept {
  od_.set(0x1016, 1, 0);
  od_.set(0x1017, 0, 0);
  od_.set(0x1400, 1, kPdoDisabled | canopen::rpdo1_id(id_));
  od_.set(0x1400, 2, 0xFF);
  od_.set(0x1400, 5, 0);
  od_.set(0x1800, 1, kPdoDisabled | canopen::tpdo1_id(id_));
  od_.set(0x1800, 2, 0xFF);
  od_.set(0x1800, 3, 0);
  od_.set(0x1800, 5, 0);
  od_.set(0x1600, 0, 0);
  od_.set(0x1A00, 0, 0);
  preset_pdos();
  master_heartbeat_seen_ = false;
  nmt_ = NmtState::kBootUp;
  boot_pending_ = true;
  sdo_ = SdoServerTransfer{};
  syncs_since_tpdo_ = 0;
  tpdo_sent_ = false;
  rpdo_seen_ = false;
}

std::int32_t DriveNode::position_counts() const noexcept {
  return static_cast<std::int32_t>(std::lround(position_)) + noise_;
}

std::uint16_t DriveNode::statusword() const noexcept {
  std::uint16_t sw = cia402::statusword_for(state_);
  if (state_ == DriveState::kOperationEnabled && std::fabs(latched_target_ - position_) < 100.0) {
    sw |= cia402::kStatusTargetReached;
  }
  if (limit_active_) sw |= cia402::kStatusInternalLimit;
  if (state_ == DriveState::kFault && error_code_ == canopen::kEmcyFollowingError) sw |= cia402::kStatusFollowingError;
  return sw;
}

bool DriveNode::rpdo_enabled() noexcept {
  return !(od_.get(0x1400, 1) & kPdoDisabled);
}
bool DriveNode::tpdo_enabled() noexcept {
  return !(od_.get(0x1800, 1) & kPdoDisabled);
}

void DriveNode::emergency(std::uint16_t code, std::uint8_t error_register, Outbox& out) noexcept {
  od_.set(0x1001, 0, error_register);
  if (code != canopen::kEmcyNoError) od_.set(0x603F, 0, code);
  CanFrame f;
  f.id = canopen::emcy_id(id_);
  f.len = 8;
  put_u16(f, 0, code);
  f.data[2] = error_register;
  f.data[3] = static_cast<std::uint8_t>(state_);  // manufacturer bytes: the drive state, for diagnosis
  (void)out.push_back(f);
  ++counters_.emcy_sent;
}

void DriveNode::tick(std::int64_t now_ns, Outbox& out) noexcept {
  if (boot_pending_) {
    boot_pending_ = false;
    nmt_ = NmtState::kPreOperational;
    if (model_.personality.send_bootup) {
      (void)out.push_back(make_frame(canopen::heartbeat_id(id_), {0x00}));  // boot-up
    }
    if (emcy_clear_pending_) {  // the reset cleared an error the master may still hold active
      emcy_clear_pending_ = false;
      emergency(canopen::kEmcyNoError, 0, out);
    }
    next_heartbeat_ns_ = now_ns;
    return;
  }
  if (transition_pending_ && now_ns >= transition_due_ns_) {
    transition_pending_ = false;
    enter_state(pending_state_, out);
    if (controlword_latched_) {  // written while the transition ran: applied now, from the new state
      controlword_latched_ = false;
      command_transition(latched_controlword_, latched_fault_reset_edge_, now_ns, out);
      latched_fault_reset_edge_ = false;
    }
  }
  if (mode_display_pending_ && now_ns >= mode_display_due_ns_) {
    mode_display_pending_ = false;
    od_.set(cia402::kModesOfOperationDisplay, 0, pending_mode_display_);
  }
  if (sdo_.mode != SdoServerTransfer::Mode::kIdle && now_ns >= sdo_.deadline_ns) {
    ++counters_.sdo_aborts;
    (void)out.push_back(canopen::sdo_abort(canopen::sdo_tx_id(id_), sdo_.at, canopen::kAbortTimeout));
    sdo_.mode = SdoServerTransfer::Mode::kIdle;
  }
  event_driven_tpdo(now_ns, out);
  // RPDO deadline monitoring: armed by the first RPDO, reported once per silence.
  const std::int64_t rpdo_deadline_ns = std::int64_t{od_.get(0x1400, 5)} * 1'000'000;
  if (rpdo_deadline_ns > 0 && rpdo_seen_ && !rpdo_timeout_reported_ && nmt_ == NmtState::kOperational &&
      rpdo_enabled() && now_ns - last_rpdo_ns_ > rpdo_deadline_ns) {
    rpdo_timeout_reported_ = true;
    ++counters_.rpdo_timeouts;
    emergency(canopen::kEmcyRpdoTimeout, 0x11, out);  // generic + communication error
  }
  const std::uint32_t producer_ms = od_.get(0x1017, 0);
  if (producer_ms > 0 && now_ns >= next_heartbeat_ns_) {
    (void)out.push_back(make_frame(canopen::heartbeat_id(id_), {static_cast<std::uint8_t>(nmt_)}));
    next_heartbeat_ns_ = now_ns + std::int64_t{producer_ms} * 1'000'000;
  }
  const std::uint32_t consumer = od_.get(0x1016, 1);
  const std::int64_t timeout_ns = std::int64_t{consumer & 0xFFFF} * 1'000'000;
  if (timeout_ns > 0 && master_heartbeat_seen_ && now_ns - master_heartbeat_ns_ > timeout_ns) {
    // The master is gone: stop the motion the drive was following, and say so once.
    master_heartbeat_seen_ = false;  // re-armed by the next master heartbeat
    ++counters_.heartbeat_timeouts;
    if (state_ == DriveState::kOperationEnabled) state_ = DriveState::kQuickStopActive;
    transition_pending_ = controlword_latched_ = false;
    emergency(canopen::kEmcyHeartbeat, 0x11, out);  // generic + communication error
  }
}

void DriveNode::handle(const CanFrame& f, std::int64_t now_ns, Outbox& out) noexcept {
  if (f.flags & (CanFrame::kExtended | CanFrame::kRemote | CanFrame::kError | CanFrame::kFd)) return;
  if (f.id == canopen::kNmt) {
    if (f.len != 2 || (f.data[1] != 0 && f.data[1] != id_)) return;
    switch (static_cast<canopen::NmtCommand>(f.data[0])) {
      case canopen::NmtCommand::kStart: nmt_ = NmtState::kOperational; break;
      case canopen::NmtCommand::kStop: nmt_ = NmtState::kStopped; break;
      case canopen::NmtCommand::kEnterPreOperational: nmt_ = NmtState::kPreOperational; break;
      case canopen::NmtCommand::kResetNode:
        emcy_clear_pending_ = error_code_ != 0 || od_.get(0x1001, 0) != 0;
        state_ = DriveState::kSwitchOnDisabled;
        error_code_ = 0;
        od_.set(0x1001, 0, 0);
        od_.set(0x603F, 0, 0);
        transition_pending_ = controlword_latched_ = mode_display_pending_ = false;
        commutated_ = false;  // a reset node is a power cycle of the application
        reset_communication();
        break;
      case canopen::NmtCommand::kResetCommunication: reset_communication(); break;
    }
    return;
  }
  if (f.id == canopen::kSync) {
    if (f.len == 1) {  // CiA 301 counter: 1..overflow, wraps to 1
      if (last_sync_counter_ >= 0 && f.data[0] != last_sync_counter_ + 1 && f.data[0] != 1) ++counters_.sync_gaps;
      last_sync_counter_ = f.data[0];
    }
    if (nmt_ == NmtState::kOperational) on_sync(now_ns, out);
    return;
  }
  if (f.id == canopen::sdo_rx_id(id_)) {
    if (nmt_ != NmtState::kStopped && nmt_ != NmtState::kBootUp) serve_sdo(f, now_ns, out);
    return;
  }
  if (f.id == canopen::rpdo1_id(id_)) {
    if (nmt_ == NmtState::kOperational && rpdo_enabled()) receive_rpdo(f, now_ns, out);
    return;
  }
  if (od_.get(0x1016, 1) != 0 && f.id == master_heartbeat_id()) {
    if (f.len == 1) {
      master_heartbeat_seen_ = true;
      master_heartbeat_ns_ = now_ns;
    }
  }
}

// The values the drive computes rather than stores, brought up to date before they are read or sent.
void DriveNode::refresh_process_values() noexcept {
  od_.set(cia402::kStatusword, 0, statusword());
  od_.set(cia402::kPositionActual, 0, static_cast<std::uint32_t>(position_counts()));
  od_.set(cia402::kVelocityActual, 0, static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(velocity_))));
}

void DriveNode::serve_sdo(const CanFrame& f, std::int64_t now_ns, Outbox& out) noexcept {
  ++counters_.sdo_requests;
  const canopen::SdoMessage m = canopen::decode_sdo(f, true);
  const std::uint32_t reply_id = canopen::sdo_tx_id(id_);
  auto abort = [&](std::uint32_t code) {
    ++counters_.sdo_aborts;
    (void)out.push_back(canopen::sdo_abort(reply_id, m.at, code));
  };
  if (m.kind != canopen::SdoMessage::Kind::kSegmented) sdo_.mode = SdoServerTransfer::Mode::kIdle;
  switch (m.kind) {
    case canopen::SdoMessage::Kind::kUploadRequest: {
      if (m.at.index == cia402::kStatusword || m.at.index == cia402::kPositionActual ||
          m.at.index == cia402::kVelocityActual) {
        refresh_process_values();
      }
      const OdEntry* e = od_.find(m.at.index, m.at.sub);
      if (!e) return abort(od_.has_index(m.at.index) ? canopen::kAbortNoSubIndex : canopen::kAbortNoObject);
      if (!e->is_string()) {
        (void)out.push_back(canopen::sdo_upload_response(id_, m.at, e->value, e->size));
        return;
      }
      const std::string_view text = od_.text(*e);
      if (!text.empty() && text.size() <= 4) {  // short enough for one expedited frame
        std::uint32_t packed = 0;
        for (std::size_t i = 0; i < text.size(); ++i)
          packed |= std::uint32_t{static_cast<std::uint8_t>(text[i])} << (8 * i);
        (void)out.push_back(canopen::sdo_upload_response(id_, m.at, packed, static_cast<int>(text.size())));
        return;
      }
      sdo_ = SdoServerTransfer{};
      sdo_.mode = SdoServerTransfer::Mode::kUpload;
      sdo_.at = m.at;
      sdo_.size = std::min(text.size(), sdo_.bytes.size());
      for (std::size_t i = 0; i < sdo_.size; ++i) sdo_.bytes[i] = static_cast<std::uint8_t>(text[i]);
      sdo_.deadline_ns = now_ns + kSdoServerTimeoutNs;
      (void)out.push_back(
          canopen::sdo_initiate_upload_segmented_response(id_, m.at, static_cast<std::uint32_t>(sdo_.size)));
      return;
    }
    case canopen::SdoMessage::Kind::kDownloadRequest: {
      const OdEntry* e = od_.find(m.at.index, m.at.sub);
      if (!e) return abort(od_.has_index(m.at.index) ? canopen::kAbortNoSubIndex : canopen::kAbortNoObject);
      if (e->access != RW::kReadWrite) return abort(canopen::kAbortReadOnly);
      if (e->is_string()) {
        std::uint8_t bytes[4];
        const int n = m.size == 0 ? 4 : m.size;
        for (int i = 0; i < n; ++i) bytes[i] = static_cast<std::uint8_t>(m.value >> (8 * i));
        if (const std::uint32_t code = write_string(*e, bytes, static_cast<std::size_t>(n)); code != 0) {
          return abort(code);
        }
        (void)out.push_back(canopen::sdo_download_response(id_, m.at));
        return;
      }
      if (m.size != 0 && m.size != e->size) return abort(canopen::kAbortLength);
      if (const std::uint32_t code = write_object(m.at.index, m.at.sub, m.value, now_ns, out); code != 0) {
        return abort(code);
      }
      (void)out.push_back(canopen::sdo_download_response(id_, m.at));
      return;
    }
    case canopen::SdoMessage::Kind::kAbort: return;  // the client gave up; the transfer (if any) is dropped
    case canopen::SdoMessage::Kind::kSegmented: return serve_segmented(f, now_ns, out);
    default: return abort(canopen::kAbortCommand);
  }
}

void DriveNode::serve_segmented(const CanFrame& f, std::int64_t now_ns, Outbox& out) noexcept {
  using Kind = canopen::SdoSegmentMessage::Kind;
  using Mode = SdoServerTransfer::Mode;
  ++counters_.sdo_segments;
  const canopen::SdoSegmentMessage m = canopen::decode_sdo_segmented(f, true);
  auto abort = [&](canopen::SdoAddress at, std::uint32_t code) {
    ++counters_.sdo_aborts;
    sdo_.mode = Mode::kIdle;
    (void)out.push_back(canopen::sdo_abort(canopen::sdo_tx_id(id_), at, code));
  };
  switch (m.kind) {
    case Kind::kInitiateDownload: {
      sdo_.mode = Mode::kIdle;  // a new initiate replaces whatever was in progress
      const OdEntry* e = od_.find(m.at.index, m.at.sub);
      if (!e) return abort(m.at, od_.has_index(m.at.index) ? canopen::kAbortNoSubIndex : canopen::kAbortNoObject);
      if (e->access != RW::kReadWrite) return abort(m.at, canopen::kAbortReadOnly);
      const std::size_t room = e->is_string() ? e->capacity : e->size;
      if (m.size_indicated && m.size > room) return abort(m.at, canopen::kAbortLengthTooHigh);
      if (m.size_indicated && !e->is_string() && m.size != e->size) return abort(m.at, canopen::kAbortLength);
      sdo_ = SdoServerTransfer{};
      sdo_.mode = Mode::kDownload;
      sdo_.at = m.at;
      sdo_.size_indicated = m.size_indicated;
      sdo_.size = m.size;
      sdo_.deadline_ns = now_ns + kSdoServerTimeoutNs;
      (void)out.push_back(canopen::sdo_download_response(id_, m.at));
      return;
    }
    case Kind::kDownloadSegment: {
      if (sdo_.mode != Mode::kDownload) return abort(sdo_.at, canopen::kAbortCommand);
      if (m.toggle != sdo_.toggle) return abort(sdo_.at, canopen::kAbortToggle);
      const OdEntry* e = od_.find(sdo_.at.index, sdo_.at.sub);
      if (!e) return abort(sdo_.at, canopen::kAbortNoObject);
      const std::size_t room = e->is_string() ? e->capacity : e->size;
      if (sdo_.done + static_cast<std::size_t>(m.length) > std::min(room, sdo_.bytes.size())) {
        return abort(sdo_.at, canopen::kAbortLengthTooHigh);
      }
      for (int i = 0; i < m.length; ++i) sdo_.bytes[sdo_.done++] = m.data[i];
      sdo_.deadline_ns = now_ns + kSdoServerTimeoutNs;
      const bool toggle = sdo_.toggle;
      sdo_.toggle = !sdo_.toggle;
      if (m.last) {
        if (sdo_.size_indicated && sdo_.done != sdo_.size) return abort(sdo_.at, canopen::kAbortLength);
        std::uint32_t code = 0;
        if (e->is_string()) {
          code = write_string(*e, sdo_.bytes.data(), sdo_.done);
        } else if (sdo_.done != e->size) {
          code = canopen::kAbortLength;
        } else {
          std::uint32_t value = 0;
          for (std::size_t i = 0; i < sdo_.done; ++i) value |= std::uint32_t{sdo_.bytes[i]} << (8 * i);
          code = write_object(sdo_.at.index, sdo_.at.sub, value, now_ns, out);
        }
        if (code != 0) return abort(sdo_.at, code);
        sdo_.mode = Mode::kIdle;
      }
      (void)out.push_back(canopen::sdo_download_segment_response(id_, toggle));
      return;
    }
    case Kind::kUploadSegmentRequest: {
      if (sdo_.mode != Mode::kUpload) return abort(sdo_.at, canopen::kAbortCommand);
      if (m.toggle != sdo_.toggle) return abort(sdo_.at, canopen::kAbortToggle);
      const std::size_t left = sdo_.size - sdo_.done;
      const int n = static_cast<int>(std::min<std::size_t>(left, canopen::kSdoSegmentBytes));
      const bool last = left <= static_cast<std::size_t>(canopen::kSdoSegmentBytes);
      (void)out.push_back(canopen::sdo_upload_segment(id_, sdo_.toggle, sdo_.bytes.data() + sdo_.done, n, last));
      sdo_.done += static_cast<std::size_t>(n);
      sdo_.toggle = !sdo_.toggle;
      sdo_.deadline_ns = now_ns + kSdoServerTimeoutNs;
      if (last) sdo_.mode = Mode::kIdle;
      return;
    }
    default: return abort(sdo_.mode != Mode::kIdle ? sdo_.at : canopen::SdoAddress{}, canopen::kAbortCommand);
  }
}

std::uint32_t DriveNode::write_string(const OdEntry& entry, const std::uint8_t* bytes, std::size_t size) noexcept {
  if (size > entry.capacity) return canopen::kAbortLengthTooHigh;
  char text[255];
  for (std::size_t i = 0; i < size; ++i) text[i] = static_cast<char>(bytes[i]);
  // A VISIBLE_STRING may arrive padded with NULs (expedited frames are 4 bytes): the text ends there.
  std::size_t length = 0;
  while (length < size && text[length] != '\0') ++length;
  return od_.set_string(entry.index, entry.sub, std::string_view(text, length))
             ? 0u
             : static_cast<std::uint32_t>(canopen::kAbortGeneral);
}

std::uint32_t DriveNode::check_mapping(std::uint16_t map_index, std::uint8_t count) noexcept {
  if (count > 4) return canopen::kAbortValueRange;
  int bits = 0;
  for (std::uint8_t s = 1; s <= count; ++s) {
    const std::uint32_t entry = od_.get(map_index, s);
    const OdEntry* target = od_.find(static_cast<std::uint16_t>(entry >> 16), static_cast<std::uint8_t>(entry >> 8));
    if (!target || !target->mappable || (entry & 0xFF) != target->size * 8u) return canopen::kAbortNotMappable;
    bits += static_cast<int>(entry & 0xFF);
  }
  return bits > 64 ? static_cast<std::uint32_t>(canopen::kAbortPdoLength) : 0u;
}

std::uint32_t DriveNode::write_object(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::int64_t now_ns,
                                      Outbox& out) noexcept {
  if (index == 0x1600 || index == 0x1A00) {
    const std::uint16_t comm = index == 0x1600 ? 0x1400 : 0x1800;
    if (!(od_.get(comm, 1) & kPdoDisabled)) return canopen::kAbortDeviceState;  // map only a disabled PDO
    if (sub == 0) {
      if (const std::uint32_t code = check_mapping(index, static_cast<std::uint8_t>(value)); code != 0) return code;
    } else if (od_.get(index, 0) != 0) {
      return canopen::kAbortDeviceState;  // entries change only while the count is 0 (CiA 301)
    } else {
      const OdEntry* target = od_.find(static_cast<std::uint16_t>(value >> 16), static_cast<std::uint8_t>(value >> 8));
      if (!target || !target->mappable || (value & 0xFF) != target->size * 8u) return canopen::kAbortNotMappable;
    }
  } else if ((index == 0x1400 || index == 0x1800) && sub == 1) {
    const std::uint32_t old = od_.get(index, 1);
    const bool was_valid = !(old & kPdoDisabled), now_valid = !(value & kPdoDisabled);
    if (was_valid && now_valid && (old & 0x7FF) != (value & 0x7FF)) return canopen::kAbortValueRange;
    if (value & 0x3FFFF800u) return canopen::kAbortValueRange;           // 29-bit ids are not supported here
    if (index == 0x1800 && !was_valid && now_valid) tpdo_sent_ = false;  // the first TPDO after enabling goes out
  } else if ((index == 0x1400 || index == 0x1800) && sub == 2) {
    // 0 acyclic synchronous, 1..240 every n-th SYNC, 254/255 event-driven; 241..253 are reserved.
    if (value > 240 && value < 0xFE) return canopen::kAbortValueRange;
    if (index == 0x1800) syncs_since_tpdo_ = 0;
  } else if (index == 0x1800 && sub == 3) {
    if (tpdo_enabled()) return canopen::kAbortDeviceState;  // CiA 301: inhibit time only while the PDO is invalid
  } else if (index == cia402::kModesOfOperation) {
    if (static_cast<std::int8_t>(value) != cia402::kModeCyclicSynchronousPosition) return canopen::kAbortValueRange;
    if (model_.personality.mode_display_delay_ns > 0) {
      mode_display_pending_ = true;
      pending_mode_display_ = value;
      mode_display_due_ns_ = now_ns + model_.personality.mode_display_delay_ns;
    } else {
      od_.set(cia402::kModesOfOperationDisplay, 0, value);
    }
  } else if (index == cia402::kControlword) {
    od_.set(index, sub, value);
    write_controlword(static_cast<std::uint16_t>(value), now_ns, out);
    return 0;
  } else if (index == cia402::kInterpolationPeriod && sub == 2) {
    const auto exponent = static_cast<std::int8_t>(value);
    if (exponent < -6 || exponent > -1) return canopen::kAbortValueRange;
  }
  od_.set(index, sub, value);
  return 0;
}

void DriveNode::write_controlword(std::uint16_t cw, std::int64_t now_ns, Outbox& out) noexcept {
  const bool fault_reset_edge = (cw & 0x80) && !(last_controlword_ & 0x80);
  last_controlword_ = cw;
  if (transition_pending_) {  // a real drive finishes the running transition first; the latest command wins
    controlword_latched_ = true;
    latched_controlword_ = cw;
    latched_fault_reset_edge_ = latched_fault_reset_edge_ || fault_reset_edge;
    return;
  }
  command_transition(cw, fault_reset_edge, now_ns, out);
}

void DriveNode::command_transition(std::uint16_t cw, bool fault_reset_edge, std::int64_t now_ns, Outbox& out) noexcept {
  const DriveState next = cia402::apply_controlword(state_, cw, fault_reset_edge);
  if (next == state_) return;
  const bool first_enable = next == DriveState::kOperationEnabled && !commutated_;
  const std::int64_t delay = first_enable && model_.personality.commutation_ns > 0 ? model_.personality.commutation_ns
                                                                                   : model_.personality.transition_ns;
  if (delay <= 0) return enter_state(next, out);
  transition_pending_ = true;
  pending_state_ = next;
  transition_due_ns_ = now_ns + delay;
}

void DriveNode::enter_state(DriveState next, Outbox& out) noexcept {
  const DriveState before = state_;
  state_ = next;
  if (before == DriveState::kFault && state_ != DriveState::kFault) {
    error_code_ = 0;
    following_since_ns_ = -1;
    od_.set(0x603F, 0, 0);
    emergency(canopen::kEmcyNoError, 0, out);  // error reset: the master may clear the error it holds
  }
  if (before != DriveState::kOperationEnabled && state_ == DriveState::kOperationEnabled) {
    // CSP starts from the target the master set (it should be the actual position).
    latched_target_ = static_cast<std::int32_t>(od_.get(cia402::kTargetPosition, 0));
    following_since_ns_ = -1;
    commutated_ = true;
  }
}

void DriveNode::enter_fault(std::uint16_t code, Outbox& out) noexcept {
  state_ = DriveState::kFault;
  transition_pending_ = controlword_latched_ = false;  // a fault overrides what was commanded
  error_code_ = code;
  emergency(code, 0x21, out);  // generic + device profile
}

void DriveNode::receive_rpdo(const CanFrame& f, std::int64_t now_ns, Outbox& out) noexcept {
  const auto count = static_cast<std::uint8_t>(od_.get(0x1600, 0));
  int bytes = 0;
  for (std::uint8_t s = 1; s <= count; ++s) bytes += static_cast<int>(od_.get(0x1600, s) & 0xFF) / 8;
  if (f.len != bytes) {
    ++counters_.bad_pdos;
    emergency(canopen::kEmcyPdoLength, 0x11, out);
    return;
  }
  ++counters_.rpdos;
  rpdo_seen_ = true;
  last_rpdo_ns_ = now_ns;
  rpdo_timeout_reported_ = false;
  std::size_t at = 0;
  for (std::uint8_t s = 1; s <= count; ++s) {
    const std::uint32_t entry = od_.get(0x1600, s);
    const auto index = static_cast<std::uint16_t>(entry >> 16);
    const int n = static_cast<int>(entry & 0xFF) / 8;
    const std::uint32_t v = get_le(f, at, n);
    at += static_cast<std::size_t>(n);
    if (index == cia402::kControlword) {
      if (v != last_controlword_) write_controlword(static_cast<std::uint16_t>(v), now_ns, out);
      od_.set(index, 0, v);
    } else {
      od_.set(index, static_cast<std::uint8_t>(entry >> 8), v);
    }
  }
}

double DriveNode::interpolation_period_s() noexcept {
  if (!od_.has_index(cia402::kInterpolationPeriod)) {
    // Without 0x60C2 the drive interpolates over the SYNC period it measures (4 ms until it has one).
    return measured_sync_period_s_;
  }
  const double value = od_.get(cia402::kInterpolationPeriod, 1);
  const auto exponent = static_cast<std::int8_t>(od_.get(cia402::kInterpolationPeriod, 2));
  return value * std::pow(10.0, exponent);
}

void DriveNode::move_motor(double dt) noexcept {
  double v_des = 0.0;
  if (state_ == DriveState::kOperationEnabled) {
    v_des = std::clamp((latched_target_ - position_) / std::max(model_.lag_s, dt), -model_.v_max, model_.v_max);
  }
  // Other states: brake to rest at a_max (quick stop deceleration).
  const double dv = std::clamp(v_des - velocity_, -model_.a_max * dt, model_.a_max * dt);
  velocity_ += dv;
  position_ += velocity_ * dt;
  // xorshift32: deterministic per node.
  noise_state_ ^= noise_state_ << 13;
  noise_state_ ^= noise_state_ >> 17;
  noise_state_ ^= noise_state_ << 5;
  const int span = 2 * model_.noise_counts + 1;
  noise_ = model_.noise_counts > 0
               ? static_cast<std::int32_t>(noise_state_ % static_cast<std::uint32_t>(span)) - model_.noise_counts
               : 0;
}

void DriveNode::on_sync(std::int64_t now_ns, Outbox& out) noexcept {
  ++counters_.syncs;
  if (counters_.syncs > 1 && now_ns > last_sync_ns_) {
    measured_sync_period_s_ = std::clamp(static_cast<double>(now_ns - last_sync_ns_) * 1e-9, 1e-4, 0.1);
  }
  last_sync_ns_ = now_ns;
  if (state_ == DriveState::kOperationEnabled) {
    const auto target = static_cast<std::int32_t>(od_.get(cia402::kTargetPosition, 0));
    const auto lo = static_cast<std::int32_t>(od_.get(cia402::kSoftwarePositionLimit, 1));
    const auto hi = static_cast<std::int32_t>(od_.get(cia402::kSoftwarePositionLimit, 2));
    if (target < lo || target > hi) {
      ++counters_.refused_targets;
      if (!limit_active_) emergency(canopen::kEmcyReferenceLimit, 0x21, out);  // once per excursion
      limit_active_ = true;
    } else {
      limit_active_ = false;
      latched_target_ = target;
    }
  }
  move_motor(interpolation_period_s());
  if (state_ == DriveState::kOperationEnabled) {
    const double error = std::fabs(latched_target_ - position_);
    if (error > od_.get(cia402::kFollowingErrorWindow, 0)) {
      if (following_since_ns_ < 0) following_since_ns_ = now_ns;
      const std::int64_t allowed = std::int64_t{od_.get(cia402::kFollowingErrorTimeout, 0)} * 1'000'000;
      if (now_ns - following_since_ns_ >= allowed) {
        ++counters_.following_errors;
        enter_fault(canopen::kEmcyFollowingError, out);
      }
    } else {
      following_since_ns_ = -1;
    }
  }
  refresh_process_values();
  if (!tpdo_enabled()) return;
  const std::uint32_t transmission = od_.get(0x1800, 2);
  if (transmission >= 1 && transmission <= 240) {  // every n-th SYNC
    if (++syncs_since_tpdo_ >= transmission) {
      syncs_since_tpdo_ = 0;
      send_tpdo(build_tpdo(), now_ns, out);
    }
  } else if (transmission == 0) {  // acyclic synchronous: at the SYNC after the mapped data changed
    const CanFrame tpdo = build_tpdo();
    if (!tpdo_sent_ || !same_payload(tpdo, last_tpdo_)) send_tpdo(tpdo, now_ns, out);
  }
}

CanFrame DriveNode::build_tpdo() const noexcept {
  CanFrame tpdo;
  tpdo.id = od_.get(0x1800, 1) & 0x7FF;
  const auto count = static_cast<std::uint8_t>(od_.get(0x1A00, 0));
  for (std::uint8_t s = 1; s <= count; ++s) {
    const std::uint32_t entry = od_.get(0x1A00, s);
    const std::uint32_t v = od_.get(static_cast<std::uint16_t>(entry >> 16), static_cast<std::uint8_t>(entry >> 8));
    const int n = static_cast<int>(entry & 0xFF) / 8;
    put_le(tpdo, tpdo.len, n, v);
    tpdo.len = static_cast<std::uint8_t>(tpdo.len + n);
  }
  return tpdo;
}

void DriveNode::send_tpdo(const CanFrame& tpdo, std::int64_t now_ns, Outbox& out) noexcept {
  tpdo_sent_ = true;
  last_tpdo_ = tpdo;
  last_tpdo_ns_ = now_ns;
  ++tpdos_produced_;
  const std::uint32_t every = model_.personality.drop_every_nth_tpdo;
  if (every > 0 && tpdos_produced_ % every == 0) {  // lossy-tpdo: lost on the way, deterministically
    ++counters_.tpdos_dropped;
    return;
  }
  (void)out.push_back(tpdo);
  ++counters_.tpdos;
}

// Transmission types 254/255: on a change of the mapped data, but not sooner than the inhibit time after
// the previous one; and when the event timer runs out without a change.
void DriveNode::event_driven_tpdo(std::int64_t now_ns, Outbox& out) noexcept {
  if (nmt_ != NmtState::kOperational || !tpdo_enabled()) return;
  if (od_.get(0x1800, 2) < 0xFE) return;
  refresh_process_values();
  const CanFrame tpdo = build_tpdo();
  const std::int64_t since = now_ns - last_tpdo_ns_;
  const std::int64_t inhibit_ns = std::int64_t{od_.get(0x1800, 3)} * 100'000;
  const std::int64_t event_ns = std::int64_t{od_.get(0x1800, 5)} * 1'000'000;
  const bool changed = !tpdo_sent_ || !same_payload(tpdo, last_tpdo_);
  if ((changed && (!tpdo_sent_ || since >= inhibit_ns)) || (tpdo_sent_ && event_ns > 0 && since >= event_ns)) {
    send_tpdo(tpdo, now_ns, out);
  }
}

}  // namespace arkin::hal
