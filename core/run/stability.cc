#include "core/run/stability.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <complex>
#include <numbers>


#include "core/forces/hertz_contact.h"
#include "core/forces/oil_film.h"

namespace rotordem::core {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Directions sampled when linearising the film (its stiffness is anisotropic).
constexpr int kFilmDirections = 12;
// Bisection iterations for the run-time bounds (2^-50 of the interval).
constexpr int kBisections = 50;

// Tolerance of the stability tests below (undamped leapfrog sits on the unit circle).
constexpr double kStabilitySlack = 1e-12;

// Is one step of `kind` with step dt stable on x'' + c x' + w2 x = 0 (per unit mass)? Closed
// forms (Jury's conditions on the characteristic polynomial) for the leapfrog family, |R(z)|
// on the two eigenvalues for Runge-Kutta methods. With p = dt^2 w2, g = dt c:
//   central differences  x_{n+1} - 2 x_n + x_{n-1} = -p x_n - g (x_n - x_{n-1}):
//     l^2 + (p + g - 2) l + (1 - g):  g <= 2 and p + 2 g <= 4
//   leapfrog, forces at u_n = 3/2 v_{n-1/2} - 1/2 v_{n-3/2}:
//     l^3 + (p + 3g/2 - 2) l^2 + (1 - 2g) l + g/2:  p + 4 g <= 4, g < 2 and
//     1 - a0^2 >= |a0 a2 - a1|  (a2, a1, a0 the coefficients)
bool stable_step(double w2, double c, double dt, IntegratorKind kind) {
  const double p = dt * dt * w2, g = dt * c;
  switch (kind) {
    case IntegratorKind::central_difference:
      return g <= 2.0 + kStabilitySlack && p + 2.0 * g <= 4.0 + kStabilitySlack;
    case IntegratorKind::automatic:
    case IntegratorKind::leapfrog: {
      const double a2 = p + 1.5 * g - 2.0, a1 = 1.0 - 2.0 * g, a0 = 0.5 * g;
      return p + 4.0 * g <= 4.0 + kStabilitySlack && a0 < 1.0 &&
             1.0 - a0 * a0 + kStabilitySlack >= std::fabs(a0 * a2 - a1);
    }
    case IntegratorKind::rk4:
    case IntegratorKind::dopri5: {
      const std::complex<double> disc = std::sqrt(std::complex<double>(c * c - 4.0 * w2, 0.0));
      for (double sign : {1.0, -1.0}) {
        const std::complex<double> z = dt * 0.5 * (-c + sign * disc);
        std::complex<double> r = 1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)));
        if (kind == IntegratorKind::dopri5) {
          const std::complex<double> z5 = z * z * z * z * z;
          r += z5 / 120.0 + z5 * z / 600.0;
        }
        if (std::abs(r) > 1.0 + kStabilitySlack) return false;
      }
      return true;
    }
    case IntegratorKind::bdf:
      return true;  // A(alpha)-stable: a damped oscillator never limits the step
  }
  return false;
}

struct DofLoads {
  std::vector<double> k, c;  // Gershgorin row sums of stiffness and damping per DOF
  std::vector<std::string> label;
  std::vector<double> label_k;
  void add(int dof, double dk, double dc, const std::string& what) {
    if (dof < 0) return;
    k[dof] += dk;
    c[dof] += dc;
    if (dk > label_k[dof]) {
      label_k[dof] = dk;
      label[dof] = what;
    }
  }
  void add_translation(const Model& m, int e, double dk, double dc, const std::string& what) {
    if (m.dof[e] < 0) return;
    add(m.dof[e], dk, dc, what);
    add(m.dof[e] + 1, dk, dc, what);
  }
};

// Both ends of a two-body interaction: row sums are doubled when the other end moves too.
void add_pair(const Model& m, DofLoads& loads, int a, int b, double k, double c,
              const std::string& what) {
  const double fa = m.dof[b] >= 0 ? 2.0 : 1.0;
  const double fb = m.dof[a] >= 0 ? 2.0 : 1.0;
  loads.add_translation(m, a, fa * k, fa * c, what);
  loads.add_translation(m, b, fb * k, fb * c, what);
}

