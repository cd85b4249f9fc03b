// Floquet analysis of the synchronous (Period-1) orbit of a compiled model, by shooting on
// the one-revolution map of the DEM state.
//
// The map P advances the full state z = (q, v) by one revolution of the drive at constant
// speed (t = 0 -> T, fixed steps). A Period-1 orbit is a fixed point z* = P(z*), found by
// Newton's method with the Jacobian dP/dz from forward differences (one revolution per
// column); its eigenvalues are the Floquet multipliers mu. The orbit is stable when every
// |mu| < 1; it loses stability by period doubling when a real multiplier crosses -1, by a fold
// at +1, by a Neimark-Sacker bifurcation when a complex pair leaves the unit circle.
//
// Coordinates are scaled for Newton and the differences: positions by the length scale L
// (the bearing clearance), velocities by L omega. Contact history is not part of z: the
// analysis is meant for orbits without rub (the Adiletta rig), where the map is smooth.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/model/model.h"
#include "core/run/run.h"
#include "core/model/state.h"

namespace rotordem::core {

struct FloquetOptions {
  IntegratorKind integrator = IntegratorKind::rk4;
  int steps_per_revolution = 400;
  double length_scale = 0.0;          // [m] L; 0 = the first bearing's clearance
  int warmup_revolutions = 400;       // from the guess (or the initial state) before Newton
  int max_newton_iterations = 25;
  double newton_tolerance = 1e-11;    // max |P(z) - z| in scaled units
  double difference_step = 1e-7;      // forward-difference step in scaled units
};

struct FloquetResult {
  bool converged = false;
  std::string reason;                 // why not converged
  double speed_rpm = 0.0;
  State orbit;                        // a state on the orbit at the section (t = 0)
  std::vector<std::complex<double>> multipliers;  // sorted by decreasing modulus
  double max_modulus = 0.0;
  double most_negative_real = 0.0;    // the smallest real part among the real multipliers
  int newton_iterations = 0;
  double residual = 0.0;              // final max |P(z) - z|, scaled
};

// The Period-1 orbit at `speed_rpm` and its multipliers. `guess` (a state at a section) seeds
// the warm-up; null = the model's initial state.
FloquetResult period_one_orbit(const Model& m, double speed_rpm, const FloquetOptions& options,
                               const State* guess = nullptr);

// Speed in [rpm_low, rpm_high] where a real multiplier of the Period-1 orbit crosses -1,
// located by scanning with `scan_step` and bisecting to `tolerance_rpm`. nullopt when the
// orbit does not flip in the interval (or is already unstable at rpm_low).
struct FlipCrossing {
  double speed_rpm = 0.0;
  FloquetResult below, above;  // the orbits bracketing the crossing
};
std::optional<FlipCrossing> period_doubling_speed(const Model& m, double rpm_low, double rpm_high,
                                                  double scan_step, double tolerance_rpm,
                                                  const FloquetOptions& options);

}  // namespace rotordem::core
