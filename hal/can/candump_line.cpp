#include "hal/can/candump_line.hpp"

#include <cstdio>

namespace arkin::hal {

namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::size_t format_candump_line(const CanFrame& frame, std::int64_t time_ns, std::string_view iface, char* out,
                                std::size_t capacity) noexcept {
  if (capacity < kCandumpLineMax || iface.size() > 15) return 0;
  const long long sec = time_ns / 1'000'000'000;
  const long long usec = (time_ns % 1'000'000'000) / 1000;
  int n =
      std::snprintf(out, capacity, "(%010lld.%06lld) %.*s ", sec, usec, static_cast<int>(iface.size()), iface.data());
  if (n < 0) return 0;
  std::size_t at = static_cast<std::size_t>(n);
  // Error frames are written with the CAN_ERR_FLAG bit in an 8-digit id, as candump does.
  const bool eight = (frame.flags & (CanFrame::kExtended | CanFrame::kError)) != 0;
  const std::uint32_t id = (frame.flags & CanFrame::kError) ? (frame.id | 0x20000000u) : frame.id;
  n = std::snprintf(out + at, capacity - at, eight ? "%08X" : "%03X", id);
  at += static_cast<std::size_t>(n);
  out[at++] = '#';
  if (frame.flags & CanFrame::kFd) {
    out[at++] = '#';
    out[at++] = kHex[(frame.flags & CanFrame::kBitRateSwitch) ? 1 : 0];
  } else if (frame.flags & CanFrame::kRemote) {
    out[at++] = 'R';
  }
  if (!(frame.flags & CanFrame::kRemote)) {
    for (int i = 0; i < frame.len; ++i) {
      out[at++] = kHex[frame.data[static_cast<std::size_t>(i)] >> 4];
      out[at++] = kHex[frame.data[static_cast<std::size_t>(i)] & 0xF];
    }
  }
  out[at++] = '\n';
  out[at] = '\0';
  return at;
}

bool parse_candump_line(std::string_view line, CanFrame& frame, std::int64_t* time_ns,
                        std::string_view* iface) noexcept {
  frame = CanFrame{};
  std::size_t at = 0;
  if (line.size() < 5 || line[0] != '(') return false;
  const std::size_t close = line.find(')');
  if (close == std::string_view::npos) return false;
  long long sec = 0, frac = 0;
  int frac_digits = 0;
  bool in_frac = false;
  for (std::size_t i = 1; i < close; ++i) {
    const char c = line[i];
    if (c == '.') {
      in_frac = true;
    } else if (c >= '0' && c <= '9') {
      if (in_frac) {
        if (frac_digits < 9) {
          frac = frac * 10 + (c - '0');
          ++frac_digits;
        }
      } else {
        sec = sec * 10 + (c - '0');
      }
    } else {
      return false;
    }
  }
  while (frac_digits < 9) {
    frac *= 10;
    ++frac_digits;
  }
  if (time_ns) *time_ns = sec * 1'000'000'000 + frac;
  at = close + 1;
  while (at < line.size() && line[at] == ' ') ++at;
  const std::size_t name_end = line.find(' ', at);
  if (name_end == std::string_view::npos) return false;
  if (iface) *iface = line.substr(at, name_end - at);
  at = name_end + 1;
  const std::size_t hash = line.find('#', at);
  if (hash == std::string_view::npos) return false;
  const std::size_t id_digits = hash - at;
  if (id_digits != 3 && id_digits != 8) return false;
  std::uint32_t id = 0;
  for (std::size_t i = at; i < hash; ++i) {
    const int v = hex_value(line[i]);
    if (v < 0) return false;
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  if (id_digits == 8) {
    if (id & 0x20000000u) {
      frame.flags |= CanFrame::kError;
      id &= 0x1FFFFFFFu;
    } else {
      frame.flags |= CanFrame::kExtended;
      id &= 0x1FFFFFFFu;
    }
  }
  frame.id = id;
  at = hash + 1;
  if (at < line.size() && line[at] == '#') {
    frame.flags |= CanFrame::kFd;
    if (at + 1 >= line.size() || hex_value(line[at + 1]) < 0) return false;
    if (hex_value(line[at + 1]) & 1) frame.flags |= CanFrame::kBitRateSwitch;
    at += 2;
  } else if (at < line.size() && line[at] == 'R') {
    frame.flags |= CanFrame::kRemote;
    return true;
  }
  const int max_len = (frame.flags & CanFrame::kFd) ? 64 : 8;
  while (at + 1 < line.size() && hex_value(line[at]) >= 0 && hex_value(line[at + 1]) >= 0) {
    if (frame.len >= max_len) return false;
    frame.data[frame.len++] = static_cast<std::uint8_t>(hex_value(line[at]) * 16 + hex_value(line[at + 1]));
    at += 2;
  }
  return at >= line.size() || line[at] == '\n' || line[at] == '\r' || line[at] == ' ';
}

}  // namespace arkin::hal
