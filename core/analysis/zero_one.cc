#include "core/analysis/zero_one.h"

#include <cmath>
#include <complex>
#include <numeric>
#include <random>

#include "core/analysis/random.h"

namespace rotordem::core::analysis {
namespace {

// Pearson correlation of (1, 2, ..., n) with y; 0 when y is constant.
double correlation_with_index(const std::vector<double>& y) {
  const auto n = static_cast<double>(y.size());
  const double mean_x = 0.5 * (n + 1.0);
  const double mean_y = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double dx = static_cast<double>(i + 1) - mean_x;
    const double dy = y[i] - mean_y;
    sxy += dx * dy;
    sxx += dx * dx;
    syy += dy * dy;
  }
  return syy > 0.0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

}  // namespace

ZeroOneResult zero_one_test(std::span<const double> phi, const ZeroOneOptions& options) {
  ZeroOneResult res;
  const auto num = static_cast<int>(phi.size());
  res.num_samples = num;
  if (options.num_c < 1 || !(options.c_min > 0.0) || !(options.c_max > options.c_min) ||
      !(options.c_max < std::numbers::pi) || !(options.lag_fraction > 0.0) ||
      !(options.lag_fraction <= 0.5)) {
    return fail(res, Status::invalid_argument,
                "need num_c >= 1, 0 < c_min < c_max < pi, 0 < lag_fraction <= 0.5");
  }
  if (!all_finite(phi)) {
    return fail(res, Status::non_finite, "the observable contains NaN or Inf");
  }
  const int num_lags = static_cast<int>(options.lag_fraction * num);
  if (num < kZeroOneMinSamples || num_lags < 2) {
    return fail(res, Status::insufficient_data,
                std::to_string(num) + " samples; the 0-1 test needs at least " +
                    std::to_string(kZeroOneMinSamples));
  }

  const double mean_phi = std::accumulate(phi.begin(), phi.end(), 0.0) / num;
  std::mt19937_64 rng(options.seed);
  std::vector<std::complex<double>> z(static_cast<std::size_t>(num) + 1);  // z[n] = p + i q
  std::vector<double> d(static_cast<std::size_t>(num_lags));
  for (int ic = 0; ic < options.num_c; ++ic) {
    const double c = options.c_min + (options.c_max - options.c_min) * uniform01(rng);
    z[0] = 0.0;
    for (int j = 1; j <= num; ++j) {
      z[j] = z[j - 1] + phi[j - 1] * std::polar(1.0, j * c);
    }
    const double oscillation = mean_phi * mean_phi / (1.0 - std::cos(c));
    for (int n = 1; n <= num_lags; ++n) {
      double m = 0.0;
      for (int j = 1; j + n <= num; ++j) m += std::norm(z[j + n] - z[j]);
      m /= (num - n);
      d[n - 1] = m - oscillation * (1.0 - std::cos(n * c));
    }
    res.c.push_back(c);
    res.k_c.push_back(correlation_with_index(d));
  }
  res.k = quantile(res.k_c, 0.5);
  res.k_low = quantile(res.k_c, 0.25);
  res.k_high = quantile(res.k_c, 0.75);
  res.status = Status::ok;
  if (num < kZeroOneRecommendedSamples) {
    res.reason = "N = " + std::to_string(num) + " < " + std::to_string(kZeroOneRecommendedSamples) +
                 ": K is less reliable";
  }
  return res;
}

}  // namespace rotordem::core::analysis
