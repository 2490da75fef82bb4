#include "hal/can/socketcan_transport.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace arkin::hal {

namespace {

std::string os_error(const std::string& iface, const char* call) {
  return "CAN interface '" + iface + "': " + call + " failed: " + std::strerror(errno);
}

}  // namespace

std::unique_ptr<SocketCanTransport> SocketCanTransport::open(const SocketCanOptions& options, std::string& error) {
  const std::string& iface = options.interface_name;
  if (iface.empty() || iface.size() >= IFNAMSIZ) {
    error = "CAN interface name '" + iface + "' is empty or longer than " + std::to_string(IFNAMSIZ - 1);
    return nullptr;
  }
  const int s = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) {
    error = os_error(iface, "socket(PF_CAN, SOCK_RAW, CAN_RAW)") + " (no SocketCAN in this kernel?)";
    return nullptr;
  }
  auto fail = [&](const char* call) {
    error = os_error(iface, call);
    ::close(s);
    return nullptr;
  };
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, iface.c_str(), iface.size() + 1);
  if (::ioctl(s, SIOCGIFINDEX, &ifr) < 0) return fail("SIOCGIFINDEX (does the interface exist? ip link show)");
  const int ifindex = ifr.ifr_ifindex;
  bool fd = false;
  if (options.want_fd && ::ioctl(s, SIOCGIFMTU, &ifr) == 0 && ifr.ifr_mtu == CANFD_MTU) {
    const int on = 1;
    fd = ::setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof(on)) == 0;
  }
  static_assert(sizeof(can_filter) == sizeof(CanFilter));
  can_filter filters[limits::kMaxFilters];
  for (std::size_t i = 0; i < options.filters.size(); ++i) {
    filters[i].can_id = options.filters[i].id;
    // Data frames only, 11-bit unless the filter's id carries CAN_EFF_FLAG (can_frame.hpp).
    filters[i].can_mask = options.filters[i].mask | CAN_EFF_FLAG | CAN_RTR_FLAG;
  }
  if (!options.filters.empty() &&
      ::setsockopt(s, SOL_CAN_RAW, CAN_RAW_FILTER, filters,
                   static_cast<socklen_t>(options.filters.size() * sizeof(can_filter))) < 0) {
    return fail("setsockopt(CAN_RAW_FILTER)");
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  if (::setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) < 0) {
    return fail("setsockopt(CAN_RAW_ERR_FILTER)");
  }
  const int on = 1;
  if (::setsockopt(s, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on)) < 0) return fail("setsockopt(SO_TIMESTAMPNS)");
  if (options.receive_buffer_bytes > 0) {
    // FORCE passes rmem_max when privileged; else the kernel caps the plain request at rmem_max.
    if (::setsockopt(s, SOL_SOCKET, SO_RCVBUFFORCE, &options.receive_buffer_bytes, sizeof(int)) < 0) {
      (void)::setsockopt(s, SOL_SOCKET, SO_RCVBUF, &options.receive_buffer_bytes, sizeof(int));
    }
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) return fail("bind");
  return std::unique_ptr<SocketCanTransport>(new SocketCanTransport(s, fd));
}

SocketCanTransport::~SocketCanTransport() {
  ::close(socket_);
}

namespace {

// Fills `raw` from `frame`; false when the payload does not fit the frame type.
bool to_raw(const CanFrame& frame, bool fd_enabled, canfd_frame& raw, std::size_t& size) noexcept {
  raw = canfd_frame{};
  raw.can_id = frame.id | ((frame.flags & CanFrame::kExtended) ? CAN_EFF_FLAG : 0u) |
               ((frame.flags & CanFrame::kRemote) ? CAN_RTR_FLAG : 0u) |
               ((frame.flags & CanFrame::kError) ? CAN_ERR_FLAG : 0u);
  const bool fd = (frame.flags & CanFrame::kFd) != 0;
  if ((fd && (!fd_enabled || frame.len > CANFD_MAX_DLEN)) || (!fd && frame.len > CAN_MAX_DLEN)) return false;
  raw.len = frame.len;
  if (fd && (frame.flags & CanFrame::kBitRateSwitch)) raw.flags = CANFD_BRS;
  std::memcpy(raw.data, frame.data.data(), frame.len);
  size = fd ? CANFD_MTU : CAN_MTU;
  return true;
}

}  // namespace

Status SocketCanTransport::send(const CanFrame& frame) noexcept {
  std::size_t sent = 0;
  return send_batch(&frame, 1, sent);
}

