// Period-n detection on a sequence of Poincare points, with a transient guard.
//
// Method (docs/physics.md §5.1). P_0 ... P_{N-1} are the once-per-revolution samples of the observed
// element, nondimensionalised by the caller (positions / C, velocities / (C omega)), one per row
// of an N x d matrix. With the residual
//
//   r_n(k) = ||P_{k+n} - P_k||_inf,   k = 0 ... N-n-1,
//
// the motion is Period-n for the smallest n <= n_max with max_k r_n(k) < tol (the "mismatch").
// A second, noise-tolerant opinion clusters the points by single linkage with radius r_c: n
// clusters, a cluster visit sequence periodic with period n, every cluster's spread <= r_c/2.
//
// Transient guard. A slowly converging Period-1 near a flip (multiplier mu ~ -1) gives
// P_k = P* + A mu^k: r_2 = |A| |mu|^k (1 - mu^2) passes the tolerance long before
// r_1 = |A| |mu|^k |1 - mu| does, and a naive test reports Period-2. Likewise an oscillatory
// transient near a Neimark-Sacker point masquerades as P3, P4... The guard looks at how each
// residual evolves over the window: split r_m into kGuardBlocks blocks, take each block's
// maximum q_i (the envelope); a residual is contracting when the q_i fall strictly from block to
// block, by more than kGuardMinDecay overall, and the least-squares fit q_i ~ a + b rho^{s_i}
// (s_i the block start; variable projection: linear in a, b, a 1-D search over rho) tends to a
// limit |a| < tol (an orbit converging to a longer period has r_m decaying to a > 0). A contracting
// r_m with m < n means the orbit is still converging to Period-m: the verdict is not_converged with
// the contraction rate rho (an estimate of the modulus of the slowest Floquet multiplier of the
// m-th iterate per iterate) and the number of further iterates until r_m < tol. A contracting r_n
// itself (within tolerance) is reported but does not change the verdict; converged() refuses it
// until r_n is kSettledFraction below tol.
//
// Rotation number (docs/physics.md §5.1 pitfall iii). In a plane (u, v) of the state the points wind
// around their centroid; with theta_k their polar angle and the increments
// dtheta_k = wrap(theta_{k+1} - theta_k) in (-pi, pi], the rotation number is
// mean(dtheta) / (2 pi) mod 1, in [0, 1). For a Period-n set it is exactly w/n (w the winding of
// one cycle); for a torus it is the irrational winding of the section curve. Counter-clockwise
// (u towards v) is positive, so a clockwise 0.382 reads 0.618. Steps near half a turn are
// ambiguous on a distorted curve (some wrap to -pi, some to +pi): rotation numbers near 1/2 are
// then unreliable, except for an exact P-2 (1/2). The same angles give the closed-curve test used
// to confirm quasi-periodic motion: sorted by angle, the points lie on a closed curve when the
// radius varies little between angular neighbours and no angular gap is large.
//
// Symbols: N points, d coordinates, n period, m a shorter period, tol the P-n tolerance
// (nondimensional), r_c the clustering radius, rho the contraction rate per iterate [-].
#pragma once

#include <numbers>
#include <string>
#include <vector>

#include "core/analysis/common.h"
#include "core/analysis/fraction.h"

