#include "reference/floquet.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace rotordem::reference {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Revolutions of plain integration from the static equilibrium before the first Newton solve;
// enough for the stable P1 orbit at the sweep start to attract the state into Newton's basin.
constexpr int kStartTransientRevs = 300;
// Backtracking halves a Newton step at most this many times when the residual grows.
constexpr int kMaxBacktracks = 8;
// Amplitudes (along the critical eigenvector, units of C) tried to jump onto a doubled branch.
constexpr double kBranchSwitchAmplitudes[] = {1e-3, 3e-3, 1e-2, 3e-2, 1e-1};
// Fallback for branch switching: revolutions of plain integration from the perturbed orbit.
constexpr int kBranchSwitchTransientRevs = 1000;
// A branch-switch result closer than this to the parent orbit (or a fixed point of the parent's
// map) is the parent orbit found again, not the doubled one [units of C, C omega].
constexpr double kDistinctOrbitTolerance = 1e-6;
// Initial push along the critical direction for the transient fallback [units of C].
constexpr double kBranchSwitchKick = 1e-3;
// A branch whose last converged orbit has a real multiplier within this of +1 ended at a fold.
constexpr double kFoldMultiplierDistance = 0.1;

struct UnstableCounts {
  int real_below_minus_one = 0;  // real multipliers < -1
  int real_above_one = 0;        // real multipliers > 1
  int complex_outside = 0;       // complex (non-real) multipliers with |mu| > 1
  int total() const { return real_below_minus_one + real_above_one + complex_outside; }
};

// Eigen returns an exact zero imaginary part for real eigenvalues (1x1 Schur blocks).
bool is_real(const std::complex<double>& m) { return m.imag() == 0.0; }

UnstableCounts count_unstable(const Multipliers& mu) {
  UnstableCounts c;
  for (const std::complex<double>& m : mu) {
    if (std::abs(m) <= 1.0) continue;
    if (!is_real(m)) {
      ++c.complex_outside;
    } else if (m.real() < 0.0) {
      ++c.real_below_minus_one;
    } else {
      ++c.real_above_one;
    }
  }
  return c;
}

// Signed distance |mu| - 1 of the multiplier of the given crossing type nearest the unit circle.
double crossing_value(const Multipliers& mu, Crossing type) {
  double best = kNaN;
  for (const std::complex<double>& m : mu) {
    const bool matches = type == Crossing::neimark_sacker    ? !is_real(m)
                         : type == Crossing::period_doubling ? is_real(m) && m.real() < 0.0
                                                             : is_real(m) && m.real() > 0.0;
    if (!matches) continue;
    const double g = std::abs(m) - 1.0;
    if (std::isnan(best) || std::abs(g) < std::abs(best)) best = g;
  }
  return best;
}

Multipliers sorted_eigenvalues(const Matrix4& m) {
  const Eigen::EigenSolver<Matrix4> solver(m, false);
  Multipliers mu = solver.eigenvalues();
  std::sort(mu.begin(), mu.end(), [](const std::complex<double>& a, const std::complex<double>& b) {
    return std::abs(a) > std::abs(b);
  });
  return mu;
}

// Real eigenvector of the real negative multiplier nearest -1 (zero if there is none).
State4 period_doubling_direction(const Matrix4& m) {
  const Eigen::EigenSolver<Matrix4> solver(m, true);
  State4 best = State4::Zero();
  double best_distance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    const std::complex<double> mu = solver.eigenvalues()[i];
    if (!is_real(mu) || mu.real() >= 0.0) continue;
    const double distance = std::abs(mu.real() + 1.0);
    if (distance < best_distance) {
      best_distance = distance;
      best = solver.eigenvectors().col(i).real().normalized();
    }
  }
  return best;
}

JournalModel model_at(const RigParameters& rig, double speed_rpm) {
  return make_journal_model(rig, rpm_to_rad_per_s(speed_rpm));
}

