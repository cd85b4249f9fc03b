// Rigid symmetric rotor in cylindrical whirl on two Capone pi-film short bearings (the Adiletta
// rig, docs/physics.md sections 1.4 and 1.6). Independent reference model: shares no code with core/.
//
// Each journal carries half the rotor mass m_b = M/2 and sees half the unbalance force:
//   m_b Xdd = F_x + m_b e omega^2 cos(omega t)
//   m_b Ydd = F_y + m_b e omega^2 sin(omega t) - m_b g          (CCW spin, gravity along -y)
//   e = m_u r_u / M                                               unbalance eccentricity [m]
// F is Capone's force (capone.h). With tau = omega t and z = (x, y, x', y') = (X/C, Y/C,
// Xdot/(C omega), Ydot/(C omega)) this becomes
//   x'' = k_f f_x + rho cos tau,   y'' = k_f f_y + rho sin tau - k_g
//   k_f = sigma_F / (m_b C omega^2) = Sigma / omegabar,  rho = e / C,  k_g = g / (C omega^2)
//   Sigma = mu R L^3 / (4 C^2 m_b sqrt(g C)),  omegabar = omega sqrt(C / g).
#pragma once

#include <Eigen/Core>
#include <complex>
#include <limits>

#include "reference/capone.h"

namespace rotordem::reference {

using State4 = Eigen::Vector4d;  // (x, y, x', y'), dimensionless (units C and C omega)
using Matrix4 = Eigen::Matrix4d;
using Multipliers = Eigen::Vector4cd;

inline constexpr double kStandardGravity = 9.81;  // [m/s^2], the value the rig data use

// Physical rig data; the defaults are reading A of the Adiletta rig (docs/physics.md section 1.6).
struct RigParameters {
  double rotor_mass = 16.69;          // M [kg]
  double journal_radius = 0.040;      // R [m] (reading A: D = 80 mm is the journal diameter)
  double bearing_length = 0.016;      // L [m]
  double radial_clearance = 0.25e-3;  // C [m]
  double oil_viscosity = 1.76e-2;     // mu [Pa s]
  double unbalance_mass = 11.54e-3;   // m_u [kg]
  double unbalance_radius = 61.5e-3;  // r_u [m] (the paper's "6.15e-2 mm" read as 61.5 mm)
  double gravity = kStandardGravity;  // g [m/s^2]
};

RigParameters adiletta_reading_a();  // R = 40 mm, L/D = 0.2
RigParameters adiletta_reading_b();  // R = 20 mm, L/D = 0.4

double rpm_to_rad_per_s(double speed_rpm);
double rad_per_s_to_rpm(double omega);

double bearing_mass(const RigParameters& rig);                       // m_b = M/2 [kg]
double unbalance_eccentricity(const RigParameters& rig);             // e = m_u r_u / M [m]
double dimensionless_unbalance(const RigParameters& rig);            // rho = e / C [-]
double rig_constant(const RigParameters& rig);                       // Sigma [-], speed independent
double stability_parameter(const RigParameters& rig, double omega);  // omegabar [-]
double film_force_scale(const RigParameters& rig, double omega);     // sigma_F [N]
double bearing_load(const RigParameters& rig);                       // W = m_b g [N]

// Coefficients of the dimensionless equations of motion at one spin speed.
struct JournalModel {
  double film_coefficient = 0.0;  // k_f = sigma_F / (m_b C omega^2) [-]
  double unbalance = 0.0;         // rho = e / C [-] (0 for the balanced rotor)
  double gravity = 0.0;           // k_g = g / (C omega^2) = 1 / omegabar^2 [-]
};

JournalModel make_journal_model(const RigParameters& rig, double omega, bool balanced = false);

// dz/dtau at phase tau (the unbalance points along +x at tau = 0).
State4 journal_rhs(const JournalModel& model, double tau, const State4& z);

// Dimensional acceleration (Xdd, Ydd) [m/s^2] at time t [s], position [m], velocity [m/s]; the
// same equations in SI, kept for cross-checks against the dimensionless form and the DEM.
Eigen::Vector2d journal_acceleration(const RigParameters& rig, double omega, double t,
                                     const Eigen::Vector2d& position,
                                     const Eigen::Vector2d& velocity);

// One classic RK4 step of size dtau from phase tau.
State4 rk4_step(const JournalModel& model, double tau, const State4& z, double dtau);

// Integrates num_revs revolutions from phase 0 with steps_per_rev RK4 steps each; the phase is
// restarted at 0 every revolution (the right-hand side is 2 pi periodic), so long runs do not
// lose precision in cos(tau). If max_eccentricity is given, it is raised to the largest |(x, y)|
// met at the RK4 nodes after the start.
State4 integrate_revolutions(const JournalModel& model, const State4& z0, int num_revs,
                             int steps_per_rev, double* max_eccentricity = nullptr);

// Static equilibrium of a journal under the load ratio W / sigma_F (pure rotation).
struct StaticEquilibrium {
  double eccentricity = 0.0;    // epsilon_0 [-]
  double attitude_angle = 0.0;  // psi, between the load line (-y) and the eccentricity [rad]
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // (x0, y0) = (eps sin psi, -eps cos psi)
  double load_ratio = 0.0;                             // W / sigma_F [-]
};

// Solves sigma_F f(x0, y0, 0, 0) = (0, W) from Capone's force alone (bisection in epsilon on
// |f|, direction from the force at (epsilon, 0)); does not use the closed form of section 1.4.
StaticEquilibrium solve_static_equilibrium(double load_ratio);
StaticEquilibrium static_equilibrium(const RigParameters& rig, double omega);

// Linearisation of the balanced rotor about the static equilibrium (dimensionless, per tau).
struct LinearStability {
  Eigen::Vector4cd eigenvalues;  // of dz/dtau = A z
  double max_real_part = 0.0;    // growth rate of the least stable mode [1/rad of spin]
  double whirl_ratio = 0.0;      // |Im| of the least stable mode = whirl frequency / omega
  bool stable = false;
};

Matrix4 balanced_system_matrix(double film_coefficient, const Eigen::Vector2d& equilibrium);
LinearStability linear_stability(const Matrix4& system_matrix);
LinearStability balanced_linear_stability(const RigParameters& rig, double omega);

// Balanced-rotor oil-whip (Hopf) threshold of the rig: the lowest speed in [lo, hi] rpm at which
// the static equilibrium becomes linearly unstable; found = false if it is stable throughout.
struct HopfThreshold {
  bool found = false;
  double speed_rpm = std::numeric_limits<double>::quiet_NaN();
  double omega_bar = std::numeric_limits<double>::quiet_NaN();
  double eccentricity = std::numeric_limits<double>::quiet_NaN();
  double whirl_ratio = std::numeric_limits<double>::quiet_NaN();
};
HopfThreshold balanced_hopf_threshold(const RigParameters& rig, double lo_rpm = 100.0,
                                      double hi_rpm = 100000.0);

// Dimensionless form (docs/physics.md section 1.4 table): for a static eccentricity eps0 the balanced
// rotor is x'' = (1/(Phi(eps0) omegabar^2)) f + gravity; returns the threshold omegabar, or +inf
// when the equilibrium is stable for every omegabar up to omega_bar_max.
double threshold_omega_bar(double eps0, double* whirl_ratio = nullptr,
                           double omega_bar_max = 1.0e3);

}  // namespace rotordem::reference
