// lib/base binary_io.h: values round-trip bit for bit, and a reader never reads past its end.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "synmov/base/binary_io.h"

namespace {

std::uint64_t bits(double d) {
  std::uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}

}  // namespace

TEST_SUITE("lib") {
  TEST_CASE("binary_io: doubles, floats and integers round-trip bit for bit, little-endian") {
    std::uint64_t nan_bits = 0x7ff8dead0000beefull;  // a quiet NaN with a payload
    double nan;
    std::memcpy(&nan, &nan_bits, sizeof nan);
    const double values[] = {0.0,
                             -0.0,
                             1.0 / 3.0,
                             std::numeric_limits<double>::denorm_min(),
                             -std::numeric_limits<double>::infinity(),
                             nan};
    synmov::BinaryWriter w;
    for (double v : values) w.f64(v);
    w.f32(-0.0f);
    w.u32(0x01020304u);
    w.i64(-2);
    w.str("walk");
    w.boolean(true);
    const std::string bytes = w.bytes();
    CHECK(bytes.size() == 6 * 8 + 4 + 4 + 8 + 8 + 4 + 1);
    CHECK(bytes[6 * 8 + 4] == 0x04);  // the u32's low byte first
    synmov::BinaryReader r(bytes, "test");
    for (double v : values) CHECK(bits(r.f64("v")) == bits(v));
    CHECK(std::signbit(r.f32("f")));
    CHECK(r.u32("u") == 0x01020304u);
    CHECK(r.i64("i") == -2);
    CHECK(r.str("s") == "walk");
    CHECK(r.boolean("b"));
    CHECK(r.at_end());
  }

  TEST_CASE("binary_io: truncation, impossible counts and bad booleans are errors with offsets") {
    synmov::BinaryWriter w;
    w.u32(7);
    w.u64(1000);  // a count of 1000 doubles with no doubles behind it
    w.u8(2);
    const std::string bytes = w.bytes();
    synmov::BinaryReader r(bytes, "file 'x'");
    CHECK(r.u32("a") == 7);
    CHECK_THROWS_WITH_AS(r.f64s("values"),
                         "file 'x': values: count 1000 does not fit the 1 bytes left at byte 4",
                         synmov::Error);
    synmov::BinaryReader r2(bytes, "file 'x'");
    r2.raw(12, "skip");
    CHECK_THROWS_WITH_AS(r2.boolean("flag"), "file 'x': flag is 2, not a boolean 0 or 1 at byte 12",
                         synmov::Error);
    synmov::BinaryReader r3(std::string_view(bytes).substr(0, 6), "file 'x'");
    r3.u32("a");
    CHECK_THROWS_WITH_AS(r3.u64("n"), "file 'x': truncated: n needs 8 bytes, 2 left at byte 4",
                         synmov::Error);
  }
}
