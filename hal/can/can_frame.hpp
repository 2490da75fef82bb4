// One CAN frame as the HAL passes it around: classic (0..8 bytes) or CAN FD (0..64 bytes).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>

namespace arkin::hal {

struct CanFrame {
  enum Flags : std::uint8_t {
    kExtended = 1u << 0,  // 29-bit identifier
    kRemote = 1u << 1,    // remote transmission request (classic only)
    kError = 1u << 2,     // error frame: id holds the CAN_ERR_* class bits, data the details (linux/can/error.h)
    kFd = 1u << 3,        // CAN FD frame
    kBitRateSwitch = 1u << 4,
  };
  std::uint32_t id = 0;  // 11- or 29-bit identifier, no flag bits
  std::uint8_t len = 0;  // payload bytes
  std::uint8_t flags = 0;
  std::array<std::uint8_t, 64> data{};
  std::int64_t timestamp_ns = 0;  // receive time from the kernel (CLOCK_REALTIME ns); 0 when unknown
};

// A frame from id and bytes (classic data frame).
inline CanFrame make_frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) noexcept {
  CanFrame frame;
  frame.id = id;
  for (std::uint8_t b : bytes) {
    if (frame.len < 8) frame.data[frame.len++] = b;
  }
  return frame;
}

// Little-endian payload access (CANopen is little-endian). `bytes` (0..4) of v at data[at], and back.
inline void put_le(CanFrame& f, std::size_t at, int bytes, std::uint32_t v) noexcept {
  for (int i = 0; i < bytes; ++i) f.data[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint32_t get_le(const CanFrame& f, std::size_t at, int bytes) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= std::uint32_t{f.data[at + static_cast<std::size_t>(i)]} << (8 * i);
  return v;
}
inline void put_u16(CanFrame& f, int at, std::uint16_t v) noexcept {
  put_le(f, static_cast<std::size_t>(at), 2, v);
}
inline void put_u32(CanFrame& f, int at, std::uint32_t v) noexcept {
  put_le(f, static_cast<std::size_t>(at), 4, v);
}
inline std::uint16_t get_u16(const CanFrame& f, int at) noexcept {
  return static_cast<std::uint16_t>(get_le(f, static_cast<std::size_t>(at), 2));
}
inline std::uint32_t get_u32(const CanFrame& f, int at) noexcept {
  return get_le(f, static_cast<std::size_t>(at), 4);
}

// An acceptance filter: a frame passes when (id & mask) == (filter.id & mask), as CAN_RAW_FILTER does. A filter
// passes 11-bit frames; with bit 31 set in `id` (CAN_EFF_FLAG) it passes 29-bit frames instead.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0x7FF;
};

}  // namespace arkin::hal
