// The core's side of implicit integration: see implicit.h.
#include "core/run/integrators/implicit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/forces/dynamics.h"

namespace rotordem::core {

namespace {

StiffSolverFactory g_factory = nullptr;
std::string g_name;

// Relative increment of the forward differences: sqrt of the machine epsilon.
constexpr double kFdIncrement = 1.4901161193847656e-08;

}  // namespace

void set_stiff_solver_factory(StiffSolverFactory factory, const char* name) {
  g_factory = factory;
  g_name = factory != nullptr && name != nullptr ? name : "";
}

StiffSolverFactory stiff_solver_factory() { return g_factory; }

const std::string& stiff_solver_name() { return g_name; }

FirstOrderSystem::FirstOrderSystem(const Model& m, Workspace& ws)
    : m_(m), ws_(ws), q_(m.num_dof), v_(m.num_dof), f_(m.num_dof), f0_(m.num_dof) {
  committed.assign(m.contacts.size(), {});
  // Column colouring: column i changes the force rows of every interaction that contains DOF
  // i; two columns share a group when their row sets do not meet (one evaluation then gives
  // both columns). Interactions as DOF sets:
  const int n = m.num_dof;
  std::vector<std::vector<int>> sets;
  auto element_dofs = [&](int e, std::vector<int>& out) {
    if (e < 0) return;
    if (m.dof[e] >= 0) {
      out.push_back(m.dof[e]);
      out.push_back(m.dof[e] + 1);
    }
    if (m.spin_dof[e] >= 0) out.push_back(m.spin_dof[e]);
  };
  for (int e = 0; e < m.num_elements; ++e) {
    sets.emplace_back();
    element_dofs(e, sets.back());
  }
  for (const BendingLink& l : m.bending) {
    sets.emplace_back();
    element_dofs(l.a, sets.back());
    element_dofs(l.b, sets.back());
  }
  for (const TorsionLink& l : m.torsion) {
    sets.emplace_back();
    element_dofs(l.a, sets.back());
    element_dofs(l.b, sets.back());
  }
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
  for (const ShaftOperator& s : m.shafts) {
    sets.emplace_back();
    for (int e : s.nodes) element_dofs(e, sets.back());
  }
  std::vector<std::vector<char>> rows(n, std::vector<char>(n, 0));
  for (const std::vector<int>& set : sets) {
    for (int i : set) {
      for (int j : set) rows[i][j] = 1;
    }
  }
  group_of_dof_.assign(n, -1);
  std::vector<std::vector<char>> group_rows;
  for (int i = 0; i < n; ++i) {
    int g = 0;
    for (; g < static_cast<int>(group_rows.size()); ++g) {
      bool meets = false;
      for (int r = 0; r < n && !meets; ++r) meets = rows[i][r] && group_rows[g][r];
      if (!meets) break;
    }
    if (g == static_cast<int>(group_rows.size())) group_rows.emplace_back(n, 0);
    for (int r = 0; r < n; ++r) group_rows[g][r] = group_rows[g][r] || rows[i][r];
    group_of_dof_[i] = g;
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

bool FirstOrderSystem::jacobian(double t, const double* y, const double* ydot, double* jac) {
  ++jacobian_evaluations;
  const int n = m_.num_dof, size = 2 * n;
  std::fill(jac, jac + static_cast<std::ptrdiff_t>(size) * size, 0.0);
  for (int d = 0; d < n; ++d) jac[static_cast<std::ptrdiff_t>(n + d) * size + d] = 1.0;  // dq'/dv
  for (int d = 0; d < n; ++d) f0_[d] = ydot[n + d];
  // Block b = 0: columns of q, b = 1: columns of v; one evaluation per colour group.
  for (int b = 0; b < 2; ++b) {
    for (int g = 0; g < num_groups_; ++g) {
      for (int d = 0; d < n; ++d) {
        q_[d] = y[d];
        v_[d] = y[n + d];
      }
      for (int d = 0; d < n; ++d) {
        if (group_of_dof_[d] != g) continue;
        double& x = b == 0 ? q_[d] : v_[d];
        const double scale = b == 0 ? typical_q : typical_v;
        x += kFdIncrement * std::max(std::fabs(x), scale);
      }
      evaluate_forces(m_, t, q_, v_, committed, 0.0, ws_, f_);
      for (int d = 0; d < n; ++d) {
        if (group_of_dof_[d] != g) continue;
        const double base = y[b * n + d];
        const double inc = (b == 0 ? q_[d] : v_[d]) - base;
        double* col = jac + static_cast<std::ptrdiff_t>(b * n + d) * size;
        // Rows of this column: the DOFs its interactions touch (others are exactly zero, and
        // another column of the group owns them).
        for (int r = 0; r < n; ++r) {
          const double df = f_[r] * m_.inv_inertia[r] - f0_[r];
          if (df != 0.0 && column_touches(d, r)) col[n + r] = df / inc;
        }
      }
    }
  }
  for (int k = 0; k < size * size; ++k) {
    if (!std::isfinite(jac[k])) return false;
  }
  return true;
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
