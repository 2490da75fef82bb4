// The `candump -L` log line, "(1700000000.123456) vcan0 181#0102030405060708", that candump, canplayer and
// python-can read and write. Formatting writes into a caller's buffer (no heap).
#pragma once

#include <cstddef>
#include <string_view>

#include "hal/can/can_frame.hpp"

namespace arkin::hal {

// Longest line: "(" 20 "." 6 ") " iface(15) " " 8 "##" 1 + 128 hex + "\n" < 200.
inline constexpr std::size_t kCandumpLineMax = 200;

// Writes one line (with '\n') for `frame` received/sent at `time_ns` (CLOCK_REALTIME ns) on `iface`.
// Returns the length written (0 if `capacity` is too small).
std::size_t format_candump_line(const CanFrame& frame, std::int64_t time_ns, std::string_view iface, char* out,
                                std::size_t capacity) noexcept;

// Parses one line; false when it is not a candump -L data/error frame line. `time_ns`, `iface` optional.
bool parse_candump_line(std::string_view line, CanFrame& frame, std::int64_t* time_ns = nullptr,
                        std::string_view* iface = nullptr) noexcept;

}  // namespace arkin::hal
