#include "core/analysis/fft.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "core/analysis/random.h"

namespace rotordem::core::analysis {
namespace {

// The FFT's round-off is O(eps log L |x|_1); 1e-10 leaves margin at L = 1024, |x_j| <= 1.
constexpr double kDftAgreement = 1e-10;

std::vector<std::complex<double>> naive_dft(const std::vector<std::complex<double>>& x) {
  const std::size_t len = x.size();
  std::vector<std::complex<double>> out(len);
  for (std::size_t k = 0; k < len; ++k) {
    for (std::size_t j = 0; j < len; ++j) {
      out[k] += x[j] * std::polar(1.0, -2.0 * std::numbers::pi * static_cast<double>(j * k % len) /
                                           static_cast<double>(len));
    }
  }
  return out;
}

TEST(Fft, MatchesNaiveDftOnRandomData) {
  std::mt19937_64 rng(7);
  for (std::size_t len : {1u, 2u, 8u, 64u, 1024u}) {
    std::vector<std::complex<double>> x(len);
    for (auto& v : x) v = {2.0 * uniform01(rng) - 1.0, 2.0 * uniform01(rng) - 1.0};
    const auto expected = naive_dft(x);
    ASSERT_EQ(fft(x), Status::ok);
    for (std::size_t k = 0; k < len; ++k) {
      EXPECT_NEAR(std::abs(x[k] - expected[k]), 0.0, kDftAgreement) << "L " << len << " k " << k;
    }
  }
}

TEST(Fft, RejectsNonPowerOfTwoAndLeavesDataAlone) {
  std::vector<std::complex<double>> x(12, 1.0);
  EXPECT_EQ(fft(x), Status::invalid_argument);
  EXPECT_EQ(x[0], std::complex<double>(1.0));
  EXPECT_EQ(next_power_of_two(1000), 1024u);
  EXPECT_EQ(next_power_of_two(1024), 1024u);
  EXPECT_TRUE(is_power_of_two(4096));
  EXPECT_FALSE(is_power_of_two(0));
}

}  // namespace
}  // namespace rotordem::core::analysis
