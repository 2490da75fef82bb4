#include "vision/synthetic.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstddef>

namespace arkin::vision {
namespace {

// SplitMix64: tiny, fast, the same sequence everywhere.
struct Rng {
  std::uint64_t state;
  std::uint64_t next() noexcept {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform() noexcept { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  int integer(int lo, int hi) noexcept {  // inclusive
    return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
};

constexpr double kPi = 3.14159265358979323846;
constexpr int kInkBlack = 16;  // printed black / white before the contrast gain
constexpr int kInkWhite = 240;

// Quantiles of the standard normal at (i + 0.5) / 4096, by the Acklam rational approximation (|error| < 1.2e-9).
double normal_quantile(double p) noexcept {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01, -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  if (p < 0.02425) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  if (p > 1.0 - 0.02425) {
    return -normal_quantile(1.0 - p);
  }
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

struct NormalTable {
  float values[4096];
  NormalTable() noexcept {
    for (int i = 0; i < 4096; ++i) {
      values[i] = static_cast<float>(normal_quantile((i + 0.5) / 4096.0));
    }
  }
};
const NormalTable& normal_table() noexcept {
  static const NormalTable table;  // built on first use, no heap
  return table;
}

std::uint8_t clamp_u8(double v) noexcept {
  return static_cast<std::uint8_t>(v < 0.0 ? 0.0 : (v > 255.0 ? 255.0 : v + 0.5));
}

// ---- clutter -------------------------------------------------------------------------------------------------

void draw_texture(ImageView<Gray8> frame, Rng& rng) noexcept {
  // Two octaves of value noise: a 64 px lattice (broad shading) and a 16 px one (texture).
  constexpr int kCoarse = 64, kFine = 16;
  // Lattices for the largest frame in either orientation (render_synthetic checks the frame fits).
  constexpr int kSide = limits::kMaxFrameSide;
  std::uint8_t coarse[(kSide / kCoarse + 2) * (kSide / kCoarse + 2)];
  std::uint8_t fine[(kSide / kFine + 2) * (kSide / kFine + 2)];
  const int cw = frame.width() / kCoarse + 2, ch = frame.height() / kCoarse + 2;
  const int fw = frame.width() / kFine + 2, fh = frame.height() / kFine + 2;
  const int base = rng.integer(60, 200);
  for (int i = 0; i < cw * ch; ++i) coarse[i] = static_cast<std::uint8_t>(rng.integer(0, 80));
  for (int i = 0; i < fw * fh; ++i) fine[i] = static_cast<std::uint8_t>(rng.integer(0, 40));
  for (int y = 0; y < frame.height(); ++y) {
    const int cy = y / kCoarse, fy = y / kFine;
    const int wy_c = y % kCoarse, wy_f = y % kFine;
    Gray8* row = frame.row(y);
    for (int x = 0; x < frame.width(); ++x) {
      const int cx = x / kCoarse, fx = x / kFine;
      const int wx_c = x % kCoarse, wx_f = x % kFine;
      const std::uint8_t* c0 = coarse + static_cast<std::ptrdiff_t>(cy) * cw + cx;
      const std::uint8_t* f0 = fine + static_cast<std::ptrdiff_t>(fy) * fw + fx;
      const int vc = ((c0[0] * (kCoarse - wx_c) + c0[1] * wx_c) * (kCoarse - wy_c) +
                      (c0[cw] * (kCoarse - wx_c) + c0[cw + 1] * wx_c) * wy_c) /
                     (kCoarse * kCoarse);
      const int vf = ((f0[0] * (kFine - wx_f) + f0[1] * wx_f) * (kFine - wy_f) +
                      (f0[fw] * (kFine - wx_f) + f0[fw + 1] * wx_f) * wy_f) /
                     (kFine * kFine);
      row[x] = static_cast<Gray8>(std::clamp(base + vc - 40 + vf - 20, 0, 255));
    }
  }
}

// Fills the convex quad (any winding) with `value`, or a checker of 2 levels when `checker` > 0 (cell in px).
void fill_quad(ImageView<Gray8> frame, const Eigen::Vector2d (&q)[4], int value, int value2, int checker) noexcept {
  double x0 = q[0].x(), x1 = q[0].x(), y0 = q[0].y(), y1 = q[0].y();
  for (const auto& p : q) {
    x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x()), y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
  }
  const int ix0 = std::max(0, static_cast<int>(std::floor(x0))),
            ix1 = std::min(frame.width() - 1, static_cast<int>(std::ceil(x1)));
  const int iy0 = std::max(0, static_cast<int>(std::floor(y0))),
            iy1 = std::min(frame.height() - 1, static_cast<int>(std::ceil(y1)));
  double area = 0.0;
  for (int i = 0; i < 4; ++i) {
    const auto& a = q[i];
    const auto& b = q[(i + 1) % 4];
    area += a.x() * b.y() - b.x() * a.y();
  }
  const double sign = area >= 0.0 ? 1.0 : -1.0;
  for (int y = iy0; y <= iy1; ++y) {
    for (int x = ix0; x <= ix1; ++x) {
      bool inside = true;
      for (int i = 0; i < 4 && inside; ++i) {
        const auto& a = q[i];
        const auto& b = q[(i + 1) % 4];
        inside = sign * ((b.x() - a.x()) * (y - a.y()) - (b.y() - a.y()) * (x - a.x())) >= 0.0;
      }
      if (inside) {
        const bool alt = checker > 0 && (((x - ix0) / checker + (y - iy0) / checker) & 1) != 0;
        frame.at(x, y) = static_cast<Gray8>(alt ? value2 : value);
      }
    }
  }
}

void draw_clutter(ImageView<Gray8> frame, int count, Rng& rng) noexcept {
  const int w = frame.width(), h = frame.height();
  for (int s = 0; s < count; ++s) {
    const int kind = rng.integer(0, 4);
    const double cx = rng.uniform(-20.0, w + 20.0), cy = rng.uniform(-20.0, h + 20.0);
    const double size = rng.uniform(8.0, 120.0);
    const int value = rng.integer(0, 255), value2 = rng.integer(0, 255);
    if (kind == 0 || kind == 1 || kind == 4) {
      // Rectangle (kind 0 axis-aligned, 1 rotated + skewed quad, 4 rotated checker patch).
      const double a = kind == 0 ? 0.0 : rng.uniform(0.0, kPi);
      const double hw = size * 0.5, hh = size * rng.uniform(0.2, 0.8);
      const double ca = std::cos(a), sa = std::sin(a);
      Eigen::Vector2d q[4];
      const double sx[4] = {-hw, hw, hw, -hw}, sy[4] = {-hh, -hh, hh, hh};
      for (int i = 0; i < 4; ++i) {
        const double jitter = kind == 1 ? rng.uniform(-0.2, 0.2) * size : 0.0;
        q[i] = {cx + ca * sx[i] - sa * sy[i] + jitter, cy + sa * sx[i] + ca * sy[i] - jitter};
      }
      fill_quad(frame, q, value, value2, kind == 4 ? rng.integer(3, 12) : 0);
    } else if (kind == 2) {
      // Disc or ring.
      const double r = size * 0.5, r_in = rng.uniform() < 0.5 ? r * rng.uniform(0.3, 0.8) : 0.0;
      const int x0 = std::max(0, static_cast<int>(cx - r)), x1 = std::min(w - 1, static_cast<int>(cx + r));
      const int y0 = std::max(0, static_cast<int>(cy - r)), y1 = std::min(h - 1, static_cast<int>(cy + r));
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
          if (d2 <= r * r && d2 >= r_in * r_in) frame.at(x, y) = static_cast<Gray8>(value);
        }
      }
    } else {
      // Thick bar (a long thin quad): lines, cables, table edges.
      const double a = rng.uniform(0.0, kPi), len = size * 2.0, half = rng.uniform(0.5, 4.0);
      const double ca = std::cos(a), sa = std::sin(a);
      const Eigen::Vector2d q[4] = {{cx - ca * len - sa * half, cy - sa * len + ca * half},
                                    {cx + ca * len - sa * half, cy + sa * len + ca * half},
                                    {cx + ca * len + sa * half, cy + sa * len - ca * half},
                                    {cx - ca * len + sa * half, cy - sa * len - ca * half}};
      fill_quad(frame, q, value, value2, 0);
    }
  }
}

// ---- markers -------------------------------------------------------------------------------------------------

// An inclusive pixel box; empty when x1 < x0 or y1 < y0.
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  [[nodiscard]] bool empty() const noexcept { return x1 < x0 || y1 < y0; }
  [[nodiscard]] PixelBox grown(int r, int width, int height) const noexcept {
    return empty() ? *this
                   : PixelBox{std::max(0, x0 - r), std::max(0, y0 - r), std::min(width - 1, x1 + r),
                              std::min(height - 1, y1 + r)};
  }
  void add(const PixelBox& b) noexcept {
    if (b.empty()) return;
    *this = empty() ? b : PixelBox{std::min(x0, b.x0), std::min(y0, b.y0), std::max(x1, b.x1), std::max(y1, b.y1)};
  }
};

struct MarkerRaster {
  Eigen::Matrix3d plane_from_normalized;  // homogeneous normalized image point -> (X, Y, 1) on the marker plane
  double side_m = 0.0;
  int cells = 0;    // black square cells per side (n + 2)
  int squares = 1;  // print squares per cell (MarkerFamily::print_squares / cells): 1, or 8 for pattern markers
  int id = 0;
  std::uint64_t flipped = 0;
  double supersample_margin = 0.0;  // in print squares: closer than this to a square's edge -> edge coverage
};

// Grey level of the printed marker at marker-plane cell coordinates (cu right, cv down from the black square's
// top-left), or -1 outside the quiet zone.
int marker_ink(const MarkerFamily& family, const MarkerRaster& m, double cu, double cv) noexcept {
  const int n = m.cells;
  const int c = static_cast<int>(std::floor(cu)), r = static_cast<int>(std::floor(cv));
  if (c < -1 || r < -1 || c > n || r > n) return -1;
  if (c == -1 || r == -1 || c == n || r == n) return kInkWhite;
  int grey = family.printed_grey(m.id, static_cast<int>(std::floor(cv * m.squares)),
                                 static_cast<int>(std::floor(cu * m.squares)));
  if (m.flipped != 0 && c > 0 && r > 0 && c < n - 1 && r < n - 1) {  // payload cells of a coded marker
    const int nb = family.bits_per_side;
    if (((m.flipped >> (nb * nb - 1 - ((r - 1) * nb + (c - 1)))) & 1U) != 0U) grey = 255 - grey;
  }
  return kInkBlack + (grey * (kInkWhite - kInkBlack) + 127) / 255;
}

Eigen::Vector2d pixel_to_normalized(const CameraIntrinsics& cam, double px, double py) noexcept {
  if (cam.has_distortion()) return undistort_to_normalized(cam, Eigen::Vector2d(px, py), 8);
  return {(px - cam.cx) / cam.fx, (py - cam.cy) / cam.fy};
}

bool cell_coords(const MarkerRaster& m, const Eigen::Vector2d& xn, double* cu, double* cv) noexcept {
  const Eigen::Vector3d p = m.plane_from_normalized * Eigen::Vector3d(xn.x(), xn.y(), 1.0);
  if (std::abs(p.z()) < 1e-12) return false;
  const double cell = m.side_m / m.cells;
  *cu = (p.x() / p.z() + 0.5 * m.side_m) / cell;
  *cv = (0.5 * m.side_m - p.y() / p.z()) / cell;
  return true;
}

// Fraction of a pixel's square footprint on the side n.(p - centre) < s of a straight edge (n unit): the
// distribution of n.p over the square is the sum of two uniforms of widths |n.x| and |n.y|, a trapezoid.
double pixel_coverage(const Eigen::Vector2d& n, double s) noexcept {
  const double a = std::max(std::abs(n.x()), std::abs(n.y())), b = std::min(std::abs(n.x()), std::abs(n.y()));
  const double outer = 0.5 * (a + b), inner = 0.5 * (a - b);
  if (s <= -outer) return 0.0;
  if (s >= outer) return 1.0;
  if (s < -inner) return (s + outer) * (s + outer) / (2.0 * a * b);
  if (s > inner) return 1.0 - (outer - s) * (outer - s) / (2.0 * a * b);
  return 0.5 + s / a;
}

// The grey level of a pixel near the grid of print squares, from the exact area split of its footprint by the one
// edge of ink that crosses it (straight over a pixel), so the drawn edge is where the marker's edge is at every
// sub-pixel phase (a 4 x 4 supersample has four levels per axis and puts an edge parallel to a pixel axis up to
// 1/8 px off). -1 when a corner of ink is in the pixel or the squares are under two pixels: the caller
// supersamples. grad_u, grad_v: cells per pixel along x and y; `background` where the marker's quiet zone ends.
int edge_pixel_value(const MarkerFamily& family, const MarkerRaster& m, double cu, double cv, Eigen::Vector2d grad_u,
                     Eigen::Vector2d grad_v, int background) noexcept {
  grad_u *= m.squares;
  grad_v *= m.squares;
  const double len_u = grad_u.norm(), len_v = grad_v.norm();
  if (!(len_u > 1e-12 && len_v > 1e-12 && len_u < 0.5 && len_v < 0.5)) return -1;
  const double fu = cu * m.squares, fv = cv * m.squares;
  const double line_u = std::round(fu), line_v = std::round(fv);
  const Eigen::Vector2d n_u = grad_u / len_u, n_v = grad_v / len_v;
  const double s_u = (line_u - fu) / len_u, s_v = (line_v - fv) / len_v;  // pixels to each nearest line
  bool hits_u = std::abs(s_u) < 0.5 * (std::abs(n_u.x()) + std::abs(n_u.y()));
  bool hits_v = std::abs(s_v) < 0.5 * (std::abs(n_v.x()) + std::abs(n_v.y()));
  if (hits_u && hits_v) {  // two grid lines cross the pixel; a line with the same ink on both sides is no edge
    const double u0 = (line_u - 0.5) / m.squares, u1 = (line_u + 0.5) / m.squares;
    const double v0 = (line_v - 0.5) / m.squares, v1 = (line_v + 0.5) / m.squares;
    const int i00 = marker_ink(family, m, u0, v0), i10 = marker_ink(family, m, u1, v0);
    const int i01 = marker_ink(family, m, u0, v1), i11 = marker_ink(family, m, u1, v1);
    hits_u = i00 != i10 || i01 != i11;
    hits_v = i00 != i01 || i10 != i11;
    if (hits_u && hits_v) return -1;  // a corner of ink
  }
  auto ink_at = [&](double u, double v) {
    const int ink = marker_ink(family, m, u, v);
    return ink >= 0 ? ink : background;
  };
  if (!hits_u && !hits_v) return ink_at(cu, cv);
  // The inks half a square either side of the edge, weighted by the pixel's area on each side.
  const double line = hits_u ? line_u : line_v;
  const double before = (line - 0.5) / m.squares, after = (line + 0.5) / m.squares;
  const int ink_low = hits_u ? ink_at(before, cv) : ink_at(cu, before);
  const int ink_high = hits_u ? ink_at(after, cv) : ink_at(cu, after);
  const double low = hits_u ? pixel_coverage(n_u, s_u) : pixel_coverage(n_v, s_v);
  return static_cast<int>(std::lround(low * ink_low + (1.0 - low) * ink_high));
}

// Where a marker lands: its raster and the pixel box it draws in (empty when nothing is drawn).
struct MarkerFootprint {
  MarkerRaster raster;
  PixelBox box;
};

MarkerFootprint place_marker(const SyntheticScene& scene, const SyntheticMarker& marker, int width, int height,
                             MarkerTruth* truth) noexcept {
  const CameraIntrinsics& cam = scene.camera;
  MarkerFootprint footprint;
  MarkerRaster& m = footprint.raster;
  const MarkerFamily& family = *scene.family;
  m.side_m = marker.side_m;
  m.cells = family.cells_per_side();
  m.squares = family.print_squares() / m.cells;
  m.id = marker.id;
  m.flipped = marker.flipped_bits;
  Eigen::Matrix3d H;
  H.col(0) = marker.T_cam_marker.R.col(0);
  H.col(1) = marker.T_cam_marker.R.col(1);
  H.col(2) = marker.T_cam_marker.t;
  m.plane_from_normalized = H.inverse();

  // Ground truth: the black square's corners TL, TR, BR, BL (x right, y up in the marker frame).
  const double h = 0.5 * marker.side_m, q = h + marker.side_m / m.cells;  // q: quiet-zone half side
  const double sx[4] = {-1, 1, 1, -1}, sy[4] = {1, 1, -1, -1};
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  bool visible = true;
  truth->id = marker.id;
  truth->T_cam_marker = marker.T_cam_marker;
  truth->side_px = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d pc = marker.T_cam_marker * Eigen::Vector3d(sx[i] * h, sy[i] * h, 0.0);
    const Eigen::Vector3d pq = marker.T_cam_marker * Eigen::Vector3d(sx[i] * q, sy[i] * q, 0.0);
    if (pc.z() <= 1e-6 || pq.z() <= 1e-6) visible = false;
    truth->corners[i] = project(cam, pc);
    const Eigen::Vector2d pix_q = project(cam, pq);
    x0 = std::min(x0, pix_q.x()), x1 = std::max(x1, pix_q.x()), y0 = std::min(y0, pix_q.y()),
    y1 = std::max(y1, pix_q.y());
  }
  for (int i = 0; i < 4; ++i) truth->side_px += 0.25 * (truth->corners[(i + 1) % 4] - truth->corners[i]).norm();
  truth->in_frame = visible && x0 >= 0.0 && y0 >= 0.0 && x1 <= width - 1.0 && y1 <= height - 1.0;
  // Facing away or behind the camera: nothing drawn.
  if (!visible || marker.T_cam_marker.R.col(2).dot(marker.T_cam_marker.t) >= 0.0) {
    truth->in_frame = false;
    return footprint;
  }
  // Distortion bends straight edges outward; pad the box so the bent quiet zone is covered. A box wholly off the
  // frame stays empty (x0 > x1 or y0 > y1).
  const double pad = cam.has_distortion() ? 0.1 * (x1 - x0 + y1 - y0) + 2.0 : 2.0;
  const auto clamp_floor = [](double v, int hi) { return static_cast<int>(std::floor(std::clamp(v, -1.0, hi + 1.0))); };
  const auto clamp_ceil = [](double v, int hi) { return static_cast<int>(std::ceil(std::clamp(v, -1.0, hi + 1.0))); };
  footprint.box = {std::max(0, clamp_floor(x0 - pad, width)), std::max(0, clamp_floor(y0 - pad, height)),
                   std::min(width - 1, clamp_ceil(x1 + pad, width)),
                   std::min(height - 1, clamp_ceil(y1 + pad, height))};
  // Cells per pixel, worst case over the quiet-zone corners (perspective makes the far side denser).
  double cells_per_px = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d pq = marker.T_cam_marker * Eigen::Vector3d(sx[i] * q, sy[i] * q, 0.0);
    const Eigen::Vector2d p = project(cam, pq);
    double u0, v0, u1, v1, u2, v2;
    cell_coords(m, pixel_to_normalized(cam, p.x(), p.y()), &u0, &v0);
    cell_coords(m, pixel_to_normalized(cam, p.x() + 1.0, p.y()), &u1, &v1);
    cell_coords(m, pixel_to_normalized(cam, p.x(), p.y() + 1.0), &u2, &v2);
    cells_per_px =
        std::max(cells_per_px, std::abs(u1 - u0) + std::abs(u2 - u0) + std::abs(v1 - v0) + std::abs(v2 - v0));
  }
  m.supersample_margin = 0.75 * cells_per_px * m.squares + 1e-6;
  return footprint;
}

