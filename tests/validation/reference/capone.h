// Capone's closed form of the pi-film short journal bearing (independent reference model).
//
//   sigma_F = mu omega R L^3 / (4 C^2)                                  force scale [N]
//   x = X/C, y = Y/C, x' = Xdot/(C omega), y' = Ydot/(C omega)          (tau = omega t)
//   A     = sqrt((x - 2y')^2 + (y + 2x')^2)
//   alpha = atan2(-(y + 2x'), -(x - 2y'))      (robust form of Capone's sign() expression)
//   q     = 1 - x^2 - y^2
//   G     = (2/sqrt(q)) [pi/2 + atan((y cos alpha - x sin alpha)/sqrt(q))]
//   V     = [2 + (y cos alpha - x sin alpha) G] / q
//   S     = (x cos alpha + y sin alpha) / [1 - (x cos alpha + y sin alpha)^2]
//   f_x   = -(A/q) [3x V - G sin alpha - 2 S cos alpha]
//   f_y   = -(A/q) [3y V + G cos alpha - 2 S sin alpha]
//   F     = sigma_F f                                                   force on the journal [N]
//
// References: G. Capone, La Meccanica Italiana 199 (1986) 37-46; L'Energia Elettrica 68(3)
// (1991); docs/physics.md section 1.2. CCW rotation (omega > 0), journal centre
// relative to the bearing centre; valid inside the clearance circle (q > 0).
//
// This file is part of the validation reference model and shares no code with core/.
#pragma once

#include <Eigen/Core>

namespace rotordem::reference {

// Dimensionless journal state (x, y, x', y'): position in units of C, velocity in units of C omega.
using FilmState = Eigen::Vector4d;
// d f / d (x, y, x', y'), dimensionless.
using FilmJacobian = Eigen::Matrix<double, 2, 4>;

// Dimensionless pi-film force f = F / sigma_F at the state (x, y, x', y'). A = 0 gives f = 0.
Eigen::Vector2d capone_force(double x, double y, double xp, double yp);
inline Eigen::Vector2d capone_force(const FilmState& s) {
  return capone_force(s[0], s[1], s[2], s[3]);
}

// Central-difference Jacobian of capone_force; step is the perturbation in every component.
inline constexpr double kDefaultJacobianStep = 1e-6;  // balances h^2 truncation and round-off
FilmJacobian capone_jacobian(const FilmState& s, double step = kDefaultJacobianStep);

// sigma_F = mu omega R L^3 / (4 C^2) [N].
double capone_force_scale(double viscosity, double omega, double journal_radius,
                          double bearing_length, double radial_clearance);

}  // namespace rotordem::reference
