#include "core/analysis/common.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rotordem::core::analysis {

const char* to_string(Status status) {
  switch (status) {
    case Status::ok:
      return "ok";
    case Status::insufficient_data:
      return "insufficient_data";
    case Status::non_finite:
      return "non_finite";
    case Status::invalid_argument:
      return "invalid_argument";
  }
  return "unknown";
}

bool all_finite(const PointsView& points) { return points.allFinite(); }

bool all_finite(std::span<const double> values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

double row_distance(const PointsView& points, Eigen::Index i, Eigen::Index j) {
  return (points.row(i) - points.row(j)).lpNorm<Eigen::Infinity>();
}

double extent(const PointsView& points) {
  if (points.rows() < 2 || points.cols() == 0) return 0.0;
  return (points.colwise().maxCoeff() - points.colwise().minCoeff()).maxCoeff();
}

Eigen::MatrixXd stack_columns(std::initializer_list<std::span<const double>> columns) {
  std::size_t num_rows = std::numeric_limits<std::size_t>::max();
  for (const auto& c : columns) num_rows = std::min(num_rows, c.size());
  if (columns.size() == 0) num_rows = 0;
  Eigen::MatrixXd out(static_cast<Eigen::Index>(num_rows),
                      static_cast<Eigen::Index>(columns.size()));
  Eigen::Index j = 0;
  for (const auto& c : columns) {
    for (std::size_t i = 0; i < num_rows; ++i) out(static_cast<Eigen::Index>(i), j) = c[i];
    ++j;
  }
  return out;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return values[lo] + frac * (values[hi] - values[lo]);
}

}  // namespace rotordem::core::analysis
