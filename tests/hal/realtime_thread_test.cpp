// Realtime setup helpers: the CPU wake-up latency request is in force exactly while its holder lives.
#include "hal/realtime/realtime_thread.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <optional>

namespace arkin::hal {
namespace {

// The kernel's current aggregate request, in microseconds (reading the device gives it), if readable.
std::optional<std::int32_t> current_request_us() {
  const int fd = ::open("/dev/cpu_dma_latency", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  std::int32_t value = 0;
  const bool ok = ::read(fd, &value, sizeof value) == static_cast<ssize_t>(sizeof value);
  ::close(fd);
  return ok ? std::optional<std::int32_t>(value) : std::nullopt;
}

TEST(CpuWakeupLatencyHold, RequestLastsAsLongAsTheHolder) {
  const std::optional<std::int32_t> before = current_request_us();
  {
    CpuWakeupLatencyHold hold(0);
    if (!hold.held()) {
      // Not permitted here (no root): the degraded mode is a clear message and an unchanged request.
      EXPECT_NE(hold.message().find("not held"), std::string::npos) << hold.message();
      EXPECT_EQ(current_request_us(), before);
      return;
    }
    EXPECT_EQ(hold.message(), "CPU wake-up latency: held at 0 us");
    ASSERT_TRUE(current_request_us().has_value());
    EXPECT_EQ(*current_request_us(), 0);
  }
  ASSERT_TRUE(before.has_value());
  EXPECT_EQ(current_request_us(), before) << "the request must end with its holder";
}

}  // namespace
}  // namespace arkin::hal
