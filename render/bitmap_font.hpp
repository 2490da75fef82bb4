// A built-in 5x7 bitmap font (printable ASCII 32..126) for overlay text: no font files, no heap.
// Glyph rows are 5 bits wide, the most significant of the 5 bits is the leftmost column.
#pragma once

#include <array>
#include <cstdint>

namespace arkin::render {

inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;
inline constexpr int kGlyphAdvance = 6;  // one column of spacing
inline constexpr int kLineAdvance = 9;

using Glyph = std::array<std::uint8_t, kGlyphHeight>;

// Characters outside 32..126 map to '?'.
const Glyph& glyph(char c) noexcept;

}  // namespace arkin::render
