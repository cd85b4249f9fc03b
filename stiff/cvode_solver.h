// rotordem_stiff: the implicit integrator behind `integrator: bdf`, SUNDIALS CVODE(S).
//
// Why a library and why this one: a stiff solver (variable-order BDF, Newton iterations with a
// reused Jacobian, error control, dense output, root finding) is a well-studied piece of
// numerical software that CVODE (LLNL, BSD-3, Debian's libsundials-dev 6.4) provides and keeps;
// writing one by hand would re-implement it less well. The core stays Eigen-only: it defines the
// interface (core/run/integrators/implicit.h: the first-order system, its finite-difference
// Jacobian and the contact root functions) and this library implements it; the CLI and the
// server link it and call register_cvode() at startup.
//
// Configuration: CVODE BDF (orders 1-5, CV_BDF with Newton iteration) with the core's
// Jacobian blocks da/dq, da/dv (FirstOrderSystem::jacobian_blocks: the linear interactions'
// constant part plus coloured differences of the nonlinear columns only) in a second-order
// block matrix whose Newton matrix is solved through its n x n velocity Schur complement
// (stiff/second_order_solver.h: Eigen's blocked LU of n x n instead of SUNDIALS' dense LU of
// 2n x 2n; on turbine_generator.json, n = 159, this took bdf from 46 s to ~2-3 s per revolution),
// absolute tolerances per component (rtol 0), the run's stop times, the contact gaps as root
// functions. Every CVODE object is created at setup; a step allocates nothing.
//
// The library is CVODES (CVODE plus forward sensitivity, the same BDF code): with
// StiffOptions::tangent_atol set, reset_tangent()/tangent() integrate one tangent vector
// w' = J(t, y) w (FirstOrderSystem::tangent_rhs as the sensitivity right-hand side, no
// parameters; staggered corrector with the state's Newton matrix; w on the state's steps,
// outside the error test by default), the variational equations of bdf's Lyapunov exponent
// (core/run/variational.h).
#pragma once

#include <memory>

#include "core/run/integrators/implicit.h"

namespace rotordem::stiff {

// A CVODE BDF solver for `system` (the system must outlive it).
std::unique_ptr<core::StiffSolver> make_cvode_solver(core::FirstOrderSystem& system,
                                                     const core::StiffOptions& options);

// Registers make_cvode_solver as the core's stiff solver ("SUNDIALS CVODES <version>").
void register_cvode();

}  // namespace rotordem::stiff
