#include "render/rasterizer.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <type_traits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <Eigen/LU>

#include "base/lanes.hpp"
#include "render/line_drawing.hpp"

namespace arkin::render {
namespace {

// Channel k (0 r, 1 g, 2 b) of a colour, scaled to [0, 1]. By name: indexing past &color.r is undefined behaviour.
float channel_unit(const Rgb8& c, int k) noexcept {
  return static_cast<float>(k == 0 ? c.r : (k == 1 ? c.g : c.b)) / 255.0f;
}

constexpr int kSubPixelBits = 8;
constexpr std::int64_t kSubPixel = std::int64_t{1} << kSubPixelBits;
// Projected coordinates are clamped here before snapping, so edge products stay far inside int64.
constexpr float kMaxPixelCoordinate = 32768.0f;

enum ClipBit : std::uint32_t { kNear = 1, kLeft = 2, kRight = 4, kTop = 8, kBottom = 16, kFar = 32 };
constexpr int kClipPlanes = 5;  // the far plane is left to the depth test

inline std::uint32_t outcode(const RenderCamera& c, float x, float y, float z) noexcept {
  std::uint32_t o = 0;
  o |= z < c.near_m ? kNear : 0u;
  o |= z > c.far_m ? kFar : 0u;
  o |= x < c.clip_x_min * z ? kLeft : 0u;
  o |= x > c.clip_x_max * z ? kRight : 0u;
  o |= y < c.clip_y_min * z ? kTop : 0u;
  o |= y > c.clip_y_max * z ? kBottom : 0u;
  return o;
}

struct ClipVertex {
  float x, y, z;
  float lit[3];
};

inline float plane_distance(int plane, const ClipVertex& v, const RenderCamera& c) noexcept {
  switch (plane) {
    case 0: return v.z - c.near_m;
    case 1: return v.x - c.clip_x_min * v.z;
    case 2: return c.clip_x_max * v.z - v.x;
    case 3: return v.y - c.clip_y_min * v.z;
    default: return c.clip_y_max * v.z - v.y;
  }
}

// Sutherland-Hodgman against one plane; returns the new vertex count (<= n + 1).
int clip_against(int plane, const ClipVertex* in, int n, ClipVertex* out, const RenderCamera& c) noexcept {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const ClipVertex& a = in[i];
    const ClipVertex& b = in[(i + 1) % n];
    const float da = plane_distance(plane, a, c), db = plane_distance(plane, b, c);
    if (da >= 0) {
      out[m++] = a;
    }
    if ((da >= 0) != (db >= 0)) {
      const float t = da / (da - db);
      ClipVertex v;
      v.x = a.x + t * (b.x - a.x);
      v.y = a.y + t * (b.y - a.y);
      v.z = a.z + t * (b.z - a.z);
      for (int k = 0; k < 3; ++k) {
        v.lit[k] = a.lit[k] + t * (b.lit[k] - a.lit[k]);
      }
      if (plane == 0) {
        v.z = std::max(v.z, c.near_m);  // rounding must not put it behind the plane
      }
      out[m++] = v;
    }
  }
  return m;
}

// Round to nearest sub-pixel (half away from zero); NaN lands on 0. No libm call on the hot path.
inline std::int64_t snap(float v) noexcept {
  const float clamped = std::clamp(v, -kMaxPixelCoordinate, kMaxPixelCoordinate) * static_cast<float>(kSubPixel);
  return static_cast<std::int64_t>(clamped >= 0.0f ? clamped + 0.5f : clamped - 0.5f);
}
inline std::int64_t floor_sub(std::int64_t v) noexcept {
  return v >> kSubPixelBits;
}
inline std::int64_t ceil_sub(std::int64_t v) noexcept {
  return -((-v) >> kSubPixelBits);
}

// One edge's bound on the pixel offsets k of a row (those with e + k * s >= 0), walked from row to row without
// a division or a multiplication: with u = |s|, f = floor(e / u) and r = e - f * u in [0, u), the bound is
// k >= -f when s > 0 and k <= f when s < 0. Moving one row down adds t to e, that is q = floor(t / u) to f and
// m = t - q * u to r, plus a carry when r reaches u.
struct EdgeWalk {
  std::int64_t f = 0, r = 0, u = 1, q = 0, m = 0;
  bool lower = false;       // s > 0: the edge bounds the span from the left
  bool horizontal = false;  // s == 0

