#include "vision/quads.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace arkin::vision {
namespace {

// Clockwise on screen (y down): E, SE, S, SW, W, NW, N, NE.
constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};
// After a step in direction d, the search starts just after the clear pixel it came from (the backtrack): d + 6
// for a diagonal step, d + 7 for a straight one (mod 8).
constexpr int kNextSearch[8] = {7, 7, 1, 1, 3, 3, 5, 5};

// Traces the outer boundary from (x, y), the component's top-left pixel. Returns the point count, or -1 when
// the boundary is longer than `cap` points.
int trace_contour(const std::uint8_t* dark, int stride, int sx, int sy, int cap, std::int16_t* out_x,
                  std::int16_t* out_y, std::int64_t& steps) noexcept {
  // Twice round, so that a search from any direction reads 8 consecutive entries.
  const int offsets[16] = {1, stride + 1, stride, stride - 1, -1, -stride - 1, -stride, -stride + 1,
                           1, stride + 1, stride, stride - 1, -1, -stride - 1, -stride, -stride + 1};
  const std::uint8_t* start = dark + static_cast<std::ptrdiff_t>(sy + 1) * stride + (sx + 1);
  const std::uint8_t* p = start;
  int x = sx, y = sy;
  int count = 0;
  out_x[count] = static_cast<std::int16_t>(x);
  out_y[count] = static_cast<std::int16_t>(y);
  ++count;
  // The pixel to the west is clear (first pixel of the run): search clockwise from north-west.
  int search = 5;
  int first_dir = -1;
  for (;;) {
    int d = -1;
    for (int k = search; k < search + 8; ++k) {
      if (p[offsets[k]] != 0) {
        d = k & 7;
        break;
      }
    }
    ++steps;
    if (d < 0) return count;  // isolated pixel
    if (p == start) {
      if (first_dir < 0) {
        first_dir = d;
      } else if (d == first_dir) {
        return count;  // back at the start, leaving the same way: closed
      }
    }
    p += offsets[d];
    x += kDx[d];
    y += kDy[d];
    if (p == start && first_dir >= 0) {
      // Do not store the start twice; the loop decides at the next step whether the contour is closed.
    } else {
      if (count >= cap) return -1;
      out_x[count] = static_cast<std::int16_t>(x);
      out_y[count] = static_cast<std::int16_t>(y);
      ++count;
    }
    // Next search starts just after the clear pixel we came from (the backtrack), clockwise.
    search = kNextSearch[d];
  }
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) noexcept {
  return a.x() * b.y() - a.y() * b.x();
}

// Twice the signed area of the triangle (a, b, point i), exact: contour coordinates are below 2^14, so each
// product is below 2^29 and the difference below 2^30.
inline int cross_at(const std::int16_t* xs, const std::int16_t* ys, int ax, int ay, int dx, int dy, int i) noexcept {
  return dx * (ys[i] - ay) - dy * (xs[i] - ax);
}

// Whether every boundary point lies near the chord of its side between the corners idx (contour order, cyclic);
// the sides' total, shortest and longest length.
bool sides_fit(const std::int16_t* xs, const std::int16_t* ys, int m, const int idx[4], double slack_px,
               double* side_sum, double* side_min, double* side_max) noexcept {
  *side_sum = 0.0;
  *side_min = 1e9;
  *side_max = 0.0;
  for (int s = 0; s < 4; ++s) {
    const int a = idx[s], b = idx[(s + 1) & 3];
    const int ax = xs[a], ay = ys[a], dx = xs[b] - ax, dy = ys[b] - ay;
    const double len = std::sqrt(static_cast<double>(dx * dx + dy * dy));
    if (len < 2.0) return false;
    *side_sum += len;
    *side_min = std::min(*side_min, len);
    *side_max = std::max(*side_max, len);
    const double tol = (slack_px + 0.06 * len) * len;  // distance * len, compared without a division
    // The points a .. b - 1, cyclic: a .. m - 1 and 0 .. b - 1 when the side wraps.
    const int end = b > a ? b : m;
    for (int i = a; i < end; ++i) {
      if (std::abs(cross_at(xs, ys, ax, ay, dx, dy, i)) > tol) return false;
    }
    for (int i = 0; b <= a && i < b; ++i) {
      if (std::abs(cross_at(xs, ys, ax, ay, dx, dy, i)) > tol) return false;
    }
  }
  return true;
}

