// sin and cos of one angle together, without libm: the joint transforms of FK, IK and the dynamics need
// both for every joint, and this costs about half the instructions of libm's sincos (about 90), or a quarter
// for a pair of angles (sin_cos_pair). Results do
// not depend on the C library (a compiler that fuses multiply-adds, as GCC does for aarch64, still changes
// the last bits). Within 1 ulp of glibc's sin and cos for |x| <= 1e5 rad (tested, also under qemu-aarch64);
// beyond that, and for a non-finite x, it falls back to std::sin / std::cos.
// arc_tangent(y, x), atan2 for the closed-form IK's angles, likewise without libm (about a third of its
// instructions): within 2 ulp of glibc's atan2 (measured over 4e6 samples; tested to 3); zeros, infinities and NaN take
// std::atan2. arc_tangent_pair: two of them in one vector, the same bits.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace arkin::kinematics {

struct SinCos {
  double sin = 0.0;
  double cos = 1.0;
};

// Two angles at once, lane by lane in one 128-bit vector (SSE2 on x86-64, NEON on aarch64; GCC splits it into
// scalars where there is no such unit): the same instructions as one angle, so a pair costs what one does.
// The quadrant is applied without branches: with random joint vectors each angle's quadrant is a coin toss
// for the branch predictor. One code path for one angle and for two: the results are the same bits.
struct SinCosPair {
  SinCos first;
  SinCos second;
};

inline SinCos sin_cos(double x) noexcept;

inline SinCosPair sin_cos_pair(double x0, double x1) noexcept {
  if (!(std::abs(x0) <= 1e5 && std::abs(x1) <= 1e5)) return {sin_cos(x0), sin_cos(x1)};
  using Double2 = double __attribute__((vector_size(16)));
  using Int2 = std::int64_t __attribute__((vector_size(16)));
  // Cody-Waite reduction r = x - k pi/2, |r| <= pi/4: pi/2 in three parts, the first two of 33
  // significant bits so that k times each is exact for |k| < 2^20.
  constexpr double kTwoOverPi = 0.6366197723675814;
  constexpr double kHalfPi1 = 1.5707963267341256;
  constexpr double kHalfPi2 = 6.077100506303966e-11;
  constexpr double kHalfPi3 = 2.0222662487959506e-21;
  // Adding 1.5 * 2^52 rounds to the nearest integer and leaves it in the low bits of the mantissa.
  constexpr double kRoundingShift = 6755399441055744.0;
  const Double2 x = {x0, x1};
  const Double2 shifted = x * kTwoOverPi + kRoundingShift;
  const Int2 turns = std::bit_cast<Int2>(shifted);  // low two bits: the quadrant
  const Double2 k = shifted - kRoundingShift;
  const Double2 a = x - k * kHalfPi1;  // exact
  const Double2 b = k * kHalfPi2;      // exact
  const Double2 r = a - b;
  const Double2 r_tail = ((a - r) - b) - k * kHalfPi3;  // what r misses of the reduced angle
  const Double2 r2 = r * r;
  // Taylor series to r^17 and r^16: the first omitted terms are below 1e-19 on |r| <= pi/4. The tail
  // enters to first order, and cos keeps the rounding error of 1 - r^2/2.
  // Estrin's scheme: the terms pair up, so the chain of dependent multiply-adds is half as long as Horner's.
  const Double2 r4 = r2 * r2;
  const Double2 r8 = r4 * r4;
  const Double2 sin_poly = ((-1.6666666666666666e-01 + r2 * 8.333333333333333e-03) +
                            r4 * (-1.984126984126984e-04 + r2 * 2.7557319223985893e-06)) +
                           r8 * ((-2.505210838544172e-08 + r2 * 1.6059043836821613e-10) +
                                 r4 * (-7.647163731819816e-13 + r2 * 2.8114572543455206e-15));
  const Double2 cos_poly = ((4.1666666666666664e-02 + r2 * -1.388888888888889e-03) +
                            r4 * (2.48015873015873e-05 + r2 * -2.755731922398589e-07)) +
                           r8 * ((2.08767569878681e-09 + r2 * -1.1470745597729725e-11) + r4 * 4.779477332387385e-14);
  const Double2 half_r2 = 0.5 * r2;
  const Double2 s = r + (r * r2 * sin_poly + r_tail * (1.0 - half_r2));
  const Double2 w = 1.0 - half_r2;
  const Double2 c = w + (((1.0 - w) - half_r2) + (r4 * cos_poly - r * r_tail));
  // Quadrant 0: (s, c), 1: (c, -s), 2: (-s, -c), 3: (-c, s).
  const Int2 odd = -(turns & 1);
  const Int2 s_bits = std::bit_cast<Int2>(s), c_bits = std::bit_cast<Int2>(c);
  constexpr std::int64_t kSignBit = INT64_MIN;
  const auto sines = std::bit_cast<Double2>(((c_bits & odd) | (s_bits & ~odd)) ^ ((turns << 62) & kSignBit));
  const auto cosines = std::bit_cast<Double2>(((s_bits & odd) | (c_bits & ~odd)) ^ (((turns + 1) << 62) & kSignBit));
  return {{sines[0], cosines[0]}, {sines[1], cosines[1]}};
}