namespace rotordem::core::analysis {

// Guard blocks: iid noise gives 8 strictly falling block maxima with probability 1/8! = 2.5e-5.
inline constexpr int kGuardBlocks = 8;
// A contracting residual must lose at least 1% over the window: smaller trends are noise-level.
inline constexpr double kGuardMinDecay = 0.99;
// Residuals below this (relative to max(1, max |P|)) are round-off: neither trend nor mismatch.
inline constexpr double kRoundoffFloor = 1e-12;
// Closed curve: 95% of angular neighbours differ in radius by < 5% of the set's extent.
inline constexpr double kClosedCurveRoughness = 0.05;
// Closed curve: no angular gap above 2 pi / 32, i.e. at least ~32 distinct angles (else a P-n set).
inline constexpr double kClosedCurveMaxGap = 2.0 * std::numbers::pi / 32.0;
// Quantile of the neighbour radius jumps used for the roughness (tolerates a few outliers).
inline constexpr double kRoughnessQuantile = 0.95;

struct PeriodOptions {
  int max_period = 16;             // n_max (docs/physics.md §5.1)
  double tolerance = 1e-6;         // tol on ||P_{k+n} - P_k||_inf, nondimensional (RK4 value)
  int min_points_per_period = 16;  // n is tested only if N >= this * n (docs/physics.md advises 64)
  double scale = 0.0;              // orbit diameter for r_c; 0 = extent of the Poincare set
  double cluster_radius = 1e-3;    // r_c / scale (docs/physics.md: 1e-3 ... 1e-2); r_c >= tol
  int plane_u = 0;                 // column of the first in-plane coordinate (rotation number)
  int plane_v = 1;                 // column of the second
};

enum class PeriodVerdict {
  periodic,       // the P-n test passes and no shorter residual is contracting
  not_converged,  // a residual is contracting: a transient towards Period-`period`
  not_periodic,   // no n <= max_period passes and no residual is contracting
};

const char* to_string(PeriodVerdict verdict);

// Geometric decay of one residual r_m(k) over the window (see the guard above).
struct Contraction {
  bool detected = false;
  int period = 0;                        // m
  double rate = 0.0;                     // rho per iterate, < 1 when detected [-]
  double limit = 0.0;                    // extrapolated lim r_m (a), nondimensional
  double residual_end = 0.0;             // r_m at the end of the window
  double iterations_to_tolerance = 0.0;  // further iterates until r_m < tol (0 if already)
};

struct Winding {
  Status status = Status::insufficient_data;
  std::string reason;
  double rotation_number = 0.0;  // [0, 1), turns per iterate around the centroid
  Fraction fraction;             // nearest p/q with q <= 16
  double max_angular_gap = 0.0;  // [rad] largest gap between sorted polar angles
  double roughness = 0.0;        // kRoughnessQuantile of |r_{i+1} - r_i| / extent, angle-sorted
  bool on_closed_curve = false;  // roughness and gap below kClosedCurve*
};

struct ClusterResult {
  Status status = Status::insufficient_data;
  std::string reason;
  double radius = 0.0;  // r_c used, nondimensional
  int num_clusters = 0;
  double max_spread = 0.0;  // max over clusters of max ||P - centroid||_inf
  int visit_period = 0;     // smallest n <= max_period with label_{k+n} = label_k (0 = none)
  bool periodic = false;    // num_clusters == visit_period and max_spread <= r_c / 2
  std::vector<int> labels;  // cluster of each point, numbered in order of first visit
};

struct PeriodResult {
  Status status = Status::insufficient_data;
  std::string reason;
  PeriodVerdict verdict = PeriodVerdict::not_periodic;
  int period = 0;         // periodic: n; not_converged: the limit period m; else 0
  double mismatch = 0.0;  // max_k r_period(k) (r_best_period when period == 0)
  int best_period = 0;    // the tested n with the smallest mismatch
  double best_mismatch = 0.0;
  double tolerance = 0.0;          // tol used
  int num_tested = 0;              // n = 1 ... num_tested were tested (short windows test fewer)
  std::vector<double> mismatches;  // [n - 1] = max_k r_n(k)
  Contraction contraction;         // not_converged: the converging residual; periodic: r_n if
                                   // still contracting within tolerance; else not detected
  ClusterResult clusters;          // the second opinion
  Winding winding;                 // rotation number and closed-curve test (needs d >= 2)
};

// Period-n test with the transient guard, clustering and winding. Needs
// N >= options.min_points_per_period points.
PeriodResult detect_period(const PointsView& points, const PeriodOptions& options = {});

// Single-linkage clustering with radius `radius` (> 0), visit period up to max_period.
ClusterResult cluster_points(const PointsView& points, double radius, int max_period);

// Rotation number and closed-curve test in the plane of columns (u, v). Needs >= 3 points and a
// non-degenerate plane extent.
Winding winding(const PointsView& points, int u, int v);

// The contraction test of one residual series r (see the guard); tol is the P-n tolerance and
// floor the round-off level below which values count as zero.
Contraction residual_contraction(const std::vector<double>& r, double tol, double floor);

// ----- Early stop of the transient -----------------------------------------------------------

enum class ConvergenceVerdict {
  periodic,    // Period-n, no residual contracting, both halves of the window agree
  stationary,  // no period, nothing contracting, both halves statistically alike (QP, chaos)
  transient,   // anything else: keep simulating
};

const char* to_string(ConvergenceVerdict verdict);

// converged() accepts a Period-n whose own residual still contracts only once that residual is
// this far below tol: two decades of margin, so the verdict cannot flip while the rest decays.
inline constexpr double kSettledFraction = 1e-2;
// A stationary window: the sliced W1 distance of its halves is below this fraction of their
// extent (chaotic clouds of 64-128 points sit near 0.02-0.05 of it).
inline constexpr double kStationaryDistance = 0.1;

struct ConvergenceCheck {
  Status status = Status::insufficient_data;
  std::string reason;
  ConvergenceVerdict verdict = ConvergenceVerdict::transient;
  bool converged = false;                // verdict != transient
  int period = 0;                        // periodic: n; transient towards Period-m: m; else 0
  double mismatch = 0.0;                 // max_k r_n(k) of the full window
  double contraction_rate = 0.0;         // rho of the contracting residual (0 = none)
  double iterations_to_tolerance = 0.0;  // extrapolated, when contracting
  double half_distance = 0.0;            // stationary test: sliced W1 of the halves / extent
};

// Call on the latest window of Poincare points (e.g. the last 2 x 64 n_max revolutions, at
// least 2 x min_points_per_period) after the minimum discard; stop the transient when
// `converged`. Periodic needs the same Period-n on the whole window and on each half, no
// contracting shorter residual, and its own residual either not contracting or settled below
// kSettledFraction * tol at the window's end; stationary needs no period, no contracting
// residual and halves closer than kStationaryDistance.
ConvergenceCheck converged(const PointsView& window, const PeriodOptions& options = {});

}  // namespace rotordem::core::analysis
