#include "core/model/shaft_modal_reduction.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace rotordem::core {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// An interior stiffness pivot below this fraction of the largest is a mechanism.
constexpr double kSingularPivot = 1e-12;

std::string hz_text(double hz) {
  std::ostringstream s;
  s.precision(6);
  s << hz;
  return s.str();
}

// A node meshed by compile() ("SHAFT/nodeK"), not a station the scene named.
bool generated_node(const Model& m, const ShaftOperator& s, int e) {
  const std::string prefix = s.name + "/node";
  const std::string& n = m.element_names[e];
  if (n.size() <= prefix.size() || n.compare(0, prefix.size(), prefix) != 0) return false;
  return std::all_of(n.begin() + static_cast<std::ptrdiff_t>(prefix.size()), n.end(),
                     [](char c) { return c >= '0' && c <= '9'; });
}

// Craig-Bampton of one linear operator over local coordinates ordered boundary [0, nb),
// interior [nb, nb + ni), driven [nb + ni, nb + ni + nd) (prescribed, all at the drive angle).
struct CraigBampton {
  Eigen::MatrixXd t;                // (nb + ni) x (nb + nm)
  Eigen::MatrixXd k, c, m;          // reduced operators (nb + nm square)
  Eigen::VectorXd driven_inertia;   // T^T M t_d
  Eigen::VectorXd reaction_k, reaction_c;  // (1_D^T K T)^T, (1_D^T C T)^T
  Eigen::VectorXd psi_d;            // interior static twist per unit driven angle
  double driven_self = 0.0;         // t_d^T M t_d
  int num_modes = 0;
  double kept_max_hz = 0.0, dropped_min_hz = 0.0;
};

CraigBampton craig_bampton(const Eigen::MatrixXd& kf, const Eigen::MatrixXd& cf,
                           const Eigen::VectorXd& mass, int nb, int ni, int nd, double cutoff_hz,
                           const std::string& what) {
  const int nbi = nb + ni;
  CraigBampton r;
  const Eigen::MatrixXd kii = kf.block(nb, nb, ni, ni);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(kii);
  const Eigen::VectorXd pivots = ldlt.vectorD();
  if (ldlt.info() != Eigen::Success || !(pivots.minCoeff() > kSingularPivot * pivots.maxCoeff())) {
    throw std::invalid_argument(
        "shaft reduction: the " + what +
        " stiffness of the interior shaft nodes is singular once the stations are held (a free "
        "shaft end with more than one meshed node beyond its last station?)");
  }
  const Eigen::MatrixXd psi = -ldlt.solve(kf.block(nb, 0, ni, nb));
  r.psi_d = Eigen::VectorXd::Zero(ni);
  if (nd > 0) r.psi_d = -ldlt.solve(Eigen::VectorXd(kf.block(nb, nbi, ni, nd).rowwise().sum()));

  // Fixed-interface modes: K_ii phi = w^2 M_ii phi, in the symmetric form M^-1/2 K M^-1/2.
  const Eigen::VectorXd inv_sqrt_m = mass.segment(nb, ni).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd sym = inv_sqrt_m.asDiagonal() * kii * inv_sqrt_m.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(sym);
  std::vector<int> keep;
  for (int k = 0; k < ni; ++k) {
    const double hz = std::sqrt(std::max(0.0, es.eigenvalues()[k])) / kTwoPi;
    if (hz <= cutoff_hz) {
      keep.push_back(k);
      r.kept_max_hz = hz;
    } else {
      r.dropped_min_hz = hz;
      break;
    }
  }
  r.num_modes = static_cast<int>(keep.size());
  const int nm = r.num_modes;
  Eigen::MatrixXd phi(ni, nm);
  for (int k = 0; k < nm; ++k) {
    Eigen::VectorXd col = inv_sqrt_m.asDiagonal() * es.eigenvectors().col(keep[k]);
    Eigen::Index at = 0;
    col.cwiseAbs().maxCoeff(&at);
    col /= col[at];  // the largest nodal deflection (twist) is +1
    phi.col(k) = col;
  }
  r.t = Eigen::MatrixXd::Zero(nbi, nb + nm);
  r.t.topLeftCorner(nb, nb).setIdentity();
  r.t.block(nb, 0, ni, nb) = psi;
  r.t.block(nb, nb, ni, nm) = phi;
  const Eigen::MatrixXd kbi = kf.topLeftCorner(nbi, nbi), cbi = cf.topLeftCorner(nbi, nbi);
  r.k = r.t.transpose() * kbi * r.t;
  r.c = r.t.transpose() * cbi * r.t;
  r.m = r.t.transpose() * mass.head(nbi).asDiagonal() * r.t;
  for (Eigen::MatrixXd* x : {&r.k, &r.c, &r.m}) *x = 0.5 * (*x + x->transpose()).eval();
  if (nd > 0) {
    Eigen::VectorXd td = Eigen::VectorXd::Zero(nbi);
    td.tail(ni) = r.psi_d;
    r.driven_inertia = r.t.transpose() * (mass.head(nbi).cwiseProduct(td));
    r.driven_self = td.dot(mass.head(nbi).cwiseProduct(td));
    r.reaction_k = (kf.block(nbi, 0, nd, nbi).colwise().sum() * r.t).transpose();
    r.reaction_c = (cf.block(nbi, 0, nd, nbi).colwise().sum() * r.t).transpose();
  }
  return r;
}

