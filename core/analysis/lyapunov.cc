#include "core/analysis/lyapunov.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace rotordem::core::analysis {

namespace {

struct BlockStatistics {
  std::vector<double> means;  // of each block
  double spread = 0.0;          // std of the block means
  double standard_error = 0.0;  // spread / sqrt(number of blocks)
};

// Blocks b = 0 .. num_blocks-1 of x, block b = [n b / num_blocks, n (b + 1) / num_blocks);
// num_blocks >= 2 and <= x.size().
BlockStatistics block_statistics(const std::vector<double>& x, std::size_t num_blocks) {
  BlockStatistics st;
  const std::size_t num = x.size();
  st.means.reserve(num_blocks);
  for (std::size_t b = 0; b < num_blocks; ++b) {
    const std::size_t begin = num * b / num_blocks;
    const std::size_t end = num * (b + 1) / num_blocks;
    const double block_sum = std::accumulate(x.begin() + static_cast<std::ptrdiff_t>(begin),
                                             x.begin() + static_cast<std::ptrdiff_t>(end), 0.0);
    st.means.push_back(block_sum / static_cast<double>(end - begin));
  }
  const double blocks = static_cast<double>(num_blocks);
  const double mean = std::accumulate(st.means.begin(), st.means.end(), 0.0) / blocks;
  double var = 0.0;
  for (double m : st.means) var += (m - mean) * (m - mean);
  st.spread = std::sqrt(var / (blocks - 1.0));
  st.standard_error = st.spread / std::sqrt(blocks);
  return st;
}

}  // namespace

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
  BlockStatistics st = block_statistics(log_growth, num_blocks);
  res.block_means = std::move(st.means);
  res.spread = st.spread;
  res.standard_error = st.standard_error;
  res.status = Status::ok;
  return res;
}

int settled_blocks(const std::vector<double>& log_growth, const LyapunovOptions& options) {
  if (!std::isfinite(options.stop_above) && !std::isfinite(options.stop_below)) return 0;
  const std::size_t block = static_cast<std::size_t>(
      std::max(1, options.num_intervals / std::max(options.num_blocks, 2)));
  const std::size_t n = log_growth.size();
  const std::size_t blocks = n / block;
  if (n % block != 0 || blocks < static_cast<std::size_t>(std::max(options.min_blocks_to_stop, 2)) ||
      blocks >= static_cast<std::size_t>(options.num_blocks)) {
    return 0;  // mid-block, too few blocks, or the full length anyway
  }
  // n = blocks * block: block_statistics' blocks are exactly the completed ones.
  const BlockStatistics st = block_statistics(log_growth, blocks);
  const double mean = std::accumulate(log_growth.begin(), log_growth.end(), 0.0) /
                      static_cast<double>(n);
  const double margin = options.stop_standard_errors * st.standard_error;
  const bool settled = mean - margin > options.stop_above || mean + margin < options.stop_below;
  return settled ? static_cast<int>(blocks) : 0;
}

}  // namespace rotordem::core::analysis
