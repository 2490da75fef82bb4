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

}  // namespace

DriveNode::DriveNode(int node_id, const DriveModel& model, const ArmModel& arm) noexcept
    : id_(node_id), model_(model), position_(model.initial_counts), latched_target_(model.initial_counts) {
  noise_state_ = 0x9E3779B9u ^ static_cast<std::uint32_t>(node_id * 7919);
  build_dictionary(arm);
}

void DriveNode::build_dictionary(const ArmModel& arm) noexcept {
  ObjectDictionary& od = od_;
  od.add(0x1000, 0, 4, RW::kReadOnly, 0x00020192);  // CiA 402 device, servo drive
  od.add(0x1001, 0, 1, RW::kReadOnly, 0);           // error register
  od.add(0x1016, 0, 1, RW::kReadOnly, 1);
  od.add(0x1016, 1, 4, RW::kReadWrite, 0);  // consumer: (master node << 16) | time ms; 0 = off
  od.add(0x1017, 0, 2, RW::kReadWrite, 0);  // producer heartbeat time, ms
  od.add(0x1018, 0, 1, RW::kReadOnly, 4);
  od.add(0x1018, 1, 4, RW::kReadOnly, arm.vendor_id);
  od.add(0x1018, 2, 4, RW::kReadOnly, arm.product_code);
  od.add(0x1018, 3, 4, RW::kReadOnly, arm.revision);
  od.add(0x1018, 4, 4, RW::kReadOnly, 0x5A000000u | static_cast<std::uint32_t>(id_));  // serial
  od.add(0x1400, 0, 1, RW::kReadOnly, 2);
  od.add(0x1400, 1, 4, RW::kReadWrite, kPdoDisabled | canopen::rpdo1_id(id_));
  od.add(0x1400, 2, 1, RW::kReadWrite, 0xFF);
  od.add(0x1600, 0, 1, RW::kReadWrite, 0);
  for (std::uint8_t s = 1; s <= 4; ++s) od.add(0x1600, s, 4, RW::kReadWrite, 0);
  od.add(0x1800, 0, 1, RW::kReadOnly, 2);
  od.add(0x1800, 1, 4, RW::kReadWrite, kPdoDisabled | canopen::tpdo1_id(id_));
  od.add(0x1800, 2, 1, RW::kReadWrite, 0xFF);
  od.add(0x1A00, 0, 1, RW::kReadWrite, 0);
  for (std::uint8_t s = 1; s <= 4; ++s) od.add(0x1A00, s, 4, RW::kReadWrite, 0);
  od.add(0x603F, 0, 2, RW::kReadOnly, 0);  // error code
  od.add(cia402::kControlword, 0, 2, RW::kReadWrite, 0, true);
  od.add(cia402::kStatusword, 0, 2, RW::kReadOnly, 0, true);
  od.add(cia402::kModesOfOperation, 0, 1, RW::kReadWrite, 0, true);
  od.add(cia402::kModesOfOperationDisplay, 0, 1, RW::kReadOnly, 0, true);
  od.add(cia402::kPositionActual, 0, 4, RW::kReadOnly, 0, true);
  od.add(cia402::kFollowingErrorWindow, 0, 4, RW::kReadWrite, model_.following_window);
  od.add(cia402::kFollowingErrorTimeout, 0, 2, RW::kReadWrite, model_.following_timeout_ms);
  od.add(cia402::kTargetPosition, 0, 4, RW::kReadWrite, static_cast<std::uint32_t>(latched_target_), true);
  od.add(cia402::kSoftwarePositionLimit, 0, 1, RW::kReadOnly, 2);
  od.add(cia402::kSoftwarePositionLimit, 1, 4, RW::kReadWrite, static_cast<std::uint32_t>(model_.min_counts));
  od.add(cia402::kSoftwarePositionLimit, 2, 4, RW::kReadWrite, static_cast<std::uint32_t>(model_.max_counts));
  od.add(cia402::kInterpolationPeriod, 0, 1, RW::kReadOnly, 2);
  od.add(cia402::kInterpolationPeriod, 1, 1, RW::kReadWrite, 4);
  od.add(cia402::kInterpolationPeriod, 2, 1, RW::kReadWrite, static_cast<std::uint8_t>(-3));
}