void draw_marker(const SyntheticScene& scene, const MarkerFootprint& footprint, ImageView<Gray8> frame) noexcept {
  const CameraIntrinsics& cam = scene.camera;
  const MarkerFamily& family = *scene.family;
  const MarkerRaster& m = footprint.raster;
  const int ix0 = footprint.box.x0, ix1 = footprint.box.x1, iy0 = footprint.box.y0, iy1 = footprint.box.y1;
  // Pixel -> homogeneous cell coordinates in one matrix when there is no distortion (stepped along each row).
  const double cell = m.side_m / m.cells;
  Eigen::Matrix3d to_cells;
  to_cells << 1.0 / cell, 0.0, 0.5 * m.side_m / cell, 0.0, -1.0 / cell, 0.5 * m.side_m / cell, 0.0, 0.0, 1.0;
  Eigen::Matrix3d K_inv;
  K_inv << 1.0 / cam.fx, 0.0, -cam.cx / cam.fx, 0.0, 1.0 / cam.fy, -cam.cy / cam.fy, 0.0, 0.0, 1.0;
  const Eigen::Matrix3d C = to_cells * m.plane_from_normalized * K_inv;
  const bool linear = !cam.has_distortion();
  const double margin = m.supersample_margin;
  const double cell_margin = margin / m.squares;  // margin is in print squares, the cull test below in cells
  for (int y = iy0; y <= iy1; ++y) {
    Eigen::Vector3d hc = C * Eigen::Vector3d(ix0, y, 1.0);
    const Eigen::Vector3d step = C.col(0);
    for (int x = ix0; x <= ix1; ++x, hc += step) {
      double cu, cv;
      if (linear) {
        if (std::abs(hc.z()) < 1e-12) continue;
        cu = hc.x() / hc.z();
        cv = hc.y() / hc.z();
      } else if (!cell_coords(m, pixel_to_normalized(cam, x, y), &cu, &cv)) {
        continue;
      }
      if (cu < -1.0 - cell_margin || cv < -1.0 - cell_margin || cu > m.cells + 1.0 + cell_margin ||
          cv > m.cells + 1.0 + cell_margin) {
        continue;
      }
      const double fu = cu * m.squares, fv = cv * m.squares;
      const double du = fu - std::floor(fu), dv = fv - std::floor(fv);
      const double edge = std::min(std::min(du, 1.0 - du), std::min(dv, 1.0 - dv));
      const int background = frame.at(x, y);
      if (edge > margin) {
        const int ink = marker_ink(family, m, cu, cv);
        if (ink >= 0) frame.at(x, y) = static_cast<Gray8>(ink);
        continue;
      }
      // Near one square edge: the exact area split of the pixel by that edge (edge_pixel_value).
      Eigen::Vector2d grad_u, grad_v;  // cells per pixel along x, y
      if (linear) {
        grad_u = {(C(0, 0) - cu * C(2, 0)) / hc.z(), (C(0, 1) - cu * C(2, 1)) / hc.z()};
        grad_v = {(C(1, 0) - cv * C(2, 0)) / hc.z(), (C(1, 1) - cv * C(2, 1)) / hc.z()};
      } else {
        double ux = cu, vx = cv, uy = cu, vy = cv;  // no gradient (supersample below) where a neighbour fails
        if (cell_coords(m, pixel_to_normalized(cam, x + 0.5, y), &ux, &vx) &&
            cell_coords(m, pixel_to_normalized(cam, x, y + 0.5), &uy, &vy)) {
          grad_u = {2.0 * (ux - cu), 2.0 * (uy - cu)};
          grad_v = {2.0 * (vx - cv), 2.0 * (vy - cv)};
        } else {
          grad_u = grad_v = Eigen::Vector2d::Zero();
        }
      }
      const int value = edge_pixel_value(family, m, cu, cv, grad_u, grad_v, background);
      if (value >= 0) {
        frame.at(x, y) = static_cast<Gray8>(value);
        continue;
      }
      // Near a corner of squares (or squares under two pixels): average 4 x 4 samples over the footprint.
      int sum = 0;
      for (int k = 0; k < 16; ++k) {
        const double px = x - 0.375 + 0.25 * (k & 3), py = y - 0.375 + 0.25 * (k >> 2);
        double su, sv;
        int ink = -1;
        bool ok;
        if (linear) {
          const Eigen::Vector3d hs = C * Eigen::Vector3d(px, py, 1.0);
          ok = std::abs(hs.z()) > 1e-12;
          su = ok ? hs.x() / hs.z() : 0.0;
          sv = ok ? hs.y() / hs.z() : 0.0;
        } else {
          ok = cell_coords(m, pixel_to_normalized(cam, px, py), &su, &sv);
        }
        if (ok) ink = marker_ink(family, m, su, sv);
        sum += ink >= 0 ? ink : background;
      }
      frame.at(x, y) = static_cast<Gray8>((sum + 8) / 16);
    }
  }
}

