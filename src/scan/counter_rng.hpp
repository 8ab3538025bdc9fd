// A counter-based random generator: a pure function of (seed, problem, component), so random
// initial states do not depend on rank count, tiling or resume history.
#pragma once

#include <cstdint>

namespace odeatlas {

/// SplitMix64's finaliser (Steele, Lea & Flood, OOPSLA 2014): a bijective 64-bit mix.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Uniform in [0, 1) with 53 random bits.
inline double counter_uniform(std::uint64_t seed, std::uint64_t problem, std::uint64_t component) {
  const std::uint64_t bits = mix64(mix64(mix64(seed) ^ problem) ^ (component * 0xd1b54a32d192ed03ULL));
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

}  // namespace odeatlas
