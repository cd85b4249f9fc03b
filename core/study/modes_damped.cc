// The damped lateral eigenproblem and the labelling of its modes (modes_parts.h).
#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <vector>

#include <Eigen/Eigenvalues>

#include "core/study/modes_linear.h"
#include "core/study/modes_parts.h"

namespace rotordem::core::modes_detail {

DampedSpectrum solve_damped(const Eigen::MatrixXd& k, const Eigen::MatrixXd& c,
                            const Eigen::VectorXd& mass) {
  const int n = static_cast<int>(mass.size());
  DampedSpectrum out;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  a.topRightCorner(n, n).setIdentity();
  const Eigen::VectorXd inv_m = mass.cwiseInverse();
  a.bottomLeftCorner(n, n) = -(inv_m.asDiagonal() * k);
  a.bottomRightCorner(n, n) = -(inv_m.asDiagonal() * c);
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(a);
  if (solver.info() != Eigen::Success) throw std::runtime_error("damped modes: eigensolver failed");
  out.s = solver.eigenvalues();
  const Eigen::VectorXcd& s = out.s;
  const double scale = s.cwiseAbs().maxCoeff();
  struct Entry {
    Eigen::Index i;
    double im;
  };
  std::vector<Entry> oscillating;
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    const double mag = std::abs(s[i]);
    // Rigid-body motions have s = 0 to rounding (~eps * |s|max, whose square is the
    // eigenvalue scale of K phi = omega^2 M phi).
    if (mag <= std::sqrt(kRigidBodyTolerance) * scale) {
      ++out.num_rigid_body;
    } else if (std::abs(s[i].imag()) <= kRealEigenvalue * mag) {
      ++out.num_overdamped;
    } else if (s[i].imag() > 0.0) {
      oscillating.push_back({i, s[i].imag()});
    }
  }
  std::sort(oscillating.begin(), oscillating.end(),
            [](const Entry& x, const Entry& y) { return x.im < y.im; });
  for (const Entry& en : oscillating) out.oscillating.push_back(en.i);
  out.vectors = solver.eigenvectors();
  return out;
}

Mode damped_mode(const DampedSpectrum& sp, Eigen::Index i, const Eigen::VectorXd& mass,
                 const Model& m, const std::vector<ModeNode>& nodes, double omega) {
  const int n = static_cast<int>(mass.size());
  const Eigen::MatrixXcd& v = sp.vectors;
  const std::complex<double> si = sp.s[i];
  Mode md;
  md.frequency_hz = si.imag() / kTwoPi;
  md.damping_ratio = -si.real() / std::abs(si);
  md.stable = si.real() <= 0.0;
  // Whirl: the modal angular momentum sum m Im(x conj(y)) against the spin (CCW, +z).
  double momentum = 0.0;
  for (int d = 0; d + 1 < n; d += 2) {
    momentum += mass[d] * (v(d, i) * std::conj(v(d + 1, i))).imag();
  }
  md.direction = (momentum >= 0.0) == (omega >= 0.0) ? "forward" : "backward";
  const Eigen::Index num_nodes = static_cast<Eigen::Index>(nodes.size());
  md.shape_x = Eigen::VectorXcd::Zero(num_nodes);
  md.shape_y = Eigen::VectorXcd::Zero(num_nodes);
  std::complex<double> largest = 0.0;
  for (Eigen::Index nn = 0; nn < num_nodes; ++nn) {
    const int d = m.dof[nodes[static_cast<std::size_t>(nn)].element];
    if (d < 0) continue;
    md.shape_x[nn] = v(d, i);
    md.shape_y[nn] = v(d + 1, i);
    for (const std::complex<double>& z : {md.shape_x[nn], md.shape_y[nn]}) {
      if (std::abs(z) > std::abs(largest)) largest = z;
    }
  }
  if (std::abs(largest) > 0.0) {
    md.shape_x /= largest;
    md.shape_y /= largest;
  }
  return md;
}

}  // namespace rotordem::core::modes_detail