// ---- optics and sensor ---------------------------------------------------------------------------------------

void gaussian_blur(ImageView<Gray8> frame, std::uint16_t* scratch, double sigma) noexcept {
  const int radius = std::min(15, static_cast<int>(std::ceil(3.0 * sigma)));
  int weights[31] = {};
  double total = 0.0;
  double raw[31] = {};
  for (int k = -radius; k <= radius; ++k) {
    raw[k + radius] = std::exp(-0.5 * k * k / (sigma * sigma));
    total += raw[k + radius];
  }
  int sum = 0;
  for (int k = 0; k < 2 * radius + 1; ++k) {
    weights[k] = static_cast<int>(std::lround(raw[k] / total * 4096.0));
    sum += weights[k];
  }
  weights[radius] += 4096 - sum;  // exact unit gain
  const int w = frame.width(), h = frame.height();
  // Horizontal: u8 -> u16 (scaled by 16 to keep 4 fractional bits). Tap-major loops vectorise.
  std::int32_t acc[limits::kMaxFrameSide + 32];
  std::int32_t padded[limits::kMaxFrameSide + 32];
  for (int y = 0; y < h; ++y) {
    const Gray8* in = frame.row(y);
    for (int x = -radius; x < w + radius; ++x) padded[x + radius] = in[std::clamp(x, 0, w - 1)];
    std::fill(acc, acc + w, 0);
    for (int k = 0; k <= 2 * radius; ++k) {
      const int wk = weights[k];
      const std::int32_t* src = padded + k;
      for (int x = 0; x < w; ++x) acc[x] += wk * src[x];
    }
    std::uint16_t* out = scratch + static_cast<std::ptrdiff_t>(y) * w;
    for (int x = 0; x < w; ++x) out[x] = static_cast<std::uint16_t>((acc[x] + 128) >> 8);
  }
  // Vertical: u16 -> u8.
  for (int y = 0; y < h; ++y) {
    std::fill(acc, acc + w, 0);
    for (int k = -radius; k <= radius; ++k) {
      const int wk = weights[k + radius];
      const std::uint16_t* src = scratch + static_cast<std::ptrdiff_t>(std::clamp(y + k, 0, h - 1)) * w;
      for (int x = 0; x < w; ++x) acc[x] += wk * src[x];
    }
    Gray8* out = frame.row(y);
    for (int x = 0; x < w; ++x) out[x] = static_cast<Gray8>(std::min(255, (acc[x] + 32768) >> 16));
  }
}

