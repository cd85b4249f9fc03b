// Assembly of the linear lateral system and of the linearised oil films (modes_parts.h).
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "core/forces/oil_film.h"
#include "core/study/modes_parts.h"

namespace rotordem::core::modes_detail {

// A linear spring s between DOF ia (or, if -1, a point held at pa) and DOF ib (pb):
// the force on a is -s (u_a - u_b); fixed ends go into b.
void add_spring(Eigen::MatrixXd& k, Eigen::VectorXd* b, int ia, double pa, int ib, double pb,
                double s) {
  if (ia >= 0) {
    k(ia, ia) += s;
    if (ib >= 0) {
      k(ia, ib) -= s;
    } else if (b) {
      (*b)[ia] += s * pb;
    }
  }
  if (ib >= 0) {
    k(ib, ib) += s;
    if (ia >= 0) {
      k(ib, ia) -= s;
    } else if (b) {
      (*b)[ib] += s * pa;
    }
  }
}

// ---- the linear lateral system on the Model's translational DOFs: f = -K q - C v + b ----


std::string fmt(double x, int digits) {
  std::ostringstream os;
  os.precision(digits);
  os << x;
  return os.str();
}

int tdof(const Model& m, int e, int dir) { return m.dof[e] < 0 ? -1 : m.dof[e] + dir; }

double element_position(const Model& m, int e, int dir, const Eigen::VectorXd& q) {
  return m.dof[e] < 0 ? m.rest_position[e][dir] : q[m.dof[e] + dir];
}

LateralSystem lateral_system(const Model& m, bool with_shafts) {
  const int n = m.num_translational_dof;
  LateralSystem s{Eigen::MatrixXd::Zero(n, n), Eigen::MatrixXd::Zero(n, n),
                  Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
  for (int d = 0; d < n; ++d) s.mass[d] = 1.0 / m.inv_inertia[d];
  for (const SupportSpring& sp : m.supports) {
    const int d = m.dof[sp.element];
    s.k(d, d) += sp.kx;
    s.k(d + 1, d + 1) += sp.ky;
    s.c(d, d) += sp.cx;
    s.c(d + 1, d + 1) += sp.cy;
    s.b[d] += sp.kx * sp.anchor[0];
    s.b[d + 1] += sp.ky * sp.anchor[1];
  }
  for (const BendingLink& l : m.bending) {
    for (int dir = 0; dir < 2; ++dir) {
      const int ia = tdof(m, l.a, dir), ib = tdof(m, l.b, dir);
      if (ia >= 0 && ia == ib) continue;  // both ends in one rigid body
      add_spring(s.k, &s.b, ia, m.rest_position[l.a][dir], ib, m.rest_position[l.b][dir], l.k);
      add_spring(s.c, nullptr, ia, 0.0, ib, 0.0, l.c);
    }
  }
  if (!with_shafts) return s;
  for (const ShaftOperator& op : m.shafts) {
    const Eigen::MatrixXd ks = op.beam.stiffness_matrix();
    const int nn = static_cast<int>(op.nodes.size());
    for (int dir = 0; dir < 2; ++dir) {
      for (int i = 0; i < nn; ++i) {
        const int di = tdof(m, op.nodes[i], dir);
        if (di < 0) continue;
        for (int j = 0; j < nn; ++j) {
          const int dj = tdof(m, op.nodes[j], dir);
          if (dj >= 0) {
            s.k(di, dj) += ks(i, j);
            s.c(di, dj) += op.beta * ks(i, j);
          } else {
            s.b[di] -= ks(i, j) * m.rest_position[op.nodes[j]][dir];
          }
        }
      }
    }
  }
  return s;
}

// Per-element elastic force of the supports, links and shafts for element displacements u
// (one direction): what lateral_system's K and b express, element by element.
Eigen::VectorXd element_forces(const Model& m, int dir, const Eigen::VectorXd& u) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(m.num_elements);
  for (const SupportSpring& sp : m.supports) {
    f[sp.element] -= (dir == 0 ? sp.kx : sp.ky) * (u[sp.element] - sp.anchor[dir]);
  }
  for (const BendingLink& l : m.bending) {
    const double fa = -l.k * (u[l.a] - u[l.b]);
    f[l.a] += fa;
    f[l.b] -= fa;
  }
  for (const ShaftOperator& op : m.shafts) {
    const int nn = static_cast<int>(op.nodes.size());
    std::vector<double> w(nn), fw(nn), scratch(op.beam.scratch_size());
    for (int k = 0; k < nn; ++k) w[k] = u[op.nodes[k]];
    op.beam.apply(w.data(), fw.data(), scratch.data());
    for (int k = 0; k < nn; ++k) f[op.nodes[k]] += fw[k];
  }
  return f;
}

// ---- constraints: oil-film journals pinned to their housings at rest ----

Reduction pin_journals(const Model& m, bool pin) {
  const int n = m.num_translational_dof;
  const int ground = n;
  std::vector<int> parent(n + 1);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  if (pin) {
    for (const Bearing& b : m.bearings) {
      for (int dir = 0; dir < 2; ++dir) {
        const int j = tdof(m, b.journal, dir), h = tdof(m, b.housing, dir);
        const int rj = find(j < 0 ? ground : j), rh = find(h < 0 ? ground : h);
        if (rj == rh) continue;
        // The ground stays a root; otherwise the lower DOF does (deterministic).
        if (rj == ground || (rh != ground && rj < rh)) {
          parent[rh] = rj;
        } else {
          parent[rj] = rh;
        }
      }
    }
  }
  Reduction r;
  r.map.assign(n, -1);
  std::map<int, int> index_of_root;
  for (int d = 0; d < n; ++d) {
    const int root = find(d);
    if (root == ground) continue;
    auto [it, inserted] = index_of_root.emplace(root, r.size);
    if (inserted) {
      ++r.size;
      r.parity.push_back(d % 2);
    }
    r.map[d] = it->second;
  }
  return r;
}

Eigen::MatrixXd reduce_matrix(const Eigen::MatrixXd& a, const Reduction& r) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(r.size, r.size);
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    if (r.map[i] < 0) continue;
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      if (r.map[j] >= 0) out(r.map[i], r.map[j]) += a(i, j);
    }
  }
  return out;
}

