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
// The implementation is in core/shaft_beam.cc.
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

  // Scratch doubles apply() needs.
  int scratch_size() const;

  // f = -K w: the elastic forces the shaft exerts on its nodes for nodal deflections w
  // (both arrays of size num_nodes()). O(n); allocates nothing; `scratch` has scratch_size().
  void apply(const double* w, double* f, double* scratch) const;

  // The condensed stiffness K (n x n, symmetric, rigid-body modes in its null space) [N/m].
  Eigen::MatrixXd stiffness_matrix() const;

 private:
  std::vector<double> positions_;
  std::vector<double> ei_;
  // Precomputed LDL^T factors of the tridiagonal three-moment matrix (interior nodes).
  std::vector<double> inv_interval_;  // 1 / L_k
  std::vector<double> diag_;          // factorized diagonal
  std::vector<double> sub_;           // factorized sub-diagonal multipliers
  std::vector<double> off_;           // original off-diagonal L_k/(6 EI_k)
};

}  // namespace rotordem::core
