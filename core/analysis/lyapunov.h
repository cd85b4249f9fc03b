// Largest Lyapunov exponent by two-trajectory renormalisation (Benettin).
//
// Method (docs/physics.md §5.2(a); Benettin, Galgani, Giorgilli & Strelcyn, Meccanica 15 (1980) 9;
// Wolf, Swift, Swinney & Vastano, Physica D 16 (1985) 285). A reference and a perturbed state
// start d0 apart. Every renormalisation interval (e.g. one revolution) both are advanced, their
// distance d_k measured, and the perturbed state pulled back along the separation to d0:
//
//   perturbed <- reference + (d0 / d_k) (perturbed - reference),
//   lambda = (1/K) sum_{k=1..K} ln(d_k / d0)   [1/interval],
//
// after a transient of intervals that align the separation with the most unstable direction
// and are not averaged. The spread is the standard deviation of the means of num_blocks
// consecutive blocks of the K intervals; spread / sqrt(num_blocks) is the standard error of
// lambda, so the caller can tell a converged estimate from a noisy one (the sign is resolved
// when |lambda| is several standard errors).
//
// With one revolution as the interval and Poincare-section states this is the exponent of the
// Poincare map per revolution: no zero exponent of the flow direction to confuse it (§5.2(a)).
//
// Symbols: d0 initial (and renormalised) separation in the caller's nondimensional distance,
// d_k separation after interval k, K averaged intervals, lambda the exponent.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/analysis/common.h"

