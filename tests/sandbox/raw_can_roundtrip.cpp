// Sends a frame on vcan0 through one raw AF_CAN socket and receives it on another, checking the kernel
// really carries SocketCAN traffic in the sandbox. Exit 0 on success; a message and exit 1 otherwise.
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace {

int open_raw(const char* iface) {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    std::fprintf(stderr, "socket(PF_CAN): %s\n", std::strerror(errno));
    return -1;
  }
  ifreq request{};
  std::snprintf(request.ifr_name, IFNAMSIZ, "%s", iface);
  if (ioctl(fd, SIOCGIFINDEX, &request) < 0) {
    std::fprintf(stderr, "SIOCGIFINDEX %s: %s\n", iface, std::strerror(errno));
    close(fd);
    return -1;
  }
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = request.ifr_ifindex;
  if (bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) < 0) {
    std::fprintf(stderr, "bind %s: %s\n", iface, std::strerror(errno));
    close(fd);
    return -1;
  }
  return fd;
}

}  // namespace

int main(int argc, char** argv) {
  const char* iface = argc > 1 ? argv[1] : "vcan0";
  const int tx = open_raw(iface);
  const int rx = open_raw(iface);
  if (tx < 0 || rx < 0) {
    return 1;
  }
  // The receiver only takes COB-ID 0x181, so the frame below must pass the kernel's filter.
  can_filter filter{0x181, CAN_SFF_MASK};
  setsockopt(rx, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof(filter));

  can_frame sent{};
  sent.can_id = 0x181;
  sent.len = 8;
  for (int i = 0; i < 8; ++i) {
    sent.data[i] = static_cast<__u8>(0xA0 + i);
  }
  can_frame other{};
  other.can_id = 0x7FF;  // filtered out
  other.len = 1;
  if (write(tx, &other, sizeof(other)) != sizeof(other) || write(tx, &sent, sizeof(sent)) != sizeof(sent)) {
    std::fprintf(stderr, "write: %s\n", std::strerror(errno));
    return 1;
  }
  pollfd waiting{rx, POLLIN, 0};
  if (poll(&waiting, 1, 2000) != 1) {
    std::fprintf(stderr, "no frame received within 2 s\n");
    return 1;
  }
  can_frame received{};
  if (read(rx, &received, sizeof(received)) != sizeof(received)) {
    std::fprintf(stderr, "read: %s\n", std::strerror(errno));
    return 1;
  }
  if (received.can_id != sent.can_id || received.len != sent.len || std::memcmp(received.data, sent.data, 8) != 0) {
    std::fprintf(stderr, "received frame differs: id %x len %d\n", received.can_id, received.len);
    return 1;
  }
  std::printf("raw AF_CAN round trip on %s: ok (id 0x%03X, 8 bytes, filter held 0x7FF back)\n", iface, received.can_id);
  close(tx);
  close(rx);
  return 0;
}
