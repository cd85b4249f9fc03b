// The variational (tangent) equations along a bdf trajectory, one revolution at a time: the
// Lyapunov exponent of a bdf run (core/study/sweep.cc, lyapunov_exponent).
//
// Why not two trajectories: a BDF step sequence cannot be replayed, so a perturbed trajectory
// 1e-9 away takes its own steps and locates its own contact onsets, and their integration
// noise, far above the separation, is what it measures (the rub Jeffcott with gravity at
// 1.20 omega_n: +0.038 per revolution for a stable period-1 orbit, RK4 -0.079). The tangent
// vector w of y = [q; v] obeys w' = J(t, y) w (FirstOrderSystem::tangent_rhs) and is integrated
// by the stiff solver together with the state, by the same steps and in its error test
// (StiffSolver::reset_tangent: CVODES forward sensitivity with one direction): the
// derivative of the discrete map, no separation, no noise of its own.
//
// Per revolution: the solver restarts at the state with w normalised (|w| = 1 in the norm
// below), steps to t0 + T, and ln(|w(t0 + T)|) is the interval's log growth. At every contact
// onset or separation (a root: the solver restarts there, as the run loop does) w is
// renormalised too (the growth so far is accumulated) after the saltation jump
//   w+ = w- + (f+ - f-) (n . w-) / (n . f-),   n = grad g (the gap's root function),
// which is zero when the vector field is continuous at the onset (a contact force that vanishes
// at zero penetration: no contact damping, or a Hertz law, whose damping goes with S^1/4) and
// is the first-order jump of the flow's derivative when it is not (a linear spring-dashpot's
// C dS/dt at impact). f- and f+ are the field just before and after the root (y -+ tau f).
// A grazing onset (n . f- ~ 0, the radial speed of the touch) has an unbounded saltation and is
// not corrected (counted in grazing_onsets).
//
// Norm: the two-trajectory method's nondimensional distance, q/L and v/(L omega) over the
// translational DOFs (sweep.cc), so the two methods estimate the same number. The state and
// the tangent are in y's units; non-translational DOFs (spin, torsion) are carried in w but not
// in its norm, as in the two-trajectory distance.
//
// Contact tangential histories are committed after every accepted step as in the run loop
// (core/run/implicit_step.cc); their own sensitivity is not part of w (the solver's state is
// y), so on a scene with tangential springs the exponent omits the history's direction.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/model/model.h"
#include "core/model/state.h"
#include "core/model/workspace.h"

namespace rotordem::core {

class FirstOrderSystem;
class StiffSolver;

class VariationalAdvancer {
 public:
  // omega [rad/s] the constant drive speed, length [m] the norm's length scale; tolerance:
  // the state's absolute tolerance and tangent_tolerance the tangent's (both in units of the
  // error length scale, velocities times omega; the tangent is normalised to 1).
  VariationalAdvancer(const Model& m, double omega, double length, double tolerance,
                      double tangent_tolerance);
  ~VariationalAdvancer();
  // A stiff solver is registered and integrates a tangent.
  bool available() const { return available_; }
  // The initial tangent: every translational coordinate equally (the two-trajectory method's
  // perturbation), normalised.
  Eigen::VectorXd initial_tangent() const;
  // One revolution of s and w (w normalised on return); the interval's ln(|w_end| / |w_start|),
  // NaN when the solver failed (error() says why).
  double advance(State& s, Eigen::VectorXd& w);
  // The norm of w: sqrt(sum over translational DOFs of (w_q / L)^2 + (w_v / (L omega))^2).
  double norm(const Eigen::Ref<const Eigen::VectorXd>& w) const;

  std::int64_t roots() const { return roots_; }               // onsets and separations
  std::int64_t grazing_onsets() const { return grazing_; }    // saltation skipped
  double max_saltation() const { return max_saltation_; }     // largest |w+ - w-| / |w-|
  std::int64_t steps() const;
  const std::string& error() const { return error_; }

 private:
  bool restart(double t, const Eigen::VectorXd& w);
  void saltation(double t, Eigen::VectorXd& w);
  void commit_histories(State& s, double h);

  const Model& m_;
  Workspace ws_;
  double omega_ = 0.0, length_ = 0.0, period_ = 0.0;
  bool available_ = false;
  std::unique_ptr<FirstOrderSystem> sys_;
  std::unique_ptr<StiffSolver> solver_;
  std::vector<double> y_, yp_, f0_, far_, fm_, fp_, g_, gp_, grad_;  // scratch, sized once
  std::int64_t roots_ = 0, grazing_ = 0;
  double max_saltation_ = 0.0;
  std::string error_;
};

}  // namespace rotordem::core
