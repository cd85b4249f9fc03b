// An independent Euler-Bernoulli finite-element model for the shaft tests: Hermite cubic
// elements with (w, theta = dw/dz) at each node. Cubic Hermite elements are exact for a beam
// loaded only at its nodes, so the FE results are the exact beam results up to rounding; the
// code shares nothing with core/shaft_beam.* or core/shaft_reduction.* (different unknowns,
// different equations).
//
// DOF order: (w_0, theta_0, w_1, theta_1, ...). Forces conjugate to w, moments to theta.
#pragma once

#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

namespace rotordem::test {

inline Eigen::MatrixXd fe_full_stiffness(const std::vector<double>& z,
                                         const std::vector<double>& ei) {
  const int n = static_cast<int>(z.size());
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  for (int e = 0; e + 1 < n; ++e) {
    const double l = z[e + 1] - z[e];
    const double c = ei[e] / (l * l * l);
    Eigen::Matrix4d ke;
    ke << 12, 6 * l, -12, 6 * l,              //
        6 * l, 4 * l * l, -6 * l, 2 * l * l,  //
        -12, -6 * l, 12, -6 * l,              //
        6 * l, 2 * l * l, -6 * l, 4 * l * l;
    k.block<4, 4>(2 * e, 2 * e) += c * ke;
  }
  return k;
}

// Static condensation onto the translations: K_c = K_ww - K_wt K_tt^-1 K_tw.
inline Eigen::MatrixXd fe_condensed_stiffness(const std::vector<double>& z,
                                              const std::vector<double>& ei) {
  const int n = static_cast<int>(z.size());
  const Eigen::MatrixXd k = fe_full_stiffness(z, ei);
  Eigen::MatrixXd kww(n, n), kwt(n, n), ktt(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      kww(i, j) = k(2 * i, 2 * j);
      kwt(i, j) = k(2 * i, 2 * j + 1);
      ktt(i, j) = k(2 * i + 1, 2 * j + 1);
    }
  }
  return kww - kwt * ktt.llt().solve(kwt.transpose());
}

// The beam on rigid pins at `supports` (w = 0, theta free), unit loads along +w at `loads`.
struct FeSupported {
  Eigen::MatrixXd flexibility;      // (loads x loads) deflection at i per unit load at j
  Eigen::MatrixXd reactions;        // (supports x loads) support force on the beam, along +w
  Eigen::MatrixXd support_moments;  // (supports x loads) EI w'' at the support
};

inline FeSupported fe_supported(const std::vector<double>& z, const std::vector<double>& ei,
                                const std::vector<int>& supports, const std::vector<int>& loads) {
  const int n = static_cast<int>(z.size());
  const Eigen::MatrixXd k = fe_full_stiffness(z, ei);
  std::vector<bool> fixed(2 * n, false);
  for (int s : supports) fixed[2 * s] = true;
  std::vector<int> free;
  for (int d = 0; d < 2 * n; ++d) {
    if (!fixed[d]) free.push_back(d);
  }
  const int nf = static_cast<int>(free.size());
  Eigen::MatrixXd kff(nf, nf);
  for (int i = 0; i < nf; ++i) {
    for (int j = 0; j < nf; ++j) kff(i, j) = k(free[i], free[j]);
  }
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(kff);
  const int np = static_cast<int>(loads.size());
  const int ns = static_cast<int>(supports.size());
  FeSupported out;
  out.flexibility.resize(np, np);
  out.reactions.resize(ns, np);
  out.support_moments.resize(ns, np);
  for (int j = 0; j < np; ++j) {
    Eigen::VectorXd p = Eigen::VectorXd::Zero(nf);
    for (int i = 0; i < nf; ++i) {
      if (free[i] == 2 * loads[j]) p[i] = 1.0;
    }
    const Eigen::VectorXd uf = lu.solve(p);
    Eigen::VectorXd u = Eigen::VectorXd::Zero(2 * n);
    for (int i = 0; i < nf; ++i) u[free[i]] = uf[i];
    const Eigen::VectorXd f = k * u;  // external nodal forces and moments
    for (int i = 0; i < np; ++i) out.flexibility(i, j) = u[2 * loads[i]];
    for (int i = 0; i < ns; ++i) {
      const int s = supports[i];
      out.reactions(i, j) = f[2 * s];
      // EI w'' at node s: the end moment of an adjacent element (the right end of the element
      // on its left: +M2; the left end of the element on its right: -M1).
      const int e = (s > 0) ? s - 1 : 0;
      const double l = z[e + 1] - z[e];
      const double c = ei[e] / (l * l * l);
      const Eigen::Vector4d ue(u[2 * e], u[2 * e + 1], u[2 * e + 2], u[2 * e + 3]);
      Eigen::Vector4d row_m1(6 * l, 4 * l * l, -6 * l, 2 * l * l);
      Eigen::Vector4d row_m2(6 * l, 2 * l * l, -6 * l, 4 * l * l);
      out.support_moments(i, j) = (s > 0) ? c * row_m2.dot(ue) : -c * row_m1.dot(ue);
    }
  }
  return out;
}

}  // namespace rotordem::test
