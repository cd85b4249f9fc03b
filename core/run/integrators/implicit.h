// Implicit (stiff) integration: what the core gives a stiff solver, and what it expects back.
//
// The core depends on Eigen only, so the solver itself lives outside it (rotordem_stiff,
// stiff/: SUNDIALS CVODE, BDF orders 1-5 with a direct linear solver). The core owns
//   - the first-order form of the equations, y = [q; v], y' = [v; M^-1 F(t, q, v)]
//     (FirstOrderSystem::rhs, the same evaluate_forces as every other method),
//   - its Jacobian (FirstOrderSystem::jacobian_blocks: dq'/dq = 0 and dq'/dv = I are exact and
//     implied; the force blocks da/dq, da/dv are the linear interactions' constant part, exact
//     from their coefficients, plus forward differences of the columns that a nonlinear
//     interaction touches, coloured greedily so that columns whose nonlinear rows do not meet
//     share one evaluation),
//   - the root functions that locate contact onsets and separations (the gap of every
//     contact pair, FirstOrderSystem::roots),
//   - the run loop (core/run/implicit_step.cc, run_implicit_steps): sections and orbit samples
//     come from the solver's dense output (the interpolating polynomial of its last step), so the
//     Poincare map is sampled at exact times; rub statistics from accepted steps only, with
//     each onset located by the root finder.
// A solver library registers a factory (set_stiff_solver_factory) before runs start; the CLI
// and the server do it at startup. Without one, `bdf` runs end with a clear reason and
// `automatic` never picks it.
//
// Tangential-spring histories are frozen over a step and committed after each accepted step
// from the slip over it (first order in the history: BDF is meant for film- and shaft-stiff
// scenes; `automatic` keeps dopri5 for rub).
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

class FirstOrderSystem {
 public:
  // ws must outlive the system (its scratch is used for every evaluation).
  FirstOrderSystem(const Model& m, Workspace& ws);

  int size() const { return 2 * m_.num_dof; }
  int num_dof() const { return m_.num_dof; }
  const Model& model() const { return m_; }
  Workspace& workspace() { return ws_; }

  // y' at (t, y) with the histories `committed`. Allocates nothing, throws nothing. Returns
  // false when the forces are not finite (the solver then retries with a smaller step).
  bool rhs(double t, const double* y, double* ydot);
  // Dense Jacobian dy'/dy, column-major with leading dimension size(), at (t, y) whose y' is
  // ydot. Allocates nothing. The same numbers as jacobian_blocks().
  bool jacobian(double t, const double* y, const double* ydot, double* jac);
  // The two force blocks of the Jacobian: a = da/dq, b = da/dv (a = M^-1 F), column-major
  // n x n each (dq'/dq = 0 and dq'/dv = I are exact and not stored). The linear interactions
  // (shaft beam operators with their stiffness-proportional damping, torsion and bending
  // links, support springs; gravity and driven unbalance do not depend on the state) give a
  // constant part, built once exactly from their coefficients (linear_jacobian_blocks); only
  // the columns of DOFs that a nonlinear interaction (oil film, contact, free-spin unbalance)
  // touches are forward differences of the force evaluation, with that constant part
  // subtracted, so that columns whose nonlinear rows do not meet share one evaluation (one
  // evaluation per colour for the q columns and one for the v columns). Allocates nothing.
  bool jacobian_blocks(double t, const double* y, const double* ydot, double* a, double* b);
  // Column groups used by jacobian_blocks() (each group costs one evaluation for its q columns
  // and one for its v columns; DOFs without a nonlinear interaction need none).
  int num_column_groups() const { return num_groups_; }
  // The constant (linear-interaction) part of the blocks.
  const Eigen::MatrixXd& linear_block_a() const { return lin_a_; }
  const Eigen::MatrixXd& linear_block_b() const { return lin_b_; }

  // The variational (tangent) equations: w' = J(t, y) w, i.e. [w_q; w_v]' = [w_v; da/dq w_q +
  // da/dv w_v], at (t, y) whose y' is ydot. Without a nonlinear interaction J is the constant
  // linear part (exact); otherwise the force rows are a central difference of the force
  // evaluation along w, (a(y + h w) - a(y - h w)) / 2h, h w of cbrt(machine epsilon) of the
  // state's scale (typical_q, typical_v): two evaluations, error ~1e-11 relative on a smooth
  // force (exact on a piecewise-linear one except within h of a kink). Allocates nothing.
  bool tangent_rhs(double t, const double* y, const double* ydot, const double* w,
                   double* wdot);

