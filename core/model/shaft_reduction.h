// SpanReduction: the paper's §3 reduction of a multi-span shaft to single spans, as reported
// quantities (equivalent stiffness and equivalent loads, docs/physics.md §4.6).
//
// Given a ShaftBeam (nodes, EI per interval), a set of support nodes (rigid pins: w = 0, no
// settlement, free rotation) and a set of load nodes (point loads P_j along +w), the shaft is
// a statically indeterminate continuous beam. The redundants are the bending moments over the
// interior supports; they solve the three-moment (Clapeyron) equations
//
//   sum_u delta_tu X_u = -Delta_tj,  delta_tu = int m_t m_u / EI dz,  Delta_tj = int m_t m0_j/EI dz
//
// where m0_j is the moment diagram of a unit load at node j on the primary structure (hinges
// over the interior supports: simply supported spans, overhangs as cantilevers of the end
// spans) and m_t the triangular diagram of a unit moment over interior support t. For a span
// of uniform EI these are exactly the classical coefficients L/(6EI), L/(3EI) and load terms
// P a b (L + a)/(6 L EI) of docs/physics.md §4.6; a stepped span is integrated exactly (every
// diagram is linear between nodes). Then, by the unit-load theorem,
//
//   F_ij = int M_j m0_i / EI dz              flexibility [m/N]: deflection at i per unit P_j
//   k_eq,i = 1 / F_ii                        equivalent single-span stiffness [N/m]
//   C_ij = F_ij / F_ii (j != i), C_ii = 0    equivalent-load coefficients [-]
//   delta_i = (P_i + P_eq,i) / k_eq,i,  P_eq,i = sum_j C_ij P_j,  i.e. delta = F P exactly.
//
// Sign conventions are those of core/model/shaft_beam.h: loads, deflections and reactions along +w
// (a reaction is the force the support exerts on the shaft, so a downward load gives mostly
// upward, i.e. negative-along-the-load, reactions: sum of reactions = -sum of loads);
// moments are M = EI w'' (hogging over an interior support is positive:
// M = -(the sagging-positive moment of docs/physics.md)).
//
// What is reduced and what is approximated:
//   * Exact (for the Euler-Bernoulli model): the reduction is static condensation with rigid
//     supports; nothing is lost for static loads at the load nodes.
//   * In dynamics, the paper's single-span model is exact only if P_j contains, at each step,
//     every force on the other load nodes (inertia, damping, bearing, contact); supports are
//     rigid here, whereas the engine's runtime operator (ShaftBeam) treats every node as a
//     "support with settlement", so flexible bearings and inertia everywhere come for free.
//   * Approximations shared by both: massless slopes (no rotary or diametral inertia of the
//     shaft sections, hence no gyroscopic moments), no shear deformation, and the shaft's mass
//     lumped onto its nodes (core/study/modes_linear.h), not distributed.
//
// Not on the hot path: dense, allocates, throws std::invalid_argument on bad node lists.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/model/shaft_beam.h"

namespace rotordem::core {

struct SpanReduction {
  std::vector<int> support_nodes;  // ascending node indices of the rigid supports
  std::vector<int> load_nodes;     // node indices of the loads, in the order given

  // Per unit load at load node j (column j):
  Eigen::MatrixXd support_moments;  // (supports x loads) M = EI w'' at each support [N m/N]
  Eigen::MatrixXd reactions;        // (supports x loads) support force on the shaft [N/N]
  Eigen::MatrixXd flexibility;      // (loads x loads) F_ij [m/N]

  Eigen::VectorXd equivalent_stiffness;          // k_eq,i = 1/F_ii [N/m]
  Eigen::MatrixXd equivalent_load_coefficients;  // C_ij = F_ij/F_ii, zero diagonal [-]

  int num_supports() const { return static_cast<int>(support_nodes.size()); }
  int num_loads() const { return static_cast<int>(load_nodes.size()); }

  // For loads P (size num_loads(), [N]):
  Eigen::VectorXd deflections(const Eigen::VectorXd& loads) const;              // F P [m]
  Eigen::VectorXd equivalent_loads(const Eigen::VectorXd& loads) const;         // C P [N]
  Eigen::VectorXd support_reactions(const Eigen::VectorXd& loads) const;        // [N]
  Eigen::VectorXd support_bending_moments(const Eigen::VectorXd& loads) const;  // [N m]
};

// support_nodes: at least two, strictly increasing, valid node indices; load_nodes: distinct
// valid node indices, none of them a support (a load on a rigid support goes straight to it).
SpanReduction reduce_spans(const ShaftBeam& shaft, std::vector<int> support_nodes,
                           std::vector<int> load_nodes);

}  // namespace rotordem::core
