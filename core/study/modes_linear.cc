#include "core/study/modes_linear.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace rotordem::core {

LinearModes linear_modes(const Eigen::MatrixXd& stiffness, const Eigen::VectorXd& mass,
                         const std::vector<int>& fixed_dofs, double rigid_body_tolerance) {
  const Eigen::Index n = stiffness.rows();
  if (stiffness.cols() != n || mass.size() != n) {
    throw std::invalid_argument("linear_modes: K must be square and match the mass vector");
  }
  std::vector<bool> fixed(static_cast<std::size_t>(n), false);
  for (int d : fixed_dofs) {
    if (d < 0 || d >= n) throw std::invalid_argument("linear_modes: fixed DOF out of range");
    fixed[static_cast<std::size_t>(d)] = true;
  }
  LinearModes modes;
  for (int d = 0; d < static_cast<int>(n); ++d) {
    if (fixed[static_cast<std::size_t>(d)]) continue;
    if (!(mass[d] > 0.0)) throw std::invalid_argument("linear_modes: a free DOF has no mass");
    modes.free_dofs.push_back(d);
  }
  const Eigen::Index m = static_cast<Eigen::Index>(modes.free_dofs.size());
  Eigen::VectorXd inv_sqrt_mass(m);
  for (Eigen::Index i = 0; i < m; ++i) inv_sqrt_mass[i] = 1.0 / std::sqrt(mass[modes.free_dofs[i]]);
  Eigen::MatrixXd a(m, m);
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      a(i, j) =
          inv_sqrt_mass[i] * stiffness(modes.free_dofs[i], modes.free_dofs[j]) * inv_sqrt_mass[j];
    }
  }
  modes.omega_squared.resize(m);
  modes.omega.resize(m);
  modes.shapes = Eigen::MatrixXd::Zero(n, m);
  modes.rigid_body.assign(static_cast<std::size_t>(m), false);
  if (m == 0) return modes;

  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(a);
  if (solver.info() != Eigen::Success) {
    throw std::runtime_error("linear_modes: eigensolver did not converge");
  }
  const Eigen::VectorXd& lambda = solver.eigenvalues();  // ascending
  const double scale = lambda.cwiseAbs().maxCoeff();
  for (Eigen::Index k = 0; k < m; ++k) {
    const bool zero = std::abs(lambda[k]) <= rigid_body_tolerance * scale;
    modes.rigid_body[static_cast<std::size_t>(k)] = zero;
    if (zero) ++modes.num_rigid_body;
    modes.omega_squared[k] = zero ? 0.0 : lambda[k];
    modes.omega[k] = std::sqrt(std::max(modes.omega_squared[k], 0.0));
    Eigen::VectorXd phi = inv_sqrt_mass.cwiseProduct(solver.eigenvectors().col(k));
    Eigen::Index largest = 0;
    phi.cwiseAbs().maxCoeff(&largest);
    if (phi[largest] < 0.0) phi = -phi;  // deterministic sign: largest component positive
    for (Eigen::Index i = 0; i < m; ++i) modes.shapes(modes.free_dofs[i], k) = phi[i];
  }
  return modes;
}

std::vector<double> lumped_nodal_masses(const std::vector<double>& positions,
                                        const std::vector<double>& mass_per_length) {
  const std::size_t n = positions.size();
  if (n < 2 || mass_per_length.size() != n - 1) {
    throw std::invalid_argument("lumped_nodal_masses: need n >= 2 nodes and n - 1 intervals");
  }
  std::vector<double> masses(n, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double half = 0.5 * mass_per_length[i] * (positions[i + 1] - positions[i]);
    if (!(half >= 0.0)) {
      throw std::invalid_argument("lumped_nodal_masses: positions must increase, masses >= 0");
    }
    masses[i] += half;
    masses[i + 1] += half;
  }
  return masses;
}

}  // namespace rotordem::core
