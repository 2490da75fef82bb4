#include "hal/can/loopback_bus.hpp"

namespace arkin::hal {

LoopbackBus::LoopbackBus(int endpoints) noexcept
    : endpoints_(endpoints < 1 ? 1
                               : (endpoints > static_cast<int>(limits::kMaxLoopbackEndpoints)
                                      ? static_cast<int>(limits::kMaxLoopbackEndpoints)
                                      : endpoints)) {
  for (int i = 0; i < endpoints_; ++i) {
    endpoint(i).bus_ = this;
    endpoint(i).index_ = i;
  }
}

void LoopbackBus::inject_error(int from, std::uint32_t error_class, std::array<std::uint8_t, 8> data) noexcept {
  CanFrame frame;
  frame.id = error_class;
  frame.flags = CanFrame::kError;
  frame.len = 8;
  for (std::size_t i = 0; i < 8; ++i) frame.data[i] = data[i];
  for (int to = 0; to < endpoints_; ++to) {
    (void)ring(from, to).try_push(frame);  // an error frame may be lost when a receiver is full, as in the kernel
  }
}

Status LoopbackEndpoint::set_filters(const CanFilter* filters, std::size_t count) noexcept {
  filters_.clear();
  for (std::size_t i = 0; i < count; ++i) {
    if (!filters_.push_back(filters[i])) return {StatusCode::kCapacityExceeded, "more CAN filters than kMaxFilters"};
  }
  return Status::ok();
}

bool LoopbackEndpoint::accepts(const CanFrame& frame) const noexcept {
  if (filters_.empty()) return true;
  // As CAN_RAW_FILTER with the EFF flag in the mask: a filter takes 11-bit or 29-bit frames, never both.
  const std::uint32_t id = frame.id | ((frame.flags & CanFrame::kExtended) ? 0x80000000u : 0u);
  for (const CanFilter& f : filters_) {
    const std::uint32_t mask = f.mask | 0x80000000u;
    if ((id & mask) == (f.id & mask)) return true;
  }
  return false;
}

Status LoopbackEndpoint::send(const CanFrame& frame) noexcept {
  if (frame.len > 64 || (!(frame.flags & CanFrame::kFd) && frame.len > 8)) {
    return {StatusCode::kInvalidArgument, "CAN payload longer than the frame type allows"};
  }
  for (int to = 0; to < bus_->endpoints_; ++to) {
    if (to == index_) continue;
    if (!bus_->ring(index_, to).try_push(frame)) {
      bus_->endpoint(to).overflows_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  ++counters_.sent;
  return Status::ok();
}

bool LoopbackEndpoint::receive(CanFrame& out) noexcept {
  const int n = bus_->endpoints_;
  // Bounded: every pending frame is looked at once at most per call. Frames from one sender keep their
  // order; the ring (from, from) carries error frames an endpoint injects for itself.
  for (std::size_t budget = limits::kRxQueue * limits::kMaxLoopbackEndpoints; budget > 0; --budget) {
    bool any = false;
    for (int k = 0; k < n; ++k) {
      const int from = (next_source_ + k) % n;
      if (!bus_->ring(from, index_).try_pop(out)) continue;
      any = true;
      next_source_ = (from + 1) % n;
      if (out.flags & CanFrame::kError) {
        ++counters_.error_frames;
        apply_error_frame(out, status_);
        break;  // look again
      }
      if (!accepts(out)) {
        ++filtered_;
        break;
      }
      ++counters_.received;
      return true;
    }
    if (!any) return false;
  }
  return false;
}

}  // namespace arkin::hal