void motion_blur(ImageView<Gray8> frame, std::uint8_t* copy, double length, double angle) noexcept {
  const int w = frame.width(), h = frame.height();
  for (int y = 0; y < h; ++y) std::copy(frame.row(y), frame.row(y) + w, copy + static_cast<std::ptrdiff_t>(y) * w);
  const int taps = std::max(2, static_cast<int>(std::lround(length)) + 1);
  int dx[64], dy[64];
  const int n = std::min(taps, 64);
  for (int k = 0; k < n; ++k) {
    const double s = (k / (n - 1.0) - 0.5) * length;
    dx[k] = static_cast<int>(std::lround(s * std::cos(angle)));
    dy[k] = static_cast<int>(std::lround(s * std::sin(angle)));
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int acc = 0;
      for (int k = 0; k < n; ++k) {
        acc += copy[static_cast<std::ptrdiff_t>(std::clamp(y + dy[k], 0, h - 1)) * w + std::clamp(x + dx[k], 0, w - 1)];
      }
      frame.at(x, y) = static_cast<Gray8>((acc + n / 2) / n);
    }
  }
}

// Defocus: the mean over a disc of radius r (each tap weighted by the share of its pixel inside the disc, from
// 4 x 4 sub-samples), borders clamped.
void defocus_blur(ImageView<Gray8> frame, std::uint8_t* copy, double radius) noexcept {
  const int w = frame.width(), h = frame.height();
  const int r = std::min(8, static_cast<int>(std::ceil(radius)));
  int weights[17][17] = {};
  int total = 0;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      int inside = 0;
      for (int sy = 0; sy < 4; ++sy) {
        for (int sx = 0; sx < 4; ++sx) {
          const double px = dx - 0.5 + (sx + 0.5) / 4.0, py = dy - 0.5 + (sy + 0.5) / 4.0;
          inside += px * px + py * py <= radius * radius ? 1 : 0;
        }
      }
      weights[dy + r][dx + r] = inside;
      total += inside;
    }
  }
  for (int y = 0; y < h; ++y) std::copy(frame.row(y), frame.row(y) + w, copy + static_cast<std::ptrdiff_t>(y) * w);
  for (int y = 0; y < h; ++y) {
    Gray8* out = frame.row(y);
    for (int x = 0; x < w; ++x) {
      int sum = 0;
      for (int dy = -r; dy <= r; ++dy) {
        const std::uint8_t* row = copy + static_cast<std::ptrdiff_t>(std::clamp(y + dy, 0, h - 1)) * w;
        for (int dx = -r; dx <= r; ++dx) sum += weights[dy + r][dx + r] * row[std::clamp(x + dx, 0, w - 1)];
      }
      out[x] = static_cast<Gray8>((sum + total / 2) / total);
    }
  }
}