std::uint32_t DriveNode::master_heartbeat_id() const noexcept {
  return canopen::kHeartbeatBase + ((od_.get(0x1016, 1) >> 16) & 0x7F);
}

void DriveNode::reset_communication() noexcept {
  od_.set(0x1016, 1, 0);
  od_.set(0x1017, 0, 0);
  od_.set(0x1400, 1, kPdoDisabled | canopen::rpdo1_id(id_));
  od_.set(0x1400, 2, 0xFF);
  od_.set(0x1800, 1, kPdoDisabled | canopen::tpdo1_id(id_));
  od_.set(0x1800, 2, 0xFF);
  od_.set(0x1600, 0, 0);
  od_.set(0x1A00, 0, 0);
  master_heartbeat_seen_ = false;
  nmt_ = NmtState::kBootUp;
  boot_pending_ = true;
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
    (void)out.push_back(make_frame(canopen::heartbeat_id(id_), {0x00}));  // boot-up
    next_heartbeat_ns_ = now_ns;
    return;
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
        state_ = DriveState::kSwitchOnDisabled;
        error_code_ = 0;
        od_.set(0x1001, 0, 0);
        od_.set(0x603F, 0, 0);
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
    if (nmt_ != NmtState::kStopped && nmt_ != NmtState::kBootUp) serve_sdo(f, out);
    return;
  }
  if (f.id == canopen::rpdo1_id(id_)) {
    if (nmt_ == NmtState::kOperational && rpdo_enabled()) receive_rpdo(f, out);
    return;
  }
  if (od_.get(0x1016, 1) != 0 && f.id == master_heartbeat_id()) {
    if (f.len == 1) {
      master_heartbeat_seen_ = true;
      master_heartbeat_ns_ = now_ns;
    }
  }
}

void DriveNode::serve_sdo(const CanFrame& f, Outbox& out) noexcept {
  ++counters_.sdo_requests;
  const canopen::SdoMessage m = canopen::decode_sdo(f, true);
  const std::uint32_t reply_id = canopen::sdo_tx_id(id_);
  auto abort = [&](std::uint32_t code) {
    ++counters_.sdo_aborts;
    (void)out.push_back(canopen::sdo_abort(reply_id, m.at, code));
  };
  switch (m.kind) {
    case canopen::SdoMessage::Kind::kUploadRequest: {
      if (m.at.index == cia402::kStatusword) od_.set(cia402::kStatusword, 0, statusword());
      if (m.at.index == cia402::kPositionActual) {
        od_.set(cia402::kPositionActual, 0, static_cast<std::uint32_t>(position_counts()));
      }
      const OdEntry* e = od_.find(m.at.index, m.at.sub);
      if (!e) return abort(od_.has_index(m.at.index) ? canopen::kAbortNoSubIndex : canopen::kAbortNoObject);
      (void)out.push_back(canopen::sdo_upload_response(id_, m.at, e->value, e->size));
      return;
    }
    case canopen::SdoMessage::Kind::kDownloadRequest: {
      const OdEntry* e = od_.find(m.at.index, m.at.sub);
      if (!e) return abort(od_.has_index(m.at.index) ? canopen::kAbortNoSubIndex : canopen::kAbortNoObject);
      if (e->access == RW::kReadOnly) return abort(canopen::kAbortReadOnly);
      if (m.size != 0 && m.size != e->size) return abort(canopen::kAbortLength);
      if (const std::uint32_t code = write_object(m.at.index, m.at.sub, m.value, e->size); code != 0) {
        return abort(code);
      }
      (void)out.push_back(canopen::sdo_download_response(id_, m.at));
      return;
    }
    case canopen::SdoMessage::Kind::kAbort: return;  // the client gave up; nothing is in progress here
    case canopen::SdoMessage::Kind::kSegmented: return abort(canopen::kAbortUnsupportedAccess);
    default: return abort(canopen::kAbortCommand);
  }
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

std::uint32_t DriveNode::write_object(std::uint16_t index, std::uint8_t sub, std::uint32_t value, int size) noexcept {
  (void)size;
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
    if (value & 0x3FFFF800u) return canopen::kAbortValueRange;  // 29-bit ids are not supported here
  } else if ((index == 0x1400 || index == 0x1800) && sub == 2) {
    if (value != 1 && value < 0xFE) return canopen::kAbortValueRange;  // synchronous every SYNC or event-driven
  } else if (index == cia402::kModesOfOperation) {
    if (static_cast<std::int8_t>(value) != cia402::kModeCyclicSynchronousPosition) return canopen::kAbortValueRange;
    od_.set(cia402::kModesOfOperationDisplay, 0, value);
  } else if (index == cia402::kControlword) {
    od_.set(index, sub, value);
    write_controlword(static_cast<std::uint16_t>(value));
    return 0;
  } else if (index == cia402::kInterpolationPeriod && sub == 2) {
    const auto exponent = static_cast<std::int8_t>(value);
    if (exponent < -6 || exponent > -1) return canopen::kAbortValueRange;
  }
  od_.set(index, sub, value);
  return 0;
}

