// synmov base: a small binary writer and reader for state files (crowd checkpoints).
//
// Encoding: little-endian fixed-width integers; doubles and floats as their IEEE-754 bit
// patterns (memcpy into an integer of the same width), so every value round-trips bit for bit,
// NaN payloads and signed zeros included; booleans as one byte 0 or 1; strings and vectors as a
// u64 element count followed by the elements. The reader never reads past its end: every
// length is checked against the bytes left before anything is allocated, and every failure
// throws Error "<what>: <reason> at byte <offset>".
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "synmov/base/error.h"

namespace synmov {

class BinaryWriter {
 public:
  void u8(std::uint8_t v) { bytes_.push_back(char(v)); }
  void u32(std::uint32_t v) { le(v); }
  void u64(std::uint64_t v) { le(v); }
  void i32(std::int32_t v) { le(std::uint32_t(v)); }
  void i64(std::int64_t v) { le(std::uint64_t(v)); }
  void boolean(bool v) { u8(v ? 1 : 0); }
  void f32(float v) {
    std::uint32_t b;
    std::memcpy(&b, &v, sizeof b);
    le(b);
  }
  void f64(double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    le(b);
  }
  void vec2(glm::dvec2 v) { f64(v.x), f64(v.y); }
  void vec3(glm::dvec3 v) { f64(v.x), f64(v.y), f64(v.z); }
  void fvec3(glm::vec3 v) { f32(v.x), f32(v.y), f32(v.z); }
  void fquat(glm::quat q) { f32(q.w), f32(q.x), f32(q.y), f32(q.z); }
  void str(std::string_view s) {
    u64(s.size());
    bytes_.append(s);
  }
  /// Raw bytes with no length (magic numbers, digests).
  void raw(std::string_view s) { bytes_.append(s); }
  /// A u64 count and then each element written by `put(writer, element)`.
  template <class T, class F>
  void vec(const std::vector<T>& v, F put) {
    u64(v.size());
    for (const T& e : v) put(*this, e);
  }
  void f64s(const std::vector<double>& v) {
    vec(v, [](BinaryWriter& w, double d) { w.f64(d); });
  }
  const std::string& bytes() const { return bytes_; }
  std::string take() { return std::move(bytes_); }

 private:
  template <class U>
  void le(U v) {
    char b[sizeof(U)];
    for (std::size_t i = 0; i < sizeof(U); ++i) b[i] = char((v >> (8 * i)) & 0xffu);
    bytes_.append(b, sizeof(U));
  }
  std::string bytes_;
};

class BinaryReader {
 public:
  /// Reads `bytes` (not copied: it must outlive the reader); `what` starts every error message
  /// (e.g. "checkpoint 'out/f.ckpt'").
  BinaryReader(std::string_view bytes, std::string what) : b_(bytes), what_(std::move(what)) {}

  std::uint8_t u8(const char* field) { return std::uint8_t(take(1, field)[0]); }
  std::uint32_t u32(const char* field) { return le<std::uint32_t>(field); }
  std::uint64_t u64(const char* field) { return le<std::uint64_t>(field); }
  std::int32_t i32(const char* field) { return std::int32_t(le<std::uint32_t>(field)); }
  std::int64_t i64(const char* field) { return std::int64_t(le<std::uint64_t>(field)); }
  bool boolean(const char* field) {
    const std::size_t at = at_;
    const std::uint8_t v = u8(field);
    if (v > 1) fail(std::string(field) + " is " + std::to_string(v) + ", not a boolean 0 or 1", at);
    return v != 0;
  }
  float f32(const char* field) {
    const std::uint32_t b = u32(field);
    float v;
    std::memcpy(&v, &b, sizeof v);
    return v;
  }
  double f64(const char* field) {
    const std::uint64_t b = u64(field);
    double v;
    std::memcpy(&v, &b, sizeof v);
    return v;
  }
  glm::dvec2 vec2(const char* field) {
    const double x = f64(field);
    return {x, f64(field)};
  }
  glm::dvec3 vec3(const char* field) {
    const double x = f64(field);
    const double y = f64(field);
    return {x, y, f64(field)};
  }
  glm::vec3 fvec3(const char* field) {
    const float x = f32(field);
    const float y = f32(field);
    return {x, y, f32(field)};
  }
  glm::quat fquat(const char* field) {
    const float w = f32(field);
    const float x = f32(field);
    const float y = f32(field);
    return {w, x, y, f32(field)};
  }
  std::string str(const char* field) {
    const std::size_t n = count(field, 1);
    return std::string(take(n, field));
  }
  std::string_view raw(std::size_t n, const char* field) { return take(n, field); }
  /// An element count whose elements take at least `min_element_bytes` each: more than the
  /// bytes left can hold is an error before anything is allocated.
  std::size_t count(const char* field, std::size_t min_element_bytes) {
    const std::size_t at = at_;
    const std::uint64_t n = u64(field);
    const std::size_t per = min_element_bytes == 0 ? 1 : min_element_bytes;
    if (n > left() / per)
      fail(std::string(field) + ": count " + std::to_string(n) + " does not fit the " +
               std::to_string(left()) + " bytes left",
           at);
    return std::size_t(n);
  }
  /// A u64 count and then `count` elements read by `get(reader)`.
  template <class T, class F>
  std::vector<T> vec(const char* field, std::size_t min_element_bytes, F get) {
    const std::size_t n = count(field, min_element_bytes);
    std::vector<T> v;
    v.reserve(n);
    for (std::size_t i = 0; i < n; ++i) v.push_back(get(*this));
    return v;
  }
  std::vector<double> f64s(const char* field) {
    return vec<double>(field, 8, [field](BinaryReader& r) { return r.f64(field); });
  }

  std::size_t offset() const { return at_; }
  std::size_t left() const { return b_.size() - at_; }
  bool at_end() const { return at_ == b_.size(); }
  const std::string& what() const { return what_; }
  /// Throws Error "<what>: <reason> at byte <at>".
  [[noreturn]] void fail(const std::string& reason, std::size_t at) const {
    throw Error(what_ + ": " + reason + " at byte " + std::to_string(at));
  }
  [[noreturn]] void fail(const std::string& reason) const { fail(reason, at_); }

 private:
  std::string_view take(std::size_t n, const char* field) {
    if (n > left())
      fail(std::string("truncated: ") + field + " needs " + std::to_string(n) + " bytes, " +
           std::to_string(left()) + " left");
    const std::string_view s = b_.substr(at_, n);
    at_ += n;
    return s;
  }
  template <class U>
  U le(const char* field) {
    const std::string_view s = take(sizeof(U), field);
    U v = 0;
    for (std::size_t i = 0; i < sizeof(U); ++i) v |= U(std::uint8_t(s[i])) << (8 * i);
    return v;
  }
  std::string_view b_;
  std::size_t at_ = 0;
  std::string what_;
};

}  // namespace synmov
