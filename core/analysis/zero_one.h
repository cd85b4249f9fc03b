// Gottwald-Melbourne 0-1 test for chaos, modified (D_c) version.
//
// Method (docs/physics.md §5.2(b); Gottwald & Melbourne, Proc. R. Soc. A 460 (2004) 603 and SIAM
// J. Appl. Dyn. Syst. 8 (2009) 129). Input: a scalar observable phi_j, j = 1 ... N, sampled on
// the Poincare section (once per revolution; oversampled continuous data give a false K ~ 0).
// For each frequency c:
//
//   p_c(n) = sum_{j<=n} phi_j cos(j c),   q_c(n) = sum_{j<=n} phi_j sin(j c)
//   M_c(n) = mean_{j=1..N-n} [ (p_c(j+n) - p_c(j))^2 + (q_c(j+n) - q_c(j))^2 ],  n = 1 ... N/10
//   D_c(n) = M_c(n) - (mean phi)^2 (1 - cos n c) / (1 - cos c)
//   K_c    = corr(n, D_c(n))                      (Pearson correlation over n)
//   K      = median of K_c over num_c frequencies c uniform in (pi/5, 4 pi/5).
//
// The translation (p_c, q_c) is bounded for regular motion (K ~ 0) and diffuses for chaos
// (M_c grows linearly, K ~ 1). D_c removes the oscillating term of a non-zero mean; the median
// discards resonant c near 2 pi times a rotation number. The c are drawn from a fixed seed
// (deterministic across platforms, see random.h). Cost O(num_c N^2 / 10): about 0.05 s at
// N = 2000, 1 s at N = 10^4.
//
// Symbols: phi the observable, N samples, c the test frequency [rad per sample], K in [-1, 1].
#pragma once

#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "core/analysis/common.h"

namespace rotordem::core::analysis {

// Below this many samples M_c(n) has too few lags (N/10 < 10) for a correlation.
inline constexpr int kZeroOneMinSamples = 100;
// docs/physics.md §5.2(b): N >= 1000 for a reliable K; fewer is allowed but noted.
inline constexpr int kZeroOneRecommendedSamples = 1000;

struct ZeroOneOptions {
  int num_c = 100;                              // frequencies c
  double c_min = std::numbers::pi / 5.0;        // [rad]
  double c_max = 4.0 * std::numbers::pi / 5.0;  // [rad]
  double lag_fraction = 0.1;                    // n = 1 ... lag_fraction N
  std::uint64_t seed = 20040603;                // fixed: the test is deterministic
};

struct ZeroOneResult {
  Status status = Status::insufficient_data;
  std::string reason;
  double k = 0.0;           // median K_c
  double k_low = 0.0;       // 25% quantile of K_c (spread of the estimate)
  double k_high = 0.0;      // 75% quantile of K_c
  int num_samples = 0;      // N
  std::vector<double> c;    // the frequencies used [rad]
  std::vector<double> k_c;  // K_c per frequency
};

ZeroOneResult zero_one_test(std::span<const double> phi, const ZeroOneOptions& options = {});

}  // namespace rotordem::core::analysis
