// Periodic orbits of the unbalanced rigid rotor by shooting, their Floquet multipliers, and a
// continuation sweep in speed that locates every change of stability.
//
// n-revolution map P_n: z(0) -> z(2 pi n) of the dimensionless journal state (rigid_rotor.h),
// integrated with classic RK4 at a fixed number of steps per revolution. A period-n orbit is a
// fixed point P_n(z*) = z*, found by Newton with the monodromy matrix M = dP_n/dz (central
// differences of the discrete map). Floquet multipliers are the eigenvalues of M; the orbit is
// stable when all |mu| < 1. A multiplier leaving the unit circle through -1 is a period doubling,
// through +1 a fold, a complex pair a Neimark-Sacker bifurcation. Crossings are bracketed by
// bisection on the number of unstable multipliers, then refined by a secant step on the
// crossing multiplier's |mu| - 1.
#pragma once

#include <string>
#include <vector>

#include "reference/rigid_rotor.h"

namespace rotordem::reference {

struct ShootingOptions {
  int steps_per_rev = 400;          // RK4 steps per revolution
  int period_revs = 1;              // n: period of the orbit in revolutions
  double fd_step = 1e-6;            // monodromy finite-difference step [units of C, C omega]
  double newton_tolerance = 1e-11;  // on |P_n(z) - z|_inf
  int max_newton_iterations = 40;
};

State4 revolution_map(const JournalModel& model, const State4& z0, const ShootingOptions& options);
Matrix4 monodromy_matrix(const JournalModel& model, const State4& z0,
                         const ShootingOptions& options);

struct PeriodicOrbit {
  bool converged = false;
  int period_revs = 1;
  State4 state = State4::Zero();  // z at tau = 0 mod 2 pi (unbalance along +x)
  Matrix4 monodromy = Matrix4::Zero();
  Multipliers multipliers = Multipliers::Zero();  // sorted by decreasing modulus
  double residual = 0.0;                          // |P_n(z) - z|_inf at the returned state
  double one_rev_defect = 0.0;  // |P_1(z) - z|_inf: ~0 means a period-1 orbit in disguise
  int newton_iterations = 0;
  double max_eccentricity = 0.0;  // max |(x, y)| over the orbit (RK4 nodes)
  double spectral_radius() const;
  int num_unstable() const;  // number of multipliers with |mu| > 1
};

PeriodicOrbit shoot_orbit(const JournalModel& model, const State4& guess,
                          const ShootingOptions& options);

// Stable P1 orbit of the rig at one speed, starting from the static equilibrium and a transient.
PeriodicOrbit period1_orbit(const RigParameters& rig, double speed_rpm,
                            const ShootingOptions& options);

enum class Crossing { period_doubling, fold, neimark_sacker };
std::string to_string(Crossing crossing);

struct StabilityChange {
  double speed_rpm = 0.0;    // located crossing speed
  double bracket_rpm = 0.0;  // width of the bisection bracket around it [rpm]
  Crossing type = Crossing::period_doubling;
  bool stability_lost = true;  // true: the number of unstable multipliers grows with speed
  int num_unstable_below = 0;  // unstable multipliers just below / above the crossing
  int num_unstable_above = 0;
  bool stable_below = false;  // the orbit as a whole (all |mu| < 1) just below / above
  bool stable_above = false;
  Multipliers multipliers = Multipliers::Zero();  // at speed_rpm
  State4 state = State4::Zero();                  // orbit state at speed_rpm
  State4 critical_direction = State4::Zero();     // real eigenvector of the -1 multiplier (PD)
};

struct SweepPoint {
  double speed_rpm = 0.0;
  PeriodicOrbit orbit;
};

struct SweepOptions {
  double from_rpm = 3000.0;
  double to_rpm = 8000.0;
  double step_rpm = 50.0;
  double min_step_rpm = 0.01;          // continuation gives up (branch end) below this step
  double locate_tolerance_rpm = 1e-3;  // bisection bracket width of every located crossing
  // A period-n (n > 1) branch has merged into the P1 orbit when |P_1(z) - z| falls below this.
  double merge_tolerance = 1e-5;
  ShootingOptions shooting;
};

struct SweepResult {
  int period_revs = 1;
  std::vector<SweepPoint> points;
  std::vector<StabilityChange> changes;  // in increasing speed
  bool branch_ended = false;             // Newton lost the branch (e.g. a fold turns it back)
  bool merged_into_p1 = false;           // a period-n branch collapsed onto the P1 orbit
  double branch_end_rpm = 0.0;           // last converged speed if branch_ended or merged_into_p1
  // The branch ended because a real multiplier reached +1 (saddle-node: the orbit ceases to
  // exist); fold_rpm extrapolates the last two points with the square-root law (1 - mu)^2 ~ s*-s.
  bool ends_at_fold = false;
  double fold_rpm = 0.0;
};

// Continuation from a converged orbit at start.speed_rpm up to options.to_rpm (options.from_rpm is
// ignored; options.shooting.period_revs must equal start.orbit.period_revs).
SweepResult sweep_orbit(const RigParameters& rig, const SweepPoint& start,
                        const SweepOptions& options);

// P1 continuation from options.from_rpm (stable orbit from a transient) to options.to_rpm.
SweepResult sweep_period1(const RigParameters& rig, const SweepOptions& options);

// The period-2n orbit born at a period doubling of a period-n branch: shooting on the 2n-rev map
// at pd.speed_rpm + offset_rpm from the old orbit pushed along the critical direction. Returns
// an unconverged orbit if Newton only finds the old orbit again.
SweepPoint period_doubled_orbit(const RigParameters& rig, const StabilityChange& pd,
                                int parent_period_revs, double offset_rpm,
                                const ShootingOptions& parent_options);

// First change in the sweep that makes a stable orbit unstable through -1, or nullptr.
const StabilityChange* first_period_doubling(const SweepResult& sweep);

}  // namespace rotordem::reference
