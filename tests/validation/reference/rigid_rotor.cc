#include "reference/rigid_rotor.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace rotordem::reference {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Bisection in eccentricity stops at this interval width (a few ulps of 1).
constexpr double kEccentricityResolution = 4.0e-16;
// Upper end of the eccentricity bracket; |f| is ~1e30 there, above any physical load ratio.
constexpr double kMaxEccentricity = 1.0 - 1.0e-12;
// Relative resolution of the threshold bisections (speed, omegabar).
constexpr double kThresholdResolution = 1.0e-12;
// Geometric scan factor used to find the first unstable speed before bisecting.
constexpr double kThresholdScanFactor = 1.01;

// Equilibrium for a given eccentricity: the pure-rotation force of an isotropic bearing turns with
// the journal position, so the position angle that makes the force point along +y follows from the
// force at (eps, 0).
StaticEquilibrium equilibrium_at_eccentricity(double eps) {
  const Eigen::Vector2d f = capone_force(eps, 0.0, 0.0, 0.0);
  const double position_angle = 0.5 * std::numbers::pi - std::atan2(f.y(), f.x());
  StaticEquilibrium eq;
  eq.eccentricity = eps;
  eq.position = eps * Eigen::Vector2d(std::cos(position_angle), std::sin(position_angle));
  eq.attitude_angle = std::atan2(eq.position.x(), -eq.position.y());
  eq.load_ratio = f.norm();
  return eq;
}

// Lowest x in [lo, hi] where unstable(x) becomes true, by a geometric scan then bisection;
// returns NaN if unstable(x) is false on the whole scan.
template <typename Unstable>
double first_instability(double lo, double hi, Unstable unstable) {
  double stable_x = lo;
  double x = lo;
  while (true) {
    x = std::min(x * kThresholdScanFactor, hi);
    if (unstable(x)) break;
    stable_x = x;
    if (x >= hi) return std::numeric_limits<double>::quiet_NaN();
  }
  double a = stable_x;
  double b = x;
  while (b - a > kThresholdResolution * b) {
    const double mid = 0.5 * (a + b);
    (unstable(mid) ? b : a) = mid;
  }
  return 0.5 * (a + b);
}

}  // namespace

RigParameters adiletta_reading_a() { return RigParameters{}; }

RigParameters adiletta_reading_b() {
  RigParameters rig;
  rig.journal_radius = 0.020;
  return rig;
}

double rpm_to_rad_per_s(double speed_rpm) { return speed_rpm * kTwoPi / 60.0; }
double rad_per_s_to_rpm(double omega) { return omega * 60.0 / kTwoPi; }

double bearing_mass(const RigParameters& rig) { return 0.5 * rig.rotor_mass; }

double unbalance_eccentricity(const RigParameters& rig) {
  return rig.unbalance_mass * rig.unbalance_radius / rig.rotor_mass;
}

double dimensionless_unbalance(const RigParameters& rig) {
  return unbalance_eccentricity(rig) / rig.radial_clearance;
}

double rig_constant(const RigParameters& rig) {
  const double c = rig.radial_clearance;
  const double l = rig.bearing_length;
  return rig.oil_viscosity * rig.journal_radius * l * l * l /
         (4.0 * c * c * bearing_mass(rig) * std::sqrt(rig.gravity * c));
}

double stability_parameter(const RigParameters& rig, double omega) {
  return omega * std::sqrt(rig.radial_clearance / rig.gravity);
}

double film_force_scale(const RigParameters& rig, double omega) {
  return capone_force_scale(rig.oil_viscosity, omega, rig.journal_radius, rig.bearing_length,
                            rig.radial_clearance);
}

double bearing_load(const RigParameters& rig) { return bearing_mass(rig) * rig.gravity; }

JournalModel make_journal_model(const RigParameters& rig, double omega, bool balanced) {
  const double inertia_scale = bearing_mass(rig) * rig.radial_clearance * omega * omega;
  JournalModel model;
  model.film_coefficient = film_force_scale(rig, omega) / inertia_scale;
  model.unbalance = balanced ? 0.0 : dimensionless_unbalance(rig);
  model.gravity = rig.gravity / (rig.radial_clearance * omega * omega);
  return model;
}

State4 journal_rhs(const JournalModel& model, double tau, const State4& z) {
  const Eigen::Vector2d f = capone_force(z[0], z[1], z[2], z[3]);
  return {z[2], z[3], model.film_coefficient * f.x() + model.unbalance * std::cos(tau),
          model.film_coefficient * f.y() + model.unbalance * std::sin(tau) - model.gravity};
}

Eigen::Vector2d journal_acceleration(const RigParameters& rig, double omega, double t,
                                     const Eigen::Vector2d& position,
                                     const Eigen::Vector2d& velocity) {
  const double c = rig.radial_clearance;
  const Eigen::Vector2d f = capone_force(position.x() / c, position.y() / c,
                                         velocity.x() / (c * omega), velocity.y() / (c * omega));
  const double m_b = bearing_mass(rig);
  const double e = unbalance_eccentricity(rig);
  const Eigen::Vector2d film = film_force_scale(rig, omega) * f;
  return {film.x() / m_b + e * omega * omega * std::cos(omega * t),
          film.y() / m_b + e * omega * omega * std::sin(omega * t) - rig.gravity};
}