Eigen::VectorXd reduce_vector(const Eigen::VectorXd& a, const Reduction& r) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(r.size);
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (r.map[i] >= 0) out[r.map[i]] += a[i];
  }
  return out;
}


DirectionIndex direction_index(const Reduction& r, int dir) {
  DirectionIndex d;
  d.sub_of.assign(r.size, -1);
  for (int i = 0; i < r.size; ++i) {
    if (r.parity[i] != dir) continue;
    d.sub_of[i] = static_cast<int>(d.reduced.size());
    d.reduced.push_back(i);
  }
  return d;
}

Eigen::MatrixXd sub_matrix(const Eigen::MatrixXd& a, const std::vector<int>& idx) {
  const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd out(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) out(i, j) = a(idx[i], idx[j]);
  }
  return out;
}

Eigen::VectorXd sub_vector(const Eigen::VectorXd& a, const std::vector<int>& idx) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(idx.size()));
  for (std::size_t i = 0; i < idx.size(); ++i) out[static_cast<Eigen::Index>(i)] = a[idx[i]];
  return out;
}

// Scales a real shape so that its largest component is +1.
Eigen::VectorXd unit_shape(Eigen::VectorXd v) {
  Eigen::Index k = 0;
  const double largest = v.cwiseAbs().maxCoeff(&k);
  if (largest > 0.0) v /= v[k];
  return v;
}

// ---- oil films at speed ----
double spin_rate_at(const Model& m, int e, double omega) {
  return m.spin[e] == SpinMode::none ? 0.0 : omega;
}


FilmState film_state(const Model& m, const Bearing& b, const Eigen::VectorXd& q) {
  const double dx = element_position(m, b.journal, 0, q) - element_position(m, b.housing, 0, q);
  const double dy = element_position(m, b.journal, 1, q) - element_position(m, b.housing, 1, q);
  return {dx, dy, std::hypot(dx, dy) / b.clearance};
}