SweepPoint solve_at(const RigParameters& rig, double speed_rpm, const State4& guess,
                    const ShootingOptions& options) {
  SweepPoint p;
  p.speed_rpm = speed_rpm;
  p.orbit = shoot_orbit(model_at(rig, speed_rpm), guess, options);
  return p;
}

State4 interpolate(const SweepPoint& a, const SweepPoint& b, double speed_rpm) {
  const double t = (speed_rpm - a.speed_rpm) / (b.speed_rpm - a.speed_rpm);
  return a.orbit.state + t * (b.orbit.state - a.orbit.state);
}

// Bisection on the number of unstable multipliers between two converged sweep points, then a
// secant step on the crossing multiplier.
StabilityChange locate_change(const RigParameters& rig, SweepPoint lo, SweepPoint hi,
                              const SweepOptions& options) {
  const int n_lo = lo.orbit.num_unstable();
  while (hi.speed_rpm - lo.speed_rpm > options.locate_tolerance_rpm) {
    const double mid_rpm = 0.5 * (lo.speed_rpm + hi.speed_rpm);
    const SweepPoint mid = solve_at(rig, mid_rpm, interpolate(lo, hi, mid_rpm), options.shooting);
    if (!mid.orbit.converged) break;
    (mid.orbit.num_unstable() == n_lo ? lo : hi) = mid;
  }
  const UnstableCounts c_lo = count_unstable(lo.orbit.multipliers);
  const UnstableCounts c_hi = count_unstable(hi.orbit.multipliers);
  const int d_pd = std::abs(c_hi.real_below_minus_one - c_lo.real_below_minus_one);
  const int d_fold = std::abs(c_hi.real_above_one - c_lo.real_above_one);
  const int d_ns = std::abs(c_hi.complex_outside - c_lo.complex_outside);

  StabilityChange change;
  change.type = Crossing::period_doubling;
  if (d_fold > d_pd) change.type = Crossing::fold;
  if (d_ns > std::max(d_pd, d_fold)) change.type = Crossing::neimark_sacker;
  change.bracket_rpm = hi.speed_rpm - lo.speed_rpm;
  change.num_unstable_below = c_lo.total();
  change.num_unstable_above = c_hi.total();
  change.stability_lost = c_hi.total() > c_lo.total();
  change.stable_below = c_lo.total() == 0;
  change.stable_above = c_hi.total() == 0;

  change.speed_rpm = 0.5 * (lo.speed_rpm + hi.speed_rpm);
  const double g_lo = crossing_value(lo.orbit.multipliers, change.type);
  const double g_hi = crossing_value(hi.orbit.multipliers, change.type);
  if (std::isfinite(g_lo) && std::isfinite(g_hi) && g_lo * g_hi < 0.0) {
    change.speed_rpm = lo.speed_rpm + (hi.speed_rpm - lo.speed_rpm) * g_lo / (g_lo - g_hi);
  }
  const SweepPoint at =
      solve_at(rig, change.speed_rpm, interpolate(lo, hi, change.speed_rpm), options.shooting);
  const PeriodicOrbit& orbit = at.orbit.converged ? at.orbit : lo.orbit;
  change.multipliers = orbit.multipliers;
  change.state = orbit.state;
  if (change.type == Crossing::period_doubling) {
    change.critical_direction = period_doubling_direction(orbit.monodromy);
  }
  return change;
}

// Marks a lost branch as ending at a fold and extrapolates the fold speed.
void classify_branch_end(SweepResult& out) {
  if (!out.branch_ended || out.points.size() < 2) return;
  const SweepPoint& b = out.points.back();
  const SweepPoint& a = out.points[out.points.size() - 2];
  const double g_b = crossing_value(b.orbit.multipliers, Crossing::fold);
  const double g_a = crossing_value(a.orbit.multipliers, Crossing::fold);
  if (!(std::abs(g_b) < kFoldMultiplierDistance) || !std::isfinite(g_a)) return;
  out.ends_at_fold = true;
  const double q_a = g_a * g_a;
  const double q_b = g_b * g_b;
  out.fold_rpm =
      q_a > q_b ? b.speed_rpm + (b.speed_rpm - a.speed_rpm) * q_b / (q_a - q_b) : b.speed_rpm;
}

}  // namespace

