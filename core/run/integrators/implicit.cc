// The core's side of implicit integration: see implicit.h.
#include "core/run/integrators/implicit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "core/forces/dynamics.h"

namespace rotordem::core {

namespace {

StiffSolverFactory g_factory = nullptr;
std::string g_name;

// Relative increment of the forward differences: sqrt of the machine epsilon.
constexpr double kFdIncrement = 1.4901161193847656e-08;
// Relative increment of the central differences (tangent_rhs): cbrt of the machine epsilon.
constexpr double kCentralIncrement = 6.0554544523933395e-06;

}  // namespace

void set_stiff_solver_factory(StiffSolverFactory factory, const char* name) {
  g_factory = factory;
  g_name = factory != nullptr && name != nullptr ? name : "";
}

StiffSolverFactory stiff_solver_factory() { return g_factory; }

const std::string& stiff_solver_name() { return g_name; }

FirstOrderSystem::FirstOrderSystem(const Model& m, Workspace& ws)
    : m_(m),
      ws_(ws),
      q_(m.num_dof),
      v_(m.num_dof),
      f_(m.num_dof),
      f0_(m.num_dof),
      dq_(Eigen::VectorXd::Zero(m.num_dof)),
      lin_a_(Eigen::MatrixXd::Zero(m.num_dof, m.num_dof)),
      lin_b_(Eigen::MatrixXd::Zero(m.num_dof, m.num_dof)),
      blk_a_(m.num_dof, m.num_dof),
      blk_b_(m.num_dof, m.num_dof),
      spin_accel_saved_(ws.spin_accel) {
  committed.assign(m.contacts.size(), {});
  const int n = m.num_dof;
  // ---- the constant part: forces of the linear interactions (core/forces/support.h,
  // bending.h, torsion.h, the shaft's f = -K w - beta K w'), exact from their coefficients.
  auto add = [](Eigen::MatrixXd& blk, int row, int col, double value) {
    if (row >= 0 && col >= 0) blk(row, col) += value;
  };
  for (const SupportSpring& s : m.supports) {
    const int d = m.dof[s.element];
    if (d < 0) continue;
    add(lin_a_, d, d, -s.kx);
    add(lin_a_, d + 1, d + 1, -s.ky);
    add(lin_b_, d, d, -s.cx);
    add(lin_b_, d + 1, d + 1, -s.cy);
  }
  for (const BendingLink& l : m.bending) {  // f_a = -k (c_a - c_b) - c (v_a - v_b), f_b = -f_a
    const int da = m.dof[l.a], db = m.dof[l.b];
    for (int dir = 0; dir < 2; ++dir) {
      const int ca = da >= 0 ? da + dir : -1, cb = db >= 0 ? db + dir : -1;
      for (const auto& [row, sign] : {std::pair{ca, 1.0}, std::pair{cb, -1.0}}) {
        add(lin_a_, row, ca, -sign * l.k);
        add(lin_a_, row, cb, sign * l.k);
        add(lin_b_, row, ca, -sign * l.c);
        add(lin_b_, row, cb, sign * l.c);
      }
    }
  }
  for (const TorsionLink& l : m.torsion) {  // on free spins only (a driven spin is t's)
    const int sa = m.spin_dof[l.a], sb = m.spin_dof[l.b];
    for (const auto& [row, sign] : {std::pair{sa, 1.0}, std::pair{sb, -1.0}}) {
      add(lin_a_, row, sa, -sign * l.k);
      add(lin_a_, row, sb, sign * l.k);
      add(lin_b_, row, sa, -sign * l.c);
      add(lin_b_, row, sb, sign * l.c);
    }
  }
  for (const ShaftOperator& s : m.shafts) {
    const Eigen::MatrixXd k = s.beam.stiffness_matrix();
    const int nodes = static_cast<int>(s.nodes.size());
    for (int i = 0; i < nodes; ++i) {
      const int di = m.dof[s.nodes[i]];
      if (di < 0) continue;
      for (int j = 0; j < nodes; ++j) {
        const int dj = m.dof[s.nodes[j]];
        if (dj < 0) continue;
        for (int dir = 0; dir < 2; ++dir) {
          lin_a_(di + dir, dj + dir) -= k(i, j);
          lin_b_(di + dir, dj + dir) -= s.beta * k(i, j);
        }
      }
    }
  }
  lin_a_ = m.inv_inertia.asDiagonal() * lin_a_;
  lin_b_ = m.inv_inertia.asDiagonal() * lin_b_;

  // ---- the difference columns: the DOFs of the nonlinear interactions. Column i changes the
  // nonlinear force rows of every such interaction that contains DOF i; two columns share a
  // group when their row sets do not meet (one evaluation then gives both columns).
  std::vector<std::vector<int>> sets;
  auto element_dofs = [&](int e, std::vector<int>& out) {
    if (e < 0) return;
    if (m.dof[e] >= 0) {
      out.push_back(m.dof[e]);
      out.push_back(m.dof[e] + 1);
    }
    if (m.spin_dof[e] >= 0) out.push_back(m.spin_dof[e]);
  };
  for (const ContactPair& c : m.contacts) {
    sets.emplace_back();
    element_dofs(c.inner, sets.back());
    element_dofs(c.outer, sets.back());
  }
  for (const Bearing& b : m.bearings) {
    sets.emplace_back();
    element_dofs(b.journal, sets.back());
    element_dofs(b.housing, sets.back());
  }
  for (const Unbalance& u : m.unbalances) {
    if (m.spin[u.element] != SpinMode::free) continue;  // driven: a function of t only
    sets.emplace_back();
    element_dofs(u.element, sets.back());
  }
  std::vector<std::vector<char>> rows(n, std::vector<char>(n, 0));
  std::vector<char> nonlinear(n, 0);
  for (const std::vector<int>& set : sets) {
    for (int i : set) {
      nonlinear[i] = 1;
      for (int j : set) rows[i][j] = 1;
    }
  }
  group_of_dof_.assign(n, -1);
  std::vector<std::vector<char>> group_rows;
  for (int i = 0; i < n; ++i) {
    if (!nonlinear[i]) continue;
    int g = 0;
    for (; g < static_cast<int>(group_rows.size()); ++g) {
      bool meets = false;
      for (int r = 0; r < n && !meets; ++r) meets = rows[i][r] && group_rows[g][r];
      if (!meets) break;
    }
    if (g == static_cast<int>(group_rows.size())) {
      group_rows.emplace_back(n, 0);
      group_columns_.emplace_back();
    }
    for (int r = 0; r < n; ++r) group_rows[g][r] = group_rows[g][r] || rows[i][r];
    group_of_dof_[i] = g;
    group_columns_[g].push_back(i);
  }
  num_groups_ = static_cast<int>(group_rows.size());
  touches_ = std::move(rows);
}

bool FirstOrderSystem::rhs(double t, const double* y, double* ydot) {
  const int n = m_.num_dof;
  for (int d = 0; d < n; ++d) {
    q_[d] = y[d];
    v_[d] = y[n + d];
  }
  evaluate_forces(m_, t, q_, v_, committed, 0.0, ws_, f_);
  bool finite = true;
  for (int d = 0; d < n; ++d) {
    ydot[d] = y[n + d];
    ydot[n + d] = f_[d] * m_.inv_inertia[d];
    finite = finite && std::isfinite(ydot[n + d]);
  }
  return finite;
}

bool FirstOrderSystem::jacobian_blocks(double t, const double* y, const double* ydot, double* a,
                                       double* b) {
  ++jacobian_evaluations;
  const int n = m_.num_dof;
  Eigen::Map<Eigen::MatrixXd> out_a(a, n, n), out_b(b, n, n);
  out_a = lin_a_;
  out_b = lin_b_;
  if (num_groups_ == 0) return true;
  // A free-spin unbalance reads the spin acceleration of the evaluation before (the
  // workspace's spin_accel): every evaluation here sees the same one, and the base force is
  // evaluated again with it (ydot may have been evaluated with another).
  (void)ydot;
  spin_accel_saved_ = ws_.spin_accel;
  for (int d = 0; d < n; ++d) {
    q_[d] = y[d];
    v_[d] = y[n + d];
  }
  evaluate_forces(m_, t, q_, v_, committed, 0.0, ws_, f_);
  for (int d = 0; d < n; ++d) f0_[d] = f_[d] * m_.inv_inertia[d];
  // Block k = 0: columns of q, k = 1: columns of v; one evaluation per colour group.
  for (int k = 0; k < 2; ++k) {
    const Eigen::MatrixXd& lin = k == 0 ? lin_a_ : lin_b_;
    Eigen::Map<Eigen::MatrixXd>& out = k == 0 ? out_a : out_b;
    for (int g = 0; g < num_groups_; ++g) {
      for (int d = 0; d < n; ++d) {
        q_[d] = y[d];
        v_[d] = y[n + d];
      }
      for (int d : group_columns_[g]) {
        double& x = k == 0 ? q_[d] : v_[d];
        const double scale = k == 0 ? typical_q : typical_v;
        const double base = x;
        x += kFdIncrement * std::max(std::fabs(x), scale);
        dq_[d] = x - base;
      }
      ws_.spin_accel = spin_accel_saved_;
      evaluate_forces(m_, t, q_, v_, committed, 0.0, ws_, f_);
      for (int d : group_columns_[g]) {
        // Rows of this column: the DOFs its nonlinear interactions touch (the others are the
        // linear part, exact already; another column of the group owns the rest of the
        // change). The linear part of the group's whole increment is taken out first.
        for (int r = 0; r < n; ++r) {
          if (!column_touches(d, r)) continue;
          double linear = 0.0;
          for (int c : group_columns_[g]) linear += lin(r, c) * dq_[c];
          const double df = f_[r] * m_.inv_inertia[r] - f0_[r] - linear;
          out(r, d) = lin(r, d) + df / dq_[d];
        }
      }
      for (int d : group_columns_[g]) dq_[d] = 0.0;
    }
  }
  ws_.spin_accel = spin_accel_saved_;
  return out_a.allFinite() && out_b.allFinite();
}

bool FirstOrderSystem::jacobian(double t, const double* y, const double* ydot, double* jac) {
  const int n = m_.num_dof, size = 2 * n;
  if (!jacobian_blocks(t, y, ydot, blk_a_.data(), blk_b_.data())) return false;
  Eigen::Map<Eigen::MatrixXd> j(jac, size, size);
  j.setZero();
  j.topRightCorner(n, n).diagonal().setOnes();  // dq'/dv
  j.bottomLeftCorner(n, n) = blk_a_;
  j.bottomRightCorner(n, n) = blk_b_;
  return true;
}

bool FirstOrderSystem::tangent_rhs(double t, const double* y, const double* ydot,
                                   const double* w, double* wdot) {
  (void)ydot;
  const int n = m_.num_dof;
  for (int d = 0; d < n; ++d) wdot[d] = w[n + d];  // dq'/dv = I
  if (num_groups_ == 0) {  // linear: J is the constant part, exact
    for (int d = 0; d < n; ++d) {
      double sum = 0.0;
      for (int c = 0; c < n; ++c) sum += lin_a_(d, c) * w[c] + lin_b_(d, c) * w[n + c];
      wdot[n + d] = sum;
    }
    return std::isfinite(Eigen::Map<const Eigen::VectorXd>(wdot, 2 * n).sum());
  }
  // h: the increment h w is cbrt(eps) of the state's size in its own scales (at least 1).
  double w_norm = 0.0, y_norm = 0.0;
  for (int d = 0; d < n; ++d) {
    w_norm = std::max({w_norm, std::fabs(w[d]) / typical_q, std::fabs(w[n + d]) / typical_v});
    y_norm = std::max({y_norm, std::fabs(y[d]) / typical_q, std::fabs(y[n + d]) / typical_v});
  }
  if (!(w_norm > 0.0)) {
    for (int d = 0; d < n; ++d) wdot[n + d] = 0.0;
    return std::isfinite(w_norm);
  }
  const double h = kCentralIncrement * std::max(1.0, y_norm) / w_norm;
  spin_accel_saved_ = ws_.spin_accel;
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    for (int d = 0; d < n; ++d) {
      q_[d] = y[d] + sign * h * w[d];
      v_[d] = y[n + d] + sign * h * w[n + d];
    }
    ws_.spin_accel = spin_accel_saved_;
    evaluate_forces(m_, t, q_, v_, committed, 0.0, ws_, side == 0 ? f0_ : f_);
  }
  ws_.spin_accel = spin_accel_saved_;
  bool finite = true;
  for (int d = 0; d < n; ++d) {
    wdot[n + d] = (f0_[d] - f_[d]) * m_.inv_inertia[d] / (2.0 * h);
    finite = finite && std::isfinite(wdot[n + d]);
  }
  return finite;
}

void FirstOrderSystem::roots(double /*t*/, const double* y, double* g) const {
  for (std::size_t c = 0; c < m_.contacts.size(); ++c) {
    const ContactPair& p = m_.contacts[c];
    double pos[2][2];
    const int ends[2] = {p.inner, p.outer};
    for (int k = 0; k < 2; ++k) {
      const int d = m_.dof[ends[k]];
      for (int j = 0; j < 2; ++j) pos[k][j] = d >= 0 ? y[d + j] : m_.rest_position[ends[k]][j];
    }
    g[c] = p.gap - std::hypot(pos[0][0] - pos[1][0], pos[0][1] - pos[1][1]);
  }
}

void FirstOrderSystem::pack(const State& s, double* y) const {
  const int n = m_.num_dof;
  for (int d = 0; d < n; ++d) {
    y[d] = s.q[d];
    y[n + d] = s.v[d];
  }
}

void FirstOrderSystem::unpack(const double* y, double t, State& s) const {
  const int n = m_.num_dof;
  s.t = t;
  for (int d = 0; d < n; ++d) {
    s.q[d] = y[d];
    s.v[d] = y[n + d];
  }
}

}  // namespace rotordem::core