// Moves each corner, in turn, to the contour point between its two neighbours farthest from their chord (the
// inscribed quad's area only grows), until no corner moves or after kSpreadRounds passes over the four: at most
// kSpreadRounds x m points. The corners keep their cyclic order. A corner whose neighbours have not moved since it
// was last placed is where it would be placed again (the first farthest point, ties keep it), and is skipped.
constexpr int kSpreadRounds = 3;
void spread_corners(const std::int16_t* xs, const std::int16_t* ys, int m, int idx[4]) noexcept {
  bool stale[4] = {true, true, true, true};
  for (int round = 0; round < kSpreadRounds; ++round) {
    bool moved = false;
    for (int k = 0; k < 4; ++k) {
      if (!stale[k]) continue;
      stale[k] = false;
      const int a = idx[(k + 3) & 3], b = idx[(k + 1) & 3];
      const int ax = xs[a], ay = ys[a], dx = xs[b] - ax, dy = ys[b] - ay;
      int best = idx[k];
      int best_d = std::abs(cross_at(xs, ys, ax, ay, dx, dy, best));
      // The points a + 1 .. b - 1, cyclic.
      const int first = a + 1 == m ? 0 : a + 1;
      const int end = b >= first ? b : m;
      for (int i = first; i < end; ++i) {
        const int d = std::abs(cross_at(xs, ys, ax, ay, dx, dy, i));
        if (d > best_d) best_d = d, best = i;
      }
      for (int i = 0; b < first && i < b; ++i) {
        const int d = std::abs(cross_at(xs, ys, ax, ay, dx, dy, i));
        if (d > best_d) best_d = d, best = i;
      }
      if (best != idx[k]) {
        moved = true;
        stale[(k + 3) & 3] = stale[(k + 1) & 3] = true;
        idx[k] = best;
      }
    }
    if (!moved) return;
  }
}

// From the side corner c (its distance sc = sign x cross_at from the diagonal a + t (bx, by), sign +1 or -1), along
// the contour one way (step +1 or -1) while the points stay within 1/8 of sc, and not past the diagonal's ends i0,
// i2: the last point within 1/64 of sc (c when none). At most m points.
int near_tied_end(const std::int16_t* xs, const std::int16_t* ys, int m, int ax, int ay, int bx, int by, int sign,
                  int c, int step, int i0, int i2) noexcept {
  const int sc = sign * cross_at(xs, ys, ax, ay, bx, by, c);
  const int tied = sc - sc / 64, near = sc - sc / 8;
  int end = c;
  for (int k = 1, i = c; k < m; ++k) {
    i += step;
    i = i == m ? 0 : i < 0 ? m - 1 : i;
    if (i == i0 || i == i2) break;
    const int s = sign * cross_at(xs, ys, ax, ay, bx, by, i);
    if (s < near) break;
    if (s >= tied) end = i;
  }
  return end;
}

