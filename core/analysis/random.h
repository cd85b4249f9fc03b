// Deterministic random numbers for the analyses (0-1 test frequencies, projection directions).
//
// std::mt19937_64's output sequence is fixed by the C++ standard, but std::uniform_real_
// distribution and std::normal_distribution are implementation-defined, so results would differ
// between libstdc++ and libc++. These two helpers pin the mapping: a uniform double in [0, 1)
// from the top 53 bits, and a standard normal by the Box-Muller transform (Box & Muller, Ann.
// Math. Stat. 29 (1958) 610), z = sqrt(-2 ln(1 - u1)) cos(2 pi u2).
#pragma once

#include <cmath>
#include <numbers>
#include <random>

namespace rotordem::core::analysis {

// Uniform in [0, 1), 53 random bits.
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Standard normal (one value per call; the sine partner is discarded for simplicity).
inline double standard_normal(std::mt19937_64& rng) {
  const double u1 = uniform01(rng);
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log1p(-u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace rotordem::core::analysis
