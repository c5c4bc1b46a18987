// Counter-based Gaussian noise (docs/theory.md#disturbances): sample k of axis j is a pure function of (seed, j, k),
// so a run is reproducible bit for bit and independent of how many samples were drawn before.
#pragma once

#include <cmath>
#include <cstdint>

namespace quadsmc {

/// SplitMix64 finaliser: a bijective 64-bit mix with good avalanche.
constexpr std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// 64 random bits for (seed, stream, counter): three chained mixes keep distinct keys apart.
constexpr std::uint64_t hash3(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter) {
  return splitmix64(splitmix64(splitmix64(seed) ^ stream) ^ counter);
}

/// Uniform in (0, 1]: the top 53 bits, offset by one so that log() never sees 0.
inline double uniform_open0(std::uint64_t bits) {
  return (static_cast<double>(bits >> 11) + 1.0) * (1.0 / 9007199254740992.0);
}

/// Standard normal sample k of stream `stream` (Box–Muller on two counter-derived uniforms).
/// Always computed in double so float and double builds see the same noise sequence.
inline double gaussian_sample(std::uint64_t seed, std::uint64_t stream, std::uint64_t k) {
  const double u1 = uniform_open0(hash3(seed, stream, 2 * k));
  const double u2 = uniform_open0(hash3(seed, stream, 2 * k + 1));
  const double two_pi = 6.283185307179586476925286766559;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(two_pi * u2);
}

}  // namespace quadsmc
