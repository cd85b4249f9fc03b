#include "core/model/shaft_beam.h"

#include <cassert>
#include <cstddef>
#include <utility>

namespace rotordem::core {

ShaftBeam::ShaftBeam(std::vector<double> positions, std::vector<double> flexural_rigidity)
    : positions_(std::move(positions)), ei_(std::move(flexural_rigidity)) {
  const std::size_t n = positions_.size();
  assert(n >= 2 && ei_.size() == n - 1);
  inv_interval_.assign(n - 1, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    assert(positions_[i + 1] > positions_[i] && ei_[i] > 0.0);
    inv_interval_[i] = 1.0 / (positions_[i + 1] - positions_[i]);
  }
  // Three-moment matrix A at interior node k: diagonal (L_k/EI_k + L_{k+1}/EI_{k+1}) / 3,
  // coupling to k+1: L_{k+1} / (6 EI_{k+1}). Strictly diagonally dominant (diag >= 2 sum of
  // off-diagonals), so LDL^T without pivoting is stable.
  inv_pivot_.assign(n, 0.0);
  multiplier_.assign(n, 0.0);
  double prev_pivot = 0.0;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const double left = 1.0 / (inv_interval_[k - 1] * ei_[k - 1]);  // L_k / EI_k
    const double right = 1.0 / (inv_interval_[k] * ei_[k]);         // L_{k+1} / EI_{k+1}
    double pivot = (left + right) / 3.0;
    if (k >= 2) {
      const double coupling = left / 6.0;  // A_{k,k-1}
      multiplier_[k] = coupling / prev_pivot;
      pivot -= multiplier_[k] * coupling;
    }
    inv_pivot_[k] = 1.0 / pivot;
    prev_pivot = pivot;
  }
}

int ShaftBeam::scratch_size() const { return num_nodes(); }

void ShaftBeam::bending_moments(const double* w, double* m) const {
  const int n = num_nodes();
  if (n < 2) {
    if (n == 1) m[0] = 0.0;
    return;
  }
  m[0] = 0.0;
  m[n - 1] = 0.0;
  // Forward elimination (L y = r) with the settlement right-hand side r_k formed on the fly.
  double prev_chord = (w[1] - w[0]) * inv_interval_[0];
  for (int k = 1; k < n - 1; ++k) {
    const double chord = (w[k + 1] - w[k]) * inv_interval_[k];
    m[k] = (chord - prev_chord) - multiplier_[k] * m[k - 1];  // multiplier_[1] = 0
    prev_chord = chord;
  }
  // Back substitution (D L^T M = y); multiplier_[n-1] = 0 and m[n-1] = 0 close the sweep.
  for (int k = n - 2; k >= 1; --k) {
    m[k] = m[k] * inv_pivot_[k] - multiplier_[k + 1] * m[k + 1];
  }
}

void ShaftBeam::apply(const double* w, double* f, double* scratch) const {
  const int n = num_nodes();
  if (n < 2) {
    if (n == 1) f[0] = 0.0;
    return;
  }
  double* m = scratch;
  bending_moments(w, m);
  // f_k = -(s_{k+1} - s_k), s = dM/dz per interval, zero beyond the free ends.
  double slope_left = 0.0;
  for (int k = 0; k < n - 1; ++k) {
    const double slope_right = (m[k + 1] - m[k]) * inv_interval_[k];
    f[k] = slope_left - slope_right;
    slope_left = slope_right;
  }
  f[n - 1] = slope_left;
}

Eigen::MatrixXd ShaftBeam::stiffness_matrix() const {
  const int n = num_nodes();
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n);
  if (n < 2) return k;
  Eigen::VectorXd unit = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd force(n);
  Eigen::VectorXd scratch(scratch_size());
  for (int j = 0; j < n; ++j) {
    unit[j] = 1.0;
    apply(unit.data(), force.data(), scratch.data());
    k.col(j) = -force;
    unit[j] = 0.0;
  }
  // Exact symmetry: the columns agree with the rows only to rounding.
  const Eigen::MatrixXd kt = k.transpose();
  k = 0.5 * (k + kt);
  return k;
}

}  // namespace rotordem::core
