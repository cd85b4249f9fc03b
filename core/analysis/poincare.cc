#include "core/analysis/poincare.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/analysis/wasserstein.h"

namespace rotordem::core::analysis {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// A half-turn step must count as +1/2 whatever its round-off sign (a P-2 set winds by 1/2).
constexpr double kHalfTurnSlack = 1e-9;

// Round-off level of a point set: kRoundoffFloor relative to max(1, max |P|).
double roundoff_floor(const PointsView& points) {
  const double scale = points.size() > 0 ? points.cwiseAbs().maxCoeff() : 0.0;
  return kRoundoffFloor * std::max(1.0, scale);
}

// r_n(k) = ||P_{k+n} - P_k||_inf for k = 0 ... N-n-1.
std::vector<double> residual(const PointsView& points, int n) {
  const Eigen::Index num_points = points.rows();
  std::vector<double> r(static_cast<std::size_t>(num_points - n));
  for (Eigen::Index k = 0; k + n < num_points; ++k) {
    r[static_cast<std::size_t>(k)] = row_distance(points, k + n, k);
  }
  return r;
}

// Smallest n in [1, max_n] with labels[k + n] == labels[k] for all k; 0 if none.
int sequence_period(const std::vector<int>& labels, int max_n) {
  const int num = static_cast<int>(labels.size());
  for (int n = 1; n <= max_n && n < num; ++n) {
    bool ok = true;
    for (int k = 0; k + n < num && ok; ++k) ok = labels[k + n] == labels[k];
    if (ok) return n;
  }
  return 0;
}

// Least-squares fit q_b ~ a + b exp(-u (s_b - s_0)) for one u: returns the residual sum of
// squares and stores a, b.
double envelope_sse(const std::array<double, kGuardBlocks>& q,
                    const std::array<double, kGuardBlocks>& s, double u, double& a, double& b) {
  std::array<double, kGuardBlocks> x{};
  double mean_x = 0.0, mean_q = 0.0;
  for (int i = 0; i < kGuardBlocks; ++i) {
    x[i] = std::exp(-u * (s[i] - s[0]));
    mean_x += x[i] / kGuardBlocks;
    mean_q += q[i] / kGuardBlocks;
  }
  double sxx = 0.0, sxq = 0.0;
  for (int i = 0; i < kGuardBlocks; ++i) {
    sxx += (x[i] - mean_x) * (x[i] - mean_x);
    sxq += (x[i] - mean_x) * (q[i] - mean_q);
  }
  b = sxx > 0.0 ? sxq / sxx : 0.0;
  a = mean_q - b * mean_x;
  double sse = 0.0;
  for (int i = 0; i < kGuardBlocks; ++i) sse += (q[i] - a - b * x[i]) * (q[i] - a - b * x[i]);
  return sse;
}

struct EnvelopeFit {
  double u = 0.0;  // -ln rho per iterate
  double a = 0.0;  // limit
};

// Variable projection over u in [1e-7, 50 u_block] (rho from 1 - 1e-7 down to a decay of e^-50
// per block): a log-spaced grid, then golden-section refinement around the best grid point.
EnvelopeFit fit_envelope(const std::array<double, kGuardBlocks>& q,
                         const std::array<double, kGuardBlocks>& s, double u_block) {
  constexpr int kGrid = 400;
  const double lo = std::log(1e-7), hi = std::log(50.0 * u_block);
  double a = 0.0, b = 0.0;
  int best = 0;
  double best_sse = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kGrid; ++i) {
    const double sse = envelope_sse(q, s, std::exp(lo + (hi - lo) * i / kGrid), a, b);
    if (sse < best_sse) {
      best_sse = sse;
      best = i;
    }
  }
  double left = lo + (hi - lo) * std::max(best - 1, 0) / kGrid;
  double right = lo + (hi - lo) * std::min(best + 1, kGrid) / kGrid;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 60; ++it) {
    const double m1 = right - g * (right - left);
    const double m2 = left + g * (right - left);
    if (envelope_sse(q, s, std::exp(m1), a, b) < envelope_sse(q, s, std::exp(m2), a, b)) {
      right = m2;
    } else {
      left = m1;
    }
  }
  EnvelopeFit fit;
  fit.u = std::exp(0.5 * (left + right));
  envelope_sse(q, s, fit.u, fit.a, b);
  return fit;
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];  // path halving
    i = parent[i];
  }
  return i;
}

}  // namespace

