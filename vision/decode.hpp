// Stage 5: decoding. Samples every cell of the (n + 2)-cell black square and the one-cell quiet zone around it
// through the quad's homography, takes black and white levels from the border ring and the quiet-zone ring
// (medians), checks the border reads black, thresholds the payload at the mid-level, and matches the bits against
// every code at 4 rotations by popcount (the nearest code within detector.correction_bits wins; a tie between
// two different ids is rejected). Pattern markers (pattern.hpp) pass the same border and quiet-zone checks, then
// their inner half is sampled and matched by correlation.
#pragma once

#include "vision/detector.hpp"

namespace arkin::vision {

// Why decode_quad said no.
enum class DecodeReject : std::uint8_t { kNone, kContrast, kBorder, kCode };

struct DecodeResult {
  DecodeReject reject = DecodeReject::kNone;  // set when decode_quad returns false
  int id = -1;
  int hamming = 0;
  int rotation = 0;              // quarter turns clockwise of the upright marker in the image
  double decision_margin = 0.0;  // codes: mean |cell - threshold| / contrast; patterns: PatternMatch::margin
  double contrast = 0.0;
  double confidence = 0.0;           // codes: 1 - hamming / bits; patterns: the correlation
  bool second_read = false;          // the small-quad second read ran (DetectorParams::small_read_sharpening)
  bool second_read_skipped = false;  // it was due but not allowed (the frame's budget is spent)
};

// False when the quad is not a marker of the family (contrast, border or distance check failed).
// allow_second_read: a small quad whose first read matches no code may be read again, sharper.
bool decode_quad(const Detector& detector, ImageView<const Gray8> frame, const QuadCandidate& quad,
                 DecodeResult* result, bool allow_second_read = false) noexcept;

// The payload bits -> id, rotation and corrected bit errors, as decode_quad decides: false when no code lies within
// detector.correction_bits or two ids tie.
bool decode_bits(const Detector& detector, std::uint64_t bits, int* id, int* rotation, int* hamming) noexcept;

// Nearest code to `bits` (payload grid, families.hpp layout): id, rotation and distance; id -1 on a tie.
void nearest_code(const Detector& detector, std::uint64_t bits, int* id, int* rotation, int* distance) noexcept;

}  // namespace arkin::vision
