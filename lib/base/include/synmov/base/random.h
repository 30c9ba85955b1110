// synmov base: counter-based random streams (no clock, no global counter).
#pragma once

#include <cstdint>
#include <string_view>

namespace synmov {

/// What a random stream is drawn for: the third part of a stream's key, so that two purposes
/// of one entity never share numbers. One list for the program; the values are frozen (each is
/// part of every output drawn from its stream), mostly ASCII tags.
enum class StreamPurpose : std::uint64_t {
  /// Spawn-slot jitter of member m of a crowd group (entity: group index): stream
  /// SpawnJitter + m, one per member.
  SpawnJitter = 1,
  /// A leader's per-exhibit fruition rates (entity: fnv1a of the group id).
  LeaderTaste = 0x1eade5,
  /// A procedural painting's texture (entity: fnv1a of the exhibit id), "PTEX".
  PaintingTexture = 0x50544558,
  /// A procedural person's parameters (entity: person id), "pers".
  PersonParams = 0x70657273,
  /// A follower's standing spot around a standing leader (entity: agent id), "spot".
  StandingSpot = 0x73706f74,
  /// The bounce directions of a lightmap texel (entity: chart << 32 | texel), "lbnc".
  LightBounce = 0x6c626e63,
};

/// FNV-1a's 64-bit offset basis.
inline constexpr std::uint64_t kFnv1aBasis = 0xcbf29ce484222325ull;

/// FNV-1a (64 bit) of s: the entity key of an entity named by a string id (an exhibit, a group).
/// `basis` is FNV's offset basis unless a frozen key was built on another.
constexpr std::uint64_t fnv1a(std::string_view s, std::uint64_t basis = kFnv1aBasis) {
  std::uint64_t h = basis;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

/// Counter-based random stream keyed by (scene seed, entity, frame/purpose): the same key gives
/// the same numbers on every machine, whatever else has been drawn before. Never seeded by the
/// clock or a global counter.
class RandomStream {
 public:
  /// `stream` numbers streams of one entity; library code names it with a StreamPurpose.
  RandomStream(std::uint64_t seed, std::uint64_t entity, std::uint64_t stream = 0);
  RandomStream(std::uint64_t seed, std::uint64_t entity, StreamPurpose purpose)
      : RandomStream(seed, entity, static_cast<std::uint64_t>(purpose)) {}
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