const char* to_string(PeriodVerdict verdict) {
  switch (verdict) {
    case PeriodVerdict::periodic:
      return "periodic";
    case PeriodVerdict::not_converged:
      return "not_converged";
    case PeriodVerdict::not_periodic:
      return "not_periodic";
  }
  return "unknown";
}

const char* to_string(ConvergenceVerdict verdict) {
  switch (verdict) {
    case ConvergenceVerdict::periodic:
      return "periodic";
    case ConvergenceVerdict::stationary:
      return "stationary";
    case ConvergenceVerdict::transient:
      return "transient";
  }
  return "unknown";
}

Contraction residual_contraction(const std::vector<double>& r, double tol, double floor) {
  Contraction c;
  const std::size_t num = r.size();
  if (num < 2 * static_cast<std::size_t>(kGuardBlocks) || r.empty()) return c;
  c.residual_end = r.back();

  // Envelope: the maximum of each block and where the block starts.
  std::array<double, kGuardBlocks> q{};
  std::array<double, kGuardBlocks> s{};
  for (int b = 0; b < kGuardBlocks; ++b) {
    const std::size_t begin = num * static_cast<std::size_t>(b) / kGuardBlocks;
    const std::size_t end = num * static_cast<std::size_t>(b + 1) / kGuardBlocks;
    q[b] = *std::max_element(r.begin() + static_cast<std::ptrdiff_t>(begin),
                             r.begin() + static_cast<std::ptrdiff_t>(end));
    s[b] = static_cast<double>(begin);
  }
  if (q[0] <= floor) return c;
  for (int b = 1; b < kGuardBlocks; ++b) {
    if (q[b] > floor && q[b] >= q[b - 1]) return c;  // not strictly falling
  }
  if (std::max(q[kGuardBlocks - 1], floor) > kGuardMinDecay * q[0]) return c;

  // Rate and limit together: q_b ~ a + b rho^(s_b - s_0), linear in (a, b) for a given rho, so
  // a 1-D search over u = -ln rho (variable projection) finds the least-squares fit. A sequence
  // decaying towards a non-zero residual (an orbit converging to a longer period) then shows a
  // limit a >= tol instead of being forced through zero.
  const EnvelopeFit fit = fit_envelope(q, s, 1.0 / (s[1] - s[0]));
  c.rate = std::exp(-fit.u);
  c.limit = fit.a;
  // |a| < tol: converging to Period-m. a >= tol: to a longer period. a <= -tol: no decay to a
  // limit at all (e.g. a linear drift, which an almost-flat exponential fits with a << 0).
  if (!(c.rate < 1.0) || !(std::abs(c.limit) < tol)) return c;

  c.detected = true;
  c.iterations_to_tolerance =
      c.residual_end > tol ? std::log(tol / c.residual_end) / std::log(c.rate) : 0.0;
  return c;
}

