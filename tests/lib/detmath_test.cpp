// synmov::det (synmov/base/detmath.h): accuracy against libm over dense sweeps and edge cases,
// IEEE special values, and pinned bits of a few results, so that any change to the functions
// (which moves outputs) is noticed here first.
#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "synmov/base.h"

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDenormMin = std::numeric_limits<double>::denorm_min();

// Distance in ulp between a and b (both finite, same sign or zero).
double ulp_diff(double a, double b) {
  if (a == b) return 0;
  const double ulp = std::nextafter(std::abs(b), kInf) - std::abs(b);
  return std::abs(a - b) / ulp;
}

// Largest ulp error of f against g over n points x = lo + (hi - lo) i / n (i = 0..n).
template <class F, class G>
double max_ulp(F f, G g, double lo, double hi, int n) {
  double worst = 0;
  for (int i = 0; i <= n; ++i) {
    const double x = lo + (hi - lo) * double(i) / n;
    worst = std::max(worst, ulp_diff(f(x), g(x)));
  }
  return worst;
}

std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

}  // namespace

TEST_SUITE("lib") {
  TEST_CASE("det::log is within 2 ulp of libm from denormals to huge and handles IEEE cases") {
    namespace det = synmov::det;
    auto f = [](double x) { return det::log(x); };
    auto g = [](double x) { return std::log(x); };
    CHECK(max_ulp(f, g, 0.5, 2.0, 200000) <= 2);
    CHECK(max_ulp(f, g, 1e-6, 1.0, 100000) <= 2);
    CHECK(max_ulp(f, g, 1.0, 1e6, 100000) <= 2);
    double worst = 0;
    for (double x = kDenormMin; x < 1e300; x = std::max(x * 1.37, std::nextafter(x, kInf)))
      worst = std::max(worst, ulp_diff(f(x), g(x)));
    CHECK(worst <= 2);
    // Absolute error near 1, where log is tiny.
    for (double x = 1 - 1e-6; x < 1 + 1e-6; x += 1.1e-9) REQUIRE(std::abs(f(x) - g(x)) <= 1e-22);
    CHECK(det::log(1.0) == 0.0);
    CHECK(det::log(0.0) == -kInf);
    CHECK(det::log(-0.0) == -kInf);
    CHECK(det::log(kInf) == kInf);
    CHECK(std::isnan(det::log(-1.0)));
    CHECK(std::isnan(det::log(-kInf)));
    CHECK(std::isnan(det::log(kNaN)));
    CHECK(ulp_diff(det::log(std::numeric_limits<double>::max()),
                   std::log(1.7976931348623157e308)) <= 1);
  }

  TEST_CASE("det::pow is within a few ulp of libm where callers use it, with IEEE cases") {
    namespace det = synmov::det;
    // The documented bound: (4 + 2 |y ln x|) ulp.
    double worst = 0;  // error beyond the bound's 2 |y ln x| part
    for (double x = 1e-6; x <= 1e3; x *= 1.01)
      for (double y : {1.0 / 2.4, 2.4, 0.5, 2.0, 3.0, 0.45, 7.0, -1.5, 40.0})
        worst = std::max(worst,
                         ulp_diff(det::pow(x, y), std::pow(x, y)) - 2 * std::abs(y * std::log(x)));
    CHECK(worst <= 4);
    // sRGB's curves (|y ln x| < 6).
    worst = 0;
    for (double x = 0.0031308; x <= 1.0; x += 1e-5)
      worst = std::max({worst, ulp_diff(det::pow(x, 1.0 / 2.4), std::pow(x, 1.0 / 2.4)),
                        ulp_diff(det::pow(x, 2.4), std::pow(x, 2.4))});
    CHECK(worst <= 16);
    CHECK(det::pow(2.0, 0.0) == 1.0);
    CHECK(det::pow(kNaN, 0.0) == 1.0);
    CHECK(det::pow(1.0, kNaN) == 1.0);
    CHECK(std::isnan(det::pow(kNaN, 2.0)));
    CHECK(std::isnan(det::pow(2.0, kNaN)));
    CHECK(std::isnan(det::pow(-2.0, 0.5)));
    CHECK(det::pow(-2.0, 3.0) == doctest::Approx(-8.0).epsilon(1e-15));
    CHECK(det::pow(-2.0, 2.0) == doctest::Approx(4.0).epsilon(1e-15));
    CHECK(det::pow(0.0, 2.0) == 0.0);
    CHECK(det::pow(0.0, -2.0) == kInf);
    CHECK(det::pow(kInf, 2.0) == kInf);
    CHECK(det::pow(kInf, -2.0) == 0.0);
    CHECK(det::pow(10.0, 400.0) == kInf);
    CHECK(det::pow(10.0, -400.0) == 0.0);
  }

  TEST_CASE("det::exp, sin, cos, tan, atan2, asin, acos, hypot are within a few ulp of libm") {
    namespace det = synmov::det;
    CHECK(max_ulp([](double x) { return det::exp(x); }, [](double x) { return std::exp(x); }, -700,
                  700, 200000) <= 2);
    CHECK(max_ulp([](double x) { return det::exp(x); }, [](double x) { return std::exp(x); }, -1, 1,
                  200000) <= 2);
    // sin and cos: absolute error (the result passes through 0).
    for (double x = -100; x <= 100; x += 0.000731) {
      REQUIRE(std::abs(det::sin(x) - std::sin(x)) <= 4e-16);
      REQUIRE(std::abs(det::cos(x) - std::cos(x)) <= 4e-16);
    }
    CHECK(max_ulp([](double x) { return det::tan(x); }, [](double x) { return std::tan(x); }, -1.5,
                  1.5, 100000) <= 4);
    CHECK(max_ulp([](double x) { return det::asin(x); }, [](double x) { return std::asin(x); }, -1,
                  1, 100000) <= 4);
    CHECK(max_ulp([](double x) { return det::acos(x); }, [](double x) { return std::acos(x); }, -1,
                  1, 100000) <= 4);
    double worst = 0;
    for (double a = -3.2; a <= 3.2; a += 0.0007) {
      const double y = std::sin(a) * 2.5, x = std::cos(a) * 2.5;
      worst = std::max(worst, ulp_diff(det::atan2(y, x), std::atan2(y, x)));
    }
    CHECK(worst <= 4);
    worst = 0;
    for (double x = 1e-300; x < 1e300; x *= 3.7)
      for (double y : {0.0, 1e-310, 1e-5, 1.0, 3.3e7, 1e305})
        worst = std::max(worst, ulp_diff(det::hypot(x, y), std::hypot(x, y)));
    CHECK(worst <= 1.5);
    // Edge cases.
    CHECK(det::exp(0.0) == 1.0);
    CHECK(det::exp(-kInf) == 0.0);
    CHECK(det::exp(kInf) == kInf);
    CHECK(std::isnan(det::exp(kNaN)));
    CHECK(std::isnan(det::sin(kInf)));
    CHECK(std::isnan(det::cos(kNaN)));
    CHECK(std::isnan(det::tan(kInf)));
    // Beyond kSinCosDirectRange the argument is reduced by fmod first: defined, bounded results
    // for angles whose quadrant count would not fit an integer (was undefined behaviour).
    for (double x : {1e6 + 0.5, -3.3e12, 1e17, -1e300, 1.7976931348623157e308}) {
      const double s = det::sin(x), c = det::cos(x);
      REQUIRE(std::isfinite(s));
      REQUIRE(std::isfinite(c));
      CHECK(std::abs(s * s + c * c - 1.0) < 1e-12);
    }
    CHECK(det::atan2(0.0, 0.0) == 0.0);
    CHECK(std::isnan(det::atan2(kNaN, 1.0)));
    CHECK(det::asin(1.0) == doctest::Approx(std::asin(1.0)).epsilon(1e-16));
    CHECK(det::acos(1.0) == 0.0);
    CHECK(det::acos(-1.0) == doctest::Approx(3.141592653589793).epsilon(1e-16));
    CHECK(std::isnan(det::asin(1.0000000000000002)));
    CHECK(std::isnan(det::acos(kNaN)));
    CHECK(det::hypot(3.0, 4.0) == 5.0);
    CHECK(det::hypot(kNaN, kInf) == kInf);
    CHECK(std::isnan(det::hypot(kNaN, 1.0)));
    CHECK(det::hypot(1e308, 1e308) == doctest::Approx(1.4142135623730951e308));
    CHECK(det::hypot(kDenormMin, 0.0) == kDenormMin);
  }

  TEST_CASE("det results keep their pinned bits") {
    // Outputs (poses, fields, painting colours, normal draws) are built from these bits: a
    // change here moves output hashes and must be deliberate.
    namespace det = synmov::det;
    CHECK(bits(det::exp(1.0)) == 0x4005bf0a8b14576aull);  // e + 1 ulp
    CHECK(bits(det::log(10.0)) == 0x40026bb1bbb55516ull);
    CHECK(bits(det::pow(0.5, 1.0 / 2.4)) == 0x3fe7f910d768cfb0ull);
    CHECK(bits(det::sin(1.0)) == 0x3feaed548f090ceeull);
    CHECK(bits(det::cos(1.0)) == 0x3fe14a280fb5068cull);
    CHECK(bits(det::tan(0.7)) == 0x3feaf406c2fc78adull);
    CHECK(bits(det::atan2(1.0, 3.0)) == 0x3fd4978fa3269ee1ull);
    CHECK(bits(det::asin(0.3)) == 0x3fd380159e14f6ffull);
    CHECK(bits(det::acos(0.3)) == 0x3ff441f5ecbeef58ull);
    CHECK(bits(det::hypot(1.0, 2.0)) == 0x4001e3779b97f4a8ull);
    synmov::RandomStream rs(1, 2, 3);
    CHECK(bits(rs.normal()) == 0x3fe5ab69a9acd1b8ull);
  }
}