// A blunted corner: the blur thins a steep tag's border near a corner, and the outline there is a short edge almost
// parallel to the diagonal i0-i2, whose points are all about as far from it; the farthest may be the wrong end (the
// steep sheet's last miss: 1019 against 1012, the side from there 3.9 px off the true corner). The points within
// 1/64 of the farthest next to each side corner (near_tied_end, both ways along the contour) end at two points; an
// end at least 2 px from the side corner i1 (i3) is tried in its place, at most 8 quads besides the one that
// failed, and the first whose sides fit is kept in idx. Exact integers (cross_at); none tried without such an end.
bool near_tied_corners(const std::int16_t* xs, const std::int16_t* ys, int m, int i0, int i2, int i1, int i3,
                       int idx[4], double* side_sum, double* side_min, double* side_max) noexcept {
  const int ax = xs[i0], ay = ys[i0], bx = xs[i2] - ax, by = ys[i2] - ay;
  const auto apart = [&](int a, int b) {
    const int dx = xs[a] - xs[b], dy = ys[a] - ys[b];
    return dx * dx + dy * dy >= 4;
  };
  // Each side corner and the ends 2 px or more from it (and from each other).
  int c1[3] = {i1}, c3[3] = {i3};
  int n1 = 1, n3 = 1;
  for (const int step : {1, -1}) {
    const int e1 = near_tied_end(xs, ys, m, ax, ay, bx, by, 1, i1, step, i0, i2);
    if (apart(e1, i1) && (n1 == 1 || apart(e1, c1[1]))) c1[n1++] = e1;
    const int e3 = near_tied_end(xs, ys, m, ax, ay, bx, by, -1, i3, step, i0, i2);
    if (apart(e3, i3) && (n3 == 1 || apart(e3, c3[1]))) c3[n3++] = e3;
  }
  for (int a = 0; a < n1; ++a) {
    for (int b = a == 0 ? 1 : 0; b < n3; ++b) {
      int t[4] = {i0, c1[a], i2, c3[b]};
      std::sort(t, t + 4);
      if (t[0] == t[1] || t[1] == t[2] || t[2] == t[3]) continue;
      if (sides_fit(xs, ys, m, t, 2.0, side_sum, side_min, side_max)) {
        for (int s = 0; s < 4; ++s) idx[s] = t[s];
        return true;
      }
    }
  }
  return false;
}