  // A double division picks the quotient (off by at most one: |a| < 2^53), the exact loops settle it; a 64-bit
  // integer division costs several times more on common x86 cores.
  static std::int64_t floor_div(std::int64_t a, std::int64_t b, std::int64_t& rem) noexcept {  // b > 0
    std::int64_t quot = static_cast<std::int64_t>(static_cast<double>(a) / static_cast<double>(b));
    rem = a - quot * b;
    while (rem < 0) {
      --quot;
      rem += b;
    }
    while (rem >= b) {
      ++quot;
      rem -= b;
    }
    return quot;
  }
  void start(std::int64_t e, std::int64_t s, std::int64_t t) noexcept {
    horizontal = s == 0;
    if (horizontal) {
      return;
    }
    lower = s > 0;
    u = lower ? s : -s;
    f = floor_div(e, u, r);
    q = floor_div(t, u, m);
  }
  // Narrows [lo, hi] for the current row (e: the edge function at the row's first pixel, used only by a
  // horizontal edge, which keeps or drops the whole row), then steps to the next row.
  void narrow(std::int64_t e, std::int64_t& lo, std::int64_t& hi) noexcept {
    if (horizontal) {
      if (e < 0) {
        lo = 1;
        hi = 0;
      }
      return;
    }
    if (lower) {
      lo = std::max(lo, -f);
    } else {
      hi = std::min(hi, f);
    }
    f += q;
    r += m;
    // Branch-free carry: which rows carry follows the edge's slope, a pattern no predictor learns.
    const std::int64_t carry = -static_cast<std::int64_t>(r >= u);
    f -= carry;
    r -= u & carry;
  }
};

// A colour level from a float. Clamped unless the caller proved the value lies in [0, 255]; the clamp is
// written as the MAXSS/MINSS-shaped selects (std::clamp compiles to two branches here).
template <bool kClamp>
inline std::uint8_t level(float v) noexcept {
  if constexpr (kClamp) {
    v = v > 0.0f ? v : 0.0f;  // NaN lands on 0
    v = v < 255.0f ? v : 255.0f;
  }
  // v >= 0 here: adding 0.5 and truncating is the intended half-up rounding, with no libm call.
  return static_cast<std::uint8_t>(static_cast<int>(v + 0.5f));  // NOLINT(bugprone-incorrect-roundings)
}

// Below this, |c| + |dc/dx| |x| + |dc/dy| |y| over the frame and the vertices, a colour plane's float evaluation
// there errs by less than 1/16 of a level (four roundings of at most 2^-24 of this each).
constexpr float kExactPlaneMagnitude = 1 << 18;

// Bounding boxes narrower than this are scanned pixel by pixel instead of walking their edges.
constexpr std::int64_t kNarrowSpan = 8;

// After a depth-only pass the frontmost surface is the one within this relative distance of the stored 1/z.
constexpr float kFrontmostTolerance = 1.0f / (1 << 20);

// The per-row planes of a triangle: 1/z and colour at x = 0 of the row, and their change per pixel.
struct SpanPlanes {
  float w_y, w_dx;
  float colour_y[3];
  const float* colour_dx;
  float opacity, keep;
};

// Four pixels of a row side by side (GCC vector extensions: SSE2 on x86-64, NEON on aarch64, scalars where
// there is no such unit). Lane arithmetic is the scalar arithmetic, lane by lane, so a vector span writes the
// same depths and colours as a scalar one.
using Floats4 = float __attribute__((vector_size(16)));
using Ints4 = lanes::MaskOf<Floats4>;  // a comparison's result: all ones or all zeros (32-bit integer lanes)
using lanes::choose;
using lanes::magnitudes;
constexpr Floats4 kLaneOffsets = {0.0f, 1.0f, 2.0f, 3.0f};
constexpr Ints4 kLaneIndices = {0, 1, 2, 3};
static_assert(std::endian::native == std::endian::little, "pixels are written from the low bytes of a lane");

// Bit i set where lane i of a comparison's result is true.
inline unsigned lane_bits(Ints4 mask) noexcept {
#if defined(__SSE2__)
  return static_cast<unsigned>(_mm_movemask_ps(std::bit_cast<__m128>(mask)));
#else
  return static_cast<unsigned>((mask[0] & 1) | (mask[1] & 2) | (mask[2] & 4) | (mask[3] & 8));
#endif
}

// How many of the four bits are set (std::popcount is a library call on the x86-64 baseline, without POPCNT).
constexpr std::array<std::uint8_t, 16> kLanesSet = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};

// level<kClamp>, four lanes at a time.
template <bool kClamp>
inline Ints4 levels(Floats4 v) noexcept {
  if constexpr (kClamp) {
    v = choose(v > 0.0f, v, Floats4{});  // NaN lands on 0
    v = choose(v < 255.0f, v, Floats4{} + 255.0f);
  }
  return __builtin_convertvector(v + 0.5f, Ints4);
}

// Spans of at most this many pixels go pixel by pixel: a group of four would mostly carry masked lanes.
constexpr int kLongestScalarSpan = 3;

// Fills pixels x_begin..x_end of one row; returns the number of colour writes. Opaque and depth-only spans of
// more than kLongestScalarSpan pixels go four pixels at a time: the last group's lanes past x_end are masked out, and
// its depth read and rewrite past the row land in the next row (rewritten unchanged) or in the target's padding.
template <bool kClamp>
std::uint64_t fill_span(RasterMode mode, const SpanPlanes& s, int x_begin, int x_end, float* depth,
                        Rgb8* pixels) noexcept {
  // Locals, not s.*: the depth stores could alias the planes as far as the compiler knows.
  const float w_y = s.w_y, w_dx = s.w_dx, opacity = s.opacity, keep = s.keep;
  const float c0 = s.colour_y[0], c1 = s.colour_y[1], c2 = s.colour_y[2];
  const float d0 = s.colour_dx[0], d1 = s.colour_dx[1], d2 = s.colour_dx[2];
  std::uint64_t written = 0;
  switch (mode) {
    case RasterMode::kOpaque:
    case RasterMode::kDepthOnly:
      if (x_end - x_begin + 1 <= kLongestScalarSpan) {
        for (int x = x_begin; x <= x_end; ++x) {
          const float fx = static_cast<float>(x);
          const float w = w_y + w_dx * fx;
          if (w > depth[x]) {
            depth[x] = w;
            if (mode == RasterMode::kOpaque) {
              pixels[x] = {level<kClamp>(c0 + d0 * fx), level<kClamp>(c1 + d1 * fx), level<kClamp>(c2 + d2 * fx)};
              ++written;
            }
          }
        }
        break;
      }
      for (int x = x_begin; x <= x_end; x += 4) {
        const Floats4 fx = static_cast<float>(x) + kLaneOffsets;
        const Floats4 w = w_y + w_dx * fx;
        Floats4 stored;
        std::memcpy(&stored, depth + x, sizeof stored);
        const Ints4 pass = (w > stored) & (x + kLaneIndices <= x_end);
        const unsigned passed = lane_bits(pass);
        if (passed == 0) {
          continue;
        }
        const Floats4 kept = choose(pass, w, stored);
        std::memcpy(depth + x, &kept, sizeof kept);
        if (mode == RasterMode::kDepthOnly) {
          continue;
        }
        const Ints4 rgb =
            levels<kClamp>(c0 + d0 * fx) | (levels<kClamp>(c1 + d1 * fx) << 8) | (levels<kClamp>(c2 + d2 * fx) << 16);
        std::int32_t lanes[4];
        std::memcpy(lanes, &rgb, sizeof lanes);
        auto* bytes =
            reinterpret_cast<unsigned char*>(pixels + x);  // NOLINT(cppcoreguidelines-pro-type-reinterpret-cast)
        if (passed == 0xF) {
          // Whole groups (most of them): each lane's 4-byte store spills a zero into the next pixel, which the
          // next store overwrites; the last lane writes its 3 bytes only.
          std::memcpy(bytes, &lanes[0], 4);
          std::memcpy(bytes + 3, &lanes[1], 4);
          std::memcpy(bytes + 6, &lanes[2], 4);
          std::memcpy(bytes + 9, &lanes[3], 3);
        } else {
          for (int lane = 0; lane < 4; ++lane) {
            if ((passed >> lane) & 1u) {
              std::memcpy(bytes + sizeof(Rgb8) * static_cast<std::size_t>(lane), &lanes[lane], sizeof(Rgb8));
            }
          }
        }
        written += kLanesSet[passed];
      }
      break;
    case RasterMode::kBlendEqual:
    case RasterMode::kBlendTest:
    case RasterMode::kBlendWrite:
      for (int x = x_begin; x <= x_end; ++x) {
        const float fx = static_cast<float>(x);
        const float w = w_y + w_dx * fx;
        const bool pass =
            mode == RasterMode::kBlendEqual ? w >= depth[x] - depth[x] * kFrontmostTolerance : w > depth[x];
        if (pass) {
          if (mode == RasterMode::kBlendWrite) {
            depth[x] = w;
          }
          Rgb8& p = pixels[x];
          p = {level<kClamp>(static_cast<float>(p.r) * keep + (c0 + d0 * fx) * opacity),
               level<kClamp>(static_cast<float>(p.g) * keep + (c1 + d1 * fx) * opacity),
               level<kClamp>(static_cast<float>(p.b) * keep + (c2 + d2 * fx) * opacity)};
          ++written;
        }
      }
      break;
  }
  return written;
}

}  // namespace