DofLoads structural_loads(const Model& m) {
  DofLoads l{std::vector<double>(m.num_dof, 0.0), std::vector<double>(m.num_dof, 0.0),
             std::vector<std::string>(m.num_dof), std::vector<double>(m.num_dof, 0.0)};
  for (const SupportSpring& s : m.supports) {
    const int d = m.dof[s.element];
    const std::string what = "support of " + m.element_names[s.element];
    l.add(d, s.kx, s.cx, what);
    l.add(d + 1, s.ky, s.cy, what);
  }
  for (const BendingLink& b : m.bending) {
    add_pair(m, l, b.a, b.b, b.k, b.c,
             "bending link " + m.element_names[b.a] + ":" + m.element_names[b.b]);
  }
  for (const TorsionLink& t : m.torsion) {
    const int da = m.spin_dof[t.a], db = m.spin_dof[t.b];
    const std::string what = "torsion link " + m.element_names[t.a] + ":" + m.element_names[t.b];
    l.add(da, t.k * (db >= 0 ? 2.0 : 1.0), t.c * (db >= 0 ? 2.0 : 1.0), what);
    l.add(db, t.k * (da >= 0 ? 2.0 : 1.0), t.c * (da >= 0 ? 2.0 : 1.0), what);
  }
  for (const ShaftOperator& s : m.shafts) {
    const int n = static_cast<int>(s.nodes.size());
    std::vector<double> unit(n, 0.0), column(n, 0.0), rows(n, 0.0);
    std::vector<double> scratch(s.beam.scratch_size());
    for (int j = 0; j < n; ++j) {  // K is symmetric: column abs sums are row abs sums
      unit[j] = 1.0;
      s.beam.apply(unit.data(), column.data(), scratch.data());
      unit[j] = 0.0;
      for (int i = 0; i < n; ++i) rows[i] += std::fabs(column[i]);
    }
    for (int i = 0; i < n; ++i) {
      l.add_translation(m, s.nodes[i], rows[i], s.beta * rows[i], "shaft " + s.name);
    }
  }
  return l;
}

// Row-sum stiffness and damping of the film at eccentricity eps (worst direction).
void film_rows(const Bearing& b, double eps, double omega, double* k_row, double* c_row) {
  *k_row = 0.0;
  *c_row = 0.0;
  const double velocity_scale = std::max(std::fabs(omega), 1.0);
  for (int d = 0; d < kFilmDirections; ++d) {
    const double psi = 2.0 * std::numbers::pi * d / kFilmDirections;
    const double x = eps * b.clearance * std::cos(psi), y = eps * b.clearance * std::sin(psi);
    const FilmCoefficients f = film_coefficients(b, x, y, omega, 0.0, velocity_scale);
    *k_row = std::max({*k_row, std::fabs(f.k[0][0]) + std::fabs(f.k[0][1]),
                       std::fabs(f.k[1][0]) + std::fabs(f.k[1][1])});
    *c_row = std::max({*c_row, std::fabs(f.c[0][0]) + std::fabs(f.c[0][1]),
                       std::fabs(f.c[1][0]) + std::fabs(f.c[1][1])});
  }
}

// Contact stiffness (normal or tangential, the larger) and damping at penetration s.
void contact_rows(const ContactPair& c, double s, double* k, double* damping) {
  double f = 0.0, s_n = 0.0;
  normal_spring(c, s, &f, &s_n);
  *k = c.tangential_spring ? std::max(s_n, tangential_stiffness(c, s)) : s_n;
  *damping = normal_damping(c, s);
}

Vec2 initial_centre(const Model& m, int e) {
  const int d = m.dof[e];
  if (d < 0) return m.rest_position[e];
  return {m.q0[d], m.q0[d + 1]};
}

double unbalance_eccentricity(const Model& m, int e) {
  double me = 0.0;
  for (const Unbalance& u : m.unbalances) {
    if (u.element == e) me += u.me;
  }
  return m.mass[e] > 0.0 ? me / m.mass[e] : 0.0;
}

