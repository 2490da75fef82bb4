#include "vision/threshold.hpp"

#include <algorithm>
#include <cstring>
#include <optional>

namespace arkin::vision {
namespace {

// [1 2 1] x [1 2 1] / 16 with clamped borders, one output row at a time. The horizontal pass goes into a ring of
// three rows, so the frame is read once. Pointers are restrict so GCC vectorises the row loops.
class RowSmoother {
 public:
  RowSmoother(ImageView<const Gray8> frame, std::uint16_t* rows) noexcept
      : frame_(frame), w_(frame.width()), above_(rows), centre_(rows + w_), below_(rows + 2 * std::ptrdiff_t{w_}) {
    horizontal(frame.row(0), centre_);
    std::memcpy(above_, centre_, static_cast<std::size_t>(w_) * sizeof(std::uint16_t));
  }
  // Rows in order, 0 .. h - 1.
  void next_row(int y, std::uint8_t* __restrict out) noexcept {
    if (y + 1 < frame_.height()) {
      horizontal(frame_.row(y + 1), below_);
    } else {
      std::memcpy(below_, centre_, static_cast<std::size_t>(w_) * sizeof(std::uint16_t));
    }
    const std::uint16_t* __restrict a = above_;
    const std::uint16_t* __restrict b = centre_;
    const std::uint16_t* __restrict c = below_;
    for (int x = 0; x < w_; ++x) out[x] = static_cast<std::uint8_t>((a[x] + 2 * b[x] + c[x] + 8) >> 4);
    std::uint16_t* const recycled = above_;
    above_ = centre_;
    centre_ = below_;
    below_ = recycled;
  }