inline SinCos sin_cos(double x) noexcept {
  if (!(std::abs(x) <= 1e5)) return {std::sin(x), std::cos(x)};
  return sin_cos_pair(x, x).first;
}

// sin and cos of x[0], ..., x[n - 1], two at a time.
inline void sin_cos_each(const double* x, int n, SinCos* out) noexcept {
  int k = 0;
  for (; k + 1 < n; k += 2) {
    const SinCosPair p = sin_cos_pair(x[k], x[k + 1]);
    out[k] = p.first;
    out[k + 1] = p.second;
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
template <typename T>
inline T atan_series(T r) noexcept {
  const T r2 = r * r;
  return r * r2 *
         (-0.3333333333333333 +
          r2 * (0.2 + r2 * (-0.14285714285714285 +
                            r2 * (0.1111111111111111 + r2 * (-0.09090909090909091 + r2 * 0.07692307692307693)))));
}
}  // namespace detail

// The first-octant angle t = min / max of |x|, |y| is split at the nearest k / 8: atan t = atan(k / 8) + atan r with
// r = (t - k/8) / (1 + t k/8), |r| <= 1/16, where seven terms of atan's odd series are exact to 2^-70.
inline double arc_tangent(double y, double x) noexcept {
  using namespace detail;
  const double ax = std::abs(x), ay = std::abs(y);
  const bool steep = ay > ax;
  const double num = steep ? ax : ay, den = steep ? ay : ax;
  // Zeros, infinities, NaN; and ratios that would underflow (below 2^-1000).
  if (!(num > 1e-300 * den && den < 1e300)) return std::atan2(y, x);
  const int k = static_cast<int>(8.0 * num / den + 0.5);
  const double c = 0.125 * k;
  const double r = (num - c * den) / (den + c * num);
  double a = kAtanHi[k] + (r + (atan_series(r) + kAtanLo[k]));
  if (steep) a = (kHalfPiHi - a) + kHalfPiLo;
  if (x < 0.0) a = (kPiHi - a) + kPiLo;
  return y < 0.0 ? -a : a;
}

// arc_tangent(y0, x0) and arc_tangent(y1, x1) in the two lanes of one vector, as sin_cos_pair: the same bits as
// one at a time, for about the cost of one, and the octant chosen without branches.
struct AnglePair {
  double first;
  double second;
};
inline AnglePair arc_tangent_pair(double y0, double x0, double y1, double x1) noexcept {
  using namespace detail;
  using Double2 = double __attribute__((vector_size(16)));
  using Int2 = std::int64_t __attribute__((vector_size(16)));
  constexpr std::int64_t kSignBit = INT64_MIN;
  const Double2 x{x0, x1}, y{y0, y1};
  const Int2 x_bits = std::bit_cast<Int2>(x), y_bits = std::bit_cast<Int2>(y);
  const auto ax = std::bit_cast<Double2>(x_bits & ~kSignBit), ay = std::bit_cast<Double2>(y_bits & ~kSignBit);
  const Int2 steep = ay > ax;  // all ones where steep
  const auto ax_bits = std::bit_cast<Int2>(ax), ay_bits = std::bit_cast<Int2>(ay);
  const auto num = std::bit_cast<Double2>((ax_bits & steep) | (ay_bits & ~steep));
  const auto den = std::bit_cast<Double2>((ay_bits & steep) | (ax_bits & ~steep));
  if (!(num[0] > 1e-300 * den[0] && den[0] < 1e300 && num[1] > 1e-300 * den[1] && den[1] < 1e300)) {
    return {arc_tangent(y0, x0), arc_tangent(y1, x1)};
  }
  const Double2 nearest = 8.0 * num / den + 0.5;
  const int k0 = static_cast<int>(nearest[0]), k1 = static_cast<int>(nearest[1]);
  const Double2 c = Double2{0.125 * k0, 0.125 * k1};
  const Double2 r = (num - c * den) / (den + c * num);
  const Double2 hi{kAtanHi[k0], kAtanHi[k1]}, lo{kAtanLo[k0], kAtanLo[k1]};
  const Double2 first_octant = hi + (r + (atan_series(r) + lo));
  const Double2 mirrored = (kHalfPiHi - first_octant) + kHalfPiLo;
  const auto octant_bits = std::bit_cast<Int2>(first_octant), mirrored_bits = std::bit_cast<Int2>(mirrored);
  const auto right = std::bit_cast<Double2>((mirrored_bits & steep) | (octant_bits & ~steep));
  const Int2 left = x < 0.0;
  const auto right_bits = std::bit_cast<Int2>(right), turned_bits = std::bit_cast<Int2>((kPiHi - right) + kPiLo);
  const Int2 upper_bits = (turned_bits & left) | (right_bits & ~left);
  const auto angles = std::bit_cast<Double2>(upper_bits ^ (y_bits & kSignBit));  // y is not zero here
  return {angles[0], angles[1]};
}

}  // namespace arkin::kinematics
