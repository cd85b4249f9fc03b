// Shared vocabulary of the motion-analysis library (core/analysis/).
//
// Poincare points are passed as a read-only N x d matrix view, one point per row (row k is the
// k-th once-per-revolution sample P_k, columns e.g. x, y, vx, vy). The library never sees
// physical units: the caller nondimensionalises (e.g. positions by the bearing clearance C,
// velocities by C*omega) so that one tolerance fits every coordinate.
//
// Distances between Poincare points are in the infinity norm, ||a - b||_inf = max_i |a_i - b_i|,
// as in the Period-n test of docs/physics.md §5.1; with it the diameter of a point set is simply its
// largest coordinate range.
//
// Bad numeric input (too few points, NaN, a non-positive sample interval) is not an error: every
// analysis returns its result with a Status and a human-readable reason.
#pragma once

#include <Eigen/Core>
#include <initializer_list>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace rotordem::core::analysis {

// An N x d point set, one point per row. Binds to Eigen::MatrixXd, blocks of it, and Eigen::Map
// over the caller's storage (a row-major Map is copied once on binding).
using PointsView = Eigen::Ref<const Eigen::MatrixXd>;

enum class Status {
  ok,
  insufficient_data,  // too few points or samples for the method
  non_finite,         // the input holds NaN or Inf
  invalid_argument,   // an option or parameter is out of its range
};

const char* to_string(Status status);

// Marks a result as failed, for early returns: `return fail(res, Status::non_finite, "...")`.
template <class Result>
Result& fail(Result& result, Status status, std::string reason) {
  result.status = status;
  result.reason = std::move(reason);
  return result;
}

// The reason given for NaN or Inf in a point set.
inline constexpr const char* kNonFinitePoints = "Poincare points contain NaN or Inf";

// All entries finite.
bool all_finite(const PointsView& points);
bool all_finite(std::span<const double> values);

// ||P_i - P_j||_inf.
double row_distance(const PointsView& points, Eigen::Index i, Eigen::Index j);

// Diameter of the set in the infinity norm: the largest coordinate range (0 for < 2 points).
double extent(const PointsView& points);

// Builds the N x d matrix whose columns are the given series (N = the shortest length), e.g.
// stack_columns({x, y, vx, vy}) from a PoincareSeries after nondimensionalising.
Eigen::MatrixXd stack_columns(std::initializer_list<std::span<const double>> columns);

// The q-quantile (0 <= q <= 1, linear interpolation between order statistics) of the values;
// NaN for an empty input. Takes a copy because it reorders.
double quantile(std::vector<double> values, double q);

}  // namespace rotordem::core::analysis