 private:
  void horizontal(const Gray8* __restrict in, std::uint16_t* __restrict r) const noexcept {
    const int w = w_;
    r[0] = static_cast<std::uint16_t>(3 * in[0] + in[1]);
    for (int x = 1; x < w - 1; ++x) r[x] = static_cast<std::uint16_t>(in[x - 1] + 2 * in[x] + in[x + 1]);
    r[w - 1] = static_cast<std::uint16_t>(in[w - 2] + 3 * in[w - 1]);
  }
  ImageView<const Gray8> frame_;
  int w_;
  std::uint16_t *above_, *centre_, *below_;
};

void column_extremes(const std::uint8_t* __restrict row, std::uint8_t* __restrict mn, std::uint8_t* __restrict mx,
                     int w) noexcept {
  for (int x = 0; x < w; ++x) {
    mn[x] = std::min(mn[x], row[x]);
    mx[x] = std::max(mx[x], row[x]);
  }
}

void binarize_row(const std::uint8_t* __restrict in, const std::uint8_t* __restrict thr, std::uint8_t* __restrict out,
                  int w) noexcept {
  for (int x = 0; x < w; ++x) out[x] = static_cast<std::uint8_t>(in[x] < thr[x]);
}

// The same with the grey level taken per pixel from `raw` where raw_mask is 0xFF, from `in` where it is 0.
void binarize_row_mixed(const std::uint8_t* __restrict in, const std::uint8_t* __restrict raw,
                        const std::uint8_t* __restrict raw_mask, const std::uint8_t* __restrict thr,
                        std::uint8_t* __restrict out, int w) noexcept {
  for (int x = 0; x < w; ++x) {
    const std::uint8_t v = static_cast<std::uint8_t>((raw[x] & raw_mask[x]) | (in[x] & ~raw_mask[x]));
    out[x] = static_cast<std::uint8_t>(v < thr[x]);
  }
}

// Tile extremes of 4-pixel tiles: n tiles from 4 n column extremes. A plain function of its arguments (no lambda
// captures the bounds), so GCC can vectorise it whatever it inlines.
void tile_extremes_4(const std::uint8_t* __restrict col_min, const std::uint8_t* __restrict col_max,
                     std::uint8_t* __restrict tmin, std::uint8_t* __restrict tmax, int n) noexcept {
  for (int tx = 0; tx < n; ++tx) {
    const std::uint8_t* a = col_min + std::ptrdiff_t{4} * tx;
    const std::uint8_t* b = col_max + std::ptrdiff_t{4} * tx;
    tmin[tx] = std::min(std::min(a[0], a[1]), std::min(a[2], a[3]));
    tmax[tx] = std::max(std::max(b[0], b[1]), std::max(b[2], b[3]));
  }
}

// A band's tile extremes dilated along the band by one tile (clamped at both ends).
void dilate_band(const std::uint8_t* __restrict tmin, const std::uint8_t* __restrict tmax,
                 std::uint8_t* __restrict smin, std::uint8_t* __restrict smax, int tw) noexcept {
  if (tw == 1) {
    smin[0] = tmin[0];
    smax[0] = tmax[0];
    return;
  }
  smin[0] = std::min(tmin[0], tmin[1]);
  smax[0] = std::max(tmax[0], tmax[1]);
  for (int tx = 1; tx < tw - 1; ++tx) {
    smin[tx] = std::min(std::min(tmin[tx - 1], tmin[tx]), tmin[tx + 1]);
    smax[tx] = std::max(std::max(tmax[tx - 1], tmax[tx]), tmax[tx + 1]);
  }
  smin[tw - 1] = std::min(tmin[tw - 2], tmin[tw - 1]);
  smax[tw - 1] = std::max(tmax[tw - 2], tmax[tw - 1]);
}

// Tile thresholds of one band from the dilated extremes of the bands above (r0, q0), at (r1, q1) and below (r2, q2),
// and the tiles whose range reaches raw_limit flagged 0xFF. Returns whether any tile is flagged.
bool band_thresholds(const std::uint8_t* __restrict r0, const std::uint8_t* __restrict r1,
                     const std::uint8_t* __restrict r2, const std::uint8_t* __restrict q0,
                     const std::uint8_t* __restrict q1, const std::uint8_t* __restrict q2, std::uint8_t* __restrict thr,
                     std::uint8_t* __restrict raw_flag, int tw, int min_contrast, int raw_limit) noexcept {
  for (int tx = 0; tx < tw; ++tx) {
    const int mn = std::min(std::min(r0[tx], r1[tx]), r2[tx]);
    const int mx = std::max(std::max(q0[tx], q1[tx]), q2[tx]);
    // Threshold 0 makes nothing dark: "pixel < 0" never holds.
    thr[tx] = mx - mn < min_contrast ? 0 : static_cast<std::uint8_t>((mn + mx + 1) / 2);
    raw_flag[tx] = mx - mn >= raw_limit ? 0xFF : 0;
  }
  std::uint8_t any = 0;
  for (int tx = 0; tx < tw; ++tx) any |= raw_flag[tx];
  return any != 0;
}

// Every tile's value repeated over its 4 pixels: one 4-byte store per tile (a memset call per 4-pixel tile cost
// more than the binarisation itself).
void expand_tiles_4(const std::uint8_t* __restrict tiles, std::uint8_t* __restrict row, int n) noexcept {
  for (int tx = 0; tx < n; ++tx) {
    const std::uint32_t four = tiles[tx] * 0x01010101u;
    std::memcpy(row + std::ptrdiff_t{4} * tx, &four, sizeof four);
  }
}

}  // namespace

// One pass over the frame, tile band by tile band: smooth the band's rows, take its tile extremes, then
// threshold and binarise the band before it (a band's threshold needs the extremes of the band below). The
// smoothed rows live in a ring of two bands, so the frame is read once and the mask written once.
void adaptive_threshold(const DetectorParams& params, DetectorWorkspace& ws, ImageView<const Gray8> frame,
                        WorkCounter& work) noexcept {
  const int w = frame.width(), h = frame.height(), t = params.tile_size_px;
  const int tw = (w + t - 1) / t, th = (h + t - 1) / t;
  const bool smooth = params.smooth_before_threshold;
  auto tile_row = [tw](int ty) { return static_cast<std::ptrdiff_t>(ty) * tw; };  // first tile of band ty
  std::optional<RowSmoother> smoother;  // only when smoothing: it reads the first row at construction
  if (smooth) smoother.emplace(frame, ws.smooth_rows);
  auto smoothed_row = [&](int y) { return ws.smoothed + static_cast<std::ptrdiff_t>((y / t) % 2 * t + y % t) * w; };
  auto source_row = [&](int y) -> const std::uint8_t* { return smooth ? smoothed_row(y) : frame.row(y); };

  // Tile extremes of band ty (rows folded into per-column min/max, then columns into tiles), dilated along the
  // band by one tile: with the vertical step in band_threshold, a dark square's border tile sees the white
  // around it.
  auto band_extremes = [&](int ty) {
    const int y0 = ty * t, y1 = std::min(h, y0 + t);
    std::uint8_t* __restrict col_min = ws.col_min;
    std::uint8_t* __restrict col_max = ws.col_max;
    std::memcpy(col_min, source_row(y0), static_cast<std::size_t>(w));
    std::memcpy(col_max, source_row(y0), static_cast<std::size_t>(w));
    for (int y = y0 + 1; y < y1; ++y) column_extremes(source_row(y), col_min, col_max, w);
    std::uint8_t* __restrict tmin = ws.tile_min + tile_row(ty);
    std::uint8_t* __restrict tmax = ws.tile_max + tile_row(ty);
    int tx = 0;
    if (t == 4) {
      tile_extremes_4(col_min, col_max, tmin, tmax, w / 4);
      tx = w / 4;
    }
    for (; tx < tw; ++tx) {
      const int x0 = tx * t, x1 = std::min(w, x0 + t);
      std::uint8_t mn = col_min[x0], mx = col_max[x0];
      for (int x = x0 + 1; x < x1; ++x) {
        mn = std::min(mn, col_min[x]);
        mx = std::max(mx, col_max[x]);
      }
      tmin[tx] = mn;
      tmax[tx] = mx;
    }
    dilate_band(tmin, tmax, ws.scratch_min + tile_row(ty), ws.scratch_max + tile_row(ty), tw);
  };

  // Threshold of band ty's tiles from the dilated extremes of bands ty - 1 .. ty + 1, then its rows binarised.
  // The clear frame around the mask lets contour tracing skip bounds checks.
  const int min_contrast = params.min_contrast;
  const int raw_contrast = params.raw_binarize_contrast;
  const int stride = w + 2;
  auto band_binarize = [&](int ty) {
    const std::uint8_t* __restrict r0 = ws.scratch_min + tile_row(ty > 0 ? ty - 1 : 0);
    const std::uint8_t* __restrict r1 = ws.scratch_min + tile_row(ty);
    const std::uint8_t* __restrict r2 = ws.scratch_min + tile_row(ty < th - 1 ? ty + 1 : th - 1);
    const std::uint8_t* __restrict q0 = ws.scratch_max + tile_row(ty > 0 ? ty - 1 : 0);
    const std::uint8_t* __restrict q1 = ws.scratch_max + tile_row(ty);
    const std::uint8_t* __restrict q2 = ws.scratch_max + tile_row(ty < th - 1 ? ty + 1 : th - 1);
    std::uint8_t* __restrict thr = ws.tile_threshold + tile_row(ty);
    // High-contrast neighbourhoods: the unsmoothed pixels (the low-pass would close a 2 px white margin).
    // raw_limit 256 (or no smoothing) never holds for a range of at most 255.
    const int raw_limit = smooth ? raw_contrast : 256;
    const bool any_raw = band_thresholds(r0, r1, r2, q0, q1, q2, thr, ws.tile_raw, tw, min_contrast, raw_limit);
    if (any_raw) {
      int tm = 0;
      if (t == 4) {
        expand_tiles_4(ws.tile_raw, ws.row_raw_mask, w / 4);
        tm = w / 4;
      }
      for (; tm < tw; ++tm) {
        const int x0 = tm * t, x1 = std::min(w, x0 + t);
        std::memset(ws.row_raw_mask + x0, ws.tile_raw[tm], static_cast<std::size_t>(x1 - x0));
      }
    }
    int tx = 0;
    if (t == 4) {
      expand_tiles_4(thr, ws.row_threshold, w / 4);
      tx = w / 4;
    }
    for (; tx < tw; ++tx) {
      const int x0 = tx * t, x1 = std::min(w, x0 + t);
      std::memset(ws.row_threshold + x0, thr[tx], static_cast<std::size_t>(x1 - x0));
    }
    const int y0 = ty * t, y1 = std::min(h, y0 + t);
    for (int y = y0; y < y1; ++y) {
      std::uint8_t* out = ws.dark + static_cast<std::ptrdiff_t>(y + 1) * stride;
      out[0] = 0;
      out[w + 1] = 0;
      if (any_raw) {
        binarize_row_mixed(source_row(y), frame.row(y), ws.row_raw_mask, ws.row_threshold, out + 1, w);
      } else {
        binarize_row(source_row(y), ws.row_threshold, out + 1, w);
      }
    }
  };

  std::memset(ws.dark, 0, static_cast<std::size_t>(stride));
  std::memset(ws.dark + static_cast<std::ptrdiff_t>(h + 1) * stride, 0, static_cast<std::size_t>(stride));
  for (int ty = 0; ty < th; ++ty) {
    if (smooth) {
      const int y0 = ty * t, y1 = std::min(h, y0 + t);
      for (int y = y0; y < y1; ++y) smoother->next_row(y, smoothed_row(y));
    }
    band_extremes(ty);
    if (ty > 0) band_binarize(ty - 1);
  }
  band_binarize(th - 1);
  work.pixels_visited += static_cast<std::int64_t>(w) * h;
}

ImageView<const Gray8> decimate_2x(DetectorWorkspace& ws, ImageView<const Gray8> frame, WorkCounter& work) noexcept {
  const int w = frame.width() / 2, h = frame.height() / 2;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* __restrict a = frame.row(2 * y);
    const std::uint8_t* __restrict b = frame.row(2 * y + 1);
    std::uint8_t* __restrict out = ws.decimated + static_cast<std::ptrdiff_t>(y) * w;
    for (std::ptrdiff_t x = 0; x < w; ++x) {
      out[x] = static_cast<std::uint8_t>((a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1] + 2) >> 2);
    }
  }
  work.pixels_visited += static_cast<std::int64_t>(4) * w * h;
  return {ws.decimated, w, h, w};
}

}  // namespace arkin::vision
