// Bytes of an input file quoted in a message: control bytes escaped (\0, \xNN), so a binary file gives a visible
// message that does not stop at the first NUL or garble the terminal. Bytes from 0x80 are kept (UTF-8 text).
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace arkin {

inline std::string printable(std::string_view bytes, std::size_t max_bytes = 32) {
  std::string out;
  for (std::size_t i = 0; i < bytes.size() && i < max_bytes; ++i) {
    const auto c = static_cast<unsigned char>(bytes[i]);
    if (c == 0) {
      out += "\\0";
    } else if (c < 0x20 || c == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (bytes.size() > max_bytes) out += "...";
  return out;
}

}  // namespace arkin
