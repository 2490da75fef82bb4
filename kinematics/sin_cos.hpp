// sin and cos of one angle together, without libm: the joint transforms of FK, IK and the dynamics need
// both for every joint, and this costs about half the instructions of libm's sincos (about 90). Results do
// not depend on the C library (a compiler that fuses multiply-adds, as GCC does for aarch64, still changes
// the last bits). Within 1 ulp of glibc's sin and cos for |x| <= 1e5 rad (tested, also under qemu-aarch64);
// beyond that, and for a non-finite x, it falls back to std::sin / std::cos.
#pragma once

#include <cmath>

namespace arkin::kinematics {

struct SinCos {
  double sin = 0.0;
  double cos = 1.0;
};

inline SinCos sin_cos(double x) noexcept {
  if (!(std::abs(x) <= 1e5)) return {std::sin(x), std::cos(x)};
  // Cody-Waite reduction r = x - k pi/2, |r| <= pi/4: pi/2 in three parts, the first two of 33
  // significant bits so that k times each is exact for |k| < 2^20.
  constexpr double kTwoOverPi = 0.6366197723675814;
  constexpr double kHalfPi1 = 1.5707963267341256;
  constexpr double kHalfPi2 = 6.077100506303966e-11;
  constexpr double kHalfPi3 = 2.0222662487959506e-21;
  // Nearest turn count by truncation (one instruction; std::floor is a longer sequence on the x86-64 baseline).
  const double scaled = x * kTwoOverPi;
  const auto turns = static_cast<long long>(scaled + (scaled >= 0.0 ? 0.5 : -0.5));
  const auto k = static_cast<double>(turns);
  const double a = x - k * kHalfPi1;  // exact
  const double b = k * kHalfPi2;      // exact
  const double r = a - b;
  const double r_tail = ((a - r) - b) - k * kHalfPi3;  // what r misses of the reduced angle
  const double r2 = r * r;
  // Taylor series to r^17 and r^16: the first omitted terms are below 1e-19 on |r| <= pi/4. The tail
  // enters to first order, and cos keeps the rounding error of 1 - r^2/2.
  // Estrin's scheme: the terms pair up, so the chain of dependent multiply-adds is half as long as Horner's.
  const double r4 = r2 * r2;
  const double r8 = r4 * r4;
  const double sin_poly = ((-1.6666666666666666e-01 + r2 * 8.333333333333333e-03) +
                           r4 * (-1.984126984126984e-04 + r2 * 2.7557319223985893e-06)) +
                          r8 * ((-2.505210838544172e-08 + r2 * 1.6059043836821613e-10) +
                                r4 * (-7.647163731819816e-13 + r2 * 2.8114572543455206e-15));
  const double cos_poly = ((4.1666666666666664e-02 + r2 * -1.388888888888889e-03) +
                           r4 * (2.48015873015873e-05 + r2 * -2.755731922398589e-07)) +
                          r8 * ((2.08767569878681e-09 + r2 * -1.1470745597729725e-11) + r4 * 4.779477332387385e-14);
  const double half_r2 = 0.5 * r2;
  const double s = r + (r * r2 * sin_poly + r_tail * (1.0 - half_r2));
  const double w = 1.0 - half_r2;
  const double c = w + (((1.0 - w) - half_r2) + (r4 * cos_poly - r * r_tail));
  switch (turns & 3) {
    case 0: return {s, c};
    case 1: return {c, -s};
    case 2: return {-s, -c};
    default: return {-c, s};
  }
}

}  // namespace arkin::kinematics
