// Oil film of an infinitely long plain journal bearing, full 2-pi Sommerfeld film: the film
// model `long_full_film` (docs/physics.md §1.8).
//
// Symbols as in core/forces/oil_film.h: x = X/C, y = Y/C, eps = sqrt(x^2 + y^2) < 1, phi the
// polar angle of the journal centre, epsdot, phidot their rates [1/s], omega = w_journal +
// w_housing [rad/s]; radius R, length L, clearance C [m], viscosity mu [Pa s]. Without side
// leakage (L/D -> infinity) the Reynolds equation is one-dimensional around the circumference,
//   d/dtheta (h^3 dp/dtheta) = 6 mu R^2 (omega dh/dtheta + 2 dh/dt),  h = C (1 + eps cos theta),
// and, keeping the negative pressures (full film), its periodic solution integrates to the
// radial (outwards) and tangential components, with K_L = 6 mu R^3 L / C^2 [N s]:
//   F_r = -K_L 2 pi epsdot / (1 - eps^2)^{3/2}
//   F_t = +K_L 2 pi eps (omega - 2 phidot) / ((2 + eps^2) (1 - eps^2)^{1/2})
// At steady spin (epsdot = phidot = 0) the load is W = F_t, the attitude angle 90 degrees:
// Sommerfeld's result, W = 12 pi mu U R^2 L eps / (C^2 (2 + eps^2) sqrt(1 - eps^2)), U = omega R
// (Hamrock, Schmid, Jacobson, Fundamentals of Fluid Film Lubrication, 2nd ed., 2004;
// docs/physics.md reference 11). The squeeze term is the long squeeze-film damper,
// c = 12 pi mu R^3 L / (C^3 (1 - eps^2)^{3/2}) (full film).
// Like `full_film` (the short 2-pi film) it is linear in the velocities and leaves a balanced
// rotor unstable at every speed: a reference for slender bearings (L/D >= 2), not a model of the
// Adiletta rig.
#pragma once

#include <cmath>
#include <numbers>

#include "core/model/model.h"

namespace rotordem::core {

// K_L = 6 mu R^3 L / C^2 [N s] from the bearing's short-bearing factor mu R L^3 / (4 C^2).
inline double long_film_factor(const Bearing& b) {
  return 24.0 * b.force_factor * (b.radius * b.radius) / (b.length * b.length);
}

// Force on the journal [N] at eccentricity ratios (x, y), their rates (xd, yd) [1/s].
inline void long_film_force(const Bearing& b, double x, double y, double xd, double yd,
                            double omega, double* fx, double* fy) {
  const double eps = std::sqrt(x * x + y * y);
  if (eps == 0.0) {  // centred: only the squeeze film, along the velocity
    const double k = 2.0 * std::numbers::pi * long_film_factor(b);
    *fx = -k * xd;
    *fy = -k * yd;
    return;
  }
  const double er_x = x / eps, er_y = y / eps;            // radial unit vector
  const double et_x = -er_y, et_y = er_x;                 // tangential unit vector
  const double eps_dot = xd * er_x + yd * er_y;           // [1/s]
  const double phi_dot = (xd * et_x + yd * et_y) / eps;   // [1/s]
  const double k = 2.0 * std::numbers::pi * long_film_factor(b);
  const double one = 1.0 - eps * eps;
  const double f_r = -k * eps_dot / (one * std::sqrt(one));
  const double f_t = k * eps * (omega - 2.0 * phi_dot) / ((2.0 + eps * eps) * std::sqrt(one));
  *fx = f_r * er_x + f_t * et_x;
  *fy = f_r * er_y + f_t * et_y;
}

// Static load per unit of the short-bearing factor sigma_F = omega mu R L^3 / (4 C^2) at
// eccentricity eps, W / sigma_F = 24 (R/L)^2 2 pi eps / ((2 + eps^2) sqrt(1 - eps^2)): what the
// step-limit estimate (core/run/stability.cc) inverts for the design eccentricity.
inline double long_film_load_number(const Bearing& b, double eps) {
  const double ratio = 24.0 * (b.radius * b.radius) / (b.length * b.length);
  return ratio * 2.0 * std::numbers::pi * eps / ((2.0 + eps * eps) * std::sqrt(1.0 - eps * eps));
}

}  // namespace rotordem::core
