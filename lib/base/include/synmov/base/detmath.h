// synmov base: exp, log, pow, sin, cos, tan, atan2, asin, acos and hypot written out in plain
// double arithmetic (IEEE add, multiply, divide, sqrt only; no FMA: -ffp-contract=off), so every
// output computed with them is the same bits on every CPU and libc. glibc picks FMA or non-FMA
// code paths for these functions at run time by CPU, and the two may round differently in the
// last bit; other libcs differ more. Accuracy: a few ulp (tests/lib/detmath_test.cpp measures it
// against libm), far below anything an output can tell apart. sqrt, floor, ceil, fmod, fabs,
// remainder are correctly rounded in IEEE 754 and need no replacement.
#pragma once

#include <algorithm>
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

/// Natural logarithm: log(NaN or x < 0) = NaN, log(+-0) = -inf, log(inf) = inf; subnormals
/// exact. x = 2^k m with m in [sqrt(1/2), sqrt(2)), f = m - 1 (exact), s = f / (2 + f), then
/// log(1 + f) = f - f^2/2 + s (f^2/2 + R) with R = 2 s^2/3 + 2 s^4/5 + ... to s^22 (|s| < 0.172:
/// truncation < 1e-18 relative), and k ln 2 in two parts. Error < 2 ulp.
inline double log(double x) {
  if (std::isnan(x) || x < 0) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0) return -std::numeric_limits<double>::infinity();
  if (x == std::numeric_limits<double>::infinity()) return x;
  int k = 0;
  if (x < std::numeric_limits<double>::min()) {  // subnormal: scale by 2^54 exactly
    x *= 0x1p54;
    k = -54;
  }
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  k += int(bits >> 52) - 1023;
  double m = std::bit_cast<double>((bits & 0x000fffffffffffffull) | 0x3ff0000000000000ull);
  if (m > 1.4142135623730951) {  // m / 2 and k + 1: exact
    m *= 0.5;
    ++k;
  }
  constexpr double kLn2Hi = 6.93147180369123816490e-01;  // 32 significant bits: k * hi exact
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  const double f = m - 1.0;  // exact (Sterbenz)
  const double s = f / (2.0 + f), z = s * s, hfsq = 0.5 * f * f;
  double r = 2.0 / 23.0;
  for (int j = 21; j >= 3; j -= 2) r = r * z + 2.0 / j;
  r *= z;
  const double dk = double(k);
  return dk * kLn2Hi - ((hfsq - (s * (hfsq + r) + dk * kLn2Lo)) - f);
}

/// x^y with the IEEE special cases (pow(x, 0) = 1, pow(1, y) = 1, NaN in gives NaN out; x < 0
/// only for integer y, else NaN; pow(+-0, y) = +0 or +inf, the sign of zero not kept). Computed
/// as exp(y log x): the roundings of log x and y log x make the relative error up to
/// (4 + 2 |y ln x|) ulp: 16 ulp at most on the sRGB curves (|y ln x| < 6), about 1e-13 for
/// decay factors near 1e-100.
inline double pow(double x, double y) {
  if (y == 0 || x == 1) return 1.0;
  if (std::isnan(x) || std::isnan(y)) return std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double sign = 1.0;
  if (x < 0) {
    if (round_nearest(y) != y && std::abs(y) < 0x1p52)
      return std::numeric_limits<double>::quiet_NaN();
    // An odd integer y keeps the sign (|y| >= 2^53 is even).
    if (std::abs(y) < 0x1p53 && std::fmod(y, 2.0) != 0) sign = -1.0;
    x = -x;
  }
  if (x == 0) return y > 0 ? sign * 0.0 : sign * kInf;
  if (x == kInf) return y > 0 ? sign * kInf : sign * 0.0;
  return sign * exp(y * log(x));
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

/// Above this |x| (radians) sincos first reduces x by fmod(x, 2 pi) (exact, so the same bits
/// everywhere): the quadrant count k stays far below 2^51, where its conversion to an integer
/// would be undefined. Results there are defined but not accurate (2 pi is rounded).
inline constexpr double kSinCosDirectRange = 1e6;

/// sin and cos of x; three-part Cody-Waite reduction by pi/2 (accurate for |x| < 1e6, which
/// covers every angle the crowd forms: headings and fan offsets in a few turns).
inline void sincos(double x, double& s, double& c) {
  if (!std::isfinite(x)) {
    s = c = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  if (std::abs(x) > kSinCosDirectRange) x = std::fmod(x, 6.283185307179586);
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

/// tan x = sin x / cos x (same range as sincos); error < 3 ulp.
inline double tan(double x) {
  double s, c;
  sincos(x, s, c);
  return s / c;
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

/// asin x in [-pi/2, pi/2] as atan2(x, sqrt((1 - x)(1 + x))) (1 - x exact near 1, so no loss
/// at the ends); NaN for |x| > 1.
inline double asin(double x) {
  if (!(std::abs(x) <= 1)) return std::numeric_limits<double>::quiet_NaN();
  return atan2(x, std::sqrt((1.0 - x) * (1.0 + x)));
}

/// acos x in [0, pi] as atan2(sqrt((1 - x)(1 + x)), x); NaN for |x| > 1.
inline double acos(double x) {
  if (!(std::abs(x) <= 1)) return std::numeric_limits<double>::quiet_NaN();
  return atan2(std::sqrt((1.0 - x) * (1.0 + x)), x);
}

/// sqrt(x^2 + y^2) without overflow or underflow on the way (exact power-of-two scaling of the
/// far ranges); inf if either is infinite, else NaN if either is NaN. Error < 1.5 ulp.
inline double hypot(double x, double y) {
  x = std::abs(x), y = std::abs(y);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (x == kInf || y == kInf) return kInf;
  if (std::isnan(x) || std::isnan(y)) return std::numeric_limits<double>::quiet_NaN();
  const double big = std::max(x, y);
  double scale = 1.0;
  if (big > 0x1p500) {
    scale = 0x1p600;
    x *= 0x1p-600, y *= 0x1p-600;
  } else if (big < 0x1p-500) {
    scale = 0x1p-600;
    x *= 0x1p600, y *= 0x1p600;
  }
  return scale * std::sqrt(x * x + y * y);
}

}  // namespace synmov::det