ClusterResult cluster_points(const PointsView& points, double radius, int max_period) {
  ClusterResult res;
  res.radius = radius;
  const auto num_points = static_cast<int>(points.rows());
  if (!(radius > 0.0) || max_period < 1) {
    return fail(res, Status::invalid_argument, "cluster radius must be > 0 and max_period >= 1");
  }
  if (!all_finite(points)) {
    return fail(res, Status::non_finite, kNonFinitePoints);
  }
  if (num_points < 2) {
    return fail(res, Status::insufficient_data, "clustering needs at least 2 points");
  }

  std::vector<int> parent(static_cast<std::size_t>(num_points));
  std::iota(parent.begin(), parent.end(), 0);
  for (int i = 0; i < num_points; ++i) {
    for (int j = i + 1; j < num_points; ++j) {
      if (row_distance(points, i, j) < radius) {
        const int a = find_root(parent, i);
        const int b = find_root(parent, j);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
  }

  // Number the clusters in order of first visit.
  std::vector<int> number_of_root(static_cast<std::size_t>(num_points), -1);
  res.labels.resize(static_cast<std::size_t>(num_points));
  for (int i = 0; i < num_points; ++i) {
    const int root = find_root(parent, i);
    if (number_of_root[root] < 0) number_of_root[root] = res.num_clusters++;
    res.labels[i] = number_of_root[root];
  }

  Eigen::MatrixXd centroid = Eigen::MatrixXd::Zero(res.num_clusters, points.cols());
  Eigen::VectorXd count = Eigen::VectorXd::Zero(res.num_clusters);
  for (int i = 0; i < num_points; ++i) {
    centroid.row(res.labels[i]) += points.row(i);
    count(res.labels[i]) += 1.0;
  }
  for (int c = 0; c < res.num_clusters; ++c) centroid.row(c) /= count(c);
  for (int i = 0; i < num_points; ++i) {
    res.max_spread = std::max(
        res.max_spread, (points.row(i) - centroid.row(res.labels[i])).lpNorm<Eigen::Infinity>());
  }

  res.visit_period = sequence_period(res.labels, max_period);
  res.periodic = res.visit_period > 0 && res.visit_period == res.num_clusters &&
                 res.max_spread <= 0.5 * radius;
  res.status = Status::ok;
  return res;
}

Winding winding(const PointsView& points, int u, int v) {
  Winding w;
  const auto num_points = static_cast<std::size_t>(points.rows());
  if (u < 0 || v < 0 || u >= points.cols() || v >= points.cols() || u == v) {
    return fail(w, Status::invalid_argument,
                "plane columns must be two distinct columns of the point set");
  }
  if (!all_finite(points)) {
    return fail(w, Status::non_finite, kNonFinitePoints);
  }
  if (num_points < 3) {
    return fail(w, Status::insufficient_data, "winding needs at least 3 points");
  }
  Eigen::MatrixXd plane(points.rows(), 2);
  plane.col(0) = points.col(u);
  plane.col(1) = points.col(v);
  const double plane_extent = extent(plane);
  if (!(plane_extent > roundoff_floor(plane))) {
    return fail(w, Status::insufficient_data,
                "the points do not spread in the plane (a fixed point has no winding)");
  }

  const Eigen::RowVector2d centre = plane.colwise().mean();
  std::vector<double> theta(num_points), radius(num_points);
  for (std::size_t k = 0; k < num_points; ++k) {
    const Eigen::RowVector2d p = plane.row(static_cast<Eigen::Index>(k)) - centre;
    theta[k] = std::atan2(p(1), p(0));
    radius[k] = p.norm();
  }

  double sum = 0.0;
  for (std::size_t k = 0; k + 1 < num_points; ++k) {
    double step = std::remainder(theta[k + 1] - theta[k], kTwoPi);   // into [-pi, pi]
    if (step <= -std::numbers::pi + kHalfTurnSlack) step += kTwoPi;  // (-pi, pi]: P-2 is 1/2
    sum += step;
  }
  double rho = sum / static_cast<double>(num_points - 1) / kTwoPi;
  rho -= std::floor(rho);
  if (rho >= 1.0) rho = 0.0;
  w.rotation_number = rho;
  w.fraction = nearest_fraction(rho, 16);

  std::vector<std::size_t> order(num_points);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return theta[a] < theta[b]; });
  std::vector<double> jumps(num_points);
  for (std::size_t i = 0; i < num_points; ++i) {
    const std::size_t a = order[i];
    const std::size_t b = order[(i + 1) % num_points];
    const double gap = i + 1 < num_points ? theta[b] - theta[a] : theta[b] + kTwoPi - theta[a];
    w.max_angular_gap = std::max(w.max_angular_gap, gap);
    jumps[i] = std::abs(radius[b] - radius[a]) / plane_extent;
  }
  w.roughness = quantile(std::move(jumps), kRoughnessQuantile);
  w.on_closed_curve = w.roughness < kClosedCurveRoughness && w.max_angular_gap < kClosedCurveMaxGap;
  w.status = Status::ok;
  return w;
}

