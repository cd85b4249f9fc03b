#include "core/analysis/lyapunov.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rotordem::core::analysis {

LyapunovResult summarise_log_growth(const std::vector<double>& log_growth,
                                    const LyapunovOptions& options) {
  LyapunovResult res;
  const std::size_t num = log_growth.size();
  res.num_intervals = static_cast<int>(num);
  res.running.reserve(num);
  double sum = 0.0;
  for (std::size_t k = 0; k < num; ++k) {
    sum += log_growth[k];
    res.running.push_back(sum / static_cast<double>(k + 1));
  }
  if (num > 0) res.exponent = sum / static_cast<double>(num);
  res.exponent_per_unit = res.exponent / options.interval_length;

  const auto num_blocks = static_cast<std::size_t>(std::max(options.num_blocks, 2));
  if (num < num_blocks) {
    return fail(res, Status::insufficient_data,
                std::to_string(num) + " averaged intervals, fewer than the " +
                    std::to_string(num_blocks) + " blocks of the spread estimate");
  }
  for (std::size_t b = 0; b < num_blocks; ++b) {
    const std::size_t begin = num * b / num_blocks;
    const std::size_t end = num * (b + 1) / num_blocks;
    const double block_sum =
        std::accumulate(log_growth.begin() + static_cast<std::ptrdiff_t>(begin),
                        log_growth.begin() + static_cast<std::ptrdiff_t>(end), 0.0);
    res.block_means.push_back(block_sum / static_cast<double>(end - begin));
  }
  const double mean_of_blocks =
      std::accumulate(res.block_means.begin(), res.block_means.end(), 0.0) /
      static_cast<double>(num_blocks);
  double var = 0.0;
  for (double m : res.block_means) var += (m - mean_of_blocks) * (m - mean_of_blocks);
  res.spread = std::sqrt(var / static_cast<double>(num_blocks - 1));
  res.standard_error = res.spread / std::sqrt(static_cast<double>(num_blocks));
  res.status = Status::ok;
  return res;
}

bool settled_early(const std::vector<double>& log_growth, const LyapunovOptions& options) {
  if (!std::isfinite(options.stop_above) && !std::isfinite(options.stop_below)) return false;
  const std::size_t block = static_cast<std::size_t>(
      std::max(1, options.num_intervals / std::max(options.num_blocks, 2)));
  const std::size_t n = log_growth.size();
  const std::size_t blocks = n / block;
  if (n % block != 0 || blocks < static_cast<std::size_t>(std::max(options.min_blocks_to_stop, 2)) ||
      blocks >= static_cast<std::size_t>(options.num_blocks)) {
    return false;  // mid-block, too few blocks, or the full length anyway
  }
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t b = 0; b < blocks; ++b) {
    const double m = std::accumulate(log_growth.begin() + static_cast<std::ptrdiff_t>(b * block),
                                     log_growth.begin() + static_cast<std::ptrdiff_t>((b + 1) * block),
                                     0.0) /
                     static_cast<double>(block);
    sum += m;
    sum2 += m * m;
  }
  const double nb = static_cast<double>(blocks);
  const double mean = sum / nb;
  const double var = std::max(0.0, (sum2 - nb * mean * mean) / (nb - 1.0));
  const double margin = options.stop_standard_errors * std::sqrt(var / nb);
  return mean - margin > options.stop_above || mean + margin < options.stop_below;
}

}  // namespace rotordem::core::analysis
