// Radix-2 fast Fourier transform (in place, iterative Cooley-Tukey, decimation in time).
//
// Method: X_k = sum_{j=0}^{L-1} x_j exp(-2 pi i j k / L) for L a power of two (Cooley & Tukey,
// Math. Comp. 19 (1965) 297): bit-reversal permutation, then log2 L butterfly stages. Twiddle
// factors come from one table exp(-2 pi i m / L), m < L/2, each entry evaluated directly (no
// recurrence), so the round-off is O(eps log L). Non-power-of-two records are zero-padded by
// the caller (spectrum.h), not transformed by Bluestein's algorithm.
//
// Symbols: L transform length, x the input, X its transform (unnormalised).
#pragma once

#include <complex>
#include <cstddef>
#include <span>

#include "core/analysis/common.h"

namespace rotordem::core::analysis {

bool is_power_of_two(std::size_t n);

// Smallest power of two >= n (1 for n <= 1).
std::size_t next_power_of_two(std::size_t n);

// Forward transform in place. Returns invalid_argument (and leaves data untouched) unless the
// size is a power of two.
Status fft(std::span<std::complex<double>> data);

}  // namespace rotordem::core::analysis