double PeriodicOrbit::spectral_radius() const { return multipliers.cwiseAbs().maxCoeff(); }

int PeriodicOrbit::num_unstable() const { return count_unstable(multipliers).total(); }

std::string to_string(Crossing crossing) {
  switch (crossing) {
    case Crossing::period_doubling:
      return "period_doubling";
    case Crossing::fold:
      return "fold";
    case Crossing::neimark_sacker:
      return "neimark_sacker";
  }
  return "unknown";
}

State4 revolution_map(const JournalModel& model, const State4& z0, const ShootingOptions& options) {
  return integrate_revolutions(model, z0, options.period_revs, options.steps_per_rev);
}

Matrix4 monodromy_matrix(const JournalModel& model, const State4& z0,
                         const ShootingOptions& options) {
  Matrix4 m;
  for (int j = 0; j < 4; ++j) {
    State4 plus = z0;
    State4 minus = z0;
    plus[j] += options.fd_step;
    minus[j] -= options.fd_step;
    m.col(j) = (revolution_map(model, plus, options) - revolution_map(model, minus, options)) /
               (2.0 * options.fd_step);
  }
  return m;
}

PeriodicOrbit shoot_orbit(const JournalModel& model, const State4& guess,
                          const ShootingOptions& options) {
  PeriodicOrbit orbit;
  orbit.period_revs = options.period_revs;
  State4 z = guess;
  State4 r = revolution_map(model, z, options) - z;
  if (!r.allFinite()) return orbit;
  double res = r.lpNorm<Eigen::Infinity>();
  int it = 0;
  while (res > options.newton_tolerance && it < options.max_newton_iterations) {
    ++it;
    const Matrix4 jac = monodromy_matrix(model, z, options) - Matrix4::Identity();
    if (!jac.allFinite()) return orbit;
    const State4 dz = -jac.partialPivLu().solve(r);
    double lambda = 1.0;
    State4 z_new;
    State4 r_new;
    double res_new = 0.0;
    for (int b = 0; b <= kMaxBacktracks; ++b, lambda *= 0.5) {
      z_new = z + lambda * dz;
      r_new = revolution_map(model, z_new, options) - z_new;
      res_new = r_new.allFinite() ? r_new.lpNorm<Eigen::Infinity>()
                                  : std::numeric_limits<double>::infinity();
      if (res_new < res) break;
    }
    if (!std::isfinite(res_new)) return orbit;
    z = z_new;
    r = r_new;
    res = res_new;
  }
  orbit.state = z;
  orbit.residual = res;
  orbit.newton_iterations = it;
  orbit.converged = res <= options.newton_tolerance;
  orbit.monodromy = monodromy_matrix(model, z, options);
  orbit.multipliers = sorted_eigenvalues(orbit.monodromy);
  orbit.max_eccentricity = z.head<2>().norm();
  integrate_revolutions(model, z, options.period_revs, options.steps_per_rev,
                        &orbit.max_eccentricity);
  ShootingOptions one_rev = options;
  one_rev.period_revs = 1;
  orbit.one_rev_defect = (revolution_map(model, z, one_rev) - z).lpNorm<Eigen::Infinity>();
  return orbit;
}

PeriodicOrbit period1_orbit(const RigParameters& rig, double speed_rpm,
                            const ShootingOptions& options) {
  const double omega = rpm_to_rad_per_s(speed_rpm);
  const StaticEquilibrium eq = static_equilibrium(rig, omega);
  const JournalModel model = make_journal_model(rig, omega);
  const State4 start(eq.position.x(), eq.position.y(), 0.0, 0.0);
  const State4 guess =
      integrate_revolutions(model, start, kStartTransientRevs, options.steps_per_rev);
  ShootingOptions p1 = options;
  p1.period_revs = 1;
  return shoot_orbit(model, guess.allFinite() ? guess : start, p1);
}