// Vignetting (1 - v r^2 / r_max^2 about the centre) times a linear fall of the light toward `angle`. `area` is
// the part of a full_width x full_height frame at (x0, y0) to light.
void uneven_light(ImageView<Gray8> area, int x0, int y0, int full_width, int full_height, double vignetting,
                  double gradient, double angle) noexcept {
  const double cx = 0.5 * (full_width - 1), cy = 0.5 * (full_height - 1), r2max = cx * cx + cy * cy;
  const double ux = std::cos(angle), uy = std::sin(angle);
  const double reach = std::abs(ux) * cx + std::abs(uy) * cy;  // largest projection from the centre
  for (int y = 0; y < area.height(); ++y) {
    Gray8* row = area.row(y);
    for (int x = 0; x < area.width(); ++x) {
      const double dx = x0 + x - cx, dy = y0 + y - cy;
      const double t = reach > 0.0 ? 0.5 * (1.0 + (dx * ux + dy * uy) / reach) : 0.0;  // 0 .. 1 along the light
      const double g = (1.0 - vignetting * (dx * dx + dy * dy) / r2max) * (1.0 - gradient * t);
      row[x] = clamp_u8(row[x] * g);
    }
  }
}

// JPEG's lossy step: 8 x 8 blocks, DCT-II, quantised with the standard luminance table scaled for `quality`
// (libjpeg's scaling), inverse DCT. Blocks over the frame's edge replicate its last pixels.
void jpeg_blocks(ImageView<Gray8> frame, int quality) noexcept {
  static constexpr int kLuma[64] = {16, 11, 10, 16, 24,  40,  51,  61,  12, 12, 14, 19, 26,  58,  60,  55,
                                    14, 13, 16, 24, 40,  57,  69,  56,  14, 17, 22, 29, 51,  87,  80,  62,
                                    18, 22, 37, 56, 68,  109, 103, 77,  24, 35, 55, 64, 81,  104, 113, 92,
                                    49, 64, 78, 87, 103, 121, 120, 101, 72, 92, 95, 98, 112, 100, 103, 99};
  const int q = std::clamp(quality, 1, 100);
  const int scale = q < 50 ? 5000 / q : 200 - 2 * q;
  double quant[64];
  for (int i = 0; i < 64; ++i) quant[i] = std::clamp((kLuma[i] * scale + 50) / 100, 1, 255);
  double basis[8][8];  // basis[u][x] = C(u) / 2 cos((2x + 1) u pi / 16)
  for (int u = 0; u < 8; ++u) {
    for (int x = 0; x < 8; ++x) {
      basis[u][x] = (u == 0 ? std::sqrt(0.125) : 0.5) * std::cos((2 * x + 1) * u * kPi / 16.0);
    }
  }
  const int w = frame.width(), h = frame.height();
  for (int by = 0; by < h; by += 8) {
    for (int bx = 0; bx < w; bx += 8) {
      double block[8][8], tmp[8][8], coef[8][8];
      for (int y = 0; y < 8; ++y) {
        for (int x = 0; x < 8; ++x) block[y][x] = frame.at(std::min(bx + x, w - 1), std::min(by + y, h - 1)) - 128.0;
      }
      for (int y = 0; y < 8; ++y) {
        for (int u = 0; u < 8; ++u) {
          double s = 0.0;
          for (int x = 0; x < 8; ++x) s += basis[u][x] * block[y][x];
          tmp[y][u] = s;
        }
      }
      for (int v = 0; v < 8; ++v) {
        for (int u = 0; u < 8; ++u) {
          double s = 0.0;
          for (int y = 0; y < 8; ++y) s += basis[v][y] * tmp[y][u];
          const double qv = quant[v * 8 + u];
          coef[v][u] = std::round(s / qv) * qv;
        }
      }
      for (int v = 0; v < 8; ++v) {
        for (int x = 0; x < 8; ++x) {
          double s = 0.0;
          for (int u = 0; u < 8; ++u) s += basis[u][x] * coef[v][u];
          tmp[v][x] = s;
        }
      }
      for (int y = 0; y < 8 && by + y < h; ++y) {
        for (int x = 0; x < 8 && bx + x < w; ++x) {
          double s = 0.0;
          for (int v = 0; v < 8; ++v) s += basis[v][y] * tmp[v][x];
          frame.at(bx + x, by + y) = clamp_u8(s + 128.0);
        }
      }
    }
  }
}

