// reduce_shafts(): a Craig-Bampton (fixed-interface) modal reduction of the linear shafts of a
// compiled Model, with every nonlinear force left at its physical DOFs.
//
// Why: a meshed shaft's short intervals carry high local modes (stiffness ~ EI/L^3 and GJ/L on
// the lumped node masses) that set the explicit step although the response never excites them
// (turbine_generator.json: 26 000 steps/rev, tests/bench/README.md "Stiff rotors").
//
// Partition. Boundary DOFs b: every DOF of a shaft node that is not a generated interior node:
// the stations (journals, disks, couplings) and any generated node that another interaction
// (bearing, contact, support, link, unbalance) touches. Interior DOFs i: the generated shaft
// nodes SHAFT/nodeK with nothing but the shaft on them. Per direction (x and y share the
// three-moment K_s, C_s = beta K_s) and for torsion (GJ/L links, spin DOFs):
//
//   x_i = Psi x_b + Phi eta,   Psi = -K_ii^-1 K_ib        (static constraint modes)
//                              K_ii Phi = M_ii Phi Lambda (fixed-interface modes, f <= cutoff)
//   T = [I 0; Psi Phi],  K_r = T^T K T,  C_r = T^T C T,  M_r = T^T M T,  f_r = T^T f
//
// Psi reproduces rigid-body motion exactly, so gravity (T^T m g) and the rigid spin are exact;
// below the cutoff the reduced eigenfrequencies converge from above on the full model's
// (interlacing); the error is the truncation of the fixed-interface modes above the cutoff.
// A driven element on a torsional shaft is a boundary DOF with prescribed angle phi_d(t): its
// coupling enters as a known moment (relative angles, model.h ReducedBlock) plus the inertia
// coupling T^T M t_d alpha(t); the drive's reaction is the physical link moment 1_D^T K phi.
// Modal coordinate k is scaled so that it equals the largest nodal deflection of its mode [m]
// (torsion: the largest nodal twist [rad]); its pseudo-element SHAFT/modeK (SHAFT/torsion_modeK)
// carries it as x/y (spin angle). Interior nodes are not in the reduced model or its results.
//
// Scope: refused (std::invalid_argument with the reason) when the model has no shaft, a shaft
// node is fixed, or the interior stiffness is singular (a mechanism once the boundary is held).
// Not for `rotordem modes` (full model) or bdf (its Jacobian assumes a diagonal mass).
// Dense, allocates, O(n^3) in the shaft's node count; run once before the run loop.
#pragma once

#include "core/model/model.h"

namespace rotordem::core {

struct ShaftReductionOptions {
  double cutoff_hz = 0.0;  // keep fixed-interface modes with f <= cutoff_hz [Hz]; > 0
};

Model reduce_shafts(const Model& full, const ShaftReductionOptions& options);

}  // namespace rotordem::core