Status SocketCanTransport::send_batch(const CanFrame* frames, std::size_t count, std::size_t& sent) noexcept {
  sent = 0;
  canfd_frame raw[kBatch];
  iovec iov[kBatch];
  mmsghdr msgs[kBatch];
  while (sent < count) {
    const std::size_t n = count - sent < kBatch ? count - sent : kBatch;
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t size = 0;
      if (!to_raw(frames[sent + i], fd_, raw[i], size)) {
        return {StatusCode::kInvalidArgument, "CAN payload longer than the interface allows"};
      }
      iov[i] = iovec{&raw[i], size};
      msgs[i] = mmsghdr{};
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
    }
    std::size_t done = 0;
    int attempt = 0;
    while (done < n) {
      const int r = ::sendmmsg(socket_, msgs + done, static_cast<unsigned>(n - done), MSG_DONTWAIT);
      if (r > 0) {
        done += static_cast<std::size_t>(r);
        counters_.sent += static_cast<std::uint64_t>(r);
        continue;
      }
      if (r < 0 && errno == ENOBUFS) {
        ++counters_.enobufs;
      } else if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        ++counters_.eagain;
      } else if (!(r < 0 && errno == EINTR)) {
        ++counters_.send_failures;
        sent += done;
        return {StatusCode::kIoError, "CAN sendmmsg failed"};
      }
      if (attempt++ >= limits::kSendRetries) {
        ++counters_.send_failures;
        sent += done;
        return {StatusCode::kCapacityExceeded, "CAN transmit queue full (ENOBUFS/EAGAIN after retries)"};
      }
      ++counters_.send_retries;
    }
    sent += n;
  }
  return Status::ok();
}

bool SocketCanTransport::refill() noexcept {
  canfd_frame raw[kBatch];
  iovec iov[kBatch];
  alignas(cmsghdr) char control[kBatch][CMSG_SPACE(sizeof(timespec)) * 2];
  mmsghdr msgs[kBatch];
  for (std::size_t i = 0; i < kBatch; ++i) {
    iov[i] = iovec{&raw[i], sizeof(raw[i])};
    msgs[i] = mmsghdr{};
    msgs[i].msg_hdr.msg_iov = &iov[i];
    msgs[i].msg_hdr.msg_iovlen = 1;
    msgs[i].msg_hdr.msg_control = control[i];
    msgs[i].msg_hdr.msg_controllen = sizeof(control[i]);
  }
  const int r = ::recvmmsg(socket_, msgs, kBatch, MSG_DONTWAIT, nullptr);
  rx_at_ = 0;
  rx_count_ = 0;
  if (r <= 0) {
    if (r < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) ++counters_.receive_errors;
    return false;
  }
  for (int i = 0; i < r; ++i) {
    const std::size_t n = msgs[i].msg_len;
    if (n != CAN_MTU && n != CANFD_MTU) {
      ++counters_.receive_errors;
      continue;
    }
    CanFrame out;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msgs[i].msg_hdr); c != nullptr; c = CMSG_NXTHDR(&msgs[i].msg_hdr, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
        timespec ts;
        std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
        out.timestamp_ns = std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
      }
    }
    const bool fd = n == CANFD_MTU;
    const canfd_frame& f = raw[i];
    const std::uint8_t max = fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN;
    out.len = f.len > max ? max : f.len;
    std::memcpy(out.data.data(), f.data, out.len);
    if (f.can_id & CAN_ERR_FLAG) {
      out.id = f.can_id & CAN_ERR_MASK;
      out.flags = CanFrame::kError;
      ++counters_.error_frames;
      apply_error_frame(out, status_);
      continue;
    }
    out.flags =
        static_cast<std::uint8_t>(((f.can_id & CAN_EFF_FLAG) ? CanFrame::kExtended : 0) |
                                  ((f.can_id & CAN_RTR_FLAG) ? CanFrame::kRemote : 0) | (fd ? CanFrame::kFd : 0));
    out.id = f.can_id & ((f.can_id & CAN_EFF_FLAG) ? CAN_EFF_MASK : CAN_SFF_MASK);
    rx_[rx_count_++] = out;
  }
  return true;
}

bool SocketCanTransport::receive(CanFrame& out) noexcept {
  // Bounded: a batch of only error frames is followed by at most a few more refills.
  for (int budget = 8; budget > 0; --budget) {
    if (rx_at_ < rx_count_) {
      out = rx_[rx_at_++];
      ++counters_.received;
      return true;
    }
    if (!refill()) return false;
  }
  return false;
}

void SocketCanTransport::wait_readable(std::int64_t timeout_ns) noexcept {
  pollfd p{socket_, POLLIN, 0};
  timespec ts{static_cast<time_t>(timeout_ns / 1'000'000'000), static_cast<long>(timeout_ns % 1'000'000'000)};
  (void)::ppoll(&p, 1, &ts, nullptr);
}

}  // namespace arkin::hal
