#include "core/analysis/fft.h"

#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

namespace rotordem::core::analysis {

bool is_power_of_two(std::size_t n) { return n > 0 && (n & (n - 1)) == 0; }

std::size_t next_power_of_two(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

Status fft(std::span<std::complex<double>> data) {
  const std::size_t len = data.size();
  if (!is_power_of_two(len)) return Status::invalid_argument;
  if (len == 1) return Status::ok;

  for (std::size_t i = 1, j = 0; i < len; ++i) {  // bit-reversal permutation
    std::size_t bit = len >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(data[i], data[j]);
  }

  std::vector<std::complex<double>> twiddle(len / 2);
  for (std::size_t m = 0; m < len / 2; ++m) {
    twiddle[m] = std::polar(
        1.0, -2.0 * std::numbers::pi * static_cast<double>(m) / static_cast<double>(len));
  }
  for (std::size_t size = 2; size <= len; size <<= 1) {
    const std::size_t half = size / 2;
    const std::size_t step = len / size;
    for (std::size_t start = 0; start < len; start += size) {
      for (std::size_t k = 0; k < half; ++k) {
        const std::complex<double> t = twiddle[k * step] * data[start + k + half];
        data[start + k + half] = data[start + k] - t;
        data[start + k] += t;
      }
    }
  }
  return Status::ok;
}

}  // namespace rotordem::core::analysis