  // Root functions: per contact pair, gap minus centre distance [m] (> 0 open).
  int num_roots() const { return static_cast<int>(m_.contacts.size()); }
  void roots(double t, const double* y, double* g) const;

  // The state <-> y maps.
  void pack(const State& s, double* y) const;
  void unpack(const double* y, double t, State& s) const;

  std::vector<ContactHistory> committed;  // tangential histories seen by every evaluation
  double typical_q = 1e-6, typical_v = 1e-3;  // [m], [m/s] floor of the difference increments
  std::int64_t jacobian_evaluations = 0;

 private:
  const Model& m_;
  Workspace& ws_;
  Eigen::VectorXd q_, v_, f_, f0_, dq_;
  Eigen::MatrixXd lin_a_, lin_b_;  // the linear interactions' part of da/dq, da/dv (constant)
  Eigen::MatrixXd blk_a_, blk_b_;  // scratch of jacobian()
  std::vector<double> spin_accel_saved_;  // the workspace's, restored around each evaluation
  bool column_touches(int column, int row) const { return touches_[column][row] != 0; }

  std::vector<int> group_of_dof_;  // colour of each DOF's column (-1: linear only, no FD)
  std::vector<std::vector<int>> group_columns_;  // the DOFs of each colour
  std::vector<std::vector<char>> touches_;  // [column][row]: a nonlinear interaction couples them
  int num_groups_ = 0;
};

// Options of one solver instance.
struct StiffOptions {
  double rtol = 0.0;               // relative tolerance (0: absolute only)
  std::vector<double> atol;        // per component of y
  double h_max = 0.0;              // [s] largest step (0: none)
  double h_init = 0.0;             // [s] first step (0: the solver's estimate)
  int max_order = 5;               // BDF order cap
  bool analytic_jacobian = true;   // FirstOrderSystem::jacobian; false: the solver's own DQ
  // The tangent vector of StiffSolver::reset_tangent (empty: no tangent): its absolute
  // tolerance per component (in the units of y) and its relative tolerance; the tangent is part
  // of the error test (its steps are the state's).
  std::vector<double> tangent_atol;
  double tangent_rtol = 0.0;
};

enum class StiffStepStatus { ok, root, failure };

class StiffSolver {
 public:
  virtual ~StiffSolver() = default;
  // (Re)start at (t0, y0): after construction and after a discontinuity (a root).
  virtual bool reset(double t0, const double* y0) = 0;
  // One internal step, never past t_stop; *t and y get the step end (or the located root).
  virtual StiffStepStatus step(double t_stop, double* t, double* y) = 0;
  // y(t) for t in the last step (the solver's interpolating polynomial).
  virtual bool dense(double t, double* y) = 0;
  // Start of the last step [s].
  virtual double last_step_start() const = 0;
  virtual std::int64_t steps() const = 0;  // internal steps taken since construction
  virtual std::int64_t jacobian_updates() const = 0;
  virtual std::string last_error() const = 0;
  // One tangent vector w integrated with the state by the same steps (forward sensitivity of
  // the variational equations FirstOrderSystem::tangent_rhs), for Lyapunov exponents. Call
  // after every reset(): w restarts at w0 (the caller renormalises there). False when the
  // solver has no tangent (StiffOptions::tangent_atol empty, or not implemented).
  virtual bool reset_tangent(const double* /*w0*/) { return false; }
  // w at the end of the last step (or at the located root).
  virtual bool tangent(double* /*w*/) { return false; }
};

using StiffSolverFactory = std::unique_ptr<StiffSolver> (*)(FirstOrderSystem& system,
                                                           const StiffOptions& options);

// Registered once at program start (not thread-safe against concurrent runs).
void set_stiff_solver_factory(StiffSolverFactory factory, const char* name);
StiffSolverFactory stiff_solver_factory();
// "SUNDIALS CVODE 6.4.1" or "" when none is registered.
const std::string& stiff_solver_name();

}  // namespace rotordem::core