// The reduced shaft block holding DOF d (and d's coordinate index in it), or null.
const ReducedBlock* block_of(const Model& m, int d) {
  for (const ReducedBlock& b : m.reduced_blocks) {
    const int span = b.lateral ? 2 * b.size : b.size;
    if (d >= b.offset && d < b.offset + span) return &b;
  }
  return nullptr;
}

// Critical step of the DOFs of a reduced block (core/model/shaft_modal_reduction.h), with the
// row loads l (supports, films, contacts: the block's own shaft is not in l) plus extra (k, c)
// on up to four DOFs. The block's pencil (K_r + K_e, M_r) has, by Weyl's inequality in the
// M_r^-1/2 frame, its largest eigenvalue below lambda_max(K_r, M_r) + lambda_max(M_r^-1 K_e),
// and Gershgorin's row i of M_r^-1 K_e (K_e diagonal) is sum_j |M_r^-1_ij| k_j; damping alike.
// Each row i is then one oscillator with those rates: an upper bound, never below the truth.
double block_critical(const ReducedBlock& b, const DofLoads& l, const int extra_dof[4],
                      const double extra_k[4], const double extra_c[4], IntegratorKind kind,
                      std::string* label) {
  double dt = kInf;
  const int stride = b.stride();
  for (int dir = 0; dir < (b.lateral ? 2 : 1); ++dir) {
    for (int i = 0; i < b.size; ++i) {
      double w2 = b.max_omega2, rate = b.max_damping_rate, worst = 0.0;
      int worst_dof = -1;
      for (int j = 0; j < b.size; ++j) {
        const int dj = b.offset + dir + j * stride;
        double kj = l.k[dj], cj = l.c[dj];
        for (int x = 0; x < 4; ++x) {
          if (extra_dof[x] == dj) {
            kj += extra_k[x];
            cj += extra_c[x];
          }
        }
        const double g = std::fabs(b.inv_mass(i, j));
        w2 += g * kj;
        rate += g * cj;
        if (g * kj > worst) {
          worst = g * kj;
          worst_dof = dj;
        }
      }
      const double step = critical_step(w2, rate, 1.0, kind);
      if (step < dt) {
        dt = step;
        if (label != nullptr) {
          *label = worst > b.max_omega2 && worst_dof >= 0 && !l.label[worst_dof].empty()
                       ? l.label[worst_dof] + " (on reduced " + b.name + ")"
                       : "reduced " + b.name;
        }
      }
    }
  }
  return dt;
}

// The smallest critical step over the DOFs of elements a and b with extra (k, c) on them.
double pair_critical(const Model& m, const DofLoads& l, int a, int b, double k, double c,
                     IntegratorKind kind) {
  double dt = kInf;
  const int ends[2] = {a, b};
  int extra_dof[4] = {-1, -1, -1, -1};
  double extra_k[4] = {0.0, 0.0, 0.0, 0.0}, extra_c[4] = {0.0, 0.0, 0.0, 0.0};
  if (!m.reduced_blocks.empty()) {
    for (int i = 0; i < 2; ++i) {
      const int d = m.dof[ends[i]];
      if (d < 0) continue;
      const double f = m.dof[ends[1 - i]] >= 0 ? 2.0 : 1.0;
      for (int j = 0; j < 2; ++j) {
        extra_dof[2 * i + j] = d + j;
        extra_k[2 * i + j] = f * k;
        extra_c[2 * i + j] = f * c;
      }
    }
  }
  const ReducedBlock* done = nullptr;
  for (int i = 0; i < 2; ++i) {
    const int e = ends[i], other = ends[1 - i];
    const int d = m.dof[e];
    if (d < 0) continue;
    if (const ReducedBlock* blk = m.reduced_blocks.empty() ? nullptr : block_of(m, d)) {
      if (blk != done) dt = std::min(dt, block_critical(*blk, l, extra_dof, extra_k, extra_c, kind, nullptr));
      done = blk;
      continue;
    }
    const double f = m.dof[other] >= 0 ? 2.0 : 1.0;
    const double mass = 1.0 / m.inv_inertia[d];
    for (int j = 0; j < 2; ++j) {
      dt = std::min(dt, critical_step(l.k[d + j] + f * k, l.c[d + j] + f * c, mass, kind));
    }
  }
  return dt;
}

}  // namespace