namespace rotordem::core::analysis {

struct LyapunovOptions {
  double initial_separation = 1e-9;  // d0 (docs/physics.md: 1e-9 in the nondimensional state)
  int num_transient = 100;           // renormalised, not averaged (docs/physics.md: >= 100 revs)
  int num_intervals = 1000;          // K, averaged (docs/physics.md: >= 1000 revs)
  int num_blocks = 10;               // blocks for the spread
  double interval_length = 1.0;      // one interval in the caller's unit (1 rev, or T [s])
  // Sequential stop (off by default): after each completed block, from min_blocks_to_stop
  // blocks on, stop when the running estimate is stop_standard_errors standard errors (of the
  // blocks so far) above stop_above or below stop_below: the sign, and which side of the
  // caller's decision thresholds the exponent is on, is then settled, and more intervals only
  // narrow an interval that no longer matters. An exponent between the two (a torus) runs the
  // full length.
  double stop_above = std::numeric_limits<double>::infinity();
  double stop_below = -std::numeric_limits<double>::infinity();
  int min_blocks_to_stop = 4;
  double stop_standard_errors = 4.0;
};

struct LyapunovResult {
  Status status = Status::insufficient_data;
  std::string reason;
  double exponent = 0.0;            // lambda [1/interval]
  double exponent_per_unit = 0.0;   // lambda / interval_length [1/unit]
  double spread = 0.0;              // std of block means [1/interval]
  double standard_error = 0.0;      // spread / sqrt(num_blocks) [1/interval]
  int num_intervals = 0;            // K actually averaged
  std::vector<double> running;      // running estimate after each averaged interval [1/interval]
  std::vector<double> block_means;  // [1/interval]
};

// The statistics of the log growth factors ln(d_k / d0) (the non-template part).
LyapunovResult summarise_log_growth(const std::vector<double>& log_growth,
                                    const LyapunovOptions& options);

// The sequential stop of LyapunovOptions: the number of completed blocks of log_growth (blocks
// of num_intervals / num_blocks intervals) when they settle the exponent beyond stop_above /
// stop_below, else 0.
int settled_blocks(const std::vector<double>& log_growth, const LyapunovOptions& options);

// Generic driver. State is any copyable type; the caller supplies
//   advance(State&)                                  one renormalisation interval,
//   distance(const State&, const State&) -> double   e.g. a nondimensional Euclidean norm,
//   rescale(State& perturbed, const State& reference, double factor)
//                                perturbed = reference + factor (perturbed - reference).
// `perturbed` may be at any non-zero distance: it is rescaled to d0 first. A non-finite
// distance stops the run (status non_finite); a zero distance (d0 below the state's round-off)
// stops it with status invalid_argument. Both keep the statistics of the completed intervals.
template <class State, class Advance, class Distance, class Rescale>
LyapunovResult largest_lyapunov(State reference, State perturbed, Advance&& advance,
                                Distance&& distance, Rescale&& rescale,
                                const LyapunovOptions& options = {}) {
  LyapunovResult bad;
  const double d0 = options.initial_separation;
  if (!(d0 > 0.0) || options.num_transient < 0 || options.num_intervals < 1 ||
      options.num_blocks < 2 || options.num_intervals < options.num_blocks ||
      !(options.interval_length > 0.0)) {
    return fail(bad, Status::invalid_argument,
                "need initial_separation > 0, num_transient >= 0, num_intervals >= num_blocks "
                ">= 2, interval_length > 0");
  }
  double d = distance(reference, perturbed);
  if (!std::isfinite(d) || !(d > 0.0)) {
    return fail(bad, Status::invalid_argument,
                "the perturbed state must differ (finitely) from the reference");
  }
  rescale(perturbed, reference, d0 / d);

  std::vector<double> log_growth;
  log_growth.reserve(static_cast<std::size_t>(options.num_intervals));
  const int total = options.num_transient + options.num_intervals;
  for (int i = 0; i < total; ++i) {
    advance(reference);
    advance(perturbed);
    d = distance(reference, perturbed);
    if (!std::isfinite(d) || !(d > 0.0)) {
      LyapunovResult partial = summarise_log_growth(log_growth, options);
      return fail(partial, std::isfinite(d) ? Status::invalid_argument : Status::non_finite,
                  (std::isfinite(d) ? "separation fell to zero (d0 below round-off?)"
                                    : "a trajectory diverged") +
                      std::string(" at interval ") + std::to_string(i));
    }
    if (i >= options.num_transient) log_growth.push_back(std::log(d / d0));
    rescale(perturbed, reference, d0 / d);
    if (i >= options.num_transient) {
      if (const int blocks = settled_blocks(log_growth, options); blocks > 0) {
        LyapunovOptions done = options;
        done.num_blocks = blocks;
        return summarise_log_growth(log_growth, done);
      }
    }
  }
  return summarise_log_growth(log_growth, options);
}

// Tangent-vector version (docs/physics.md §5.2(a), variational form): the caller integrates
// the variational equations w' = J(t, y) w along the reference and supplies
//   next_log_growth() -> double   ln(|w_k| / |w_{k-1}|) of interval k, renormalising w itself,
// the limit d0 -> 0 of ln(d_k / d0) above, with the same transient, averaging, blocks and
// sequential stop. A non-finite value stops the run (status non_finite) with the statistics of
// the completed intervals.
template <class NextLogGrowth>
LyapunovResult largest_lyapunov_tangent(NextLogGrowth&& next_log_growth,
                                        const LyapunovOptions& options = {}) {
  LyapunovResult bad;
  if (options.num_transient < 0 || options.num_intervals < 1 || options.num_blocks < 2 ||
      options.num_intervals < options.num_blocks || !(options.interval_length > 0.0)) {
    return fail(bad, Status::invalid_argument,
                "need num_transient >= 0, num_intervals >= num_blocks >= 2, interval_length > 0");
  }
  std::vector<double> log_growth;
  log_growth.reserve(static_cast<std::size_t>(options.num_intervals));
  const int total = options.num_transient + options.num_intervals;
  for (int i = 0; i < total; ++i) {
    const double g = next_log_growth();
    if (!std::isfinite(g)) {
      LyapunovResult partial = summarise_log_growth(log_growth, options);
      return fail(partial, Status::non_finite,
                  "the tangent integration failed at interval " + std::to_string(i));
    }
    if (i < options.num_transient) continue;
    log_growth.push_back(g);
    if (const int blocks = settled_blocks(log_growth, options); blocks > 0) {
      LyapunovOptions done = options;
      done.num_blocks = blocks;
      return summarise_log_growth(log_growth, done);
    }
  }
  return summarise_log_growth(log_growth, options);
}

// Plain-map version: x_{k+1} = map(x_k) with map: const Eigen::VectorXd& -> Eigen::VectorXd,
// Euclidean distance, perturbation along (1, ..., 1) / sqrt(dim); one interval = one iterate.
template <class Map>
LyapunovResult largest_lyapunov_map(Map&& map, const Eigen::VectorXd& x0,
                                    const LyapunovOptions& options = {}) {
  if (x0.size() < 1 || !x0.allFinite()) {
    LyapunovResult bad;
    return fail(bad, x0.size() < 1 ? Status::invalid_argument : Status::non_finite,
                "the initial state must be non-empty and finite");
  }
  const Eigen::VectorXd direction =
      Eigen::VectorXd::Ones(x0.size()) / std::sqrt(static_cast<double>(x0.size()));
  return largest_lyapunov(
      x0, Eigen::VectorXd(x0 + options.initial_separation * direction),
      [&map](Eigen::VectorXd& x) { x = map(std::as_const(x)); },
      [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).norm(); },
      [](Eigen::VectorXd& p, const Eigen::VectorXd& r, double factor) { p = r + factor * (p - r); },
      options);
}

}  // namespace rotordem::core::analysis
