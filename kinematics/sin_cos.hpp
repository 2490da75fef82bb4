// sin and cos of one angle together, without libm: the joint transforms of FK, IK and the dynamics need both for every
// joint, and this costs about half the instructions of libm's sincos (about 90). Results do not depend on the C
// library (a compiler that fuses multiply-adds, as GCC does for aarch64, still changes the last bits). Within 1 ulp of
// glibc's sin and cos for |x| <= 1e5 rad (tested, also under qemu-aarch64); beyond that, and for a non-finite x, it
// falls back to std::sin / std::cos.
// arc_tangent(y, x), atan2 for the closed-form IK's angles, likewise without libm (about a third of its
// instructions): within 2 ulp of glibc's atan2 (measured over 4e6 samples; tested to 3); zeros, infinities and NaN take
// std::atan2.
// Both compute two angles at once (sin_cos_pair, arc_tangent_pair) in the two lanes of one vector (lanes.hpp): a pair
// costs what one angle does. Quadrants and octants are applied without branches: with random joint vectors each is a
// coin toss for the branch predictor. One angle alone is lane 0 of a pair, so one and two give the same bits.
#pragma once

#include <array>
#include <bit>
#include <cmath>

#include "kinematics/lanes.hpp"

namespace arkin::kinematics {

struct SinCos {
  double sin = 0.0;
  double cos = 1.0;
};

using SinCosPair = std::array<SinCos, 2>;
using AnglePair = std::array<double, 2>;

inline SinCos sin_cos(double x) noexcept;

inline SinCosPair sin_cos_pair(double x0, double x1) noexcept {
  if (!(std::abs(x0) <= 1e5 && std::abs(x1) <= 1e5)) return {sin_cos(x0), sin_cos(x1)};
  // Cody-Waite reduction r = x - k pi/2, |r| <= pi/4: pi/2 in three parts, the first two of 33
  // significant bits so that k times each is exact for |k| < 2^20.
  constexpr double kTwoOverPi = 0.6366197723675814;
  constexpr double kHalfPi1 = 1.5707963267341256;
  constexpr double kHalfPi2 = 6.077100506303966e-11;
  constexpr double kHalfPi3 = 2.0222662487959506e-21;
  // Adding 1.5 * 2^52 rounds to the nearest integer and leaves it in the low bits of the mantissa.
  constexpr double kRoundingShift = 6755399441055744.0;
  const Lanes x = {x0, x1};
  const Lanes shifted = x * kTwoOverPi + kRoundingShift;
  const LaneMask turns = std::bit_cast<LaneMask>(shifted);  // low two bits: the quadrant
  const Lanes k = shifted - kRoundingShift;
  const Lanes a = x - k * kHalfPi1;  // exact
  const Lanes b = k * kHalfPi2;      // exact
  const Lanes r = a - b;
  const Lanes r_tail = ((a - r) - b) - k * kHalfPi3;  // what r misses of the reduced angle
  const Lanes r2 = r * r;
  // Taylor series to r^17 and r^16: the first omitted terms are below 1e-19 on |r| <= pi/4. The tail
  // enters to first order, and cos keeps the rounding error of 1 - r^2/2.
  // Estrin's scheme: the terms pair up, so the chain of dependent multiply-adds is half as long as Horner's.
  const Lanes r4 = r2 * r2;
  const Lanes r8 = r4 * r4;
  const Lanes sin_poly = ((-1.6666666666666666e-01 + r2 * 8.333333333333333e-03) +
                          r4 * (-1.984126984126984e-04 + r2 * 2.7557319223985893e-06)) +
                         r8 * ((-2.505210838544172e-08 + r2 * 1.6059043836821613e-10) +
                               r4 * (-7.647163731819816e-13 + r2 * 2.8114572543455206e-15));
  const Lanes cos_poly = ((4.1666666666666664e-02 + r2 * -1.388888888888889e-03) +
                          r4 * (2.48015873015873e-05 + r2 * -2.755731922398589e-07)) +
                         r8 * ((2.08767569878681e-09 + r2 * -1.1470745597729725e-11) + r4 * 4.779477332387385e-14);
  const Lanes half_r2 = 0.5 * r2;
  const Lanes s = r + (r * r2 * sin_poly + r_tail * (1.0 - half_r2));
  const Lanes w = 1.0 - half_r2;
  const Lanes c = w + (((1.0 - w) - half_r2) + (r4 * cos_poly - r * r_tail));
  // Quadrant 0: (s, c), 1: (c, -s), 2: (-s, -c), 3: (-c, s).
  const LaneMask odd = -(turns & 1);
  const Lanes sines = flip_signs(choose(odd, c, s), turns << 62);
  const Lanes cosines = flip_signs(choose(odd, s, c), (turns + 1) << 62);
  return {SinCos{sines[0], cosines[0]}, SinCos{sines[1], cosines[1]}};
}

inline SinCos sin_cos(double x) noexcept {
  if (!(std::abs(x) <= 1e5)) return {std::sin(x), std::cos(x)};
  return sin_cos_pair(x, x)[0];
}

// sin and cos of x[0], ..., x[n - 1], two at a time.
inline void sin_cos_each(const double* x, int n, SinCos* out) noexcept {
  int k = 0;
  for (; k + 1 < n; k += 2) {
    const SinCosPair p = sin_cos_pair(x[k], x[k + 1]);
    // Element by element: copied whole, the pair was read back from the stack in one load while its halves were still
    // being stored there (a failed store forwarding).
    out[k].sin = p[0].sin, out[k].cos = p[0].cos;
    out[k + 1].sin = p[1].sin, out[k + 1].cos = p[1].cos;
  }
  if (k < n) out[k] = sin_cos(x[k]);
}

namespace detail {
// atan(k / 8), k = 0..8, in two parts (hi rounded to double, lo the rest).
inline constexpr double kAtanHi[9] = {0.0,
                                      0.12435499454676144,
                                      0.24497866312686414,
                                      0.35877067027057225,
                                      0.4636476090008061,
                                      0.5585993153435624,
                                      0.6435011087932844,
                                      0.7188299996216245,
                                      0.7853981633974483};
inline constexpr double kAtanLo[9] = {0.0,
                                      -3.1253241424539383e-18,
                                      1.0698755618734451e-17,
                                      -2.4623815582638635e-17,
                                      2.2698777452961687e-17,
                                      -5.4556305485916264e-18,
                                      1.5834785051444286e-17,
                                      -2.1478388444456983e-17,
                                      3.061616997868383e-17};
inline constexpr double kHalfPiHi = 1.5707963267948966, kHalfPiLo = 6.123233995736766e-17;
inline constexpr double kPiHi = 3.141592653589793, kPiLo = 1.2246467991473532e-16;

// atan(r) - r for |r| <= 1/16: seven terms of the odd series, exact to 2^-70.
inline Lanes atan_series(Lanes r) noexcept {
  const Lanes r2 = r * r;
  return r * r2 *
         (-0.3333333333333333 +
          r2 * (0.2 + r2 * (-0.14285714285714285 +
                            r2 * (0.1111111111111111 + r2 * (-0.09090909090909091 + r2 * 0.07692307692307693)))));
}

// Not zeros, infinities or NaN, nor ratios that would underflow (below 2^-1000): what the series below takes.
inline bool ordinary_ratio(double ay, double ax) noexcept {
  const bool steep = ay > ax;
  const double num = steep ? ax : ay, den = steep ? ay : ax;
  return num > 1e-300 * den && den < 1e300;
}
}  // namespace detail

inline AnglePair arc_tangent_pair(double y0, double x0, double y1, double x1) noexcept;

inline double arc_tangent(double y, double x) noexcept {
  if (!detail::ordinary_ratio(std::abs(y), std::abs(x))) return std::atan2(y, x);
  return arc_tangent_pair(y, x, y, x)[0];
}

// The first-octant angle t = min / max of |x|, |y| is split at the nearest k / 8: atan t = atan(k / 8) + atan r with
// r = (t - k/8) / (1 + t k/8), |r| <= 1/16, where seven terms of atan's odd series are exact to 2^-70.
inline AnglePair arc_tangent_pair(double y0, double x0, double y1, double x1) noexcept {
  using namespace detail;
  const Lanes x{x0, x1}, y{y0, y1};
  const Lanes ax = magnitudes(x), ay = magnitudes(y);
  const LaneMask steep = ay > ax;
  const Lanes num = choose(steep, ax, ay), den = choose(steep, ay, ax);
  // ordinary_ratio() of each lane, from the lanes' num and den.
  if (!(num[0] > 1e-300 * den[0] && den[0] < 1e300 && num[1] > 1e-300 * den[1] && den[1] < 1e300)) {
    return {arc_tangent(y0, x0), arc_tangent(y1, x1)};
  }
  const Lanes nearest = 8.0 * num / den + 0.5;
  const int k0 = static_cast<int>(nearest[0]), k1 = static_cast<int>(nearest[1]);
  const Lanes c = Lanes{0.125 * k0, 0.125 * k1};
  const Lanes r = (num - c * den) / (den + c * num);
  const Lanes hi{kAtanHi[k0], kAtanHi[k1]}, lo{kAtanLo[k0], kAtanLo[k1]};
  const Lanes first_octant = hi + (r + (atan_series(r) + lo));
  const Lanes right = choose(steep, (kHalfPiHi - first_octant) + kHalfPiLo, first_octant);
  const Lanes upper = choose(x < 0.0, (kPiHi - right) + kPiLo, right);
  const Lanes angles = flip_signs(upper, std::bit_cast<LaneMask>(y));  // y is not zero here
  return {angles[0], angles[1]};
}

}  // namespace arkin::kinematics