Vec2 film_force(const Model& m, const Bearing& b, double dx, double dy, double dvx, double dvy,
                double omega) {
  const FilmEval ev = evaluate_film(b, dx, dy, dvx, dvy, spin_rate_at(m, b.journal, omega),
                                    spin_rate_at(m, b.housing, omega));
  return {ev.fx, ev.fy};
}

// dF/d(dx, dy) (position = true) or dF/d(dvx, dvy) at rest, by central differences.
Eigen::Matrix2d film_derivative(const Model& m, const Bearing& b, double dx, double dy,
                                double omega, bool position) {
  const double h = kFilmStep * b.clearance * (position ? 1.0 : std::max(std::abs(omega), 1.0));
  Eigen::Matrix2d d;
  for (int j = 0; j < 2; ++j) {
    const double px = j == 0 ? h : 0.0, py = j == 0 ? 0.0 : h;
    const Vec2 plus = position ? film_force(m, b, dx + px, dy + py, 0, 0, omega)
                               : film_force(m, b, dx, dy, px, py, omega);
    const Vec2 minus = position ? film_force(m, b, dx - px, dy - py, 0, 0, omega)
                                : film_force(m, b, dx, dy, -px, -py, omega);
    d(0, j) = (plus[0] - minus[0]) / (2.0 * h);
    d(1, j) = (plus[1] - minus[1]) / (2.0 * h);
  }
  return d;
}

// Adds a relative 2x2 block G (force on the journal per unit journal-minus-housing motion,
// sign: f = -G u) to a translational matrix.
void add_relative_block(const Model& m, const Bearing& b, const Eigen::Matrix2d& g,
                        Eigen::MatrixXd& k) {
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) {
      const int jr = tdof(m, b.journal, r), jc = tdof(m, b.journal, c);
      const int hr = tdof(m, b.housing, r), hc = tdof(m, b.housing, c);
      if (jr >= 0 && jc >= 0) k(jr, jc) += g(r, c);
      if (jr >= 0 && hc >= 0) k(jr, hc) -= g(r, c);
      if (hr >= 0 && jc >= 0) k(hr, jc) -= g(r, c);
      if (hr >= 0 && hc >= 0) k(hr, hc) += g(r, c);
    }
  }
}

std::vector<BearingLinearisation> linearise_films(const Model& m, const Eigen::VectorXd& q,
                                                  double omega, Eigen::MatrixXd& k,
                                                  Eigen::MatrixXd& c) {
  std::vector<BearingLinearisation> out;
  for (const Bearing& b : m.bearings) {
    const FilmState st = film_state(m, b, q);
    BearingLinearisation bl;
    bl.name = b.name;
    bl.eccentricity = st.eps;
    bl.offset = {st.dx, st.dy};
    bl.force = film_force(m, b, st.dx, st.dy, 0, 0, omega);
    const double load_x = -bl.force[0], load_y = -bl.force[1];
    bl.attitude_deg = (st.eps > 0.0 && std::hypot(load_x, load_y) > 0.0)
                          ? std::atan2(load_x * st.dy - load_y * st.dx,
                                       load_x * st.dx + load_y * st.dy) * 180.0 / kPi
                          : 0.0;
    const FilmCoefficients fc =
        film_coefficients(b, st.dx, st.dy, spin_rate_at(m, b.journal, omega),
                          spin_rate_at(m, b.housing, omega), std::max(std::abs(omega), 1.0));
    bl.stiffness << fc.k[0][0], fc.k[0][1], fc.k[1][0], fc.k[1][1];
    bl.damping << fc.c[0][0], fc.c[0][1], fc.c[1][0], fc.c[1][1];
    add_relative_block(m, b, bl.stiffness, k);
    add_relative_block(m, b, bl.damping, c);
    out.push_back(bl);
  }
  return out;
}

}  // namespace rotordem::core::modes_detail
