// Seeded, reproducible random numbers.
//
// The engine is SplitMix64-seeded xoshiro256**, and every distribution is computed here from the
// raw 64-bit output, because std:: distributions differ between standard libraries. The same seed
// gives the same sequence on every platform and build. For parallel work, derive one independent
// stream per item with Stream(id) instead of sharing an engine across threads, so results do not
// depend on the thread count or scheduling.
#pragma once

#include <array>
#include <cstdint>

namespace swan {

// The largest seed a parameter may take: 2^53, the largest integer a JSON reader in any language
// keeps exactly.
inline constexpr std::int64_t kMaxSeed = std::int64_t{1} << 53;

class Rng {
 public:
  explicit Rng(std::uint64_t seed);

  // A generator for sub-stream `id`, statistically independent of this one and of other ids.
  [[nodiscard]] Rng Stream(std::uint64_t id) const;

  std::uint64_t NextU64();
  // Uniform in [0, 1) with 53 random bits.
  double Uniform01();
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi);
  // Uniform integer in [0, n), unbiased (Lemire's rejection method). n must be > 0.
  std::uint64_t UniformInt(std::uint64_t n);
  // Standard normal via the Box-Muller transform (one value per call; no cached pair, so the
  // sequence does not depend on call history beyond the engine state).
  double Normal(double mean = 0.0, double stddev = 1.0);

 private:
  std::uint64_t seed_;
  std::array<std::uint64_t, 4> state_;
};

}  // namespace swan
