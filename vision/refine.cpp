#include "vision/refine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vision/image_sampling.hpp"

namespace arkin::vision {
namespace {

// How much farther than plausible a retraced quad's corners may move (refine_quad, corner_move).
constexpr double kRetraceMove = 2.0;

struct Line {
  Eigen::Vector2d point;
  Eigen::Vector2d direction;        // unit
  double black = 0.0, white = 0.0;  // the levels its edge points were found between (fitted sides)
};

bool intersect(const Line& a, const Line& b, Eigen::Vector2d* out) noexcept {
  const double den = a.direction.x() * b.direction.y() - a.direction.y() * b.direction.x();
  if (std::abs(den) < 1e-6) return false;
  const Eigen::Vector2d d = b.point - a.point;
  const double s = (d.x() * b.direction.y() - d.y() * b.direction.x()) / den;
  *out = a.point + s * a.direction;
  return true;
}

// Fine pass: the edge offset that splits a window centred on the mid-level crossing into a black part and a
// white part holding the window's grey integral (of the piecewise-linear profile through the samples at
// s = -reach + j * step). A mid-level crossing on a bilinear profile is off by up to ~0.035 px depending on where
// the edge falls between pixel centres; on a side parallel to a pixel axis every point shares that phase, so the
// error does not average out along the line. The integral is free of it, and a window symmetric about the edge
// loses the same tails of a blurred edge on both sides. Falls back to the crossing when the window does not hold
// one clean step (the two disagree by more than half a pixel).
double area_edge_offset(const float* values, int count, double reach, double step, double black, double white,
                        double crossing) noexcept {
  const double high_end = -reach + (count - 1) * step;
  const double half = std::min(crossing + reach, high_end - crossing);
  if (half < 0.5) return crossing;
  const double lo = crossing - half, hi = crossing + half;
  auto value_at = [&](double s) {
    const double f = std::clamp((s + reach) / step, 0.0, count - 1.0);
    const int j = std::min(static_cast<int>(f), count - 2);
    return values[j] + (f - j) * (values[j + 1] - values[j]);
  };
  // Whole sample intervals inside [lo, hi] by trapezoids, the two partial ends from their interpolated values.
  const int j_lo = static_cast<int>(std::ceil((lo + reach) / step)), j_hi = static_cast<int>((hi + reach) / step);
  double integral = 0.0;
  for (int j = j_lo; j < j_hi; ++j) integral += 0.5 * (values[j] + values[j + 1]) * step;
  const double s_lo = -reach + j_lo * step, s_hi = -reach + j_hi * step;
  integral += 0.5 * (value_at(lo) + values[j_lo]) * (s_lo - lo) + 0.5 * (values[j_hi] + value_at(hi)) * (hi - s_hi);
  const double offset = (white * hi - black * lo - integral) / (white - black);
  return std::abs(offset - crossing) <= 0.5 ? offset : crossing;
}

// Edge points along side a -> b (outward normal on the left of a clockwise-on-screen quad), fitted to a line.
// sin_a and sin_b are the sines of the quad's angles at a and b: near a sharp corner the neighbouring side runs
// inside the search and level window, so the samples keep clear of it (a square seen steeply has corners of
// 20 degrees, whose neighbour is only a third of the distance along the side away).
bool fit_side(ImageView<const Gray8> frame, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double cell_px,
              double sin_a, double sin_b, bool fine, Line* line) noexcept {
  const Eigen::Vector2d d = b - a;
  const double len = d.norm();
  if (len < 3.0) return false;
  const Eigen::Vector2d u = d / len;
  const Eigen::Vector2d n(u.y(), -u.x());  // outward
  const int samples = std::clamp(static_cast<int>(len / 1.5), 4, 48);
  // Search half-width: up to half a cell each way (the next edges are a cell away), 0.75..4 px; the second
  // (fine) pass starts from refined lines and needs less reach but finer steps.
  const double reach = fine ? std::clamp(0.5 * cell_px, 0.75, 1.5) : std::clamp(0.5 * cell_px, 0.75, 4.0);
  const double kStep = fine ? 0.25 : 0.5;
  const int steps = static_cast<int>(2.0 * reach / kStep) + 1;

  // Levels for the whole side: black half a cell inside, white half a cell outside.
  double black = 0.0, white = 0.0;
  const double level_offset = std::clamp(0.5 * cell_px, 0.7, 6.0);
  // Samples from t0 to t1 along the side: at least a tenth of it from either end, and where the neighbouring side
  // is farther than the window (reach or level offset, plus 1.5 px of blur) at most 0.35 of it.
  const double window = 0.5 * (reach + level_offset) + 1.0;
  const double t0 = std::clamp(window / (std::max(sin_a, 0.2) * len), 0.1, 0.35);
  const double t1 = 1.0 - std::clamp(window / (std::max(sin_b, 0.2) * len), 0.1, 0.35);
  for (int k = 0; k < samples; ++k) {
    const double t = t0 + (t1 - t0) * (k + 0.5) / samples;
    const Eigen::Vector2d p = a + d * t;
    black += sample_bilinear(frame, p.x() - n.x() * level_offset, p.y() - n.y() * level_offset);
    white += sample_bilinear(frame, p.x() + n.x() * level_offset, p.y() + n.y() * level_offset);
  }
  black /= samples;
  white /= samples;
  if (white - black < 4.0) return false;
  const float mid = static_cast<float>(0.5 * (black + white));

  double sw = 0.0, sx = 0.0, sy = 0.0;
  double px[48], py[48];
  int found = 0;
  for (int k = 0; k < samples; ++k) {
    const double t = t0 + (t1 - t0) * (k + 0.5) / samples;
    const Eigen::Vector2d p = a + d * t;
    // Crossing nearest to the current edge estimate (s = 0), scanning outward from the middle both ways.
    float values[64];
    const int count = std::min(steps, 64);
    for (int j = 0; j < count; ++j) {
      const double s = -reach + j * kStep;
      values[j] = sample_bilinear(frame, p.x() + n.x() * s, p.y() + n.y() * s);
    }
    double best_s = 0.0, best_abs = 1e9;
    for (int j = 0; j + 1 < count; ++j) {
      if (values[j] < mid && values[j + 1] >= mid) {
        const double s = -reach + (j + (mid - values[j]) / (values[j + 1] - values[j])) * kStep;
        if (std::abs(s) < best_abs) best_abs = std::abs(s), best_s = s;
      }
    }
    if (best_abs > reach) continue;
    if (fine) best_s = area_edge_offset(values, count, reach, kStep, black, white, best_s);
    px[found] = p.x() + n.x() * best_s;
    py[found] = p.y() + n.y() * best_s;
    sx += px[found];
    sy += py[found];
    sw += 1.0;
    ++found;
  }
  if (found < std::max(3, samples / 3)) return false;
  const double cx = sx / sw, cy = sy / sw;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (int i = 0; i < found; ++i) {
    const double dx = px[i] - cx, dy = py[i] - cy;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  // Principal direction of the 2x2 scatter.
  const double angle = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
  if (dir.dot(u) < 0.0) dir = -dir;
  if (dir.dot(u) < 0.9) return false;  // the fitted line turned away from the side
  line->point = {cx, cy};
  line->direction = dir;
  line->black = black;
  line->white = white;
  return true;
}

// A point of the side that leaves corner c (thin cells across it, `cell` px) found along the fitted neighbouring
// side `along` that ends at c: in the neighbour's border column (half its cell `along_cell` inside it), which is
// black from the corner inward, the first rise through the neighbour's mid-level going from 3 cells inside c to
// 3 cells past it. `backward`: the neighbour starts at c instead (walk against its direction). False when the
// column never turns white there (the frame's edge, dark clutter, no corner).
bool side_point_along(ImageView<const Gray8> frame, const Line& along, const Eigen::Vector2d& c, bool backward,
                      double along_cell, double cell, Eigen::Vector2d* out) noexcept {
  const Eigen::Vector2d u = backward ? Eigen::Vector2d(-along.direction) : along.direction;  // toward c and past
  const Eigen::Vector2d inward = backward ? Eigen::Vector2d(u.y(), -u.x()) : Eigen::Vector2d(-u.y(), u.x());
  const Eigen::Vector2d foot = along.point + along.direction * along.direction.dot(c - along.point);
  const Eigen::Vector2d start = foot + inward * (0.5 * along_cell) - u * (3.0 * cell);
  const float mid = static_cast<float>(0.5 * (along.black + along.white));
  const double step = std::max(0.25, 6.0 * cell / 95.0);
  const int steps = static_cast<int>(6.0 * cell / step) + 1;
  float previous = sample_bilinear(frame, start.x(), start.y());
  if (previous >= mid) return false;  // the column is not black where the corner should be
  for (int j = 1; j < steps; ++j) {
    const Eigen::Vector2d p = start + u * (j * step);
    const float v = sample_bilinear(frame, p.x(), p.y());
    if (v >= mid) {
      *out = p - u * (step * (v - mid) / (v - previous));
      return true;
    }
    previous = v;
  }
  return false;
}

// How far the refined corner of traced corner c (between sides p -> c and c -> q, whose cells across them are
// cell_pc and cell_cq px) moved, as a multiple of the plausible: 1 is off a traced side's line by 0.6 of the cell
// across that side (at least 2 px), as the edge search across a side reaches half a cell. Measured against the
// lines, not as one length against the shorter side's cell: in a steep view the acute corner of a blurred tag is
// traced cells of its long side inward, and moving a long side by a pixel slides the corner along the short side
// by more.
double corner_move(const Eigen::Vector2d& p, const Eigen::Vector2d& c, const Eigen::Vector2d& q,
                   const Eigen::Vector2d& refined, double cell_pc, double cell_cq) noexcept {
  constexpr double kMinMove = 2.0;
  const Eigen::Vector2d m = refined - c;
  auto off_line = [&m](const Eigen::Vector2d& d) {
    const double len = d.norm();
    return len > 1e-9 ? std::abs(d.x() * m.y() - d.y() * m.x()) / len : m.norm();
  };
  return std::max(off_line(c - p) / std::max(kMinMove, 0.6 * cell_pc),
                  off_line(q - c) / std::max(kMinMove, 0.6 * cell_cq));
}

// One pass over the quad's four sides from `corners`: each side's line (or its traced line when it yields too few
// edge points: `kept` counts those), adjacent lines intersected into `refined`; `move` is the largest corner move
// as a multiple of the plausible (corner_move; infinite when two lines do not meet).
enum class Pass : std::uint8_t { kFitted, kTooFewSides, kDegenerate };

Pass refine_pass(ImageView<const Gray8> frame, int cells, const std::array<Eigen::Vector2d, 4>& corners, bool fine,
                 std::array<Eigen::Vector2d, 4>* refined, int* kept, double* move, Line* lines = nullptr,
                 int* kept_side = nullptr) noexcept {
  double length[4];
  for (int s = 0; s < 4; ++s) length[s] = (corners[(s + 1) & 3] - corners[s]).norm();
  Line own_lines[4];
  if (lines == nullptr) lines = own_lines;
  double across[4];  // the cell size across side s: its neighbours run across it
  for (int s = 0; s < 4; ++s) across[s] = 0.5 * (length[(s + 3) & 3] + length[(s + 1) & 3]) / cells;
  double sine[4];  // of the quad's angle at corner s
  for (int s = 0; s < 4; ++s) {
    const Eigen::Vector2d e0 = corners[s] - corners[(s + 3) & 3];
    const Eigen::Vector2d e1 = corners[(s + 1) & 3] - corners[s];
    const double n = e0.norm() * e1.norm();
    sine[s] = n > 0.0 ? std::abs(e0.x() * e1.y() - e0.y() * e1.x()) / n : 1.0;
  }
  *kept = 0;
  for (int s = 0; s < 4; ++s) {
    const Eigen::Vector2d& a = corners[s];
    const Eigen::Vector2d& b = corners[(s + 1) & 3];
    if (fit_side(frame, a, b, across[s], sine[s], sine[(s + 1) & 3], fine, &lines[s])) continue;
    if (length[s] < 3.0) return Pass::kDegenerate;
    lines[s].point = a;
    lines[s].direction = (b - a) / length[s];
    ++*kept;
    if (kept_side != nullptr) *kept_side = s;
  }
  if (*kept > 2) return Pass::kTooFewSides;
  *move = 0.0;
  for (int s = 0; s < 4; ++s) {
    // Corner s is where side s-1 (ending at it) meets side s (starting at it).
    if (!intersect(lines[(s + 3) & 3], lines[s], &(*refined)[s])) {
      *move = std::numeric_limits<double>::infinity();
      return Pass::kFitted;
    }
    *move = std::max(*move, corner_move(corners[(s + 3) & 3], corners[s], corners[(s + 1) & 3], (*refined)[s],
                                        across[(s + 3) & 3], across[s]));
  }
  return Pass::kFitted;
}

// Side `side` of the quad `c` (`lines`: the first pass's, this side's the traced one) put through the two points
// side_point_along finds at its ends, its two corners in *located moved onto it. False when an end is not found.
bool locate_kept_side(ImageView<const Gray8> frame, int cells, const std::array<Eigen::Vector2d, 4>& c, Line* lines,
                      int side, std::array<Eigen::Vector2d, 4>* located) noexcept {
  const int prev = (side + 3) & 3, next = (side + 1) & 3;
  const double len_side = (c[next] - c[side]).norm();
  const double cell = 0.5 * ((c[side] - c[prev]).norm() + (c[(next + 1) & 3] - c[next]).norm()) / cells;
  const double cell_prev = 0.5 * (len_side + (c[prev] - c[(prev + 3) & 3]).norm()) / cells;  // across side prev
  const double cell_next = 0.5 * (len_side + (c[(next + 2) & 3] - c[(next + 1) & 3]).norm()) / cells;
  Eigen::Vector2d pa, pb;
  if (!side_point_along(frame, lines[prev], c[side], false, cell_prev, cell, &pa) ||
      !side_point_along(frame, lines[next], c[next], true, cell_next, cell, &pb) || (pb - pa).norm() < 3.0) {
    return false;
  }
  lines[side].point = pa;
  lines[side].direction = (pb - pa).normalized();
  return intersect(lines[prev], lines[side], &(*located)[side]) &&
         intersect(lines[side], lines[next], &(*located)[next]);
}

}  // namespace

Refinement refine_quad(ImageView<const Gray8> frame, int cells, QuadCandidate& quad, bool* retraced,
                       bool retrace) noexcept {
  if (retraced != nullptr) *retraced = false;
  std::array<Eigen::Vector2d, 4> refined;
  int kept = 0, kept_side = 0;
  double move = 0.0;
  Line lines[4];
  if (refine_pass(frame, cells, quad.corners, false, &refined, &kept, &move, lines, &kept_side) != Pass::kFitted) {
    return Refinement::kFailed;
  }
  if (move > 1.0) {
    // The traced corners may lie farther off than the search reaches: in a steep view the blur thins a border one
    // or two cells across near a corner and the contour cuts it off, and the edge points found along the rest of
    // the side put the corner where it is. Such a move of up to kRetraceMove times the plausible is kept when a
    // second coarse pass from there finds every side and moves no corner implausibly (one more pass, at most).
    if (!retrace || move > kRetraceMove || kept > 0) return Refinement::kFailed;
    const std::array<Eigen::Vector2d, 4> moved = refined;
    if (refine_pass(frame, cells, moved, false, &refined, &kept, &move) != Pass::kFitted || kept > 0 || move > 1.0) {
      return Refinement::kFailed;
    }
    if (retraced != nullptr) *retraced = true;
  }
  if (retrace && kept == 1) {
    // One side without enough edge points: in a steep view, a thin border blurred away near a corner the contour
    // cut off, its traced line a cell or two inside at that end. It is put through its ends found along its
    // neighbours' border columns, and kept when a coarse pass from there finds every side and moves no corner
    // implausibly; otherwise the side keeps its traced line.
    std::array<Eigen::Vector2d, 4> located = refined, checked;
    int kept_again = 0;
    double move_again = 0.0;
    if (locate_kept_side(frame, cells, quad.corners, lines, kept_side, &located) &&
        refine_pass(frame, cells, located, false, &checked, &kept_again, &move_again) == Pass::kFitted &&
        kept_again == 0 && move_again <= 1.0) {
      refined = checked;
      kept = 0;
      if (retraced != nullptr) *retraced = true;
    }
  }
  const bool partial = kept > 0;
  quad.corners = refined;
  const Pass fine = refine_pass(frame, cells, quad.corners, true, &refined, &kept, &move);
  if (fine == Pass::kDegenerate) return Refinement::kFailed;
  if (fine != Pass::kFitted || move > 1.0) return Refinement::kPartial;  // keep the first pass
  quad.corners = refined;
  return partial || kept > 0 ? Refinement::kPartial : Refinement::kRefined;
}

}  // namespace arkin::vision
