// Oil-film force of a plain short journal bearing (paper §2.3.1.3, eq. (30) F_oil, (31) M_zoil).
//
// Symbols: journal centre relative to the housing X, Y [m] and their rates; radius R, axial
// length L, radial clearance C [m]; viscosity mu [Pa s]; omega = w_journal + w_housing, the sum
// of the surface angular speeds that drags oil into the wedge (Reynolds: 6 mu (U1 + U2) dh/dx).
// x = X/C, y = Y/C, eps = sqrt(x^2 + y^2) < 1.
//
// Model `capone` (default; used by Adiletta et al. 1997 Part I): the pi-film short bearing
// (half-Sommerfeld cavitation) in Capone's closed form, docs/physics.md §1.2. It is written here
// in "dimensional rates" so that omega = 0 (pure squeeze, or a rotor at rest) and omega < 0
// (clockwise) need no special case and no division by omega:
//   u_x = omega x - 2 Ydot/C,  u_y = omega y + 2 Xdot/C           [1/s]   (= omega (x - 2y'), ...)
//   A w = sqrt(u_x^2 + u_y^2),  cos a = -u_x/Aw,  sin a = -u_y/Aw   (a: Capone's alpha, via atan2)
//   q = 1 - x^2 - y^2
//   G = 2/sqrt(q) [pi/2 + atan((y cos a - x sin a)/sqrt(q))]
//   V = [2 + (y cos a - x sin a) G] / q
//   S = (x cos a + y sin a) / [1 - (x cos a + y sin a)^2]
//   F_x = -(mu R L^3/(4 C^2)) (Aw/q) [3 x V - G sin a - 2 S cos a]
//   F_y = -(mu R L^3/(4 C^2)) (Aw/q) [3 y V + G cos a - 2 S sin a]
// The positive-pressure half of the film is where (u_x, u_y) says it is, for either sign of
// omega; this is the exact integral of the pi-film pressure (checked against quadrature).
//
// Models `ocvirk_pi` (fixed-arc pi film) and `full_film` (2-pi Sommerfeld short bearing),
// docs/physics.md §1.3 (a), (b), are kept as cross-checks; with eps, phi the polar position and
// K = mu R L^3 / C^2:
//   ocvirk_pi  F_r = -K [eps^2 (omega - 2 phidot)/(1-eps^2)^2 + pi epsdot (1+2eps^2)/(2 (1-eps^2)^2.5)]
//              F_t =  K [pi eps (omega - 2 phidot)/(4 (1-eps^2)^1.5) + 2 eps epsdot/(1-eps^2)^2]
//   full_film  F_r = -K pi epsdot (1 + 2 eps^2)/(1 - eps^2)^2.5
//              F_t =  K pi eps (omega - 2 phidot)/(2 (1 - eps^2)^1.5)
//
// Model `long_full_film`: the infinitely long bearing with a full 2-pi film, in its own module
// core/forces/film_long.h (docs/physics.md §1.8).
//
// The film models are registered here: the enum BearingModel (core/model/scene.h) and its JSON
// name (api/enum_names.h), and one `case` per model in each function below that switches on it
// (evaluate_film, film_load_number, film_slenderness); the compiler lists every switch a new model
// must join. Everything else (step limits, modes, Floquet, outputs) uses these functions.
//
// Film singularity: the forces grow like (1 - eps^2)^-2..-2.5. The film is evaluated at
// min(eps, eps_max) along the actual direction (eps_max = 0.99 by default); beyond eps = 1
// the film is broken and the bearing's metal contact (core/forces/hertz_contact.h) takes over.
// The run reports how often the clamp was active.
//
// Friction moment on the journal (eq. 31, M_zoil): Couette shear over the full circumference
// plus the pressure-gradient shear of the short-bearing film,
//   M_j = -(2 pi mu R^3 L / C) (w_journal - w_housing)/sqrt(1 - eps^2) - (X F_y - Y F_x)/2
// and the housing receives M_h = -M_j - (X F_y - Y F_x) (moment balance of the film).
#pragma once

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Core>

#include "core/forces/film_long.h"
#include "core/forces/force_frame.h"
#include "core/model/model.h"

