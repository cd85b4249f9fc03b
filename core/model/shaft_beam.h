// ShaftBeam: the bending operator of a continuous shaft (paper §3, three-moment equations).
//
// A shaft is an Euler-Bernoulli beam along z whose only loads are point forces at its nodes
// (DEM elements: journals, disks, and intermediate shaft nodes). Between two nodes the
// bending moment is then linear, and the nodal moments M_k satisfy the three-moment
// (Clapeyron) equation with support settlement, written at every interior node k:
//
//   M_{k-1} L_k/(6 EI_k) + M_k (L_k/(3 EI_k) + L_{k+1}/(3 EI_{k+1})) + M_{k+1} L_{k+1}/(6 EI_{k+1})
//       = (w_{k+1} - w_k)/L_{k+1} - (w_k - w_{k-1})/L_k
//
// with moment-free ends (M_0 = M_{n-1} = 0). L_k is the length of interval k (between nodes
// k-1 and k) and EI_k its flexural rigidity [N m^2]; w are the nodal deflections in one
// transverse direction [m]. The nodal shear forces follow from the moment jumps. Solving this
// tridiagonal system each step is the exact static condensation of the beam onto its nodes
// (the nodes carry all the mass; the slopes are massless), at O(n) cost.
//
// Sign conventions (x and y are treated alike, one direction per call):
//   * w_k: deflection of node k along the transverse axis (+x or +y) [m].
//   * Every force (apply()'s f, K w, loads, bearing/support forces) acts along that same axis,
//     positive along +w [N].
//   * M_k = EI w''(z_k): the curvature-signed bending moment [N m], the one the equation above
//     is written in (it is the slope-continuity condition w'(z_k^-) = w'(z_k^+)). Under a load
//     along +w it is negative (sagging) and over an interior support positive (hogging):
//     M_k = -(the sagging-positive moment of docs/physics.md §4.6), e.g. +3(P1+P2)L/32 over the
//     middle support of two equal spans.
//   * With s_k = (M_k - M_{k-1})/L_k = dM/dz on interval k and s_0 = s_n = 0 (free ends), the
//     force the rest of the system must apply to node k to hold the deflection w is
//     F_k = s_{k+1} - s_k (M'' = q, point loads make jumps in M'). So F = K w with
//     K = D^T A^-1 D, D the (n-2) x n matrix of the right-hand side above and A the
//     tridiagonal three-moment matrix; K is symmetric positive semi-definite and
//     w^T K w / 2 = integral of M^2/(2 EI) dz is the bending energy.
//   * apply() returns f = -K w, the elastic force of the shaft on its nodes.
//
// Scope: supports are not special here; a bearing or pin is just a node that receives an
// external force, and overhangs are intervals beyond the outer bearings. n = 2 (one interval,
// moment-free ends) has no interior node: the two nodes can only move rigidly, K = 0.
// Not modelled (see also core/model/shaft_reduction.h): rotary and diametral inertia of the shaft
// sections and gyroscopic moments (the slopes are massless), shear deformation (Timoshenko),
// and distributed loads between nodes (the shaft's weight must be lumped onto the nodes).
//
// Hot-path layout: the LDL^T factors of A are indexed by node k (entries k = 1..n-2 used), so
// apply() is two sweeps over the scratch (forward elimination with the right-hand side
// formed on the fly, back substitution) and one sweep forming the shear jumps.
//
// The implementation is in core/model/shaft_beam.cc.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace rotordem::core {

class ShaftBeam {
 public:
  ShaftBeam() = default;

  // positions: axial coordinates of the n >= 2 nodes, strictly increasing [m];
  // flexural_rigidity: EI of each of the n - 1 intervals [N m^2], all > 0.
  // Preconditions are checked by the caller (compile); violating them is a programming error.
  ShaftBeam(std::vector<double> positions, std::vector<double> flexural_rigidity);

  int num_nodes() const { return static_cast<int>(positions_.size()); }
  const std::vector<double>& positions() const { return positions_; }
  const std::vector<double>& flexural_rigidity() const { return ei_; }

  // Scratch doubles apply() needs (num_nodes()).
  int scratch_size() const;

  // f = -K w: the elastic forces the shaft exerts on its nodes for nodal deflections w
  // (both arrays of size num_nodes()). O(n); allocates nothing; `scratch` has scratch_size().
  // f must not alias scratch; it may alias w.
  void apply(const double* w, double* f, double* scratch) const;

  // The nodal bending moments M_k = EI w''(z_k) for deflections w (m[0] = m[n-1] = 0), the
  // solution of the three-moment system [N m]. O(n); allocates nothing; m has num_nodes().
  void bending_moments(const double* w, double* m) const;

  // The condensed stiffness K (n x n, symmetric, rigid-body modes in its null space) [N/m].
  // Built from apply() on unit vectors and symmetrised (O(n^2)); for compile and analysis.
  Eigen::MatrixXd stiffness_matrix() const;

 private:
  std::vector<double> positions_;
  std::vector<double> ei_;
  // LDL^T of the tridiagonal three-moment matrix A over the interior nodes, indexed by node.
  std::vector<double> inv_interval_;  // [i] = 1 / L_{i+1}, the interval from node i to i+1
  std::vector<double> inv_pivot_;     // [k] = 1 / D_k (k = 1..n-2; 0 elsewhere)
  std::vector<double> multiplier_;    // [k] = L_{k,k-1} = A_{k,k-1} / D_{k-1} (k = 2..n-2)
};

}  // namespace rotordem::core
