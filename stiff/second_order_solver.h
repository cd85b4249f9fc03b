// CVODE's Newton matrix of a second-order system, stored by blocks and solved through its
// velocity Schur complement.
//
// For y = [q; v] and y' = [v; a(t, q, v)] the Jacobian is J = [[0, I], [A, B]] with
// A = da/dq and B = da/dv (n x n each; core/run/integrators/implicit.h,
// FirstOrderSystem::jacobian_blocks). Every matrix CVODE forms from it (J, its saved copy,
// M = I - gamma J) has the shape [[a11 I, a12 I], [P21, P22]] with scalars a11, a12, so the
// matrix stores two scalars and two n x n blocks (SUNMATRIX_CUSTOM: zero, copy, clone and
// scale-add-identity act on 2 n^2 numbers instead of 4 n^2, vectorised). Its solver
// eliminates the position block:
//   (P22 - (a12 / a11) P21) x2 = b2 - P21 b1 / a11,   x1 = (b1 - a12 x2) / a11,
// and factors only that n x n matrix (LU with partial pivoting, Eigen's blocked algorithm):
// 1/8 of the flops of the 2n x 2n LU. The same solution as a dense solve of M in exact
// arithmetic.
//
// Everything is allocated when the matrix and solver are made (and by CVODE's clone at its
// initialisation); setup and solve allocate nothing.
#pragma once

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

namespace rotordem::stiff {

// A second-order block matrix for n positions (2n unknowns), initially zero. Free with
// SUNMatDestroy. nullptr if an allocation fails.
SUNMatrix make_second_order_matrix(int n, SUNContext ctx);
// Its blocks: A, B column-major n x n (the Jacobian callback writes da/dq and da/dv there and
// sets the upper blocks to [[0, I]] with set_upper).
double* second_order_block_a(SUNMatrix m);
double* second_order_block_b(SUNMatrix m);
void second_order_set_upper(SUNMatrix m, double a11, double a12);

// The direct solver of such matrices. Free with SUNLinSolFree. nullptr if an allocation fails.
SUNLinearSolver make_second_order_linear_solver(int n, SUNContext ctx);

}  // namespace rotordem::stiff
