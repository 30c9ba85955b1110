// synmov base: counter-based random streams (no clock, no global counter).
#pragma once

#include <cstdint>

namespace synmov {
/// Counter-based random stream keyed by (scene seed, entity, frame/purpose): the same key gives
/// the same numbers on every machine, whatever else has been drawn before. Never seeded by the
/// clock or a global counter.
class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t entity, std::uint64_t stream = 0);
  std::uint64_t next_u64();
  /// Uniform in [0, 1), 53 random bits.
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi);
  /// Standard normal (Box-Muller, no cached second value).
  double normal();

 private:
  std::uint64_t key_, counter_ = 0;
};

/// SplitMix64 finaliser: a stateless 64-bit mix used to derive keys.
std::uint64_t mix64(std::uint64_t x);

}  // namespace synmov