std::uint64_t rasterize_triangle(const RasterVertex& a, const RasterVertex& b, const RasterVertex& c, RasterMode mode,
                                 float opacity, RasterTarget& target, ImageView<Rgb8> frame) noexcept {
  const RasterVertex* v[3] = {&a, &b, &c};
  std::int64_t X[3], Y[3];
  for (int i = 0; i < 3; ++i) {
    X[i] = snap(v[i]->px);
    Y[i] = snap(v[i]->py);
  }
  std::int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
  if (area == 0) {
    return 0;
  }
  if (area < 0) {  // make every edge function positive inside
    std::swap(v[1], v[2]);
    std::swap(X[1], X[2]);
    std::swap(Y[1], Y[2]);
    area = -area;
  }
  const int width = std::min(target.width(), frame.width());
  const int height = std::min(target.height(), frame.height());
  const std::int64_t min_x = std::max<std::int64_t>(ceil_sub(std::min({X[0], X[1], X[2]})), 0);
  const std::int64_t max_x = std::min<std::int64_t>(floor_sub(std::max({X[0], X[1], X[2]})), width - 1);
  const std::int64_t min_y = std::max<std::int64_t>(ceil_sub(std::min({Y[0], Y[1], Y[2]})), 0);
  const std::int64_t max_y = std::min<std::int64_t>(floor_sub(std::max({Y[0], Y[1], Y[2]})), height - 1);
  if (min_x > max_x || min_y > max_y) {
    return 0;  // bounding box outside the frame
  }
  // Edge i runs v[i] -> v[i+1]. E(p) = dx * (p.y - a.y) - dy * (p.x - a.x), positive inside. Top-left
  // rule (y down, this winding): an edge going up (dy < 0) is a left edge, a horizontal edge going right a
  // top edge; pixels exactly on other edges belong to the neighbour, so shared edges are filled once.
  std::int64_t e_row[3], step_x[3], step_y[3];
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const std::int64_t dx = X[j] - X[i], dy = Y[j] - Y[i];
    const std::int64_t bias = (dy < 0 || (dy == 0 && dx > 0)) ? 0 : -1;
    e_row[i] = dx * (min_y * kSubPixel - Y[i]) - dy * (min_x * kSubPixel - X[i]) + bias;
    step_x[i] = -dy * kSubPixel;
    step_y[i] = dx * kSubPixel;
  }
  // Attribute planes over the snapped vertices, in pixel units: value(x, y) = c0 + ddx * x + ddy * y.
  float vertex_x[3], vertex_y[3];  // the snapped vertices in pixels
  for (int i = 0; i < 3; ++i) {
    vertex_x[i] = static_cast<float>(X[i]) / kSubPixel;
    vertex_y[i] = static_cast<float>(Y[i]) / kSubPixel;
  }
  const float x0 = vertex_x[0], y0 = vertex_y[0];
  const float e1x = static_cast<float>(X[1] - X[0]) / kSubPixel, e1y = static_cast<float>(Y[1] - Y[0]) / kSubPixel;
  const float e2x = static_cast<float>(X[2] - X[0]) / kSubPixel, e2y = static_cast<float>(Y[2] - Y[0]) / kSubPixel;
  const float inv_d = 1.0f / (e1x * e2y - e2x * e1y);
  auto plane = [&](float a0, float a1, float a2, float& ddx, float& ddy, float& c0) {
    const float d1 = a1 - a0, d2 = a2 - a0;
    ddx = (d1 * e2y - d2 * e1y) * inv_d;
    ddy = (d2 * e1x - d1 * e2x) * inv_d;
    c0 = a0 - ddx * x0 - ddy * y0;
  };
  float w_dx, w_dy, w_c;
  plane(v[0]->inv_z, v[1]->inv_z, v[2]->inv_z, w_dx, w_dy, w_c);
  float col_dx[3], col_dy[3], col_c[3];
  for (int k = 0; k < 3; ++k) {
    plane(v[0]->color[k], v[1]->color[k], v[2]->color[k], col_dx[k], col_dy[k], col_c[k]);
  }
  // The colour planes as computed are exactly linear, so inside the triangle they take convex combinations of their
  // own values at the snapped vertices. With those values in [-1/4, 255 + 1/4], and planes small enough that a float
  // evaluation errs by less than 1/16 of a level, no pixel of the triangle needs the clamp (level() rounds v + 1/2
  // down). That holds for ill-conditioned slivers too, whose planes miss the vertex colours. Other triangles check
  // each row's two ends.
  const bool opacity_in_range = mode == RasterMode::kOpaque || (opacity >= 0.0f && opacity <= 1.0f);
  // The three channels side by side, lane 3 zero.
  const Floats4 plane_c = {col_c[0], col_c[1], col_c[2], 0.0f}, plane_dx = {col_dx[0], col_dx[1], col_dx[2], 0.0f},
                plane_dy = {col_dy[0], col_dy[1], col_dy[2], 0.0f};
  float reach_x = static_cast<float>(width), reach_y = static_cast<float>(height);  // pixels and vertices
  for (int i = 0; i < 3; ++i) {
    reach_x = std::max(reach_x, std::abs(vertex_x[i]));
    reach_y = std::max(reach_y, std::abs(vertex_y[i]));
  }
  Ints4 in_range_lanes =
      magnitudes(plane_c) + magnitudes(plane_dx) * reach_x + magnitudes(plane_dy) * reach_y < kExactPlaneMagnitude;
  for (int i = 0; i < 3; ++i) {
    const Floats4 at_vertex = plane_c + plane_dx * vertex_x[i] + plane_dy * vertex_y[i];
    in_range_lanes &= (at_vertex >= -0.25f) & (at_vertex <= 255.25f);
  }
  const bool colours_in_range = opacity_in_range && lane_bits(in_range_lanes) == 0xF;
  const bool writes_depth =
      mode == RasterMode::kOpaque || mode == RasterMode::kDepthOnly || mode == RasterMode::kBlendWrite;
  if (writes_depth) {
    target.mark_dirty(static_cast<int>(min_x), static_cast<int>(min_y), static_cast<int>(max_x),
                      static_cast<int>(max_y));
  }
  const float keep = 1.0f - opacity;
  std::uint64_t written = 0;
  const std::int64_t span_max = max_x - min_x;
  // Narrow boxes: a few exact edge tests per row are cheaper than setting up the edge walks.
  const bool narrow = span_max < kNarrowSpan;
  // Three named walks, not an array: the compiler keeps each in registers instead of storing it every row.
  EdgeWalk walk0, walk1, walk2;
  if (!narrow) {
    walk0.start(e_row[0], step_x[0], step_y[0]);
    walk1.start(e_row[1], step_x[1], step_y[1]);
    walk2.start(e_row[2], step_x[2], step_y[2]);
  }
  for (std::int64_t y = min_y; y <= max_y; ++y) {
    std::int64_t lo = 0, hi = span_max;
    if (narrow) {
      // A fixed trip count and selects instead of branches: short rows of small triangles otherwise cost
      // a mispredicted branch or two each. The inside pixels of a row form one run (each edge keeps a
      // half-line of k), so its end and its length give its start.
      // Boxes of at most half that width (most of a far cylinder's triangles) scan half as many pixels.
      hi = -1;
      std::int64_t count = 0;
      std::int64_t e0 = e_row[0], e1 = e_row[1], e2 = e_row[2];
      auto scan = [&](auto pixels) {
        for (std::int64_t k = 0; k < decltype(pixels)::value; ++k) {
          const bool inside = ((e0 | e1 | e2) >= 0) & (k <= span_max);
          count += inside ? 1 : 0;
          hi = inside ? k : hi;
          e0 += step_x[0];
          e1 += step_x[1];
          e2 += step_x[2];
        }
      };
      if (span_max < kNarrowSpan / 2) {
        scan(std::integral_constant<std::int64_t, kNarrowSpan / 2>{});
      } else {
        scan(std::integral_constant<std::int64_t, kNarrowSpan>{});
      }
      lo = hi - count + 1;
    } else {
      walk0.narrow(e_row[0], lo, hi);
      walk1.narrow(e_row[1], lo, hi);
      walk2.narrow(e_row[2], lo, hi);
    }
    for (int i = 0; i < 3; ++i) {
      e_row[i] += step_y[i];
    }
    if (lo > hi) {
      continue;
    }
    const float fy = static_cast<float>(y);
    const float w_y = w_c + w_dy * fy;
    const float r_y = col_c[0] + col_dy[0] * fy, g_y = col_c[1] + col_dy[1] * fy, b_y = col_c[2] + col_dy[2] * fy;
    float* depth = target.depth_row(static_cast<int>(y));
    Rgb8* pixels = frame.row(static_cast<int>(y));
    const int x_begin = static_cast<int>(min_x + lo), x_end = static_cast<int>(min_x + hi);
    const SpanPlanes row{w_y, w_dx, {r_y, g_y, b_y}, col_dx, opacity, keep};
    bool in_range = colours_in_range;
    if (!in_range && opacity_in_range) {
      // The colour planes are linear along the row: inside [0, 255] at both ends means inside everywhere.
      in_range = true;
      for (int k = 0; k < 3; ++k) {
        const float first = row.colour_y[k] + col_dx[k] * static_cast<float>(x_begin);
        const float last = row.colour_y[k] + col_dx[k] * static_cast<float>(x_end);
        in_range &= (first >= 0.0f) & (first <= 255.0f) & (last >= 0.0f) & (last <= 255.0f);  // no branches
      }
    }
    written += in_range ? fill_span<false>(mode, row, x_begin, x_end, depth, pixels)
                        : fill_span<true>(mode, row, x_begin, x_end, depth, pixels);
  }
  return written;
}

