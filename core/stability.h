// Time-step selection for the explicit methods, from the stability limit of the linearised
// system, contact and oil-film stiffness included (physics.md §4.8).
//
// Per DOF i, Gershgorin-type sums of the linearised stiffness and damping rows,
//   k_i = sum_j |K_ij|,  c_i = sum_j |C_ij|,  omega_i = sqrt(k_i/m_i),  zeta_i = c_i/(2 m_i omega_i)
// give the central-difference limit dt_i = (2/omega_i)(sqrt(1 + zeta_i^2) - zeta_i)
// (-> 2 m_i/c_i for a pure damper). The step is safety * min_i dt_i. Nonlinear interactions
// enter at a design state:
//   oil film   linearised (finite differences of the film force) at eps_design, worst of
//              several directions;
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

#include "core/model.h"

namespace rotordem::core {

struct StepLimits {
  double dt = 0.0;         // [s] safety * stability limit
  double dt_stable = 0.0;  // [s] the limit itself
  std::string limited_by;  // which interaction sets it
};

// Eccentricity at which the film enters the initial estimate: unbalanced journals of the
// Adiletta rig stay below it in their periodic regimes; larger excursions refine at run time.
inline constexpr double kDesignFilmEccentricity = 0.9;
// Fewest steps that must resolve one impact (physics.md §4.3: leapfrog with t_c/20 -> e error
// 0.4 %, t_c/50 -> 0.06 %).
inline constexpr double kStepsPerImpact = 30.0;

// Central-difference stability limit of one DOF with stiffness k [N/m], damping c [N s/m],
// mass m [kg]; +inf when both are zero.
double critical_step(double k, double c, double m);

StepLimits estimate_step(const Model& m, double omega_run, double safety);

// Bounds beyond which `dt` is no longer stable (with `safety`) for each bearing (film
// eccentricity, +inf if never) and contact (penetration, +inf if never).
struct ResolutionBounds {
  std::vector<double> film_eccentricity;
  std::vector<double> penetration;
};
ResolutionBounds resolution_bounds(const Model& m, double omega_run, double dt, double safety);

// Duration of an impact at approach speed v [s] (Hertz: 2.943 delta_max / v; linear: pi/omega).
double impact_duration(const ContactPair& c, double approach_speed);

}  // namespace rotordem::core
