#include "vision/decode.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "vision/homography.hpp"
#include "vision/image_sampling.hpp"
#include "vision/pattern.hpp"

namespace arkin::vision {
namespace {

float median(float* v, int n) noexcept {
  std::sort(v, v + n);
  return (n & 1) ? v[n / 2] : 0.5f * (v[n / 2 - 1] + v[n / 2]);
}

// Bits set in v, by halving sums (SWAR): vectorises on SSE2 and NEON alike.
inline int popcount64(std::uint64_t v) noexcept {
  v = v - ((v >> 1) & 0x5555555555555555ULL);
  v = (v & 0x3333333333333333ULL) + ((v >> 2) & 0x3333333333333333ULL);
  v = (v + (v >> 4)) & 0x0F0F0F0F0F0F0F0FULL;
  v += v >> 8;
  v += v >> 16;
  v += v >> 32;
  return static_cast<int>(v & 0x7F);
}

// `sum` plus the samples at the corners of the square of half-side `o` around (u, v) (marker-square coordinates),
// added in a fixed order: the cells' and the pattern samples' averages against noise.
float add_corner_samples(ImageView<const Gray8> frame, const SquareHomography& H, double u, double v, double o,
                         float sum) noexcept {
  const Eigen::Vector2d p1 = H.map(u - o, v - o), p2 = H.map(u + o, v - o);
  const Eigen::Vector2d p3 = H.map(u + o, v + o), p4 = H.map(u - o, v + o);
  return sum + sample_bilinear(frame, p1.x(), p1.y()) + sample_bilinear(frame, p2.x(), p2.y()) +
         sample_bilinear(frame, p3.x(), p3.y()) + sample_bilinear(frame, p4.x(), p4.y());
}

// The inner half of a pattern marker as kPatternSide^2 grey samples (2 x 2 per sample once a sample spans 2 px
// or more, against noise and aliasing), matched against the family's patterns.
bool decode_pattern(const Detector& detector, ImageView<const Gray8> frame, const SquareHomography& H, double side_px,
                    DecodeResult* result) noexcept {
  constexpr int kSide = limits::kPatternSide;
  const double step = 0.5 / kSide;  // the inner half, [0.25, 0.75] of the black square, in kSide samples
  const bool four = side_px * step >= 2.0;
  float samples[kPatternSamples];
  for (int r = 0; r < kSide; ++r) {
    for (int c = 0; c < kSide; ++c) {
      const double u = 0.25 + (c + 0.5) * step, v = 0.25 + (r + 0.5) * step;
      if (four) {
        samples[r * kSide + c] = 0.25f * add_corner_samples(frame, H, u, v, 0.25 * step, 0.0f);
      } else {
        const Eigen::Vector2d p = H.map(u, v);
        samples[r * kSide + c] = sample_bilinear(frame, p.x(), p.y());
      }
    }
  }
  const PatternMatch match = match_pattern(*detector.family->patterns, samples);
  if (match.id < 0 || match.confidence < detector.params.min_pattern_confidence) {
    result->reject = DecodeReject::kCode;
    return false;
  }
  result->id = match.id;
  result->hamming = 0;
  result->rotation = match.rotation;
  result->confidence = match.confidence;
  result->decision_margin = match.margin;
  return true;
}

}  // namespace

void nearest_code(const Detector& detector, std::uint64_t bits, int* id, int* rotation, int* distance) noexcept {
  const int count = 4 * detector.family->code_count;
  // First every distance (a loop the compiler vectorises: SWAR popcount, where std::popcount is a libgcc call
  // on the x86-64 baseline), then the nearest code and whether another id is as near.
  std::array<std::uint8_t, 4 * limits::kMaxFamilyCodes> dist;
  const std::uint64_t* __restrict codes = detector.rotated_codes.data();
  std::uint8_t* __restrict d = dist.data();
  for (int i = 0; i < count; ++i) {
    d[i] = static_cast<std::uint8_t>(popcount64(bits ^ codes[i]));
  }
  std::uint8_t best = 65;
  for (int i = 0; i < count; ++i) {
    best = std::min(best, d[i]);
  }
  int best_index = 0;
  while (best_index < count && d[best_index] != best) {
    ++best_index;
  }
  int ties = 0;
  for (int i = best_index + 1; i < count; ++i) {
    ties += d[i] == best && (i >> 2) != (best_index >> 2) ? 1 : 0;
  }
  *id = ties == 0 && best_index < count ? (best_index >> 2) : -1;
  *rotation = best_index & 3;
  *distance = best;
}

bool decode_bits(const Detector& detector, std::uint64_t bits, int* id, int* rotation, int* hamming) noexcept {
  nearest_code(detector, bits, id, rotation, hamming);
  return *id >= 0 && *hamming <= detector.correction_bits;
}

bool decode_quad(const Detector& detector, ImageView<const Gray8> frame, const QuadCandidate& quad,
                 DecodeResult* result, bool allow_second_read) noexcept {
  const MarkerFamily& family = *detector.family;
  const int n = family.bits_per_side, cells = n + 2;
  SquareHomography H;
  if (!square_to_quad(quad.corners, &H)) return false;
  const double cell_px = quad.side_px / cells;
  // Larger cells: average 5 samples (centre and 4 at +-0.2 cell) against noise.
  const bool five = cell_px >= 4.0;
  auto cell_value = [&](int r, int c) noexcept {
    const double u = (c + 0.5) / cells, v = (r + 0.5) / cells;
    const Eigen::Vector2d p = H.map(u, v);
    const float centre = sample_bilinear(frame, p.x(), p.y());
    return five ? add_corner_samples(frame, H, u, v, 0.2 / cells, centre) * 0.2f : centre;
  };

  float border[4 * 9], quiet[4 * 10];
  int nb = 0, nq = 0;
  for (int i = 0; i < cells; ++i) {
    // Border ring (r or c in {0, cells-1}), clockwise; quiet ring (r or c in {-1, cells}).
    border[nb++] = cell_value(0, i);
    border[nb++] = cell_value(cells - 1, i);
    if (i > 0 && i < cells - 1) {
      border[nb++] = cell_value(i, 0);
      border[nb++] = cell_value(i, cells - 1);
    }
  }
  // Quiet-zone cells whose centre is off the frame (a marker at the frame's edge) are not read.
  auto quiet_cell = [&](int r, int c) noexcept {
    const Eigen::Vector2d p = H.map((c + 0.5) / cells, (r + 0.5) / cells);
    if (p.x() < -0.5 || p.y() < -0.5 || p.x() > frame.width() - 0.5 || p.y() > frame.height() - 0.5) return;
    quiet[nq++] = cell_value(r, c);
  };
  for (int i = -1; i <= cells; ++i) {
    quiet_cell(-1, i);
    quiet_cell(cells, i);
    if (i > -1 && i < cells) {
      quiet_cell(i, -1);
      quiet_cell(i, cells);
    }
  }
  if (nq < cells) {  // under a quarter of the ring in the frame: no white reference
    result->reject = DecodeReject::kBorder;
    return false;
  }
  float border_sorted[4 * 9], quiet_sorted[4 * 10];
  std::copy(border, border + nb, border_sorted);
  std::copy(quiet, quiet + nq, quiet_sorted);
  const float black = median(border_sorted, nb), white = median(quiet_sorted, nq);
  const float contrast = white - black;
  if (contrast < static_cast<float>(detector.params.min_decode_contrast)) {
    result->reject = DecodeReject::kContrast;
    return false;
  }
  const float threshold = 0.5f * (black + white);
  int border_errors = 0;
  for (int i = 0; i < nb; ++i) border_errors += border[i] > threshold ? 1 : 0;
  // The white quiet zone must read white as well: printed text and clutter next to a dark blob do not.
  int quiet_errors = 0;
  for (int i = 0; i < nq; ++i) quiet_errors += quiet[i] < threshold ? 1 : 0;
  if (border_errors > static_cast<int>(detector.params.max_border_error_fraction * nb) ||
      quiet_errors > static_cast<int>(detector.params.max_quiet_error_fraction * nq)) {
    result->reject = DecodeReject::kBorder;
    return false;
  }
  result->contrast = contrast;
  if (family.patterns != nullptr) return decode_pattern(detector, frame, H, quad.side_px, result);

  // Payload cells and their ring of neighbours, for the sharpening below.
  float grid[8][8], payload[8 * 8];
  for (int r = 0; r < cells; ++r) {
    for (int c = 0; c < cells; ++c) {
      const bool edge = r == 0 || c == 0 || r == cells - 1 || c == cells - 1;
      if (!edge || detector.params.decode_sharpening > 0.0) grid[r][c] = cell_value(r, c);
    }
  }
  // Blur spreads each cell into its neighbours; subtracting a share of the Laplacian (as AprilTag's
  // decode_sharpening) restores isolated bits on small, soft markers.
  auto read = [&](float k, double* margin) noexcept {
    std::uint64_t bits = 0;
    *margin = 0.0;
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) {
        const float v = grid[r + 1][c + 1];
        payload[r * n + c] =
            k > 0.0f ? v + k * (4.0f * v - grid[r][c + 1] - grid[r + 2][c + 1] - grid[r + 1][c] - grid[r + 1][c + 2])
                     : v;
      }
    }
    for (int i = 0; i < n * n; ++i) {
      bits = (bits << 1) | (payload[i] > threshold ? 1U : 0U);
      *margin += std::abs(payload[i] - threshold);
    }
    return bits;
  };
  double margin = 0.0;
  int id, rotation, distance;
  if (!decode_bits(detector, read(static_cast<float>(detector.params.decode_sharpening), &margin), &id, &rotation,
                   &distance)) {
    // Small quads: a second, sharper read of the same samples (corrected reads as below: 2 px per cell).
    const bool small = detector.params.small_read_sharpening > 0.0 && cell_px < detector.params.small_read_cell_px &&
                       detector.params.decode_sharpening > 0.0;
    result->reject = DecodeReject::kCode;
    if (!small) return false;
    if (!allow_second_read) {
      result->second_read_skipped = true;
      return false;
    }
    result->second_read = true;
    if (!decode_bits(detector, read(static_cast<float>(detector.params.small_read_sharpening), &margin), &id, &rotation,
                     &distance)) {
      return false;
    }
    result->reject = DecodeReject::kNone;
  }
  if (distance > 0) {
    double shortest = 1e300;
    for (int s = 0; s < 4; ++s) shortest = std::min(shortest, (quad.corners[(s + 1) & 3] - quad.corners[s]).norm());
    if (shortest < detector.params.min_corrected_cell_px * cells) {
      result->reject = DecodeReject::kCode;
      return false;
    }
  }
  result->id = id;
  result->hamming = distance;
  result->rotation = rotation;
  result->decision_margin = margin / (n * n) / contrast;
  result->confidence = 1.0 - static_cast<double>(distance) / (n * n);
  return true;
}

}  // namespace arkin::vision