void gain_and_noise(ImageView<Gray8> frame, double gain, double sigma, double dark_sigma, Rng& rng) noexcept {
  // No noise for a sigma that is not a positive number (NaN included): every branch below then agrees.
  sigma = std::isfinite(sigma) && sigma > 0.0 ? sigma : 0.0;
  dark_sigma = std::isfinite(dark_sigma) && dark_sigma > 0.0 ? dark_sigma : 0.0;
  const NormalTable& table = normal_table();
  std::uint8_t lut[256];
  for (int v = 0; v < 256; ++v) lut[v] = clamp_u8(128.0 + gain * (v - 128.0));
  const float s = static_cast<float>(sigma), dark = static_cast<float>(dark_sigma);
  float levels[256], scaled[4096];
  if (sigma > 0.0 && dark_sigma <= 0.0) {
    for (int v = 0; v < 256; ++v) levels[v] = static_cast<float>(lut[v]);
    for (int i = 0; i < 4096; ++i) scaled[i] = s * table.values[i];
  }
  for (int y = 0; y < frame.height(); ++y) {
    Gray8* row = frame.row(y);
    int x = 0;
    if (sigma <= 0.0 && dark_sigma <= 0.0) {
      for (; x < frame.width(); ++x) row[x] = lut[row[x]];
      continue;
    }
    if (dark_sigma <= 0.0) {
      // The same sums as below with the noise's products and the levels read from tables: no conversions, no
      // branches (clamping to [0, 255] before rounding gives the same values).
      while (x < frame.width()) {
        std::uint64_t bits = rng.next();
        for (int k = 0; k < 5 && x < frame.width(); ++k, ++x, bits >>= 12) {
          const float v = levels[row[x]] + scaled[bits & 4095U];
          row[x] = static_cast<Gray8>(static_cast<int>(std::min(std::max(v, 0.0f), 255.0f) + 0.5f));
        }
      }
      continue;
    }
    while (x < frame.width()) {
      std::uint64_t bits = rng.next();
      for (int k = 0; k < 5 && x < frame.width(); ++k, ++x, bits >>= 12) {
        const float level = static_cast<float>(lut[row[x]]);
        // Noise that grows in the dark: dark_sigma more at black, none more at white.
        const float here = dark > 0.0f ? s + dark * (1.0f - level / 255.0f) : s;
        const float v = level + here * table.values[bits & 4095U];
        // v >= 0 here, so truncating v + 0.5 rounds to nearest; lround is a call on the x86-64 baseline.
        row[x] = static_cast<Gray8>(
            v < 0.0f ? 0 : (v > 255.0f ? 255 : static_cast<int>(v + 0.5f)));  // NOLINT(bugprone-incorrect-roundings)
      }
    }
  }
}

// What changes from frame to frame: the markers and the occluder, placed before anything is drawn so that a
// fixed background's caller knows the box they cover.
struct Foreground {
  StaticVector<MarkerFootprint, limits::kMaxSyntheticMarkers> markers;
  bool occluder = false;
  Eigen::Vector2d occluder_quad[4];
  int occluder_grey = 0;
  PixelBox box;  // every pixel the markers and the occluder may write
};

void place_foreground(const SyntheticScene& scene, int width, int height, SyntheticTruth& out, Rng& rng,
                      Foreground* fg) noexcept {
  out.clear();
  for (const SyntheticMarker& marker : scene.markers) {
    MarkerTruth t;
    MarkerFootprint footprint;
    if (marker.id >= 0 && marker.id < scene.family->code_count) {
      footprint = place_marker(scene, marker, width, height, &t);
    }
    fg->box.add(footprint.box);
    (void)fg->markers.push_back(footprint);
    (void)out.push_back(t);
  }
  if (scene.occlusion > 0.0 && !out.empty() && out[0].in_frame) {
    // An occluding bar over one side of the first marker, covering `occlusion` of its square.
    MarkerTruth& t = out[0];
    const double f = std::min(0.5, scene.occlusion);
    const int side = rng.integer(0, 3);
    const Eigen::Vector2d a = t.corners[side], b = t.corners[(side + 1) % 4];
    const Eigen::Vector2d d = t.corners[(side + 3) % 4], c = t.corners[(side + 2) % 4];
    const Eigen::Vector2d q[4] = {a + (a - d) * 0.3, b + (b - c) * 0.3, b + (c - b) * f, a + (d - a) * f};
    PixelBox box{width, height, -1, -1};
    for (int i = 0; i < 4; ++i) {
      fg->occluder_quad[i] = q[i];
      box.x0 = std::min(box.x0, static_cast<int>(std::floor(std::max(q[i].x(), 0.0))));
      box.y0 = std::min(box.y0, static_cast<int>(std::floor(std::max(q[i].y(), 0.0))));
      box.x1 = std::max(box.x1, static_cast<int>(std::ceil(std::min(q[i].x(), width - 1.0))));
      box.y1 = std::max(box.y1, static_cast<int>(std::ceil(std::min(q[i].y(), height - 1.0))));
    }
    fg->occluder = true;
    fg->occluder_grey = rng.integer(60, 200);
    fg->box.add(box);
    t.occluded = true;
  }
}