namespace {

// An instance's map from its mesh's frame to the camera frame: p_cam = M p + t, normals through N (renormalised
// unless the instance is rigid).
struct InstanceTransform {
  Eigen::Matrix3f M;
  Eigen::Vector3f t;
  Eigen::Matrix3f N;
};

InstanceTransform instance_transform(const MeshInstance& inst, const Pose3& pose) noexcept {
  InstanceTransform x;
  const Eigen::Matrix3f R = pose.R.cast<float>();
  const Eigen::Vector3f t = pose.t.cast<float>();
  if (inst.identity) {
    x.M = R;
    x.t = t;
    x.N = R;
    return x;
  }
  const Eigen::Matrix3f A = Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(inst.linear);
  const Eigen::Vector3f a(inst.translation[0], inst.translation[1], inst.translation[2]);
  x.M = R * A;
  x.t = R * a + t;
  x.N = inst.rigid ? x.M : Eigen::Matrix3f(R * A.inverse().transpose());
  return x;
}

// Lines and points test depth with this much slack (1/z, relative): a line drawn on a face's edge or surface,
// as CAD exports put outlines, is not lost to rounding against the face's own depth.
constexpr float kLineDepthSlack = 1e-3f;

inline void plot(ImageView<Rgb8> frame, const RasterTarget& target, int x, int y, float inv_z, const float* c,
                 float opacity, std::uint64_t& written) noexcept {
  const float stored = target.depth_row(y)[x];
  if (!(inv_z >= stored - stored * kLineDepthSlack)) {
    return;
  }
  Rgb8& p = frame.row(y)[x];
  const float keep = 1.0f - opacity;
  p = {level<true>(static_cast<float>(p.r) * keep + c[0] * opacity),
       level<true>(static_cast<float>(p.g) * keep + c[1] * opacity),
       level<true>(static_cast<float>(p.b) * keep + c[2] * opacity)};
  ++written;
}

struct LinePoint {
  Eigen::Vector3f p;  // camera frame
  Eigen::Vector3f c;  // 0..255
};

// One segment, 1 px: clipped to the near plane in the camera frame, projected, clipped to the frame (Liang-Barsky),
// then stepped one pixel along its longer axis, 1/z and colour interpolated in screen space.
bool draw_segment(LinePoint a, LinePoint b, const RenderCamera& camera, float opacity, const RasterTarget& target,
                  ImageView<Rgb8> frame, std::uint64_t& written) noexcept {
  const float near = camera.near_m;
  if (a.p.z() < near && b.p.z() < near) {
    return false;
  }
  if (a.p.z() < near || b.p.z() < near) {
    LinePoint& behind = a.p.z() < near ? a : b;
    const LinePoint& front = a.p.z() < near ? b : a;
    const float t = (near - front.p.z()) / (behind.p.z() - front.p.z());
    behind.p = front.p + t * (behind.p - front.p);
    behind.c = front.c + t * (behind.c - front.c);
    behind.p.z() = near;
  }
  const Eigen::Vector2f sa = project_vertex(camera, a.p.x(), a.p.y(), a.p.z());
  const Eigen::Vector2f sb = project_vertex(camera, b.p.x(), b.p.y(), b.p.z());
  double x0 = sa.x(), y0 = sa.y(), x1 = sb.x(), y1 = sb.y();
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) {
    return false;
  }
  // Liang-Barsky against the pixel centres' rectangle widened by half a pixel.
  double t0 = 0.0, t1 = 1.0;
  const double dx = x1 - x0, dy = y1 - y0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {x0 + 0.5, frame.width() - 0.5 - x0, y0 + 0.5, frame.height() - 0.5 - y0};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0.0) {
      if (q[k] < 0.0) {
        return false;
      }
      continue;
    }
    const double r = q[k] / p[k];
    if (p[k] < 0.0) {
      t0 = std::max(t0, r);
    } else {
      t1 = std::min(t1, r);
    }
  }
  if (t0 > t1) {
    return false;
  }
  const float wa = 1.0f / a.p.z(), wb = 1.0f / b.p.z();
  const double cx0 = x0 + t0 * dx, cy0 = y0 + t0 * dy, cx1 = x0 + t1 * dx, cy1 = y0 + t1 * dy;
  const int steps = static_cast<int>(std::ceil(std::max(std::abs(cx1 - cx0), std::abs(cy1 - cy0))));
  for (int i = 0; i <= steps; ++i) {
    const double u = steps == 0 ? 0.0 : static_cast<double>(i) / steps;
    const double t = t0 + (t1 - t0) * u;  // along the whole projected segment
    const int x = static_cast<int>(std::lround(cx0 + (cx1 - cx0) * u));
    const int y = static_cast<int>(std::lround(cy0 + (cy1 - cy0) * u));
    if (x < 0 || y < 0 || x >= frame.width() || y >= frame.height()) {
      continue;
    }
    const auto tf = static_cast<float>(t);
    const Eigen::Vector3f c = a.c + tf * (b.c - a.c);
    plot(frame, target, x, y, wa + tf * (wb - wa), c.data(), opacity, written);
  }
  return true;
}

