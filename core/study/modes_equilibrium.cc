// Static equilibrium of the lateral system with the nonlinear oil films (modes_parts.h).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/LU>

#include "core/study/modes_parts.h"

namespace rotordem::core::modes_detail {

namespace {

// b - K q + film forces: the static residual force per translational DOF [N].
Eigen::VectorXd static_residual(const Model& m, const LateralSystem& s, const Eigen::VectorXd& q,
                                double omega, double* max_eps) {
  Eigen::VectorXd r = s.b - s.k * q;
  *max_eps = 0.0;
  for (const Bearing& b : m.bearings) {
    const FilmState st = film_state(m, b, q);
    *max_eps = std::max(*max_eps, st.eps);
    const Vec2 f = film_force(m, b, st.dx, st.dy, 0.0, 0.0, omega);
    for (int dir = 0; dir < 2; ++dir) {
      const int j = tdof(m, b.journal, dir), h = tdof(m, b.housing, dir);
      if (j >= 0) r[j] += f[dir];
      if (h >= 0) r[h] -= f[dir];
    }
  }
  return r;
}

// The journal offset d (journal - housing) at which the film force at rest equals `target`
// (2D Newton with a line search inside the clearance).
Vec2 single_bearing_offset(const Model& m, const Bearing& b, const Vec2& target, double omega) {
  const double t = std::hypot(target[0], target[1]);
  if (t == 0.0) return {0.0, 0.0};
  Eigen::Vector2d d(-0.5 * b.clearance * target[0] / t, -0.5 * b.clearance * target[1] / t);
  auto res = [&](const Eigen::Vector2d& x) {
    const Vec2 f = film_force(m, b, x[0], x[1], 0, 0, omega);
    return Eigen::Vector2d(f[0] - target[0], f[1] - target[1]);
  };
  Eigen::Vector2d r = res(d);
  for (int it = 0; it < kMaxNewtonIterations && r.norm() > kNewtonForceTolerance * t; ++it) {
    const Eigen::Matrix2d jac = film_derivative(m, b, d[0], d[1], omega, true);
    const Eigen::Vector2d step = jac.fullPivLu().solve(-r);
    double alpha = 1.0;
    for (int h = 0; h < kMaxLineSearchHalvings; ++h, alpha *= 0.5) {
      const Eigen::Vector2d trial = d + alpha * step;
      if (trial.norm() < kMaxNewtonEccentricity * b.clearance && res(trial).norm() < r.norm()) break;
    }
    d += alpha * step;
    r = res(d);
  }
  return {d[0], d[1]};
}

}  // namespace

Eigen::VectorXd static_equilibrium(const Model& m, const LateralSystem& s, double omega,
                                   double speed_rpm) {
  const int n = m.num_translational_dof;
  const Reduction red = pin_journals(m, true);
  const Eigen::MatrixXd kr = reduce_matrix(s.k, red);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(kr);
  if (kr.rows() > 0 && !lu.isInvertible()) {
    throw std::runtime_error("no static equilibrium: with the journals pinned the system has a "
                             "rigid-body motion (an element or shaft held by nothing)");
  }
  const Eigen::VectorXd qr =
      kr.rows() > 0 ? Eigen::VectorXd(lu.solve(reduce_vector(s.b, red))) : Eigen::VectorXd();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  for (int d = 0; d < n; ++d) {
    q[d] = red.map[d] >= 0 ? qr[red.map[d]] : m.rest_position[m.dof_element[d]][d % 2];
  }
  // Pinned journals on fixed housings sit at the housing centre.
  for (const Bearing& b : m.bearings) {
    for (int dir = 0; dir < 2; ++dir) {
      const int j = tdof(m, b.journal, dir);
      if (j >= 0 && red.map[j] < 0) q[j] = element_position(m, b.housing, dir, q);
    }
  }
  double eps = 0.0;
  const Eigen::VectorXd r0 = s.b - s.k * q;  // the pins' reactions are -r0 at the journals
  // Journals of one rigid body share a DOF: its reaction is split evenly among their
  // bearings and the DOF moves by the mean of their offsets (each bearing taking the whole
  // load, offsets added once per bearing, started a rigid rotor beyond eps 0.98 at some
  // speeds, e.g. the bundled rig at 3700 and 6000 rpm, and Newton never took a step).
  std::vector<int> sharing(static_cast<std::size_t>(n), 0);
  for (const Bearing& b : m.bearings) {
    if (m.dof[b.journal] >= 0) ++sharing[static_cast<std::size_t>(m.dof[b.journal])];
  }
  for (const Bearing& b : m.bearings) {
    const int j = m.dof[b.journal];
    if (j < 0) continue;
    const double share = 1.0 / sharing[static_cast<std::size_t>(j)];
    const Vec2 d = single_bearing_offset(m, b, {-share * r0[j], -share * r0[j + 1]}, omega);
    q[j] += share * d[0];
    q[j + 1] += share * d[1];
  }
  const double load_scale = std::max(s.b.cwiseAbs().maxCoeff(), 1e-30);
  Eigen::VectorXd r = static_residual(m, s, q, omega, &eps);
  int it = 0;
  for (; it < kMaxNewtonIterations && r.cwiseAbs().maxCoeff() > kNewtonForceTolerance * load_scale;
       ++it) {
    Eigen::MatrixXd jac = -s.k;
    for (const Bearing& b : m.bearings) {
      const FilmState st = film_state(m, b, q);
      add_relative_block(m, b, film_derivative(m, b, st.dx, st.dy, omega, true), jac);
    }
    const Eigen::VectorXd step = jac.partialPivLu().solve(-r);
    if (!step.allFinite()) break;
    double alpha = 1.0;
    Eigen::VectorXd trial, rt;
    for (int h = 0; h < kMaxLineSearchHalvings; ++h, alpha *= 0.5) {
      trial = q + alpha * step;
      rt = static_residual(m, s, trial, omega, &eps);
      if (eps < kMaxNewtonEccentricity && rt.norm() < r.norm()) break;
    }
    if (!(eps < kMaxNewtonEccentricity)) break;
    q = trial;
    r = rt;
  }
  if (!(r.cwiseAbs().maxCoeff() <= kNewtonForceTolerance * load_scale)) {
    throw std::runtime_error("no static equilibrium found at " + fmt(speed_rpm) +
                             " rpm (residual " + fmt(r.cwiseAbs().maxCoeff()) + " N after " +
                             std::to_string(it) + " Newton steps): a journal may be pushed "
                             "beyond eps = " + fmt(kMaxNewtonEccentricity) + " by its load");
  }
  return q;
}

}  // namespace rotordem::core::modes_detail