// Farthest-point corners of a closed contour; false when it is not a plausible quad. `refit`: set when the
// corners were fitted a second time (spread_corners).
bool quad_from_contour(const DetectorParams& params, bool second_fit, const std::int16_t* xs, const std::int16_t* ys,
                       int m, QuadCandidate* quad, bool* refit) noexcept {
  if (m < 8) return false;
  // The point farthest from the centroid, in exact integers: m times its offset from the centroid (m <= 8192
  // points of coordinates < 2^14: below 2^27, squared below 2^54).
  std::int64_t sx = 0, sy = 0;
  for (int i = 0; i < m; ++i) {
    sx += xs[i];
    sy += ys[i];
  }
  int i0 = 0;
  std::int64_t best = -1;
  for (int i = 0; i < m; ++i) {
    const std::int64_t ox = static_cast<std::int64_t>(m) * xs[i] - sx, oy = static_cast<std::int64_t>(m) * ys[i] - sy;
    const std::int64_t d = ox * ox + oy * oy;
    if (d > best) best = d, i0 = i;
  }
  // Integer from here on (exact, as cross_at): the same points as in doubles, fewer instructions.
  const int ax = xs[i0], ay = ys[i0];
  int i2 = 0, far = -1;
  for (int i = 0; i < m; ++i) {
    const int d = (xs[i] - ax) * (xs[i] - ax) + (ys[i] - ay) * (ys[i] - ay);
    if (d > far) far = d, i2 = i;
  }
  const int bx = xs[i2] - ax, by = ys[i2] - ay;
  int i1 = -1, i3 = -1;
  int smax = 0, smin = 0;
  for (int i = 0; i < m; ++i) {
    const int s = cross_at(xs, ys, ax, ay, bx, by, i);
    if (s > smax) smax = s, i1 = i;
    if (s < smin) smin = s, i3 = i;
  }
  if (i1 < 0 || i3 < 0) return false;
  const double dmax = smax, dmin = smin;
  int idx[4] = {i0, i1, i2, i3};
  std::sort(idx, idx + 4);
  if (idx[0] == idx[1] || idx[1] == idx[2] || idx[2] == idx[3]) return false;

  double side_sum = 0.0, side_min = 0.0, side_max = 0.0;
  if (!sides_fit(xs, ys, m, idx, 2.0, &side_sum, &side_min, &side_max)) {
    // A thin quad (a steep view) with blurred corners: the farthest-point corners can land mid-side. One second
    // fit from the corners moved to the inscribed quad's locally largest area, for thin contours only (their extent
    // across the diagonal i0-i2 under 0.8 of its length: a rectangle longer than ~2:1; a square's is 1).
    const double diagonal_sq = static_cast<double>(bx * bx + by * by);
    const bool thin = (dmax - dmin) * (dmax - dmin) < 0.64 * diagonal_sq * diagonal_sq;
    if (!second_fit || !thin) return false;
    *refit = true;
    int spread[4] = {idx[0], idx[1], idx[2], idx[3]};
    spread_corners(xs, ys, m, spread);
    if (sides_fit(xs, ys, m, spread, 2.0, &side_sum, &side_min, &side_max)) {
      for (int s = 0; s < 4; ++s) idx[s] = spread[s];
    } else if (!near_tied_corners(xs, ys, m, i0, i2, i1, i3, idx, &side_sum, &side_min, &side_max)) {
      return false;
    }
  }
  if (side_max > params.max_aspect * side_min || side_sum * 0.25 < params.min_marker_side_px * 0.7) return false;

  Eigen::Vector2d c[4];
  for (int s = 0; s < 4; ++s) c[s] = Eigen::Vector2d(xs[idx[s]], ys[idx[s]]);
  double area = 0.0;
  for (int s = 0; s < 4; ++s) area += cross(c[s], c[(s + 1) & 3]);
  if (area < 0.0) std::swap(c[1], c[3]);
  // Convex, no angle sharper than ~15 degrees (sin > 0.26): a square seen at 80 degrees and turned in its plane has
  // corners of 17-20 degrees.
  for (int s = 0; s < 4; ++s) {
    const Eigen::Vector2d e0 = c[(s + 1) & 3] - c[s], e1 = c[(s + 2) & 3] - c[(s + 1) & 3];
    if (cross(e0, e1) <= 0.26 * e0.norm() * e1.norm()) return false;
  }
  // Boundary pixel centres sit half a pixel inside the dark/clear edge: move each corner outward.
  const Eigen::Vector2d centre = 0.25 * (c[0] + c[1] + c[2] + c[3]);
  for (int s = 0; s < 4; ++s) {
    const Eigen::Vector2d out = c[s] - centre;
    c[s] += out * (0.7071 / std::max(1.0, out.norm()));
  }
  for (int s = 0; s < 4; ++s) quad->corners[s] = c[s];
  quad->side_px = side_sum * 0.25;
  return true;
}