double critical_step(double k, double c, double m, IntegratorKind kind) {
  if ((k <= 0.0 && c <= 0.0) || kind == IntegratorKind::bdf) return kInf;
  const double scale = std::min(k > 0.0 ? 2.0 / std::sqrt(k / m) : kInf, c > 0.0 ? 2.0 * m / c : kInf);
  // Bracket the first unstable step on a geometric ladder, then bisect.
  double lo = 0.0, hi = scale / 64.0;
  while (hi < 64.0 * scale && stable_step(k / m, c / m, hi, kind)) {
    lo = hi;
    hi *= 1.25;
  }
  for (int it = 0; it < kBisections; ++it) {
    const double mid = 0.5 * (lo + hi);
    (stable_step(k / m, c / m, mid, kind) ? lo : hi) = mid;
  }
  return lo;
}

double impact_duration(const ContactPair& c, double approach_speed) {
  const double v = std::fabs(approach_speed);
  switch (c.law) {
    case NormalLaw::linear:  // half a period of the contact oscillator, whatever the speed
      return std::numbers::pi * std::sqrt(c.effective_mass / c.linear_k);
    case NormalLaw::hertz:
      break;
  }
  if (v == 0.0) return kInf;
  // delta_max from (1/2) m* v^2 = (2/5) k_h delta^{5/2}; t_c = 2.943275 delta_max / v.
  const double delta = std::pow(1.25 * c.effective_mass * v * v / c.hertz_k, 0.4);
  return 2.943275 * delta / v;
}

double design_eccentricity(const Model& m, const Bearing& b, double omega_run) {
  const double cap = std::min(kDesignFilmEccentricity, b.eps_max);
  const double sigma = b.force_factor * std::fabs(omega_run);  // F = sigma f [N]
  if (!(sigma > 0.0)) return cap;
  double mass = 0.0;
  for (int e = 0; e < m.num_elements; ++e) {
    if (m.dof[e] >= 0) mass += m.mass[e];
  }
  if (m.reduction.active) mass = m.reduction.moving_mass;  // modal masses are not physical
  int carrying = 0;
  for (const Bearing& other : m.bearings) carrying += m.dof[other.journal] >= 0 ? 1 : 0;
  const double load = mass * std::hypot(m.gravity[0], m.gravity[1]) / std::max(1, carrying);
  // Phi(eps) = W / sigma_F of the bearing's film model (film_load_number, oil_film.h; for the
  // short-bearing models eps sqrt(16 eps^2 + pi^2 (1 - eps^2)) / (1 - eps^2)^2, §1.4).
  auto phi = [&b](double e) { return film_load_number(b, e); };
  double lo = 0.0, hi = 0.999;
  for (int it = 0; it < kBisections; ++it) (phi(0.5 * (lo + hi)) < load / sigma ? lo : hi) = 0.5 * (lo + hi);
  const Vec2 pj = initial_centre(m, b.journal), ph = initial_centre(m, b.housing);
  const double eps0 = std::hypot(pj[0] - ph[0], pj[1] - ph[1]) / b.clearance;
  return std::min(cap, std::max(lo, eps0) + kDesignOrbitMargin);
}

double step_for_film(const Model& m, int bearing, double eps, double omega_run, double safety,
                     IntegratorKind kind) {
  const DofLoads l = structural_loads(m);
  const Bearing& b = m.bearings[bearing];
  double k = 0.0, c = 0.0;
  film_rows(b, std::min(eps, b.eps_max), omega_run, &k, &c);
  return safety * pair_critical(m, l, b.journal, b.housing, k, c, kind);
}

double step_for_penetration(const Model& m, int contact, double s, double /*omega_run*/,
                            double safety, IntegratorKind kind) {
  const DofLoads l = structural_loads(m);
  const ContactPair& c = m.contacts[contact];
  double k = 0.0, damping = 0.0;
  contact_rows(c, std::min(s, c.max_penetration), &k, &damping);
  return safety * pair_critical(m, l, c.inner, c.outer, k, damping, kind);
}