// Largest eigenvalue of the symmetric-definite pencil (a, m).
double max_generalized_eigenvalue(const Eigen::MatrixXd& a, const Eigen::MatrixXd& m) {
  if (a.rows() == 0) return 0.0;
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(a, m, Eigen::EigenvaluesOnly);
  return std::max(0.0, es.eigenvalues().maxCoeff());
}

ReducedBlock make_block(const std::string& name, bool lateral, int offset, const CraigBampton& cb) {
  ReducedBlock b;
  b.name = name;
  b.lateral = lateral;
  b.offset = offset;
  b.size = static_cast<int>(cb.k.rows());
  b.num_modes = cb.num_modes;
  b.stiffness = cb.k;
  b.damping = cb.c;
  b.mass = cb.m;
  b.inv_mass = cb.m.llt().solve(Eigen::MatrixXd::Identity(b.size, b.size));
  b.inv_mass = 0.5 * (b.inv_mass + b.inv_mass.transpose()).eval();
  b.max_omega2 = max_generalized_eigenvalue(cb.k, cb.m);
  b.max_damping_rate = max_generalized_eigenvalue(cb.c, cb.m);
  if (cb.driven_inertia.size() > 0) {
    b.driven = true;
    b.driven_inertia = cb.driven_inertia;
    b.driven_self_inertia = cb.driven_self;
    b.reaction_stiffness = cb.reaction_k;
    b.reaction_damping = cb.reaction_c;
  }
  return b;
}

// Modal coordinates of interior values x_i given the boundary values: the mass-weighted
// least-squares fit of x_i - Psi x_b (- psi_d phi_d) by the kept modes.
Eigen::VectorXd modal_fit(const CraigBampton& cb, const Eigen::VectorXd& mass, int nb, int ni,
                          const Eigen::VectorXd& xb, const Eigen::VectorXd& xi, double driven) {
  const int nm = cb.num_modes;
  if (nm == 0) return Eigen::VectorXd();
  const Eigen::MatrixXd psi = cb.t.block(nb, 0, ni, nb), phi = cb.t.block(nb, nb, ni, nm);
  const Eigen::VectorXd residual = xi - psi * xb - cb.psi_d * driven;
  const Eigen::VectorXd mi = mass.segment(nb, ni);
  const Eigen::MatrixXd gram = phi.transpose() * mi.asDiagonal() * phi;
  return gram.ldlt().solve(phi.transpose() * mi.cwiseProduct(residual));
}

}  // namespace