PeriodResult detect_period(const PointsView& points, const PeriodOptions& options) {
  PeriodResult res;
  res.tolerance = options.tolerance;
  const auto num_points = static_cast<int>(points.rows());
  if (options.max_period < 1 || !(options.tolerance > 0.0) || options.min_points_per_period < 2 ||
      !(options.cluster_radius > 0.0) || !(options.scale >= 0.0)) {
    return fail(res, Status::invalid_argument,
                "need max_period >= 1, tolerance > 0, min_points_per_period >= 2, "
                "cluster_radius > 0, scale >= 0");
  }
  if (points.cols() < 1) {
    return fail(res, Status::invalid_argument, "Poincare points need at least one coordinate");
  }
  if (!all_finite(points)) {
    return fail(res, Status::non_finite, kNonFinitePoints);
  }
  if (num_points < options.min_points_per_period) {
    return fail(res, Status::insufficient_data,
                std::to_string(num_points) + " Poincare points; the Period-n test needs at least " +
                    std::to_string(options.min_points_per_period) + " per period");
  }

  const double tol = options.tolerance;
  const double floor = roundoff_floor(points);
  res.num_tested = std::min(options.max_period, num_points / options.min_points_per_period);
  std::vector<std::vector<double>> r(static_cast<std::size_t>(res.num_tested));
  int first_passing = 0;
  for (int n = 1; n <= res.num_tested; ++n) {
    r[n - 1] = residual(points, n);
    const double mismatch = *std::max_element(r[n - 1].begin(), r[n - 1].end());
    res.mismatches.push_back(mismatch);
    if (res.best_period == 0 || mismatch < res.best_mismatch) {
      res.best_period = n;
      res.best_mismatch = mismatch;
    }
    if (first_passing == 0 && mismatch < tol) first_passing = n;
  }

  // Guard: a contracting shorter residual means the orbit is still converging to that period.
  const int num_guarded = first_passing > 0 ? first_passing - 1 : res.num_tested;
  for (int m = 1; m <= num_guarded; ++m) {
    Contraction c = residual_contraction(r[m - 1], tol, floor);
    if (c.detected) {
      c.period = m;
      res.verdict = PeriodVerdict::not_converged;
      res.period = m;
      res.mismatch = res.mismatches[m - 1];
      res.contraction = c;
      break;
    }
  }
  if (res.verdict != PeriodVerdict::not_converged) {
    if (first_passing > 0) {
      res.verdict = PeriodVerdict::periodic;
      res.period = first_passing;
      res.mismatch = res.mismatches[first_passing - 1];
      Contraction c = residual_contraction(r[first_passing - 1], tol, floor);
      if (c.detected) {
        c.period = first_passing;
        res.contraction = c;
      }
    } else {
      res.verdict = PeriodVerdict::not_periodic;
      res.mismatch = res.best_mismatch;
    }
  }

  const double scale = options.scale > 0.0 ? options.scale : extent(points);
  res.clusters =
      cluster_points(points, std::max(options.cluster_radius * scale, tol), options.max_period);
  if (points.cols() >= 2) {
    res.winding = winding(points, options.plane_u, options.plane_v);
  } else {
    res.winding.reason = "winding needs a plane (at least 2 coordinates)";
  }
  res.status = Status::ok;
  return res;
}

ConvergenceCheck converged(const PointsView& window, const PeriodOptions& options) {
  ConvergenceCheck out;
  const PeriodResult full = detect_period(window, options);
  out.status = full.status;
  out.reason = full.reason;
  if (full.status != Status::ok) return out;
  out.mismatch = full.mismatch;
  out.period = full.period;
  if (full.contraction.detected) {
    out.contraction_rate = full.contraction.rate;
    out.iterations_to_tolerance = full.contraction.iterations_to_tolerance;
  }

  const Eigen::Index half = window.rows() / 2;
  switch (full.verdict) {
    case PeriodVerdict::not_converged:
      out.reason = "residual of Period-" + std::to_string(full.period) + " still contracting";
      return out;
    case PeriodVerdict::periodic: {
      if (full.contraction.detected &&
          full.contraction.residual_end > kSettledFraction * full.tolerance) {
        out.reason = "Period-" + std::to_string(full.period) +
                     " within tolerance but its residual is still contracting near it";
        return out;
      }
      for (const PeriodResult& h : {detect_period(window.topRows(half), options),
                                    detect_period(window.bottomRows(half), options)}) {
        if (h.status != Status::ok || h.num_tested < full.period) continue;  // half too short
        if (h.verdict != PeriodVerdict::periodic || h.period != full.period) {
          out.reason = "the two halves of the window disagree on the period";
          return out;
        }
      }
      out.verdict = ConvergenceVerdict::periodic;
      out.converged = true;
      out.reason = "Period-" + std::to_string(full.period) + " converged";
      return out;
    }
    case PeriodVerdict::not_periodic: {
      const double window_extent = extent(window);
      const WassersteinResult d = sliced_wasserstein(window.topRows(half), window.bottomRows(half));
      if (d.status != Status::ok || !(window_extent > 0.0)) {
        out.reason = "no period and the halves cannot be compared: " + d.reason;
        return out;
      }
      out.half_distance = d.distance / window_extent;
      if (out.half_distance < kStationaryDistance) {
        out.verdict = ConvergenceVerdict::stationary;
        out.converged = true;
        out.reason = "no period up to " + std::to_string(full.num_tested) +
                     ", both halves of the window statistically alike";
      } else {
        out.reason = "no period and the halves of the window differ";
      }
      return out;
    }
  }
  return out;
}

}  // namespace rotordem::core::analysis