void DriveNode::write_controlword(std::uint16_t cw) noexcept {
  const bool fault_reset_edge = (cw & 0x80) && !(last_controlword_ & 0x80);
  last_controlword_ = cw;
  const DriveState before = state_;
  state_ = cia402::apply_controlword(state_, cw, fault_reset_edge);
  if (before == DriveState::kFault && state_ != DriveState::kFault) {
    error_code_ = 0;
    following_since_ns_ = -1;
    od_.set(0x603F, 0, 0);
    od_.set(0x1001, 0, 0);
  }
  if (before != DriveState::kOperationEnabled && state_ == DriveState::kOperationEnabled) {
    // CSP starts from the target the master set (it should be the actual position).
    latched_target_ = static_cast<std::int32_t>(od_.get(cia402::kTargetPosition, 0));
    following_since_ns_ = -1;
  }
}

void DriveNode::receive_rpdo(const CanFrame& f, Outbox& out) noexcept {
  const auto count = static_cast<std::uint8_t>(od_.get(0x1600, 0));
  int bytes = 0;
  for (std::uint8_t s = 1; s <= count; ++s) bytes += static_cast<int>(od_.get(0x1600, s) & 0xFF) / 8;
  if (f.len != bytes) {
    ++counters_.bad_pdos;
    emergency(canopen::kEmcyPdoLength, 0x11, out);
    return;
  }
  ++counters_.rpdos;
  std::size_t at = 0;
  for (std::uint8_t s = 1; s <= count; ++s) {
    const std::uint32_t entry = od_.get(0x1600, s);
    const auto index = static_cast<std::uint16_t>(entry >> 16);
    const int n = static_cast<int>(entry & 0xFF) / 8;
    const std::uint32_t v = get_le(f, at, n);
    at += static_cast<std::size_t>(n);
    if (index == cia402::kControlword) {
      if (v != last_controlword_) write_controlword(static_cast<std::uint16_t>(v));
      od_.set(index, 0, v);
    } else {
      od_.set(index, static_cast<std::uint8_t>(entry >> 8), v);
    }
  }
}

double DriveNode::interpolation_period_s() noexcept {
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
        state_ = DriveState::kFault;
        error_code_ = canopen::kEmcyFollowingError;
        emergency(canopen::kEmcyFollowingError, 0x21, out);  // generic + device profile
      }
    } else {
      following_since_ns_ = -1;
    }
  }
  od_.set(cia402::kStatusword, 0, statusword());
  od_.set(cia402::kPositionActual, 0, static_cast<std::uint32_t>(position_counts()));
  const std::uint32_t transmission = od_.get(0x1800, 2);
  if (tpdo_enabled() && transmission == 1) {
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
    (void)out.push_back(tpdo);
    ++counters_.tpdos;
  }
}

}  // namespace arkin::hal