Model reduce_shafts(const Model& full, const ShaftReductionOptions& o) {
  if (!(std::isfinite(o.cutoff_hz) && o.cutoff_hz > 0.0)) {
    throw std::invalid_argument("shaft reduction: the cutoff must be a finite frequency > 0 Hz, got " +
                                hz_text(o.cutoff_hz));
  }
  if (full.reduction.active) throw std::invalid_argument("shaft reduction: the model is already reduced");
  if (full.shafts.empty()) {
    throw std::invalid_argument("shaft reduction: the scene has no continuous shaft to reduce");
  }
  const int ne = full.num_elements;

  // ---- which shaft nodes are interior ----
  std::vector<char> touched(ne, 0);
  for (const SupportSpring& s : full.supports) touched[s.element] = 1;
  for (const BendingLink& l : full.bending) touched[l.a] = touched[l.b] = 1;
  for (const TorsionLink& l : full.torsion) {
    if (!l.shaft) touched[l.a] = touched[l.b] = 1;
  }
  for (const ContactPair& c : full.contacts) touched[c.inner] = touched[c.outer] = 1;
  for (const Bearing& b : full.bearings) touched[b.journal] = touched[b.housing] = 1;
  for (const Unbalance& u : full.unbalances) touched[u.element] = 1;
  std::vector<int> dof_users(full.num_dof, 0), shaft_count(ne, 0);
  for (int e = 0; e < ne; ++e) {
    if (full.dof[e] >= 0) ++dof_users[full.dof[e]];
  }
  for (const ShaftOperator& s : full.shafts) {
    for (int e : s.nodes) ++shaft_count[e];
  }
  std::vector<char> interior(ne, 0);
  for (const ShaftOperator& s : full.shafts) {
    for (int e : s.nodes) {
      if (full.dof[e] < 0) {
        throw std::invalid_argument("shaft reduction: shaft \"" + s.name + "\" has the fixed node \"" +
                                    full.element_names[e] +
                                    "\"; reduce only shafts whose nodes all move (hold a station "
                                    "with a support spring instead)");
      }
      interior[e] = generated_node(full, s, e) && !touched[e] && dof_users[full.dof[e]] == 1 &&
                    shaft_count[e] == 1;
    }
  }

  // ---- lateral: local coordinates over the shafts' x DOFs ----
  std::vector<int> lat_b, lat_i;  // full x DOF of each boundary / interior coordinate
  std::map<int, int> lat_local;
  for (const ShaftOperator& s : full.shafts) {
    for (int e : s.nodes) {
      if (!interior[e] && !lat_local.count(full.dof[e])) {
        lat_local[full.dof[e]] = -1;
        lat_b.push_back(full.dof[e]);
      }
    }
  }
  for (const ShaftOperator& s : full.shafts) {
    for (int e : s.nodes) {
      if (interior[e]) lat_i.push_back(full.dof[e]);
    }
  }
  if (lat_i.empty()) {
    throw std::invalid_argument("shaft reduction: the shafts have no interior (meshed) node to reduce");
  }
  const int nb = static_cast<int>(lat_b.size()), ni = static_cast<int>(lat_i.size());
  for (int k = 0; k < nb; ++k) lat_local[lat_b[k]] = k;
  for (int k = 0; k < ni; ++k) lat_local[lat_i[k]] = nb + k;
  Eigen::MatrixXd kl = Eigen::MatrixXd::Zero(nb + ni, nb + ni), cl = kl;
  Eigen::VectorXd ml(nb + ni);
  for (const auto& [d, k] : lat_local) ml[k] = 1.0 / full.inv_inertia[d];
  for (const ShaftOperator& s : full.shafts) {
    const Eigen::MatrixXd ks = s.beam.stiffness_matrix();
    const int n = static_cast<int>(s.nodes.size());
    for (int i = 0; i < n; ++i) {
      const int li = lat_local.at(full.dof[s.nodes[i]]);
      for (int j = 0; j < n; ++j) {
        const int lj = lat_local.at(full.dof[s.nodes[j]]);
        kl(li, lj) += ks(i, j);
        cl(li, lj) += s.beta * ks(i, j);
      }
    }
  }
  const CraigBampton lat = craig_bampton(kl, cl, ml, nb, ni, 0, o.cutoff_hz, "bending");

  // ---- torsion: local coordinates over the spin DOFs of the shafts' torsion links ----
  std::vector<int> tor_b, tor_i, tor_driven;  // spin DOFs (boundary, interior), driven elements
  std::map<int, int> tor_node;                // element -> local index (after the lists are made)
  bool torsion = false;
  for (const TorsionLink& l : full.torsion) {
    if (!l.shaft) continue;
    torsion = true;
    for (int e : {l.a, l.b}) {
      if (tor_node.count(e)) continue;
      tor_node[e] = -1;
      if (full.spin_dof[e] < 0) {
        tor_driven.push_back(e);
      } else if (interior[e]) {
        tor_i.push_back(e);
      } else {
        tor_b.push_back(e);
      }
    }
  }
  for (int e = 0; e < ne; ++e) {
    if (interior[e] && full.spin_dof[e] >= 0 && !tor_node.count(e)) {
      throw std::invalid_argument("shaft reduction: interior node \"" + full.element_names[e] +
                                  "\" spins freely without torsion links");
    }
  }
  const int nbt = static_cast<int>(tor_b.size()), nit = static_cast<int>(tor_i.size());
  const int ndt = static_cast<int>(tor_driven.size());
  CraigBampton tor;
  Eigen::VectorXd mt;
  if (torsion) {
    if (nit == 0) throw std::invalid_argument("shaft reduction: the torsional shaft has no interior node");
    if (nbt == 0 && ndt == 0) throw std::invalid_argument("shaft reduction: the torsional shaft has no station");
    for (int k = 0; k < nbt; ++k) tor_node[tor_b[k]] = k;
    for (int k = 0; k < nit; ++k) tor_node[tor_i[k]] = nbt + k;
    for (int k = 0; k < ndt; ++k) tor_node[tor_driven[k]] = nbt + nit + k;
    const int n = nbt + nit + ndt;
    Eigen::MatrixXd kt = Eigen::MatrixXd::Zero(n, n), ct = kt;
    mt = Eigen::VectorXd::Zero(nbt + nit);
    for (int k = 0; k < nbt; ++k) mt[k] = 1.0 / full.inv_inertia[full.spin_dof[tor_b[k]]];
    for (int k = 0; k < nit; ++k) mt[nbt + k] = 1.0 / full.inv_inertia[full.spin_dof[tor_i[k]]];
    for (const TorsionLink& l : full.torsion) {
      if (!l.shaft) continue;
      const int a = tor_node.at(l.a), b = tor_node.at(l.b);
      kt(a, a) += l.k, kt(b, b) += l.k, kt(a, b) -= l.k, kt(b, a) -= l.k;
      ct(a, a) += l.c, ct(b, b) += l.c, ct(a, b) -= l.c, ct(b, a) -= l.c;
    }
    tor = craig_bampton(kt, ct, mt, nbt, nit, ndt, o.cutoff_hz, "torsional");
  }

  // ---- the reduced model: kept elements, then the modal pseudo-elements ----
  const std::string prefix = full.shafts.size() == 1 ? full.shafts[0].name : std::string("shafts");
  Model r;
  r.name = full.name;
  r.gravity = full.gravity;
  r.drive = full.drive;
  std::vector<int> new_element(ne, -1);
  for (int e = 0; e < ne; ++e) {
    if (interior[e]) continue;
    new_element[e] = r.num_elements++;
    r.element_names.push_back(full.element_names[e]);
    r.shape.push_back(full.shape[e]);
    r.spin.push_back(full.spin[e]);
    r.mass.push_back(full.mass[e]);
    r.polar_inertia.push_back(full.polar_inertia[e]);
    r.radius.push_back(full.radius[e]);
    r.rest_position.push_back(full.rest_position[e]);
  }
  double shaft_radius = 0.0;
  for (int e = 0; e < ne; ++e) {
    if (interior[e]) shaft_radius = std::max(shaft_radius, full.radius[e]);
  }
  const int first_lateral_mode = r.num_elements;
  for (int k = 0; k < lat.num_modes; ++k) {
    ++r.num_elements;
    r.element_names.push_back(prefix + "/mode" + std::to_string(k + 1));
    r.shape.push_back(ElementShape::disk);
    r.spin.push_back(SpinMode::none);
    r.mass.push_back(lat.m(nb + k, nb + k));
    r.polar_inertia.push_back(0.0);
    r.radius.push_back(shaft_radius);
    r.rest_position.push_back({0.0, 0.0});
  }
  const int first_torsion_mode = r.num_elements;
  for (int k = 0; k < tor.num_modes; ++k) {
    ++r.num_elements;
    r.element_names.push_back(prefix + "/torsion_mode" + std::to_string(k + 1));
    r.shape.push_back(ElementShape::disk);
    r.spin.push_back(SpinMode::free);
    r.mass.push_back(0.0);
    r.polar_inertia.push_back(tor.m(nbt + k, nbt + k));
    r.radius.push_back(shaft_radius);
    r.rest_position.push_back({0.0, 0.0});
  }

  // ---- DOF layout: [lateral block pairs | other pairs | torsion block spins | other spins] ----
  std::vector<int> new_dof(full.num_dof, -1);
  int next = 0;
  for (int d : lat_b) {
    new_dof[d] = next;
    new_dof[d + 1] = next + 1;
    next += 2;
  }
  const int lat_modes_at = next;
  next += 2 * lat.num_modes;
  for (int e = 0; e < ne; ++e) {
    const int d = full.dof[e];
    if (interior[e] || d < 0 || new_dof[d] >= 0) continue;
    new_dof[d] = next;
    new_dof[d + 1] = next + 1;
    next += 2;
  }
  r.num_translational_dof = next;
  const int tor_offset = next;
  for (int e : tor_b) new_dof[full.spin_dof[e]] = next++;
  const int tor_modes_at = next;
  next += tor.num_modes;
  for (int e = 0; e < ne; ++e) {
    const int d = full.spin_dof[e];
    if (interior[e] || d < 0 || new_dof[d] >= 0) continue;
    new_dof[d] = next++;
  }
  r.num_dof = next;
  r.dof.assign(r.num_elements, -1);
  r.spin_dof.assign(r.num_elements, -1);
  for (int e = 0; e < ne; ++e) {
    if (new_element[e] < 0) continue;
    if (full.dof[e] >= 0) r.dof[new_element[e]] = new_dof[full.dof[e]];
    if (full.spin_dof[e] >= 0) r.spin_dof[new_element[e]] = new_dof[full.spin_dof[e]];
  }
  for (int k = 0; k < lat.num_modes; ++k) r.dof[first_lateral_mode + k] = lat_modes_at + 2 * k;
  for (int k = 0; k < tor.num_modes; ++k) r.spin_dof[first_torsion_mode + k] = tor_modes_at + k;

  // ---- per-DOF arrays: copied where physical, projected in the blocks ----
  r.inv_inertia = Eigen::VectorXd::Zero(r.num_dof);
  r.gravity_force = Eigen::VectorXd::Zero(r.num_dof);
  r.q0 = Eigen::VectorXd::Zero(r.num_dof);
  r.v0 = Eigen::VectorXd::Zero(r.num_dof);
  r.dof_element.assign(r.num_dof, -1);
  for (int d = 0; d < full.num_dof; ++d) {
    const int nd = new_dof[d];
    if (nd < 0) continue;
    r.inv_inertia[nd] = full.inv_inertia[d];
    r.gravity_force[nd] = full.gravity_force[d];
    r.q0[nd] = full.q0[d];
    r.v0[nd] = full.v0[d];
    r.dof_element[nd] = new_element[full.dof_element[d]];
  }
  for (int k = 0; k < lat.num_modes; ++k) {
    r.dof_element[lat_modes_at + 2 * k] = r.dof_element[lat_modes_at + 2 * k + 1] = first_lateral_mode + k;
  }
  for (int k = 0; k < tor.num_modes; ++k) r.dof_element[tor_modes_at + k] = first_torsion_mode + k;
  for (int d : full.spin_rate_from_drive) {
    if (new_dof[d] >= 0) r.spin_rate_from_drive.push_back(new_dof[d]);
  }

  ReducedBlock lb = make_block(prefix + " bending", true, 0, lat);
  for (int dir = 0; dir < 2; ++dir) {
    Eigen::VectorXd g(nb + ni), xb(nb), xi(ni), vb(nb), vi(ni);
    for (int k = 0; k < nb + ni; ++k) {
      const int d = (k < nb ? lat_b[k] : lat_i[k - nb]) + dir;
      g[k] = full.gravity_force[d];
      (k < nb ? xb[k] : xi[k - nb]) = full.q0[d];
      (k < nb ? vb[k] : vi[k - nb]) = full.v0[d];
    }
    const Eigen::VectorXd gr = lat.t.transpose() * g;
    const Eigen::VectorXd eta = modal_fit(lat, ml, nb, ni, xb, xi, 0.0);
    const Eigen::VectorXd eta_v = modal_fit(lat, ml, nb, ni, vb, vi, 0.0);
    for (int k = 0; k < lb.size; ++k) {
      const int d = k * 2 + dir;
      r.gravity_force[d] = gr[k];
      r.inv_inertia[d] = lb.inv_mass(k, k);
      if (k >= nb) {
        r.q0[d] = eta[k - nb];
        r.v0[d] = eta_v[k - nb];
      }
    }
  }
  r.reduced_blocks.push_back(std::move(lb));
  if (torsion) {
    ReducedBlock tb = make_block(prefix + " torsion", false, tor_offset, tor);
    Eigen::VectorXd xb(nbt), xi(nit), vb(nbt), vi(nit);
    for (int k = 0; k < nbt; ++k) {
      xb[k] = full.q0[full.spin_dof[tor_b[k]]];
      vb[k] = full.v0[full.spin_dof[tor_b[k]]];
    }
    for (int k = 0; k < nit; ++k) {
      xi[k] = full.q0[full.spin_dof[tor_i[k]]];
      vi[k] = full.v0[full.spin_dof[tor_i[k]]];
    }
    // The drive starts at phase 0; rates taken from the drive at the run's start reproduce
    // the rigid rotation exactly (Psi 1 + psi_d = 1), so only explicit rates enter the fit.
    const Eigen::VectorXd eta = modal_fit(tor, mt, nbt, nit, xb, xi, 0.0);
    const Eigen::VectorXd eta_v = modal_fit(tor, mt, nbt, nit, vb, vi, 0.0);
    for (int k = 0; k < tb.size; ++k) {
      const int d = tor_offset + k;
      r.inv_inertia[d] = tb.inv_mass(k, k);
      if (k >= nbt) {
        r.q0[d] = eta[k - nbt];
        r.v0[d] = eta_v[k - nbt];
      }
    }
    r.reduced_blocks.push_back(std::move(tb));
  }

  // ---- interactions, re-indexed (all kept: none touches an interior node) ----
  for (SupportSpring s : full.supports) {
    s.element = new_element[s.element];
    r.supports.push_back(s);
  }
  for (BendingLink l : full.bending) {
    l.a = new_element[l.a], l.b = new_element[l.b];
    r.bending.push_back(l);
  }
  for (TorsionLink l : full.torsion) {
    if (l.shaft) continue;
    l.a = new_element[l.a], l.b = new_element[l.b];
    r.torsion.push_back(l);
  }
  for (ContactPair c : full.contacts) {
    c.inner = new_element[c.inner], c.outer = new_element[c.outer];
    r.contacts.push_back(c);
  }
  for (Bearing b : full.bearings) {
    b.journal = new_element[b.journal], b.housing = new_element[b.housing];
    r.bearings.push_back(b);
  }
  for (Unbalance u : full.unbalances) {
    u.element = new_element[u.element];
    r.unbalances.push_back(u);
  }
  for (int e = 0; e < r.num_elements; ++e) {
    r.has_driven |= r.spin[e] == SpinMode::driven;
    r.has_free_spin |= r.spin_dof[e] >= 0;
  }

  ShaftReductionInfo& info = r.reduction;
  info.active = true;
  info.cutoff_hz = o.cutoff_hz;
  info.lateral_modes = lat.num_modes;
  info.torsion_modes = tor.num_modes;
  info.lateral_kept_max_hz = lat.kept_max_hz;
  info.lateral_dropped_min_hz = lat.dropped_min_hz;
  info.torsion_kept_max_hz = tor.kept_max_hz;
  info.torsion_dropped_min_hz = tor.dropped_min_hz;
  info.full_num_dof = full.num_dof;
  info.removed_nodes = static_cast<int>(std::count(interior.begin(), interior.end(), 1));
  for (int e = 0; e < ne; ++e) {
    if (full.dof[e] >= 0) info.moving_mass += full.mass[e];
  }
  return r;
}

}  // namespace rotordem::core