void draw_polygon_edges(const RasterVertex* poly, int n, const DrawOptions& options, float opacity,
                        ImageView<Rgb8> frame) noexcept {
  for (int i = 0; i < n; ++i) {
    const RasterVertex& a = poly[i];
    const RasterVertex& b = poly[(i + 1) % n];
    draw_line_aa(frame, {a.px, a.py}, {b.px, b.py}, options.wireframe_color, opacity);
  }
}

}  // namespace

namespace {

// The opacity of a body's lines and points (0: not drawn) and its colour override.
float body_opacity(const DrawOptions& options, std::uint16_t body, const BodyStyle*& style) noexcept {
  style = body < options.body_styles.size() ? &options.body_styles[body] : nullptr;
  const float opacity = options.alpha * (style != nullptr ? style->alpha : 1.0f);
  return (style != nullptr && !style->visible) || !(opacity > 1.0f / 512.0f) ? 0.0f : std::min(opacity, 1.0f);
}

Eigen::Vector3f line_colour(const BodyStyle* style, const float* c) noexcept {
  if (style != nullptr && style->override_color) {
    return {static_cast<float>(style->color.r), static_cast<float>(style->color.g), static_cast<float>(style->color.b)};
  }
  return 255.0f * Eigen::Vector3f(c[0], c[1], c[2]);
}

// Stage 0 of a frame: the level each LOD record draws (parents come first), by the camera's distance to its centre.
void choose_lod_levels(const MeshSet& meshes, std::span<const Pose3> T_cam_body, RasterTarget& target) noexcept {
  const std::span<const MeshLod> lods = meshes.lods();
  std::uint16_t* chosen = target.lod_levels();
  for (std::size_t l = 0; l < lods.size(); ++l) {
    const MeshLod& lod = lods[l];
    if (lod.parent != kNoLod && (lod.parent >= l || chosen[lod.parent] != lod.parent_level)) {
      chosen[l] = RasterTarget::kNoLevel;
      continue;
    }
    const Pose3& pose = T_cam_body[lod.body];
    const double d =
        (pose.R * Eigen::Vector3d(lod.center[0], lod.center[1], lod.center[2]) + pose.t).norm() / lod.scale;
    std::uint16_t level = 0;
    const int last = std::min<int>(lod.level_count, static_cast<int>(limits::kMaxLodLevels)) - 1;
    while (level < last && d >= static_cast<double>(lod.range[level])) {
      ++level;
    }
    chosen[l] = level;
  }
}

inline bool lod_drawn(const RasterTarget& target, std::size_t lod_count, std::uint16_t lod,
                      std::uint16_t level) noexcept {
  return lod == kNoLod || (lod < lod_count && target.lod_levels()[lod] == level);
}

void draw_lines_and_points(const MeshSet& meshes, std::span<const Pose3> T_cam_body, const RenderCamera& camera,
                           const DrawOptions& options, RasterTarget& target, ImageView<Rgb8> frame,
                           RenderStats& st) noexcept {
  const std::size_t lod_count = meshes.lods().size();
  for (const MeshLine& line : meshes.lines()) {
    if (!lod_drawn(target, lod_count, line.lod, line.lod_level)) {
      continue;
    }
    const BodyStyle* style = nullptr;
    const float opacity = body_opacity(options, line.body, style);
    if (opacity == 0.0f) {
      continue;
    }
    const Pose3& pose = T_cam_body[line.body];
    const Eigen::Matrix3f R = pose.R.cast<float>();
    const Eigen::Vector3f t = pose.t.cast<float>();
    const LinePoint a{R * Eigen::Vector3f(line.a[0], line.a[1], line.a[2]) + t, line_colour(style, line.color_a)};
    const LinePoint b{R * Eigen::Vector3f(line.b[0], line.b[1], line.b[2]) + t, line_colour(style, line.color_b)};
    st.lines_drawn += draw_segment(a, b, camera, opacity, target, frame, st.pixels_written) ? 1 : 0;
  }
  for (const MeshPoint& point : meshes.points()) {
    if (!lod_drawn(target, lod_count, point.lod, point.lod_level)) {
      continue;
    }
    const BodyStyle* style = nullptr;
    const float opacity = body_opacity(options, point.body, style);
    if (opacity == 0.0f) {
      continue;
    }
    const Pose3& pose = T_cam_body[point.body];
    const Eigen::Vector3f p =
        pose.R.cast<float>() * Eigen::Vector3f(point.p[0], point.p[1], point.p[2]) + pose.t.cast<float>();
    if (!(p.z() >= camera.near_m) || p.z() > camera.far_m) {
      continue;
    }
    const Eigen::Vector2f px = project_vertex(camera, p.x(), p.y(), p.z());
    if (!(px.x() > -0.5f && px.y() > -0.5f && px.x() < static_cast<float>(frame.width()) - 0.5f &&
          px.y() < static_cast<float>(frame.height()) - 0.5f)) {
      continue;
    }
    const std::uint64_t before = st.pixels_written;
    plot(frame, target, static_cast<int>(std::lround(px.x())), static_cast<int>(std::lround(px.y())), 1.0f / p.z(),
         line_colour(style, point.color).data(), opacity, st.pixels_written);
    st.points_drawn += st.pixels_written != before ? 1 : 0;
  }
}

}  // namespace

