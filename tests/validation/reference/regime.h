// Long-run regime of the unbalanced rigid rotor at one speed (docs/physics.md section 5): plain RK4
// from the static equilibrium plus a small kick, a transient, then once-per-revolution Poincare
// samples at a fixed unbalance phase (tau = 0 mod 2 pi). Period-n: smallest n <= max_period with
// max_k |P_{k+n} - P_k|_inf < period_tolerance. Otherwise a crude split into quasi-periodic and
// chaotic from a two-trajectory largest Lyapunov exponent of the Poincare map (Benettin).
// Exists only so that the DEM can be compared "same regime at each test speed".
#pragma once

#include <string>
#include <vector>

#include "reference/rigid_rotor.h"

namespace rotordem::reference {

struct RegimeOptions {
  int steps_per_rev = 400;
  int transient_revs = 1500;
  int record_revs = 256;  // Poincare samples kept for the period test
  int max_period = 16;
  double period_tolerance = 1e-6;  // [units of C and C omega]
  double kick = 0.01;              // initial x offset from the static equilibrium [units of C]
  int lyapunov_settle_revs = 100;  // separation aligns with the leading direction first
  // Averaging window of the Lyapunov estimate; 1000 revs leave ~+-5e-3/rev of noise near chaos.
  int lyapunov_revs = 4000;
  double lyapunov_separation = 1e-9;
  double distinct_tolerance = 1e-4;  // Poincare points closer than this count as one
};

// Thresholds of the decision rule (docs/physics.md section 5.2 d), per revolution.
inline constexpr double kChaosLyapunovPerRev = 1e-2;          // chaos observed at 0.05-0.45/rev
inline constexpr double kQuasiPeriodicLyapunovPerRev = 3e-3;  // QP: |lambda| within noise of 0

enum class Regime { periodic, quasi_periodic, chaotic, undecided, diverged };
std::string to_string(Regime regime);

struct RegimeResult {
  double speed_rpm = 0.0;
  Regime regime = Regime::undecided;
  int period = 0;                 // n for Regime::periodic, else 0
  double period_defect = 0.0;     // max_k |P_{k+n} - P_k|_inf for the reported (or best) n
  int best_period = 0;            // n with the smallest defect (also when not periodic)
  double lyapunov_per_rev = 0.0;  // largest Lyapunov exponent of the Poincare map [1/rev]
  int num_distinct_points = 0;    // among the recorded Poincare points
  double max_eccentricity = 0.0;  // max |(x, y)| over the recorded revolutions (RK4 nodes)
  std::vector<State4> section;    // the recorded Poincare points
};

RegimeResult classify_regime(const RigParameters& rig, double speed_rpm,
                             const RegimeOptions& options);

}  // namespace rotordem::reference