SweepResult sweep_orbit(const RigParameters& rig, const SweepPoint& start,
                        const SweepOptions& options) {
  SweepResult out;
  out.period_revs = options.shooting.period_revs;
  out.points.push_back(start);
  const bool doubled = options.shooting.period_revs > 1;
  double step = options.step_rpm;
  while (out.points.back().speed_rpm < options.to_rpm) {
    const SweepPoint& last = out.points.back();
    const double next_rpm = std::min(last.speed_rpm + step, options.to_rpm);
    const State4 guess = out.points.size() >= 2
                             ? interpolate(out.points[out.points.size() - 2], last, next_rpm)
                             : last.orbit.state;
    SweepPoint next = solve_at(rig, next_rpm, guess, options.shooting);
    const bool merged =
        doubled && next.orbit.converged && next.orbit.one_rev_defect < options.merge_tolerance;
    if (!next.orbit.converged || merged) {
      step *= 0.5;
      if (step < options.min_step_rpm) {
        out.merged_into_p1 = merged;
        out.branch_ended = !merged;
        out.branch_end_rpm = last.speed_rpm;
        break;
      }
      continue;
    }
    if (next.orbit.num_unstable() != last.orbit.num_unstable()) {
      out.changes.push_back(locate_change(rig, last, next, options));
    }
    out.points.push_back(next);
    step = std::min(2.0 * step, options.step_rpm);
  }
  classify_branch_end(out);
  return out;
}

SweepResult sweep_period1(const RigParameters& rig, const SweepOptions& options) {
  SweepOptions p1 = options;
  p1.shooting.period_revs = 1;
  SweepPoint first;
  first.speed_rpm = options.from_rpm;
  first.orbit = period1_orbit(rig, options.from_rpm, p1.shooting);
  if (!first.orbit.converged) {
    SweepResult out;
    out.branch_ended = true;
    out.branch_end_rpm = options.from_rpm;
    return out;
  }
  return sweep_orbit(rig, first, p1);
}

SweepPoint period_doubled_orbit(const RigParameters& rig, const StabilityChange& pd,
                                int parent_period_revs, double offset_rpm,
                                const ShootingOptions& parent_options) {
  ShootingOptions parent = parent_options;
  parent.period_revs = parent_period_revs;
  ShootingOptions child = parent_options;
  child.period_revs = 2 * parent_period_revs;
  const double rpm = pd.speed_rpm + offset_rpm;
  const JournalModel model = model_at(rig, rpm);
  SweepPoint out;
  out.speed_rpm = rpm;
  const PeriodicOrbit old = shoot_orbit(model, pd.state, parent);
  if (!old.converged) return out;
  const State4 direction = period_doubling_direction(old.monodromy);
  const auto is_new = [&](const PeriodicOrbit& o) {
    return o.converged &&
           (o.state - old.state).lpNorm<Eigen::Infinity>() > kDistinctOrbitTolerance &&
           (revolution_map(model, o.state, parent) - o.state).lpNorm<Eigen::Infinity>() >
               kDistinctOrbitTolerance;
  };
  for (const double amplitude : kBranchSwitchAmplitudes) {
    out.orbit = shoot_orbit(model, old.state + amplitude * direction, child);
    if (is_new(out.orbit)) return out;
  }
  ShootingOptions transient = parent;
  transient.period_revs = kBranchSwitchTransientRevs;
  const State4 settled =
      revolution_map(model, old.state + kBranchSwitchKick * direction, transient);
  out.orbit = shoot_orbit(model, settled, child);
  if (!is_new(out.orbit)) out.orbit.converged = false;
  return out;
}

const StabilityChange* first_period_doubling(const SweepResult& sweep) {
  for (const StabilityChange& c : sweep.changes) {
    if (c.type == Crossing::period_doubling && c.stability_lost && c.stable_below) return &c;
  }
  return nullptr;
}

}  // namespace rotordem::reference