Status draw_meshes(const MeshSet& meshes, std::span<const Pose3> T_cam_body, const RenderCamera& camera,
                   const DrawOptions& options, RasterTarget& target, ImageView<Rgb8> frame,
                   RenderStats* stats) noexcept {
  RenderStats local;
  RenderStats& st = stats != nullptr ? *stats : local;
  if (frame.empty() || frame.width() != target.width() || frame.height() != target.height() ||
      frame.width() != camera.intrinsics.width || frame.height() != camera.intrinsics.height) {
    return {StatusCode::kInvalidArgument, "render: frame, camera and raster target sizes differ (begin_frame?)"};
  }
  if (T_cam_body.size() < static_cast<std::size_t>(meshes.body_count())) {
    return {StatusCode::kInvalidArgument, "render: fewer body poses than bodies in the mesh set"};
  }
  if (meshes.vertices().size() > target.max_vertices()) {
    return {StatusCode::kCapacityExceeded, "render: mesh set has more vertices than the raster target holds"};
  }
  if (meshes.meshes().size() > limits::kMaxMeshes || meshes.instances().size() > limits::kMaxInstances ||
      meshes.lods().size() > limits::kMaxLods) {
    return {StatusCode::kCapacityExceeded, "render: more meshes, instances or LODs than render/limits.hpp holds"};
  }
  for (const Pose3& pose : T_cam_body.first(static_cast<std::size_t>(meshes.body_count()))) {
    if (!pose.R.allFinite() || !pose.t.allFinite()) {
      return {StatusCode::kInvalidArgument, "render: non-finite body pose"};
    }
  }
  choose_lod_levels(meshes, T_cam_body, target);
  const std::size_t lod_count = meshes.lods().size();
  const std::span<const MeshVertex> mesh_vertices = meshes.vertices();
  const std::span<const MeshTriangle> mesh_triangles = meshes.triangles();
  const std::span<const Mesh> mesh_records = meshes.meshes();
  const std::span<const MeshInstance> instances = meshes.instances();
  ScreenVertex* screen = target.vertices();
  const Eigen::Vector3f light = options.light.towards_light_cam;
  InstancePlan* plans = target.plans();  // entries [0, instances) set below
  std::uint32_t* vertex_owner = target.vertex_owner();
  constexpr std::uint32_t kNoOwner = 0xFFFFFFFFu;
  std::fill(vertex_owner, vertex_owner + mesh_records.size(), kNoOwner);

  // Stage 1: per instance, its opacity and whether its bounding box can reach the clip window.
  for (std::size_t i = 0; i < instances.size(); ++i) {
    plans[i] = {false, false, 1.0f, 0.0f};
    const MeshInstance& inst = instances[i];
    if (!lod_drawn(target, lod_count, inst.lod, inst.lod_level)) {
      continue;
    }
    const Mesh& mesh = mesh_records[inst.mesh];
    const BodyStyle* style = inst.body < options.body_styles.size() ? &options.body_styles[inst.body] : nullptr;
    float opacity = (1.0f - mesh.transparency) * options.alpha * (style != nullptr ? style->alpha : 1.0f);
    if ((style != nullptr && !style->visible) || !(opacity > 1.0f / 512.0f)) {
      continue;
    }
    opacity = std::min(opacity, 1.0f);
    const Pose3& pose = T_cam_body[inst.body];
    const InstanceTransform x = instance_transform(inst, pose);
    std::uint32_t all = ~0u;
    float corner_z_sum = 0.0f;  // the box centre's depth is the mean of its corners'
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3f p(corner & 1 ? mesh.bounds_max[0] : mesh.bounds_min[0],
                              corner & 2 ? mesh.bounds_max[1] : mesh.bounds_min[1],
                              corner & 4 ? mesh.bounds_max[2] : mesh.bounds_min[2]);
      const Eigen::Vector3f q = x.M * p + x.t;
      all &= outcode(camera, q.x(), q.y(), q.z());
      corner_z_sum += q.z();
    }
    if (all != 0) {
      ++st.meshes_rejected;
      continue;
    }
    plans[i] = {true, opacity < 0.998f, opacity, corner_z_sum / 8.0f};
  }

  // Stage 1b, per instance drawn: its mesh's vertices transformed, lit and projected into the mesh's range of
  // the screen vertices, unless they hold this instance already (a mesh drawn once is transformed once a frame).
  auto transform_vertices = [&](std::size_t i) noexcept {
    const MeshInstance& inst = instances[i];
    if (vertex_owner[inst.mesh] == i) {
      return;
    }
    vertex_owner[inst.mesh] = static_cast<std::uint32_t>(i);
    const Mesh& mesh = mesh_records[inst.mesh];
    const BodyStyle* style = inst.body < options.body_styles.size() ? &options.body_styles[inst.body] : nullptr;
    const InstanceTransform x = instance_transform(inst, T_cam_body[inst.body]);
    // Everything the vertex loop reads, in locals: its float stores could alias the options' and camera's floats.
    const bool two_sided = !mesh.solid;
    const bool gouraud = options.shading == Shading::kGouraud;
    const bool renormalise = !inst.rigid;
    const Eigen::Vector3f towards_light = light;
    const float ambient = options.light.ambient, diffuse = options.light.diffuse;
    const float emissive[3] = {mesh.emissive[0], mesh.emissive[1], mesh.emissive[2]};
    const bool fixed_colour = (style != nullptr && style->override_color) || inst.override_color;
    float colour[3] = {0, 0, 0};  // the body style's, else the instance's, when fixed_colour
    for (int k = 0; k < 3; ++k) {
      colour[k] = style != nullptr && style->override_color ? channel_unit(style->color, k) : inst.color[k];
    }
    const RenderCamera cam = camera;
    ScreenVertex* const out = screen;
    const MeshVertex* const in = mesh_vertices.data();
    const std::uint32_t end = mesh.first_vertex + mesh.vertex_count;
    for (std::uint32_t v = mesh.first_vertex; v < end; ++v) {
      const MeshVertex& mv = in[v];
      ScreenVertex& sv = out[v];
      const Eigen::Vector3f p = x.M * Eigen::Vector3f(mv.position[0], mv.position[1], mv.position[2]) + x.t;
      sv.x = p.x();
      sv.y = p.y();
      sv.z = p.z();
      sv.outcode = outcode(cam, p.x(), p.y(), p.z());
      if ((sv.outcode & kNear) == 0) {
        const Eigen::Vector2f px = project_vertex(cam, p.x(), p.y(), p.z());
        sv.px = px.x();
        sv.py = px.y();
        sv.inv_z = 1.0f / p.z();
      }
      if (gouraud) {
        Eigen::Vector3f n = x.N * Eigen::Vector3f(mv.normal[0], mv.normal[1], mv.normal[2]);
        if (renormalise) {
          const float len = n.norm();
          n = len > 0.0f ? Eigen::Vector3f(n / len) : Eigen::Vector3f::Zero();
        }
        const float d = n.dot(towards_light);
        const float intensity = ambient + diffuse * (two_sided ? std::abs(d) : std::max(d, 0.0f));
        for (int k = 0; k < 3; ++k) {
          const float base = fixed_colour ? colour[k] : mv.color[k];
          sv.lit[k] = std::min(255.0f * (emissive[k] + base * intensity), 255.0f);
        }
      }
    }
  };

  // Stage 2: triangles, in passes: opaque; translucent depth pre-pass (kFrontmostOnly); translucent blend.
  const bool prepass = options.translucent == TranslucentOrder::kFrontmostOnly && !options.wireframe;
  const RasterMode blend_mode = options.translucent == TranslucentOrder::kFrontmostOnly  ? RasterMode::kBlendEqual
                                : options.translucent == TranslucentOrder::kNearestFirst ? RasterMode::kBlendWrite
                                                                                         : RasterMode::kBlendTest;
  // The translucent instances' drawing order: nearest first for kNearestFirst, else as loaded.
  std::uint32_t* order = target.order();
  std::size_t translucent_count = 0;
  for (std::size_t i = 0; i < instances.size(); ++i) {
    if (plans[i].draw && plans[i].translucent) {
      order[translucent_count++] = static_cast<std::uint32_t>(i);
    }
  }
  if (options.translucent == TranslucentOrder::kNearestFirst) {
    std::sort(order, order + translucent_count,
              [&](std::uint32_t a, std::uint32_t b) { return plans[a].depth < plans[b].depth; });
  }
  for (int pass = 0; pass < 3; ++pass) {
    if (pass == 1) {  // after the opaque triangles: lines and points test depth against them
      draw_lines_and_points(meshes, T_cam_body, camera, options, target, frame, st);
    }
    if (pass > 0 && translucent_count == 0) {
      break;
    }
    if (pass == 1 && !prepass) {
      continue;
    }
    const std::size_t pass_instances = pass == 0 ? instances.size() : translucent_count;
    for (std::size_t k = 0; k < pass_instances; ++k) {
      const std::size_t i = pass == 0 ? k : order[k];
      const InstancePlan& plan = plans[i];
      if (!plan.draw || plan.translucent != (pass > 0)) {
        continue;
      }
      transform_vertices(i);
      const MeshInstance& inst = instances[i];
      const Mesh& mesh = mesh_records[inst.mesh];
      const BodyStyle* style = inst.body < options.body_styles.size() ? &options.body_styles[inst.body] : nullptr;
      const RasterMode mode = pass == 0 ? RasterMode::kOpaque : pass == 1 ? RasterMode::kDepthOnly : blend_mode;
      if (pass != 1) {
        st.triangles_in += mesh.triangle_count;
      }
      const bool cull = mesh.solid && options.cull_back_faces;
      const bool mirrored = inst.mirrored;
      for (std::uint32_t ti = mesh.first_triangle; ti < mesh.first_triangle + mesh.triangle_count; ++ti) {
        const MeshTriangle& tri = mesh_triangles[ti];
        const ScreenVertex* sv[3] = {&screen[tri.v[0]], &screen[tri.v[1]], &screen[tri.v[2]]};
        if ((sv[0]->outcode & sv[1]->outcode & sv[2]->outcode) != 0) {
          continue;  // wholly outside one clip plane (or beyond far)
        }
        const Eigen::Vector3f p0(sv[0]->x, sv[0]->y, sv[0]->z);
        const Eigen::Vector3f face = (Eigen::Vector3f(sv[1]->x, sv[1]->y, sv[1]->z) - p0)
                                         .cross(Eigen::Vector3f(sv[2]->x, sv[2]->y, sv[2]->z) - p0);
        const bool away = face.dot(p0) >= 0.0f;  // the camera sits at the origin
        const bool back = away != mirrored;      // a mirroring instance turns the stored winding over
        if (cull && back) {
          ++st.triangles_culled;
          continue;
        }
        ClipVertex poly[limits::kMaxClippedVertices];
        for (int v = 0; v < 3; ++v) {
          poly[v] = {sv[v]->x, sv[v]->y, sv[v]->z, {sv[v]->lit[0], sv[v]->lit[1], sv[v]->lit[2]}};
        }
        if (options.shading == Shading::kFlat) {
          const float len = face.norm();
          const float d = len > 0 ? face.dot(light) / len : 0.0f;
          // The side seen is lit, whichever way the triangle is wound.
          const float intensity =
              options.light.ambient + options.light.diffuse * (away ? std::max(-d, 0.0f) : std::max(d, 0.0f));
          for (int c = 0; c < 3; ++c) {
            float base;
            if (style != nullptr && style->override_color) {
              base = channel_unit(style->color, c);
            } else if (inst.override_color) {
              base = inst.color[c];
            } else {
              base = (mesh_vertices[tri.v[0]].color[c] + mesh_vertices[tri.v[1]].color[c] +
                      mesh_vertices[tri.v[2]].color[c]) /
                     3.0f;
            }
            const float lit = std::min(255.0f * (mesh.emissive[c] + base * intensity), 255.0f);
            poly[0].lit[c] = poly[1].lit[c] = poly[2].lit[c] = lit;
          }
        }
        int n = 3;
        const std::uint32_t crossing = (sv[0]->outcode | sv[1]->outcode | sv[2]->outcode) & ~std::uint32_t{kFar};
        RasterVertex rv[limits::kMaxClippedVertices];
        if (crossing == 0) {
          for (int v = 0; v < 3; ++v) {
            rv[v] = {sv[v]->px, sv[v]->py, sv[v]->inv_z, {poly[v].lit[0], poly[v].lit[1], poly[v].lit[2]}};
          }
        } else {
          ++st.triangles_clipped;
          ClipVertex scratch[limits::kMaxClippedVertices];
          ClipVertex* in = poly;
          ClipVertex* out = scratch;
          for (int plane = 0; plane < kClipPlanes && n >= 3; ++plane) {
            if ((crossing & (1u << plane)) != 0) {
              n = clip_against(plane, in, n, out, camera);
              std::swap(in, out);
            }
          }
          if (n < 3) {
            continue;
          }
          for (int v = 0; v < n; ++v) {
            const ClipVertex& c = in[v];
            const float z = std::max(c.z, camera.near_m);
            const Eigen::Vector2f px = project_vertex(camera, c.x, c.y, z);
            rv[v] = {px.x(), px.y(), 1.0f / z, {c.lit[0], c.lit[1], c.lit[2]}};
          }
        }
        if (options.wireframe) {
          draw_polygon_edges(rv, n, options, plan.opacity, frame);
          continue;
        }
        for (int v = 1; v + 1 < n; ++v) {
          st.triangles_drawn += mode != RasterMode::kDepthOnly ? 1 : 0;
          st.pixels_written += rasterize_triangle(rv[0], rv[v], rv[v + 1], mode, plan.opacity, target, frame);
        }
      }
    }
  }
  return Status::ok();
}

}  // namespace arkin::render
