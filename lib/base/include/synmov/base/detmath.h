// synmov base: exp, sin, cos and atan2 written out in plain double arithmetic (IEEE add, multiply,
// divide only; no FMA: -ffp-contract=off), so every output computed with them is the same bits on
// every x86-64 CPU. glibc picks FMA or non-FMA code paths for these functions at run time by CPU,
// and the two may round differently in the last bit. Accuracy: a few ulp, far below what the
// dynamics can tell apart.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace synmov::det {

/// The integer nearest to y (ties to even), for |y| < 2^51: adding and removing 1.5 * 2^52
/// rounds in the FPU's default mode with plain arithmetic (no libm call: floor is a call on
/// baseline x86-64).
inline double round_nearest(double y) {
  constexpr double kShift = 0x1.8p52;
  return (y + kShift) - kShift;
}

/// e^x. Cody-Waite reduction x = k ln2 + r, |r| <= ln2 / 2, then a degree-13 Taylor polynomial
/// (truncation error < 2e-17 relative) and an exact scaling by 2^k.
inline double exp(double x) {
  if (std::isnan(x)) return x;
  if (x > 709.0) return std::numeric_limits<double>::infinity();
  if (x < -745.0) return 0.0;
  constexpr double kInvLn2 = 1.4426950408889634;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;  // 32 significant bits: k * hi exact
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  const double k = round_nearest(x * kInvLn2);
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  double p = 1.0 / 6227020800.0;  // 1/13!
  constexpr double inv_fact[] = {1.0 / 479001600.0,
                                 1.0 / 39916800.0,
                                 1.0 / 3628800.0,
                                 1.0 / 362880.0,
                                 1.0 / 40320.0,
                                 1.0 / 5040.0,
                                 1.0 / 720.0,
                                 1.0 / 120.0,
                                 1.0 / 24.0,
                                 1.0 / 6.0,
                                 0.5,
                                 1.0,
                                 1.0};
  for (double c : inv_fact) p = p * r + c;
  // Exact scaling by 2^k: one or two multiplications by powers of two built from their bits
  // (two when 2^k alone would be subnormal or overflow).
  auto pow2 = [](int e) { return std::bit_cast<double>(std::uint64_t(e + 1023) << 52); };
  const int ki = int(k);
  if (ki > 1023) return p * pow2(1023) * pow2(ki - 1023);
  if (ki < -1022) return p * pow2(-1022) * pow2(ki + 1022);
  return p * pow2(ki);
}

namespace detail {
// sin and cos on [-pi/4, pi/4]: Taylor polynomials to r^17 / r^18 (error < 1e-17).
inline double sin_kernel(double r) {
  const double r2 = r * r;
  double p = 1.0 / 355687428096000.0;  // 1/17!
  p = p * r2 + (-1.0 / 1307674368000.0);
  p = p * r2 + (1.0 / 6227020800.0);
  p = p * r2 + (-1.0 / 39916800.0);
  p = p * r2 + (1.0 / 362880.0);
  p = p * r2 + (-1.0 / 5040.0);
  p = p * r2 + (1.0 / 120.0);
  p = p * r2 + (-1.0 / 6.0);
  return r + r * r2 * p;
}
inline double cos_kernel(double r) {
  const double r2 = r * r;
  double p = 1.0 / 6402373705728000.0;  // 1/18!
  p = p * r2 + (-1.0 / 20922789888000.0);
  p = p * r2 + (1.0 / 87178291200.0);
  p = p * r2 + (-1.0 / 479001600.0);
  p = p * r2 + (1.0 / 3628800.0);
  p = p * r2 + (-1.0 / 40320.0);
  p = p * r2 + (1.0 / 720.0);
  p = p * r2 + (-1.0 / 24.0);
  p = p * r2 + 0.5;
  return 1.0 - r2 * p;
}
}  // namespace detail

/// sin and cos of x; three-part Cody-Waite reduction by pi/2 (accurate for |x| < 1e6, which
/// covers every angle the crowd forms: headings and fan offsets in a few turns).
inline void sincos(double x, double& s, double& c) {
  if (!std::isfinite(x)) {
    s = c = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kPio2_1 = 1.57079632673412561417e+00;  // first 33 bits of pi/2
  constexpr double kPio2_2 = 6.07710050650619224932e-11;  // next 33 bits
  constexpr double kPio2_3 = 2.02226624879595063154e-21;  // the rest
  const double k = round_nearest(x * kTwoOverPi);
  const double r = ((x - k * kPio2_1) - k * kPio2_2) - k * kPio2_3;
  const double sr = detail::sin_kernel(r), cr = detail::cos_kernel(r);
  const long long q = ((static_cast<long long>(k) % 4) + 4) % 4;  // k is an integer, |k| < 2^51
  switch (q) {
    case 0:
      s = sr, c = cr;
      break;
    case 1:
      s = cr, c = -sr;
      break;
    case 2:
      s = -sr, c = -cr;
      break;
    default:
      s = -cr, c = sr;
      break;
  }
}
inline double sin(double x) {
  double s, c;
  sincos(x, s, c);
  return s;
}
inline double cos(double x) {
  double s, c;
  sincos(x, s, c);
  return c;
}

/// atan2(y, x) in (-pi, pi]; atan2(0, 0) = 0. atan of t in [0, 1] through atan(t) = pi/4 +
/// atan((t - 1) / (t + 1)) above tan(pi/8), then the Taylor series (|u| <= 0.4143: 24 terms).
inline double atan2(double y, double x) {
  if (std::isnan(x) || std::isnan(y)) return std::numeric_limits<double>::quiet_NaN();
  constexpr double kPi = 3.14159265358979323846, kPio2 = 1.57079632679489661923,
                   kPio4 = 0.78539816339744830962, kTanPi8 = 0.41421356237309504880;
  const double ax = std::abs(x), ay = std::abs(y);
  if (ax == 0 && ay == 0) return 0.0;
  const bool swap = ay > ax;
  double t = swap ? ax / ay : ay / ax;  // in [0, 1]
  double base = 0;
  if (t > kTanPi8) {
    t = (t - 1.0) / (t + 1.0);
    base = kPio4;
  }
  const double t2 = t * t;
  double p = 0;
  for (int k = 47; k >= 3; k -= 2) p = p * t2 + ((k / 2) % 2 ? -1.0 : 1.0) / k;
  double a = base + (t + t * t2 * p);
  if (swap) a = kPio2 - a;
  if (x < 0) a = kPi - a;
  return y < 0 ? -a : a;
}

}  // namespace synmov::det