namespace rotordem::core {

struct FilmEval {
  double fx = 0.0, fy = 0.0;  // [N] force on the journal (housing gets the opposite)
  double torque_journal = 0.0, torque_housing = 0.0;  // [N m]
  double eccentricity = 0.0;  // [-] e/C, unclamped
  bool clamped = false;       // eps > eps_max: film evaluated at eps_max
};

// Capone's dimensionless force times omega, in "dimensional rates" (see above) [1/s].
// x, y: eccentricity ratios (eps < 1); ux, uy as defined above. Returns 1/sqrt(1 - x^2 - y^2),
// which the film's Couette moment reuses. Written with reciprocals: three divisions and two
// square roots per call (the film is most of the Adiletta rig's force evaluation).
inline double capone_force(double x, double y, double ux, double uy, double* wfx, double* wfy) {
  const double q = 1.0 - x * x - y * y;
  const double inv_sq = 1.0 / std::sqrt(q);
  const double aw2 = ux * ux + uy * uy;
  if (aw2 == 0.0) {  // exact half-frequency whirl about the centre: no pressure (pitfall 2)
    *wfx = 0.0;
    *wfy = 0.0;
    return inv_sq;
  }
  const double aw = std::sqrt(aw2);
  const double inv_aw = 1.0 / aw;
  const double ca = -ux * inv_aw, sa = -uy * inv_aw;
  const double inv_q = inv_sq * inv_sq;
  const double cross = y * ca - x * sa;
  const double g = 2.0 * inv_sq * (0.5 * std::numbers::pi + std::atan(cross * inv_sq));
  const double v = (2.0 + cross * g) * inv_q;
  const double along = x * ca + y * sa;
  const double s = along / (1.0 - along * along);
  const double scale = -aw * inv_q;
  *wfx = scale * (3.0 * x * v - g * sa - 2.0 * s * ca);
  *wfy = scale * (3.0 * y * v + g * ca - 2.0 * s * sa);
  return inv_sq;
}

// Polar short-bearing models (ocvirk_pi, full_film), K = mu R L^3 / C^2 folded into
// force_factor * 4. Returns the force on the journal [N].
inline void polar_film_force(const Bearing& b, double x, double y, double xd, double yd,
                             double omega, double* fx, double* fy) {
  const double eps = std::sqrt(x * x + y * y);
  if (eps == 0.0) {
    *fx = 0.0;
    *fy = 0.0;
    return;
  }
  const double er_x = x / eps, er_y = y / eps;        // radial unit vector
  const double et_x = -er_y, et_y = er_x;             // tangential unit vector
  const double eps_dot = (xd * er_x + yd * er_y);     // [1/s]
  const double phi_dot = (xd * et_x + yd * et_y) / eps;  // [1/s]
  const double k = 4.0 * b.force_factor;              // mu R L^3 / C^2  [N s]
  const double one = 1.0 - eps * eps;
  const double wedge = omega - 2.0 * phi_dot;
  constexpr double kPi = std::numbers::pi;
  double f_r = 0.0, f_t = 0.0;
  switch (b.model) {
    case BearingModel::ocvirk_pi:
      f_r = -k * (eps * eps * wedge / (one * one) +
                  kPi * eps_dot * (1.0 + 2.0 * eps * eps) / (2.0 * std::pow(one, 2.5)));
      f_t = k * (kPi * eps * wedge / (4.0 * std::pow(one, 1.5)) + 2.0 * eps * eps_dot / (one * one));
      break;
    case BearingModel::full_film:
      f_r = -k * kPi * eps_dot * (1.0 + 2.0 * eps * eps) / std::pow(one, 2.5);
      f_t = k * kPi * eps * wedge / (2.0 * std::pow(one, 1.5));
      break;
    case BearingModel::capone:
    case BearingModel::long_full_film:
      assert(false && "capone and long_full_film have their own closed forms");
      break;
  }
  *fx = f_r * er_x + f_t * et_x;
  *fy = f_r * er_y + f_t * et_y;
}

// Film force and moments. (dx, dy) = journal - housing centre [m], (dvx, dvy) its rate [m/s],
// w_journal, w_housing spin rates [rad/s]. Allocation- and exception-free.
inline FilmEval evaluate_film(const Bearing& b, double dx, double dy, double dvx, double dvy,
                              double w_journal, double w_housing) {
  FilmEval out;
  const double inv_c = 1.0 / b.clearance;
  double x = dx * inv_c, y = dy * inv_c;
  const double eps = std::sqrt(x * x + y * y);
  out.eccentricity = eps;
  if (eps > b.eps_max) {
    const double shrink = b.eps_max / eps;
    x *= shrink;
    y *= shrink;
    out.clamped = true;
  }
  const double omega = w_journal + w_housing;
  const double xd = dvx * inv_c, yd = dvy * inv_c;  // [1/s]
  double inv_root = 0.0;  // 1/sqrt(1 - eps_eval^2), eps_eval = min(eps, eps_max)
  switch (b.model) {
    case BearingModel::capone: {
      double wfx = 0.0, wfy = 0.0;
      inv_root = capone_force(x, y, omega * x - 2.0 * yd, omega * y + 2.0 * xd, &wfx, &wfy);
      out.fx = b.force_factor * wfx;
      out.fy = b.force_factor * wfy;
      break;
    }
    case BearingModel::ocvirk_pi:
    case BearingModel::full_film: {
      polar_film_force(b, x, y, xd, yd, omega, &out.fx, &out.fy);
      const double eps_eval = std::min(eps, b.eps_max);
      inv_root = 1.0 / std::sqrt(1.0 - eps_eval * eps_eval);
      break;
    }
    case BearingModel::long_full_film: {
      long_film_force(b, x, y, xd, yd, omega, &out.fx, &out.fy);
      const double eps_eval = std::min(eps, b.eps_max);
      inv_root = 1.0 / std::sqrt(1.0 - eps_eval * eps_eval);
      break;
    }
  }
  const double couette = -b.couette_factor * (w_journal - w_housing) * inv_root;
  const double ex_f = dx * out.fy - dy * out.fx;  // (e x F)_z
  out.torque_journal = couette - 0.5 * ex_f;
  out.torque_housing = -out.torque_journal - ex_f;
  return out;
}

// Static load capacity W / sigma_F of the film at eccentricity eps (0 <= eps < 1), sigma_F =
// omega force_factor: what the step-limit estimate inverts for a bearing's design eccentricity
// (core/run/stability.cc). The short-bearing models share the pi-film's Phi (docs/physics.md
// §1.4; the 2-pi short film carries more, the estimate only needs the order of magnitude).
inline double film_load_number(const Bearing& b, double eps) {
  switch (b.model) {
    case BearingModel::capone:
    case BearingModel::ocvirk_pi:
    case BearingModel::full_film: {
      const double one = 1.0 - eps * eps;
      return eps * std::sqrt(16.0 * eps * eps + std::numbers::pi * std::numbers::pi * one) /
             (one * one);
    }
    case BearingModel::long_full_film:
      return long_film_load_number(b, eps);
  }
  return 0.0;
}

// The range of L/D in which a model is meant to be used, and what goes wrong outside it (the
// compile step warns).
struct FilmSlenderness {
  double min_ratio = 0.0, max_ratio = 0.0;  // [-] L/D
  const char* below = "";                   // what happens below min_ratio / above max_ratio
  const char* above = "";
};
inline FilmSlenderness film_slenderness(BearingModel model) {
  switch (model) {
    case BearingModel::capone:
    case BearingModel::ocvirk_pi:
    case BearingModel::full_film:
      // Short-bearing theory over-predicts the load by > 20 % beyond L/D 0.5 (physics.md §1.5).
      return {0.0, 0.5, "", "the short-bearing model over-predicts the load by > 20 %"};
    case BearingModel::long_full_film:
      // Side leakage, which the long-bearing model neglects, matters for short bearings (§1.8).
      return {2.0, std::numeric_limits<double>::infinity(),
              "the long-bearing model neglects side leakage and over-predicts the load", ""};
  }
  return {};
}

// Linear stiffness and damping of the film at journal offset (dx, dy) [m] from the housing,
// the journal at rest relative to it: k = -dF/d(dx, dy) [N/m], c = -dF/d(dvx, dvy) [N s/m], by
// central differences with steps kFilmDifference C (positions) and kFilmDifference C
// velocity_scale (velocities; velocity_scale ~ max(|omega|, 1) [1/s]). k[r][c]: force component
// r per unit motion along c. Shared by the stability estimate (core/run/stability.cc) and the
// linearisation of `modes` (core/study/modes.cc).
struct FilmCoefficients {
  double k[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
  double c[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
};
inline constexpr double kFilmDifference = 1e-6;  // relative step: well inside the clearance,
                                                 // far above round-off of the force
inline FilmCoefficients film_coefficients(const Bearing& b, double dx, double dy, double w_journal,
                                          double w_housing, double velocity_scale) {
  FilmCoefficients out;
  const double hx = kFilmDifference * b.clearance;
  const double hv = hx * velocity_scale;
  for (int j = 0; j < 2; ++j) {
    const double px = j == 0 ? hx : 0.0, py = j == 0 ? 0.0 : hx;
    const FilmEval p = evaluate_film(b, dx + px, dy + py, 0, 0, w_journal, w_housing);
    const FilmEval n = evaluate_film(b, dx - px, dy - py, 0, 0, w_journal, w_housing);
    const double vx = j == 0 ? hv : 0.0, vy = j == 0 ? 0.0 : hv;
    const FilmEval pv = evaluate_film(b, dx, dy, vx, vy, w_journal, w_housing);
    const FilmEval nv = evaluate_film(b, dx, dy, -vx, -vy, w_journal, w_housing);
    out.k[0][j] = -(p.fx - n.fx) / (2 * hx);
    out.k[1][j] = -(p.fy - n.fy) / (2 * hx);
    out.c[0][j] = -(pv.fx - nv.fx) / (2 * hv);
    out.c[1][j] = -(pv.fy - nv.fy) / (2 * hv);
  }
  return out;
}

// The bearing pool: every film's force and moments on journal and housing, the per-bearing
// results in ws.film_eval. A journal outside the clearance circle has a broken film (its metal
// contact, in the contact pool, carries the load); beyond the resolution bound the step is
// refined (ws.refine). Defined in oil_film.cc.
void add_film_forces(const Model& m, const ForceFrame& fr, Workspace& ws, Eigen::VectorXd& f);

}  // namespace rotordem::core