void draw_foreground(const SyntheticScene& scene, const Foreground& fg, ImageView<Gray8> frame) noexcept {
  for (const MarkerFootprint& footprint : fg.markers) draw_marker(scene, footprint, frame);
  if (fg.occluder) fill_quad(frame, fg.occluder_quad, fg.occluder_grey, 0, 0);
}

// How far the optics reach: a pixel's value after them depends on the pixels within this many of it.
int optics_reach(const SyntheticScene& scene) noexcept {
  int reach = 0;
  if (scene.motion_blur_px > 0.5) {
    reach += static_cast<int>(std::ceil(0.5 * std::min(scene.motion_blur_px, 4096.0))) + 1;
  }
  if (scene.blur_sigma_px > 0.05) reach += std::min(15, static_cast<int>(std::ceil(3.0 * scene.blur_sigma_px)));
  if (scene.defocus_radius_px > 0.25) reach += std::min(8, static_cast<int>(std::ceil(scene.defocus_radius_px)));
  return reach;
}

// The optics (motion, Gaussian, defocus) over `area`, borders clamped to it.
void apply_optics(const SyntheticScene& scene, SyntheticWorkspace& workspace, ImageView<Gray8> area) noexcept {
  if (scene.motion_blur_px > 0.5) motion_blur(area, workspace.copy, scene.motion_blur_px, scene.motion_angle_rad);
  if (scene.blur_sigma_px > 0.05) gaussian_blur(area, workspace.scratch, scene.blur_sigma_px);
  if (scene.defocus_radius_px > 0.25) defocus_blur(area, workspace.copy, scene.defocus_radius_px);
}

// The light over the pixels of `frame` in `box` (frame coordinates; the light is pointwise).
void apply_light(const SyntheticScene& scene, ImageView<Gray8> frame, const PixelBox& box) noexcept {
  if (box.empty() || !(scene.vignetting > 0.0 || scene.light_gradient > 0.0)) return;
  uneven_light(frame.sub(box.x0, box.y0, box.x1 - box.x0 + 1, box.y1 - box.y0 + 1), box.x0, box.y0, scene.camera.width,
               scene.camera.height, std::clamp(scene.vignetting, 0.0, 1.0), std::clamp(scene.light_gradient, 0.0, 1.0),
               scene.light_angle_rad);
}

void apply_sensor(const SyntheticScene& scene, ImageView<Gray8> frame, Rng& rng) noexcept {
  gain_and_noise(frame, scene.contrast_gain, scene.noise_sigma, scene.dark_noise_sigma, rng);
  if (scene.jpeg_quality > 0) jpeg_blocks(frame, scene.jpeg_quality);
}

Status check_scene(const SyntheticScene& scene, int width, int height) noexcept {
  if (width <= 0 || height <= 0 || width != scene.camera.width || height != scene.camera.height) {
    return {StatusCode::kInvalidArgument, "render_synthetic: frame size differs from the scene camera"};
  }
  if (!arkin::limits::frame_fits(width, height)) {
    return {StatusCode::kInvalidArgument, "render_synthetic: frame larger than the 1920x1080 capacity (either way)"};
  }
  if (!scene.markers.empty() && scene.family == nullptr) {
    return {StatusCode::kInvalidArgument, "render_synthetic: markers without a family"};
  }
  return Status::ok();
}

Rng noise_rng(const SyntheticScene& scene) noexcept {
  return Rng{scene.seed * 0x2545F4914F6CDD1DULL + 17};
}
Rng clutter_rng(const SyntheticScene& scene) noexcept {
  return Rng{scene.clutter_seed * 0x2545F4914F6CDD1DULL + 17};
}

bool same_background(const SyntheticScene& scene, const SyntheticBackground& bg) noexcept {
  const SyntheticScene& b = bg.scene;
  return bg.ready && b.camera.width == scene.camera.width && b.camera.height == scene.camera.height &&
         b.clutter_seed == scene.clutter_seed && b.clutter_shapes == scene.clutter_shapes &&
         b.motion_blur_px == scene.motion_blur_px && b.motion_angle_rad == scene.motion_angle_rad &&
         b.blur_sigma_px == scene.blur_sigma_px && b.defocus_radius_px == scene.defocus_radius_px &&
         b.vignetting == scene.vignetting && b.light_gradient == scene.light_gradient &&
         b.light_angle_rad == scene.light_angle_rad;
}

}  // namespace

Status render_synthetic(const SyntheticScene& scene, SyntheticWorkspace& workspace, ImageView<Gray8> frame,
                        SyntheticTruth* truth) noexcept {
  if (frame.empty()) return {StatusCode::kInvalidArgument, "render_synthetic: empty frame"};
  if (const Status s = check_scene(scene, frame.width(), frame.height()); !s) return s;
  Rng rng = noise_rng(scene);
  Rng fixed = clutter_rng(scene);
  Rng& background = scene.clutter_seed != 0 ? fixed : rng;  // 0: the clutter is drawn from the noise's seed
  draw_texture(frame, background);
  draw_clutter(frame, std::clamp(scene.clutter_shapes, 0, static_cast<int>(limits::kMaxClutterShapes)), background);
  SyntheticTruth local;
  SyntheticTruth& out = truth != nullptr ? *truth : local;
  Foreground fg;
  place_foreground(scene, frame.width(), frame.height(), out, rng, &fg);
  draw_foreground(scene, fg, frame);
  apply_optics(scene, workspace, frame);
  apply_light(scene, frame, {0, 0, frame.width() - 1, frame.height() - 1});
  apply_sensor(scene, frame, rng);
  return Status::ok();
}