// Ragged contours of at most kHullRows rows: the convex hull of the component whose root run is `root` (rows y0 ..
// y0 + rows - 1), in hx / hy (up to 4 kHullRows + 4 points, collinear boundary points kept, in order round the
// hull); its point count. A small tag's black ring broken by the blur (a gap to the payload) has an outer contour
// that dips into the ring, or runs longer than its cap; its hull is the square again. The hull is taken from the
// component's runs (each row's outermost dark pixels), so a contour cut short by its cap does not matter.
constexpr int kHullRows = 32;
constexpr int kHullCap = 4 * kHullRows + 4;
// `visited` counts the runs looked at (charged to the contour budget; a row's runs are in x order: those left of
// the component's box are skipped by bisection, those right of it are not looked at).
int component_hull(const DetectorWorkspace& ws, std::int32_t root, int y0, int rows, int x_first, int x_last,
                   std::int16_t* hx, std::int16_t* hy, std::int64_t& visited) noexcept {
  // Points sorted by (y, x): each row's leftmost and rightmost pixel of the component.
  std::int16_t px[2 * kHullRows], py[2 * kHullRows];
  int n = 0;
  for (int r = 0; r < rows; ++r) {
    int lo = INT16_MAX, hi = INT16_MIN;
    // The row's first run ending at or right of the box's left edge, by bisection (the runs of a row are in x
    // order, disjoint, so their ends are too): the runs left of the box are not looked at.
    std::int32_t first = ws.row_first_run[y0 + r], last = ws.row_first_run[y0 + r + 1];
    while (first < last) {
      const std::int32_t mid = first + (last - first) / 2;
      ++visited;
      if (ws.run_x1[mid] < x_first) {
        first = mid + 1;
      } else {
        last = mid;
      }
    }
    for (std::int32_t i = first; i < ws.row_first_run[y0 + r + 1]; ++i) {
      ++visited;
      if (ws.run_x0[i] > x_last) break;
      if (ws.parent[i] != root) continue;
      lo = std::min<int>(lo, ws.run_x0[i]);
      hi = std::max<int>(hi, ws.run_x1[i]);
    }
    if (lo > hi) continue;
    px[n] = static_cast<std::int16_t>(lo), py[n] = static_cast<std::int16_t>(y0 + r), ++n;
    if (hi != lo) px[n] = static_cast<std::int16_t>(hi), py[n] = static_cast<std::int16_t>(y0 + r), ++n;
  }
  // Andrew's monotone chain, one chain down the points and one back up; a turn the wrong way pops, a straight
  // continuation stays.
  auto turn = [&](int a, int b, int c) {
    return (hx[b] - hx[a]) * (py[c] - hy[a]) - (hy[b] - hy[a]) * (px[c] - hx[a]);
  };
  int h = 0;
  for (int i = 0; i < n; ++i) {
    while (h >= 2 && turn(h - 2, h - 1, i) < 0) --h;
    hx[h] = px[i], hy[h] = py[i], ++h;
  }
  const int lower = h + 1;
  for (int i = n - 2; i >= 0; --i) {
    while (h >= lower && turn(h - 2, h - 1, i) < 0) --h;
    hx[h] = px[i], hy[h] = py[i], ++h;
  }
  return h > 1 ? h - 1 : h;  // the last point is the first again
}

// std::lround of a frame coordinate (|v| < 2^31) without the library call: truncate (v - t is then exact), then one
// step away from zero when the dropped part is at least a half.
inline int round_half_away(double v) noexcept {
  const int t = static_cast<int>(v);
  const double f = v - t;
  return t + (f >= 0.5 ? 1 : 0) - (f <= -0.5 ? 1 : 0);
}

// Whether each side of `quad` runs over dark pixels of the mask (a pixel 1 px inside the side, one sample a pixel
// along it) for at least 2/3 of its samples: a broken ring's hull quad does, a letter's or a blob's does not.
bool sides_on_dark(const std::uint8_t* dark, int stride, int width, int height, const QuadCandidate& quad) noexcept {
  const Eigen::Vector2d centre = 0.25 * (quad.corners[0] + quad.corners[1] + quad.corners[2] + quad.corners[3]);
  for (int s = 0; s < 4; ++s) {
    const Eigen::Vector2d a = quad.corners[s], b = quad.corners[(s + 1) & 3];
    const int n = std::max(4, static_cast<int>((b - a).norm()));
    int on = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p = a + (b - a) * ((i + 0.5) / n);
      const Eigen::Vector2d q = p + (centre - p) * (1.0 / std::max(1.0, (centre - p).norm()));
      const int x = round_half_away(q.x()), y = round_half_away(q.y());
      if (x < 0 || y < 0 || x >= width || y >= height) continue;
      on += dark[static_cast<std::ptrdiff_t>(y + 1) * stride + (x + 1)] != 0 ? 1 : 0;
    }
    if (3 * on < 2 * n) return false;
  }
  return true;
}

}  // namespace

bool plausible_square_projection(const std::array<Eigen::Vector2d, 4>& corners, int frame_width, int frame_height,
                                 double corner_error_px) noexcept {
  double side[4];
  double longest = 0.0;
  for (int s = 0; s < 4; ++s) {
    side[s] = (corners[(s + 1) & 3] - corners[s]).norm();
    longest = std::max(longest, side[s]);
  }
  const double min_focal = 0.3 * std::max(frame_width, frame_height);
  const double perspective = 1.2 * longest / min_focal;
  for (int s = 0; s < 2; ++s) {
    const double a = side[s], c = side[s + 2];
    const double short_side = std::min(a, c), long_side = std::max(a, c);
    if (short_side < 1.0) return false;
    if (long_side > short_side * (1.0 + perspective) + corner_error_px) return false;
  }
  return true;
}

