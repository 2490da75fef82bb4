#include "vision/segmentation.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace arkin::vision {
namespace {

std::uint64_t load8(const std::uint8_t* p) noexcept {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// The 0/1 bytes p[0..63] as the bits of one word (bit i = p[i]). SSE2: the low bit of each byte shifted to its top
// bit (0/1 bytes: nothing crosses into the next byte), 16 bytes a movemask; elsewhere the multiply gathers the low
// bit of each of 8 bytes into the top byte.
std::uint64_t pack_64(const std::uint8_t* p) noexcept {
  std::uint64_t word = 0;
#if defined(__SSE2__)
  for (int q = 0; q < 4; ++q) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16 * q));
    word |= static_cast<std::uint64_t>(static_cast<unsigned>(_mm_movemask_epi8(_mm_slli_epi16(v, 7)))) << (16 * q);
  }
#else
  for (int part = 0; part < 8; ++part) word |= ((load8(p + 8 * part) * 0x0102040810204080ULL) >> 56) << (8 * part);
#endif
  return word;
}

std::int32_t find_root(std::int32_t* parent, std::int32_t i) noexcept {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];  // path halving
    i = parent[i];
  }
  return i;
}

}  // namespace

Status segment_components(const DetectorParams& params, DetectorWorkspace& ws, int w, int h,
                          WorkCounter& work) noexcept {
  const int stride = w + 2;
  std::int32_t n = 0;
  std::uint64_t* bits = ws.row_bits;  // (w + 63) / 64 words and a zero one
  const int words = (w + 63) / 64;
  for (int y = 0; y < h; ++y) {
    ws.row_first_run[y] = n;
    const std::uint8_t* row = ws.dark + static_cast<std::ptrdiff_t>(y + 1) * stride + 1;
    // Pack the 0/1 bytes into bits (bit i of word k = pixel 64k + i): whole words by pack_64, the row's last
    // partial word 8 bytes at a time by the multiply, then byte by byte.
    const int full_words = w / 64;
    for (int k = 0; k < full_words; ++k) bits[k] = pack_64(row + 64 * k);
    for (int k = full_words; k < words; ++k) {
      std::uint64_t word = 0;
      const int x_end = std::min(w, 64 * k + 64);
      int x = 64 * k;
      for (int part = 0; x + 8 <= x_end; x += 8, ++part) {
        const std::uint64_t v = load8(row + x);
        word |= ((v * 0x0102040810204080ULL) >> 56) << (8 * part);
      }
      for (; x < x_end; ++x) word |= static_cast<std::uint64_t>(row[x] & 1U) << (x - 64 * k);
      bits[k] = word;
    }
    bits[words] = 0;
    // Runs from bit transitions: bit i of t is set where pixel i differs from pixel i - 1 (pixel -1 and the pixels
    // from w on are clear, bits[words] == 0 ends a run reaching the row's end), so the set bits alternate between a
    // run's first pixel and the pixel after its last; ctz visits them in order.
    std::uint64_t carry = 0;  // the previous word's top bit
    bool in_run = false;
    int x0 = 0;
    for (int k = 0; k <= words; ++k) {
      const std::uint64_t word = bits[k];
      std::uint64_t t = word ^ ((word << 1) | carry);
      carry = word >> 63;
      while (t != 0) {
        const int b = 64 * k + std::countr_zero(t);
        t &= t - 1;
        if (!in_run) {
          x0 = b;
        } else {
          // A row holds at most ceil(w / 2) runs, so n stays inside the workspace's run buffers.
          ws.run_x0[n] = static_cast<std::uint16_t>(x0);
          ws.run_x1[n] = static_cast<std::uint16_t>(b - 1);
          ws.run_y[n] = static_cast<std::uint16_t>(y);
          ws.parent[n] = n;
          ++n;
        }
        in_run = !in_run;
      }
    }
  }
  ws.row_first_run[h] = n;
  ws.run_count = n;
  work.pixels_visited += static_cast<std::int64_t>(w) * h;
  work.runs += n;

  // 8-connected runs of consecutive rows belong together. The root of run i is tracked in ri (no other run of
  // row y points into i's tree yet, and linking another root under ri keeps ri a root): unite without finding it.
  for (int y = 1; y < h; ++y) {
    std::int32_t j = ws.row_first_run[y - 1];
    const std::int32_t j_end = ws.row_first_run[y];
    for (std::int32_t i = ws.row_first_run[y]; i < ws.row_first_run[y + 1]; ++i) {
      const int x0 = ws.run_x0[i], x1 = ws.run_x1[i];
      while (j < j_end && ws.run_x1[j] + 1 < x0) ++j;
      std::int32_t ri = i;
      for (std::int32_t k = j; k < j_end && ws.run_x0[k] <= x1 + 1; ++k) {
        const std::int32_t rk = find_root(ws.parent, k);
        if (rk < ri) {
          ws.parent[ri] = rk;
          ri = rk;
        } else if (ri < rk) {
          ws.parent[rk] = ri;
        }
      }
    }
  }
  // Per-component box and area, accumulated at the root (the root index is below every member's). A run's parent
  // is itself or a run before it, whose parent is already its root: one step finds the root.
  std::int64_t roots = 0;
  for (std::int32_t i = 0; i < n; ++i) {
    const std::int32_t r = ws.parent[ws.parent[i]];
    ws.parent[i] = r;
    if (r == i) {
      ++roots;
      ws.box_x0[i] = ws.run_x0[i];
      ws.box_x1[i] = ws.run_x1[i];
      ws.box_y0[i] = ws.run_y[i];
      ws.box_y1[i] = ws.run_y[i];
      ws.area[i] = static_cast<std::uint32_t>(ws.run_x1[i] - ws.run_x0[i] + 1);
    } else {
      ws.box_x0[r] = std::min(ws.box_x0[r], ws.run_x0[i]);
      ws.box_x1[r] = std::max(ws.box_x1[r], ws.run_x1[i]);
      ws.box_y1[r] = ws.run_y[i];  // raster order: the last run is the lowest
      ws.area[r] += static_cast<std::uint32_t>(ws.run_x1[i] - ws.run_x0[i] + 1);
    }
  }
  work.components += roots;

  const int min_side = params.min_marker_side_px;
  const int max_side = params.max_marker_side_px > 0 ? params.max_marker_side_px : std::min(w, h);
  const int margin = params.border_margin_px;
  std::int32_t count = 0;
  Status status = Status::ok();
  Rejections& rejected = ws.result.rejected;
  for (std::int32_t i = 0; i < n; ++i) {
    if (ws.parent[i] != i) continue;
    const int bw = ws.box_x1[i] - ws.box_x0[i] + 1, bh = ws.box_y1[i] - ws.box_y0[i] + 1;
    const int big = std::max(bw, bh), small = std::min(bw, bh);
    if (big < min_side || big > max_side || small * params.max_aspect < big) {
      // Specks (under a quarter of the smallest side) are not counted: they are most of every frame.
      rejected.size += big * 4 >= min_side ? 1 : 0;
      continue;
    }
    if (ws.box_x0[i] < margin || ws.box_y0[i] < margin || ws.box_x1[i] >= w - margin || ws.box_y1[i] >= h - margin) {
      ++rejected.frame_border;
      continue;
    }
    // A square ring of the black border covers at least about its perimeter in pixels.
    if (static_cast<int>(ws.area[i]) < bw + bh) {
      ++rejected.sparse;
      continue;
    }
    if (count == static_cast<std::int32_t>(limits::kMaxComponents)) {
      status = Status(StatusCode::kCapacityExceeded, "detect: more candidate components than kMaxComponents");
      break;
    }
    ws.candidates[count++] = i;
  }
  ws.candidate_count = count;
  work.candidates += count;
  return status;
}

}  // namespace arkin::vision
