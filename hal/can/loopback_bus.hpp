// An in-process CAN bus: up to limits::kMaxLoopbackEndpoints transports that see each other's frames,
// as processes on one vcan interface do (a sender never receives its own frames).
//
// Every (sender, receiver) pair has its own single-producer/single-consumer ring, so each endpoint may
// be driven by its own thread without locks; in single-threaded tests the bus is fully deterministic.
// Build the bus at start-up (it is large: make it with std::make_unique); send/receive never allocate.
#pragma once

#include <array>
#include <atomic>
#include <memory>

#include "base/spsc_ring.hpp"
#include "base/static_vector.hpp"
#include "hal/can/can_transport.hpp"
#include "hal/limits.hpp"

namespace arkin::hal {

class LoopbackBus;

class LoopbackEndpoint final : public CanTransport {
 public:
  Status send(const CanFrame& frame) noexcept override;
  bool receive(CanFrame& out) noexcept override;
  // Loopback: nothing to wait for (callers drive the other side themselves).
  void wait_readable(std::int64_t /*timeout_ns*/) noexcept override {}
  [[nodiscard]] const TransportCounters& counters() const noexcept override { return counters_; }
  [[nodiscard]] const BusStatus& bus_status() const noexcept override { return status_; }
  [[nodiscard]] int max_payload() const noexcept override { return 64; }

  // Acceptance filters as CAN_RAW_FILTER; none set = accept everything. Start-up only (not thread-safe
  // against a concurrent sender).
  Status set_filters(const CanFilter* filters, std::size_t count) noexcept;
  // Frames a receive filter dropped (SocketCAN drops them in the kernel, uncounted; here we can count).
  [[nodiscard]] std::uint64_t filtered() const noexcept { return filtered_; }
  // Frames lost because this endpoint's queue was full (a receiver that stopped reading, like a dead
  // process on vcan, loses frames; it never blocks the senders).
  [[nodiscard]] std::uint64_t overflows() const noexcept { return overflows_.load(std::memory_order_relaxed); }

 private:
  friend class LoopbackBus;
  [[nodiscard]] bool accepts(const CanFrame& frame) const noexcept;

  LoopbackBus* bus_ = nullptr;
  int index_ = 0;
  int next_source_ = 0;  // round-robin over senders
  StaticVector<CanFilter, limits::kMaxFilters> filters_;
  TransportCounters counters_;
  BusStatus status_;
  std::uint64_t filtered_ = 0;
  std::atomic<std::uint64_t> overflows_{0};  // written by senders
};

class LoopbackBus {
 public:
  explicit LoopbackBus(int endpoints) noexcept;
  LoopbackBus(const LoopbackBus&) = delete;
  LoopbackBus& operator=(const LoopbackBus&) = delete;

  [[nodiscard]] int endpoints() const noexcept { return endpoints_; }
  LoopbackEndpoint& endpoint(int i) noexcept { return endpoints_storage_[static_cast<std::size_t>(i)]; }

  // Puts an error frame (CAN_ERR_* class bits in `id`) in front of every endpoint, as a controller's
  // driver would. Call from the thread that sends on endpoint `from`.
  void inject_error(int from, std::uint32_t error_class, std::array<std::uint8_t, 8> data) noexcept;

 private:
  friend class LoopbackEndpoint;
  using Ring = SpscRing<CanFrame, limits::kRxQueue>;
  Ring& ring(int from, int to) noexcept {
    return rings_[static_cast<std::size_t>(from) * limits::kMaxLoopbackEndpoints + static_cast<std::size_t>(to)];
  }

  int endpoints_;
  std::array<LoopbackEndpoint, limits::kMaxLoopbackEndpoints> endpoints_storage_{};
  std::array<Ring, limits::kMaxLoopbackEndpoints * limits::kMaxLoopbackEndpoints> rings_{};
};

}  // namespace arkin::hal
