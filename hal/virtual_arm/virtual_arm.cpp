#include "hal/virtual_arm/virtual_arm.hpp"

#include <cstdio>

#include "hal/canopen/cob_id.hpp"

namespace arkin::hal {

VirtualArm::VirtualArm(const ArmModel& model, CanTransport& bus) : bus_(bus) {
  count_ = model.nodes > limits::kMaxNodes ? limits::kMaxNodes : model.nodes;
  for (std::size_t j = 0; j < count_; ++j) nodes_[j] = DriveNode(model.node_ids[j], model.drives[j], model);
}

const DriveNode* VirtualArm::find(int id) const noexcept {
  for (std::size_t j = 0; j < count_; ++j) {
    if (nodes_[j].id() == id) return &nodes_[j];
  }
  return nullptr;
}

StaticVector<CanFilter, limits::kMaxFilters> VirtualArm::filters(int master_node_id) const noexcept {
  StaticVector<CanFilter, limits::kMaxFilters> f;
  (void)f.push_back({canopen::kNmt, 0x7FF});
  (void)f.push_back({canopen::kSync, 0x7FF});
  (void)f.push_back({canopen::heartbeat_id(master_node_id), 0x7FF});
  for (std::size_t j = 0; j < count_; ++j) {
    (void)f.push_back({canopen::rpdo1_id(nodes_[j].id()), 0x7FF});
    (void)f.push_back({canopen::sdo_rx_id(nodes_[j].id()), 0x7FF});
  }
  return f;
}

void VirtualArm::flush(Outbox& out) noexcept {
  std::size_t sent = 0;
  if (!bus_.send_batch(out.data(), out.size(), sent)) send_failures_ += out.size() - sent;
  frames_out_ += sent;
  if (observer_) {
    for (std::size_t i = 0; i < sent; ++i) observer_(out[i], true);
  }
  out.clear();
}

void VirtualArm::step(std::int64_t now_ns) noexcept {
  Outbox out;
  CanFrame f;
  for (std::size_t budget = limits::kDrainPerCycle; budget > 0 && bus_.receive(f); --budget) {
    ++frames_in_;
    if (observer_) observer_(f, false);
    for (std::size_t j = 0; j < count_; ++j) {
      nodes_[j].handle(f, now_ns, out);
      if (out.size() + 8 > out.capacity()) flush(out);
    }
  }
  for (std::size_t j = 0; j < count_; ++j) nodes_[j].tick(now_ns, out);
  flush(out);
}

std::size_t VirtualArm::format_status(char* out, std::size_t capacity) const noexcept {
  std::size_t at = 0;
  auto put = [&](const char* fmt, auto... args) {
    if (at >= capacity) return;
    const int n = std::snprintf(out + at, capacity - at, fmt, args...);
    if (n > 0) at = std::min(capacity - 1, at + static_cast<std::size_t>(n));
  };
  put("arkin-arm: in %llu out %llu send-failures %llu", static_cast<unsigned long long>(frames_in_),
      static_cast<unsigned long long>(frames_out_), static_cast<unsigned long long>(send_failures_));
  for (std::size_t j = 0; j < count_; ++j) {
    const DriveNode& n = nodes_[j];
    put(" | %d %s %s pos %d syncs %llu gaps %llu rpdos %llu emcy %llu", n.id(), canopen::to_string(n.nmt()),
        cia402::to_string(n.state()), n.position_counts(), static_cast<unsigned long long>(n.counters().syncs),
        static_cast<unsigned long long>(n.counters().sync_gaps), static_cast<unsigned long long>(n.counters().rpdos),
        static_cast<unsigned long long>(n.counters().emcy_sent));
  }
  return at;
}

}  // namespace arkin::hal