Status render_synthetic_background(const SyntheticScene& scene, SyntheticWorkspace& workspace,
                                   SyntheticBackground* background) noexcept {
  const int w = scene.camera.width, h = scene.camera.height;
  if (const Status s = check_scene(scene, w, h); !s) return s;
  if (scene.clutter_seed == 0) {
    return {StatusCode::kInvalidArgument, "render_synthetic_background: the scene has no clutter_seed"};
  }
  background->ready = false;
  background->scene = scene;
  background->scene.markers.clear();
  const ImageView<Gray8> raw(background->raw, w, h);
  const ImageView<Gray8> processed(background->processed, w, h);
  Rng rng = clutter_rng(scene);
  draw_texture(raw, rng);
  draw_clutter(raw, std::clamp(scene.clutter_shapes, 0, static_cast<int>(limits::kMaxClutterShapes)), rng);
  std::copy(background->raw, background->raw + static_cast<std::ptrdiff_t>(w) * h, background->processed);
  apply_optics(scene, workspace, processed);
  apply_light(scene, processed, {0, 0, w - 1, h - 1});
  background->ready = true;
  return Status::ok();
}

Status render_synthetic(const SyntheticScene& scene, SyntheticWorkspace& workspace,
                        const SyntheticBackground& background, ImageView<Gray8> frame, SyntheticTruth* truth) noexcept {
  if (frame.empty()) return {StatusCode::kInvalidArgument, "render_synthetic: empty frame"};
  if (const Status s = check_scene(scene, frame.width(), frame.height()); !s) return s;
  if (!same_background(scene, background)) {
    return {StatusCode::kInvalidArgument,
            "render_synthetic: the background was rendered for another camera, clutter or optics"};
  }
  const int w = frame.width(), h = frame.height();
  Rng rng = noise_rng(scene);
  SyntheticTruth local;
  SyntheticTruth& out = truth != nullptr ? *truth : local;
  Foreground fg;
  place_foreground(scene, w, h, out, rng, &fg);
  // Only the pixels within the optics' reach of the foreground differ from the processed background. They are
  // computed from the raw background around them (twice the reach: the optics clamp at the area's edges, so
  // the outer ring is wrong and only the inner box is kept), exactly as render_synthetic computes them.
  const int reach = optics_reach(scene);
  const PixelBox changed = fg.box.grown(reach, w, h);
  const PixelBox area = fg.box.grown(2 * reach, w, h);
  if (!changed.empty()) {
    for (int y = area.y0; y <= area.y1; ++y) {
      const std::uint8_t* src = background.raw + static_cast<std::ptrdiff_t>(y) * w;
      std::copy(src + area.x0, src + area.x1 + 1, frame.row(y) + area.x0);
    }
    draw_foreground(scene, fg, frame);
    const ImageView<Gray8> area_view = frame.sub(area.x0, area.y0, area.x1 - area.x0 + 1, area.y1 - area.y0 + 1);
    apply_optics(scene, workspace, area_view);
    apply_light(scene, frame, changed);
  }
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* src = background.processed + static_cast<std::ptrdiff_t>(y) * w;
    Gray8* row = frame.row(y);
    if (changed.empty() || y < changed.y0 || y > changed.y1) {
      std::copy(src, src + w, row);
    } else {
      std::copy(src, src + changed.x0, row);
      std::copy(src + changed.x1 + 1, src + w, row + changed.x1 + 1);
    }
  }
  apply_sensor(scene, frame, rng);
  return Status::ok();
}

Pose3 marker_pose_for_pixel(const CameraIntrinsics& camera, double u, double v, double side_px, double side_m,
                            double roll, double tilt, double tilt_axis) noexcept {
  const double z = camera.fx * side_m / side_px;
  const Eigen::Vector3d t(z * (u - camera.cx) / camera.fx, z * (v - camera.cy) / camera.fy, z);
  // Upright and facing the camera: marker x = camera x, marker y = camera -y, marker z = camera -z.
  Eigen::Matrix3d facing;
  facing << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Eigen::Matrix3d R_roll = Eigen::AngleAxisd(-roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d R_tilt =
      Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(tilt_axis), std::sin(tilt_axis), 0.0)).toRotationMatrix();
  return {R_tilt * facing * R_roll, t};
}

void make_scene(SceneSet set, const MarkerFamily& family, std::uint64_t seed, SyntheticScene* scene) noexcept {
  Rng rng{seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(set) * 7919 + 1};
  *scene = SyntheticScene{};
  scene->family = &family;
  scene->seed = rng.next();
  const bool hard = set == SceneSet::kHard;
  if (set == SceneSet::kEmpty) {
    scene->clutter_shapes = 80;
    scene->contrast_gain = rng.uniform(0.4, 1.0);
    scene->blur_sigma_px = rng.uniform(0.0, 1.5);
    scene->noise_sigma = rng.uniform(0.0, 8.0);
    return;
  }
  scene->clutter_shapes = 40;
  scene->contrast_gain = hard ? rng.uniform(0.25, 0.55) : 1.0;
  scene->blur_sigma_px = hard ? rng.uniform(0.8, 2.0) : 0.5;
  scene->noise_sigma = hard ? 8.0 : 2.0;
  const int count = rng.integer(1, 4);
  double placed[4][3];  // u, v, radius
  int n_placed = 0;
  for (int attempt = 0; attempt < 64 && n_placed < count; ++attempt) {
    const double side_px = hard ? rng.uniform(18.0, 58.0) : rng.uniform(50.0, 200.0);
    const double radius = side_px * 0.5 * 1.25 * 1.5;  // quiet zone + tilt/rotation slack
    const double u = rng.uniform(radius + 4.0, scene->camera.width - radius - 4.0);
    const double v = rng.uniform(radius + 4.0, scene->camera.height - radius - 4.0);
    if (u <= radius || v <= radius) continue;
    bool overlap = false;
    for (int i = 0; i < n_placed; ++i) {
      const double du = u - placed[i][0], dv = v - placed[i][1];
      overlap = overlap || std::sqrt(du * du + dv * dv) < radius + placed[i][2];
    }
    if (overlap) continue;
    placed[n_placed][0] = u, placed[n_placed][1] = v, placed[n_placed][2] = radius;
    ++n_placed;
    SyntheticMarker marker;
    marker.id = rng.integer(0, family.code_count - 1);
    marker.side_m = 0.05;
    // Drawn one by one: the order of function arguments is unspecified (GCC takes them right to left on
    // x86-64 and left to right on aarch64), and the scenes must be the same on every platform. This is the
    // order x86-64 builds have always used.
    const double tilt_axis = rng.uniform(0.0, 2.0 * kPi);
    const double tilt = rng.uniform(0.0, 40.0 * kPi / 180.0);
    const double roll = rng.uniform(0.0, 2.0 * kPi);
    marker.T_cam_marker = marker_pose_for_pixel(scene->camera, u, v, side_px, marker.side_m, roll, tilt, tilt_axis);
    (void)scene->markers.push_back(marker);
  }
}

}  // namespace arkin::vision