Status fit_quads(const DetectorParams& params, DetectorWorkspace& ws, int width, int height,
                 WorkCounter& work) noexcept {
  const int stride = width + 2;
  const std::int64_t budget = params.max_contour_points_per_frame > 0 ? params.max_contour_points_per_frame
                                                                      : 4 * static_cast<std::int64_t>(width) * height;
  ws.quads.clear();
  for (std::int32_t k = 0; k < ws.candidate_count; ++k) {
    const std::int32_t r = ws.candidates[k];
    const int bw = ws.box_x1[r] - ws.box_x0[r] + 1, bh = ws.box_y1[r] - ws.box_y0[r] + 1;
    // Any quad fitted to the component (traced or hull) has its corners on pixel centres inside the box, so its
    // sides add up to at most the box's perimeter through those centres, 2 (bw + bh - 2); quad_from_contour drops a
    // quad whose sides add up to less than 4 x 0.7 min_marker_side_px. Such a component is not traced.
    if (10 * 2 * (bw + bh - 2) < 28 * params.min_marker_side_px) {
      ++ws.result.rejected.shape;
      continue;
    }
    // A quad's boundary is about its box perimeter; ragged blobs are longer and are dropped early.
    const std::int64_t left = budget - work.contour_points;
    if (left <= 0) {
      return {StatusCode::kCapacityExceeded, "detect: per-frame contour budget exhausted"};
    }
    const int cap = static_cast<int>(
        std::min<std::int64_t>({static_cast<std::int64_t>(limits::kMaxContourPoints), 3 * (bw + bh) + 16, left}));
    std::int64_t steps = 0;
    const int m = trace_contour(ws.dark, stride, ws.run_x0[r], ws.run_y[r], cap, ws.contour_x, ws.contour_y, steps);
    work.contour_points += steps;
    QuadCandidate quad;
    bool refit = false;
    // The second fits are for tags the first fit missed. Every one they rescued on the photograph sets (8 of 30,178
    // fits: 5 steep sheet, 3 tiny tags) had a box at least 12 px across both ways; a component under 2/3 of
    // min_marker_side_px across (text strokes, wires: most of the clutter) gets none.
    const bool second_fit = params.refit_quad_corners && 3 * std::min(bw, bh) >= 2 * params.min_marker_side_px;
    bool fitted = m >= 0 && quad_from_contour(params, second_fit, ws.contour_x, ws.contour_y, m, &quad, &refit);
    if (!fitted && second_fit && bh <= kHullRows) {
      // A ragged contour of few rows (a small tag, a steep one): the quad of its convex hull (also after a failed
      // corner refit of a thin contour: none of 18,094 such hull fits gave a tag on the photograph sets, but 1 of the
      // hard set's tags at full resolution and 3 at half resolution come from one).
      std::int16_t hx[kHullCap], hy[kHullCap];
      const int hm = component_hull(ws, r, ws.box_y0[r], bh, ws.box_x0[r], ws.box_x1[r], hx, hy, work.contour_points);
      bool unused = false;
      refit = true;
      fitted = quad_from_contour(params, false, hx, hy, hm, &quad, &unused) &&
               sides_on_dark(ws.dark, stride, width, height, quad);
    }
    work.corner_refits += refit ? 1 : 0;
    if (!fitted) {
      ++(m < 0 ? ws.result.rejected.contour : ws.result.rejected.shape);
      continue;
    }
    if (ws.quads.full()) {
      return {StatusCode::kCapacityExceeded, "detect: more quads than kMaxQuads"};
    }
    (void)ws.quads.push_back(quad);
    ++work.quads;
  }
  (void)height;
  return Status::ok();
}

}  // namespace arkin::vision
