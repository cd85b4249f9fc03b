// Time-step selection for the explicit methods, from the stability limit of the linearised
// system, contact and oil-film stiffness included (docs/physics.md §4.8).
//
// Per DOF i, Gershgorin-type sums of the linearised stiffness and damping rows,
//   k_i = sum_j |K_ij|,  c_i = sum_j |C_ij|
// give a scalar oscillator m_i x'' + c_i x' + k_i x = 0 whose stability limit dt_i is that of
// the method itself (critical_step): the largest dt with spectral radius <= 1 of the method's
// one-step map on that oscillator. The methods differ most where damping dominates:
//   central differences (damping at v_{n-1/2})     pure damper: dt < 2 m/c
//   leapfrog, predicted velocity 3/2 v_{n-1/2} - 1/2 v_{n-3/2}:  dt < m/c
//   RK4 |1 + z + z^2/2 + z^3/6 + z^4/24| <= 1:    dt < 2.785 m/c;  undamped dt < 2.828/omega
//   DOPRI5 (R = sum_{k<=5} z^k/k! + z^6/600):     dt < 3.307 m/c;  undamped dt < 3.4/omega
// with undamped central differences / leapfrog at dt < 2/omega (docs/physics.md §4.8). The
// oil film of the rigid Adiletta rig is damping-dominated: the predicted-velocity leapfrog has
// half the central-difference limit there (the old estimate used the central-difference
// formula for the leapfrog too: at safety 0.5 it ran at its limit). The step is safety * min_i dt_i. Nonlinear
// interactions enter at a design state:
//   oil film   linearised (finite differences of the film force) at eps_design, worst of
//              several directions; eps_design is the static eccentricity under an equal share
//              of the weight (short-bearing load capacity, docs/physics.md §1.4) plus a margin for
//              the orbit, at most kDesignFilmEccentricity (a fixed 0.9 made a lightly loaded
//              multi-span rotor take 50 times too many steps: its film damping at 0.9 is that
//              much larger than at its working eccentricity of ~0.55);
//   contacts   Hertz stiffness S_n = 3/2 k_h sqrt(S) and damping at the penetration of a design
//              impact (approach speed omega (gap + e_u) + sqrt(2 g gap)); a pair that is open
//              at the start does not limit the initial step (it may never close), it is
//              resolved when it does (see Workspace::refine and the run loop).
// At run time the same formulas turn the chosen dt into bounds (film eccentricity, contact
// penetration, impact duration) beyond which the step is refined: automatic step selection
// keeps re-estimating during transients instead of trusting the start.
#pragma once

#include <string>
#include <vector>

#include "core/model/model.h"
#include "core/run/run.h"

namespace rotordem::core {

struct StepLimits {
  double dt = 0.0;         // [s] safety * stability limit
  double dt_stable = 0.0;  // [s] the limit itself
  std::string limited_by;  // which interaction sets it
};

// Largest eccentricity at which the film enters the initial estimate: unbalanced journals of
// the Adiletta rig stay below it in their periodic regimes; larger excursions refine at run
// time.
inline constexpr double kDesignFilmEccentricity = 0.9;
// Margin added to the static eccentricity for the orbit around it.
inline constexpr double kDesignOrbitMargin = 0.1;
// Fewest steps that must resolve one impact (docs/physics.md §4.3: leapfrog with t_c/20 -> e error
// 0.4 %, t_c/50 -> 0.06 %).
inline constexpr double kStepsPerImpact = 30.0;

// Stability limit of `kind` on one DOF with stiffness k [N/m], damping c [N s/m], mass m [kg];
// +inf when both are zero. (automatic counts as leapfrog.)
double critical_step(double k, double c, double m,
                     IntegratorKind kind = IntegratorKind::central_difference);

StepLimits estimate_step(const Model& m, double omega_run, double safety,
                         IntegratorKind kind = IntegratorKind::leapfrog);

// Bounds beyond which `dt` is no longer stable (with `safety`) for each bearing (film
// eccentricity, +inf if never) and contact (penetration, +inf if never).
struct ResolutionBounds {
  std::vector<double> film_eccentricity;
  std::vector<double> penetration;
};
ResolutionBounds resolution_bounds(const Model& m, double omega_run, double dt, double safety,
                                   IntegratorKind kind = IntegratorKind::leapfrog);

// The step (safety * stability limit of `kind`) that resolves bearing b at eccentricity eps,
// and contact c at penetration s [m]: what a refinement asks for.
double step_for_film(const Model& m, int bearing, double eps, double omega_run, double safety,
                     IntegratorKind kind);
double step_for_penetration(const Model& m, int contact, double s, double omega_run,
                            double safety, IntegratorKind kind);

// Design eccentricity of bearing b at drive speed omega (see the header comment).
double design_eccentricity(const Model& m, const Bearing& b, double omega_run);

// Duration of an impact at approach speed v [s] (Hertz: 2.943 delta_max / v; linear: pi/omega).
double impact_duration(const ContactPair& c, double approach_speed);

}  // namespace rotordem::core
