// SocketCAN raw-socket transport (Linux): one CAN_RAW socket bound to an interface by name.
//
// - CAN_RAW_FILTER holds exactly the identifiers the owner uses; the kernel drops everything else.
// - Error frames are enabled (CAN_RAW_ERR_FILTER = all classes) and decoded into bus_status().
// - Receive timestamps come from the kernel (SO_TIMESTAMPNS via recvmsg), CLOCK_REALTIME ns.
// - Sends are non-blocking: EAGAIN/ENOBUFS are counted and re-tried at once, at most kSendRetries times.
// - CAN FD is switched on when the interface's MTU is CANFD_MTU and the caller asks for it.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "base/static_vector.hpp"
#include "hal/can/can_transport.hpp"
#include "hal/limits.hpp"

namespace arkin::hal {

struct SocketCanOptions {
  std::string interface_name;                            // "vcan0", "can0"
  StaticVector<CanFilter, limits::kMaxFilters> filters;  // empty: receive everything
  bool want_fd = false;                                  // use CAN FD if the MTU allows
  int receive_buffer_bytes = 0;                          // SO_RCVBUF (0: kernel default)
};

class SocketCanTransport final : public CanTransport {
 public:
  // Start-up: opens and binds the socket; errors name the interface and the failing call.
  static std::unique_ptr<SocketCanTransport> open(const SocketCanOptions& options, std::string& error);
  ~SocketCanTransport() override;
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;

  Status send(const CanFrame& frame) noexcept override;
  // sendmmsg: one syscall for a cycle's frames; a partial send is continued with the same bounded retry.
  Status send_batch(const CanFrame* frames, std::size_t count, std::size_t& sent) noexcept override;
  bool receive(CanFrame& out) noexcept override;
  void wait_readable(std::int64_t timeout_ns) noexcept override;
  [[nodiscard]] const TransportCounters& counters() const noexcept override { return counters_; }
  [[nodiscard]] const BusStatus& bus_status() const noexcept override { return status_; }
  [[nodiscard]] int max_payload() const noexcept override { return fd_ ? 64 : 8; }
  [[nodiscard]] int fd() const noexcept { return socket_; }

 private:
  SocketCanTransport(int socket, bool fd) noexcept : socket_(socket), fd_(fd) {}
  static constexpr std::size_t kBatch = 32;
  bool refill() noexcept;  // one recvmmsg into rx_
  int socket_;
  bool fd_;
  std::array<CanFrame, kBatch> rx_{};  // received, not yet taken (recvmmsg batches)
  std::size_t rx_at_ = 0, rx_count_ = 0;
  TransportCounters counters_;
  BusStatus status_;
};

}  // namespace arkin::hal