StepLimits estimate_step(const Model& m, double omega_run, double safety, IntegratorKind kind) {
  DofLoads l = structural_loads(m);
  for (const Bearing& b : m.bearings) {
    double k = 0.0, c = 0.0;
    film_rows(b, design_eccentricity(m, b, omega_run), omega_run, &k, &c);
    add_pair(m, l, b.journal, b.housing, k, c, "oil film " + b.name);
  }
  const double g = std::hypot(m.gravity[0], m.gravity[1]);
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    const ContactPair& c = m.contacts[i];
    const Vec2 pi = initial_centre(m, c.inner), po = initial_centre(m, c.outer);
    const double s0 = std::hypot(pi[0] - po[0], pi[1] - po[1]) - c.gap;
    if (s0 < 0.0) continue;  // open at the start: resolved when it closes
    // Closed at the start: design penetration from the static load it must carry.
    const double e_u = unbalance_eccentricity(m, c.inner);
    const double load = 2.0 * c.effective_mass * (g + e_u * omega_run * omega_run);
    double s = std::max(s0, 1e-12 * c.r_inner);
    switch (c.law) {
      case NormalLaw::hertz:
        if (load > 0.0) s = std::max(s, std::pow(load / c.hertz_k, 2.0 / 3.0));
        break;
      case NormalLaw::linear:  // the stiffness does not depend on the penetration
        break;
    }
    double k = 0.0, damping = 0.0;
    contact_rows(c, s, &k, &damping);
    add_pair(m, l, c.inner, c.outer, k, damping, "contact " + c.name);
  }
  StepLimits out;
  out.dt_stable = kInf;
  for (int d = 0; d < m.num_dof; ++d) {
    if (!m.reduced_blocks.empty() && block_of(m, d) != nullptr) continue;
    const double dt = critical_step(l.k[d], l.c[d], 1.0 / m.inv_inertia[d], kind);
    if (dt < out.dt_stable) {
      out.dt_stable = dt;
      out.limited_by = l.label[d].empty() ? m.element_names[m.dof_element[d]] : l.label[d];
    }
  }
  for (const ReducedBlock& b : m.reduced_blocks) {
    const int none[4] = {-1, -1, -1, -1};
    const double zero[4] = {0.0, 0.0, 0.0, 0.0};
    std::string label;
    const double dt = block_critical(b, l, none, zero, zero, kind, &label);
    if (dt < out.dt_stable) {
      out.dt_stable = dt;
      out.limited_by = label;
    }
  }
  out.dt = safety * out.dt_stable;
  return out;
}

ResolutionBounds resolution_bounds(const Model& m, double omega_run, double dt, double safety,
                                   IntegratorKind kind) {
  const DofLoads l = structural_loads(m);
  ResolutionBounds out;
  const double need = dt / safety;  // the critical step must stay above this
  for (const Bearing& b : m.bearings) {
    auto critical_at = [&](double eps) {
      double k = 0.0, c = 0.0;
      film_rows(b, eps, omega_run, &k, &c);
      return pair_critical(m, l, b.journal, b.housing, k, c, kind);
    };
    double bound = kInf;
    if (critical_at(b.eps_max) < need) {
      double lo = 0.0, hi = b.eps_max;
      for (int it = 0; it < kBisections; ++it) {
        const double mid = 0.5 * (lo + hi);
        (critical_at(mid) >= need ? lo : hi) = mid;
      }
      bound = lo;
    }
    out.film_eccentricity.push_back(bound);
  }
  for (const ContactPair& c : m.contacts) {
    auto critical_at = [&](double s) {
      double k = 0.0, damping = 0.0;
      contact_rows(c, s, &k, &damping);
      return pair_critical(m, l, c.inner, c.outer, k, damping, kind);
    };
    double bound = kInf;
    if (critical_at(c.max_penetration) < need) {
      double lo = std::log(1e-16 * c.r_inner), hi = std::log(c.max_penetration);
      for (int it = 0; it < kBisections; ++it) {
        const double mid = 0.5 * (lo + hi);
        (critical_at(std::exp(mid)) >= need ? lo : hi) = mid;
      }
      bound = std::exp(lo);
    }
    out.penetration.push_back(bound);
  }
  return out;
}

}  // namespace rotordem::core