State4 rk4_step(const JournalModel& model, double tau, const State4& z, double dtau) {
  const double half = 0.5 * dtau;
  const State4 k1 = journal_rhs(model, tau, z);
  const State4 k2 = journal_rhs(model, tau + half, z + half * k1);
  const State4 k3 = journal_rhs(model, tau + half, z + half * k2);
  const State4 k4 = journal_rhs(model, tau + dtau, z + dtau * k3);
  return z + (dtau / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

State4 integrate_revolutions(const JournalModel& model, const State4& z0, int num_revs,
                             int steps_per_rev, double* max_eccentricity) {
  const double dtau = kTwoPi / steps_per_rev;
  State4 z = z0;
  for (int rev = 0; rev < num_revs; ++rev) {
    for (int i = 0; i < steps_per_rev; ++i) {
      z = rk4_step(model, i * dtau, z, dtau);
      if (max_eccentricity != nullptr) {
        *max_eccentricity = std::max(*max_eccentricity, z.head<2>().norm());
      }
    }
  }
  return z;
}

StaticEquilibrium solve_static_equilibrium(double load_ratio) {
  double lo = 0.0;
  double hi = kMaxEccentricity;
  while (hi - lo > kEccentricityResolution) {
    const double mid = 0.5 * (lo + hi);
    (capone_force(mid, 0.0, 0.0, 0.0).norm() < load_ratio ? lo : hi) = mid;
  }
  StaticEquilibrium eq = equilibrium_at_eccentricity(0.5 * (lo + hi));
  eq.load_ratio = load_ratio;
  return eq;
}

StaticEquilibrium static_equilibrium(const RigParameters& rig, double omega) {
  return solve_static_equilibrium(bearing_load(rig) / film_force_scale(rig, omega));
}

Matrix4 balanced_system_matrix(double film_coefficient, const Eigen::Vector2d& equilibrium) {
  const FilmJacobian jac = capone_jacobian(FilmState(equilibrium.x(), equilibrium.y(), 0.0, 0.0));
  Matrix4 a = Matrix4::Zero();
  a.block<2, 2>(0, 2) = Eigen::Matrix2d::Identity();
  a.block<2, 4>(2, 0) = film_coefficient * jac;
  return a;
}

LinearStability linear_stability(const Matrix4& system_matrix) {
  const Eigen::EigenSolver<Matrix4> solver(system_matrix, false);
  LinearStability out;
  out.eigenvalues = solver.eigenvalues();
  Eigen::Index worst = 0;
  out.max_real_part = out.eigenvalues.real().maxCoeff(&worst);
  out.whirl_ratio = std::abs(out.eigenvalues[worst].imag());
  out.stable = out.max_real_part < 0.0;
  return out;
}

LinearStability balanced_linear_stability(const RigParameters& rig, double omega) {
  const StaticEquilibrium eq = static_equilibrium(rig, omega);
  const JournalModel model = make_journal_model(rig, omega, true);
  return linear_stability(balanced_system_matrix(model.film_coefficient, eq.position));
}

HopfThreshold balanced_hopf_threshold(const RigParameters& rig, double lo_rpm, double hi_rpm) {
  const auto unstable = [&rig](double rpm) {
    return !balanced_linear_stability(rig, rpm_to_rad_per_s(rpm)).stable;
  };
  HopfThreshold out;
  const double rpm = first_instability(lo_rpm, hi_rpm, unstable);
  if (std::isnan(rpm)) return out;
  const double omega = rpm_to_rad_per_s(rpm);
  out.found = true;
  out.speed_rpm = rpm;
  out.omega_bar = stability_parameter(rig, omega);
  out.eccentricity = static_equilibrium(rig, omega).eccentricity;
  out.whirl_ratio = balanced_linear_stability(rig, omega).whirl_ratio;
  return out;
}

double threshold_omega_bar(double eps0, double* whirl_ratio, double omega_bar_max) {
  constexpr double kOmegaBarMin = 1.0e-2;  // far below any threshold of the table (>= 2.5)
  const StaticEquilibrium eq = equilibrium_at_eccentricity(eps0);
  const auto stability = [&eq](double omega_bar) {
    return linear_stability(
        balanced_system_matrix(1.0 / (eq.load_ratio * omega_bar * omega_bar), eq.position));
  };
  const double omega_bar = first_instability(
      kOmegaBarMin, omega_bar_max, [&stability](double wb) { return !stability(wb).stable; });
  if (std::isnan(omega_bar)) return std::numeric_limits<double>::infinity();
  if (whirl_ratio != nullptr) *whirl_ratio = stability(omega_bar).whirl_ratio;
  return omega_bar;
}

}  // namespace rotordem::reference
