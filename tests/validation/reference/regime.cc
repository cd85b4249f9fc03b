#include "reference/regime.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rotordem::reference {
namespace {

double period_defect(const std::vector<State4>& p, int n) {
  double defect = 0.0;
  for (std::size_t k = 0; k + n < p.size(); ++k) {
    defect = std::max(defect, (p[k + n] - p[k]).lpNorm<Eigen::Infinity>());
  }
  return defect;
}

int count_distinct(const std::vector<State4>& p, double tol) {
  std::vector<State4> distinct;
  for (const State4& s : p) {
    const bool seen = std::any_of(distinct.begin(), distinct.end(), [&](const State4& d) {
      return (d - s).lpNorm<Eigen::Infinity>() < tol;
    });
    if (!seen) distinct.push_back(s);
  }
  return static_cast<int>(distinct.size());
}

double lyapunov_per_rev(const JournalModel& model, State4 z, const RegimeOptions& options) {
  const double d0 = options.lyapunov_separation;
  State4 w = z + d0 * State4::Constant(0.5);  // |(0.5, 0.5, 0.5, 0.5)|_2 = 1
  double sum = 0.0;
  for (int rev = 0; rev < options.lyapunov_settle_revs + options.lyapunov_revs; ++rev) {
    z = integrate_revolutions(model, z, 1, options.steps_per_rev);
    w = integrate_revolutions(model, w, 1, options.steps_per_rev);
    const double d = (w - z).norm();
    if (!std::isfinite(d) || d == 0.0) return std::numeric_limits<double>::quiet_NaN();
    if (rev >= options.lyapunov_settle_revs) sum += std::log(d / d0);
    w = z + (d0 / d) * (w - z);
  }
  return sum / options.lyapunov_revs;
}

}  // namespace

std::string to_string(Regime regime) {
  switch (regime) {
    case Regime::periodic:
      return "periodic";
    case Regime::quasi_periodic:
      return "quasi_periodic";
    case Regime::chaotic:
      return "chaotic";
    case Regime::undecided:
      return "undecided";
    case Regime::diverged:
      return "diverged";
  }
  return "unknown";
}

RegimeResult classify_regime(const RigParameters& rig, double speed_rpm,
                             const RegimeOptions& options) {
  RegimeResult out;
  out.speed_rpm = speed_rpm;
  const double omega = rpm_to_rad_per_s(speed_rpm);
  const JournalModel model = make_journal_model(rig, omega);
  const StaticEquilibrium eq = static_equilibrium(rig, omega);
  State4 z(eq.position.x() + options.kick, eq.position.y(), 0.0, 0.0);
  z = integrate_revolutions(model, z, options.transient_revs, options.steps_per_rev);

  out.section.reserve(options.record_revs);
  out.section.push_back(z);
  for (int k = 1; k < options.record_revs; ++k) {
    z = integrate_revolutions(model, z, 1, options.steps_per_rev, &out.max_eccentricity);
    out.section.push_back(z);
  }
  if (!z.allFinite() || out.max_eccentricity >= 1.0) {
    out.regime = Regime::diverged;
    return out;
  }

  out.period_defect = std::numeric_limits<double>::infinity();
  for (int n = 1; n <= options.max_period; ++n) {
    const double defect = period_defect(out.section, n);
    if (defect < out.period_defect) {
      out.period_defect = defect;
      out.best_period = n;
    }
    if (defect < options.period_tolerance) {
      out.regime = Regime::periodic;
      out.period = n;
      out.period_defect = defect;
      break;
    }
  }
  out.num_distinct_points = count_distinct(out.section, options.distinct_tolerance);
  out.lyapunov_per_rev = lyapunov_per_rev(model, z, options);
  if (out.regime == Regime::periodic) return out;
  if (out.lyapunov_per_rev > kChaosLyapunovPerRev) {
    out.regime = Regime::chaotic;
  } else if (std::abs(out.lyapunov_per_rev) < kQuasiPeriodicLyapunovPerRev) {
    out.regime = Regime::quasi_periodic;
  } else {
    out.regime = Regime::undecided;
  }
  return out;
}

}  // namespace rotordem::reference
