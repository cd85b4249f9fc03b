// Linear natural frequencies and mode shapes of K phi = omega^2 M phi with a diagonal
// (lumped) mass matrix: the dense helpers behind `rotordem modes` and the shaft convergence
// study.
//
//   K: stiffness [N/m] (symmetric), M = diag(m) [kg], omega [rad/s].
//
// Fixed (constrained) DOFs are removed before solving (rigid supports: w = 0). The problem is
// symmetrically scaled, A = M^-1/2 K M^-1/2, and solved by Eigen's SelfAdjointEigenSolver;
// phi = M^-1/2 y are mass-normalised (phi^T M phi = I). Eigenvalues whose magnitude is below
// rigid_body_tolerance * max|eigenvalue| are rigid-body modes: reported with omega = 0 and
// flagged (the solver's backward error is ~ eps * max|eigenvalue|, so the computed zero modes
// come out at that level with either sign). A negative eigenvalue beyond the tolerance (an
// indefinite K, i.e. a statically unstable system) keeps its omega_squared and gets omega = 0.
//
// Dense, O(n^3), allocates and throws std::invalid_argument on bad input: compile/analysis
// code, not the step.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace rotordem::core {

// Default relative threshold for a zero (rigid-body) eigenvalue: well above the solver's
// rounding (~1e-14 for the sizes used) and below the first flexible mode of a free-free
// chain of some hundreds of nodes (~(1.5/n)^4 of the largest).
inline constexpr double kRigidBodyTolerance = 1e-12;

struct LinearModes {
  std::vector<int> free_dofs;     // the DOFs kept, ascending
  Eigen::VectorXd omega_squared;  // [rad^2/s^2] ascending, one per free DOF; 0 for rigid-body
  Eigen::VectorXd omega;          // [rad/s] sqrt(max(omega_squared, 0))
  Eigen::MatrixXd shapes;         // (num_dof x modes) mass-normalised, 0 on the fixed DOFs
  std::vector<bool> rigid_body;   // per mode
  int num_rigid_body = 0;

  int num_modes() const { return static_cast<int>(omega.size()); }
};

// stiffness: n x n symmetric; mass: n lumped masses (> 0 on the free DOFs) [kg];
// fixed_dofs: indices in [0, n), any order, duplicates allowed.
LinearModes linear_modes(const Eigen::MatrixXd& stiffness, const Eigen::VectorXd& mass,
                         const std::vector<int>& fixed_dofs,
                         double rigid_body_tolerance = kRigidBodyTolerance);

// Lumps a beam's mass per length onto its nodes: half of each interval's mass m_i L_i to each
// of its two end nodes. positions: n >= 2 strictly increasing [m]; mass_per_length: one per
// interval (n - 1) [kg/m]. Returns n nodal masses [kg].
std::vector<double> lumped_nodal_masses(const std::vector<double>& positions,
                                        const std::vector<double>& mass_per_length);

}  // namespace rotordem::core
