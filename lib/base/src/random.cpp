#include <cmath>
#include <numbers>

#include "synmov/base.h"

namespace synmov {

std::uint64_t mix64(std::uint64_t x) {
  // SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijection with good avalanche.
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

RandomStream::RandomStream(std::uint64_t seed, std::uint64_t entity, std::uint64_t stream)
    : key_(mix64(mix64(mix64(seed) ^ entity) ^ (stream * 0xd1b54a32d192ed03ull))) {}

std::uint64_t RandomStream::next_u64() {
  // Counter-based: output i is a pure function of (key, i), so streams never interfere.
  return mix64(key_ ^ mix64(counter_++));
}

double RandomStream::uniform() {
  return double(next_u64() >> 11) * 0x1.0p-53;
}

double RandomStream::uniform(double lo, double hi) {
  return lo + (hi - lo) * uniform();
}

double RandomStream::normal() {
  // 1 - u in (0, 1] keeps log finite; det:: so the numbers are the same with every libm.
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * det::log(u1)) * det::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace synmov
