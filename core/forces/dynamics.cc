#include "core/forces/dynamics.h"

#include <cassert>
#include <cmath>

#include "core/forces/bending.h"
#include "core/forces/gravity.h"
#include "core/forces/hertz_contact.h"
#include "core/forces/oil_film.h"
#include "core/forces/shaft.h"
#include "core/forces/support.h"
#include "core/forces/torsion.h"
#include "core/forces/unbalance.h"
#include "core/run/stability.h"

namespace rotordem::core {

double spin_angle(const Model& m, const Workspace& ws, int e, double t, const Eigen::VectorXd& q) {
  switch (m.spin[e]) {
    case SpinMode::driven:
      return ws.drive.phase(t);
    case SpinMode::free:
      return q[m.spin_dof[e]];
    case SpinMode::none:
      break;
  }
  return 0.0;
}

double spin_rate(const Model& m, const Workspace& ws, int e, double t, const Eigen::VectorXd& v) {
  switch (m.spin[e]) {
    case SpinMode::driven:
      return ws.drive.omega(t);
    case SpinMode::free:
      return v[m.spin_dof[e]];
    case SpinMode::none:
      break;
  }
  return 0.0;
}

// The force sum: one stage per interaction pool, in a fixed order (the summation order of f).
void evaluate_forces(const Model& m, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                     const std::vector<ContactHistory>& committed, double slip_dt, Workspace& ws,
                     Eigen::VectorXd& f) {
  // The workspace is sized by this model and the state belongs to it (Workspace(const Model&)).
  assert(q.size() == m.num_dof && v.size() == m.num_dof);
  assert(committed.size() == m.contacts.size() && ws.contact_eval.size() == m.contacts.size());
  assert(ws.film_eval.size() == m.bearings.size());
  ++ws.force_evaluations;
  ws.drive_torque = 0.0;
  const ForceFrame fr{t, q, v, m.has_driven ? ws.drive.omega(t) : 0.0};
  set_gravity_force(m, f);                           // gravity.h
  add_support_forces(m, fr, f);                      // support.h
  add_bending_forces(m, fr, f);                      // bending.h
  add_shaft_forces(m, fr, ws, f);                    // shaft.h
  add_reduced_shaft_forces(m, fr, ws, f);            // shaft.h (reduced models only)
  add_torsion_moments(m, fr, ws, f);                 // torsion.h
  add_unbalance_forces(m, fr, ws, f);                // unbalance.h
  add_contact_forces(m, fr, committed, slip_dt, ws, f);  // hertz_contact.h
  add_film_forces(m, fr, ws, f);                     // oil_film.h
  if (m.has_free_spin) {
    for (int e = 0; e < m.num_elements; ++e) {
      const int d = m.spin_dof[e];
      if (d >= 0) ws.spin_accel[e] = f[d] * m.inv_inertia[d];
    }
    for (const ReducedBlock& b : m.reduced_blocks) {
      if (b.lateral) continue;
      for (int i = 0; i < b.size; ++i) {
        double a = 0.0;
        for (int j = 0; j < b.size; ++j) a += b.inv_mass(i, j) * f[b.offset + j];
        ws.spin_accel[m.dof_element[b.offset + i]] = a;
      }
    }
  }
}

void accelerations(const Model& m, const Eigen::VectorXd& f, Eigen::VectorXd& a) {
  a = f.cwiseProduct(m.inv_inertia);
  for (const ReducedBlock& b : m.reduced_blocks) {
    const int n = b.size, stride = b.stride();
    for (int dir = 0; dir < (b.lateral ? 2 : 1); ++dir) {
      const double* fb = f.data() + b.offset + dir;
      double* ab = a.data() + b.offset + dir;
      for (int i = 0; i < n; ++i) ab[i * stride] = 0.0;
      for (int j = 0; j < n; ++j) {
        const double fj = fb[j * stride];
        for (int i = 0; i < n; ++i) ab[i * stride] += b.inv_mass(i, j) * fj;
      }
    }
  }
}

bool check_impacts(const Model& m, const State& s, Workspace& ws) {
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    if (ws.closed_at_start[i]) continue;  // only first contacts can overshoot
    const ContactPair& c = m.contacts[i];
    const Kinematics in = kinematics(m, c.inner, s.q, s.v);
    const Kinematics out = kinematics(m, c.outer, s.q, s.v);
    const double dx = in.x - out.x, dy = in.y - out.y;
    const double d2 = dx * dx + dy * dy;
    if (d2 <= c.gap * c.gap) continue;
    const double dist = std::sqrt(d2);
    const double approach = ((in.vx - out.vx) * dx + (in.vy - out.vy) * dy) / dist;
    const double duration = impact_duration(c, approach);
    if (duration < kStepsPerImpact * ws.dt) {
      ws.refine = RefineReason::impact;
      ws.refine_index = static_cast<int>(i);
      ws.refine_value = duration;
      return false;
    }
  }
  return true;
}

double mechanical_energy(const Model& m, const Workspace& ws, double t, const Eigen::VectorXd& q,
                         const Eigen::VectorXd& v) {
  double energy = 0.0;
  for (int d = 0; d < m.num_dof; ++d) energy += 0.5 * v[d] * v[d] / m.inv_inertia[d];
  energy += gravity_energy(m, q);
  for (const SupportSpring& s : m.supports) {
    const Kinematics k = kinematics(m, s.element, q, v);
    energy += support_energy(s, k.x, k.y);
  }
  for (const BendingLink& l : m.bending) {
    const Kinematics a = kinematics(m, l.a, q, v);
    const Kinematics b = kinematics(m, l.b, q, v);
    energy += bending_energy(l, a.x - b.x, a.y - b.y);
  }
  for (const TorsionLink& l : m.torsion) {
    energy += torsion_energy(l, spin_angle(m, ws, l.a, t, q) - spin_angle(m, ws, l.b, t, q));
  }
  for (const ShaftOperator& s : m.shafts) {
    const int n = static_cast<int>(s.nodes.size());
    std::vector<double> w(n), fw(n), scratch(s.beam.scratch_size());
    for (int dir = 0; dir < 2; ++dir) {
      for (int k = 0; k < n; ++k) {
        const int e = s.nodes[k];
        w[k] = m.dof[e] >= 0 ? q[m.dof[e] + dir] : m.rest_position[e][dir];
      }
      s.beam.apply(w.data(), fw.data(), scratch.data());
      for (int k = 0; k < n; ++k) energy -= 0.5 * w[k] * fw[k];  // 1/2 w^T K w, f = -K w
    }
  }
  for (const ContactPair& c : m.contacts) {
    const Kinematics in = kinematics(m, c.inner, q, v);
    const Kinematics out = kinematics(m, c.outer, q, v);
    const double dist = std::hypot(in.x - out.x, in.y - out.y);
    energy += contact_energy(c, dist - c.gap);
  }
  // Reduced shaft blocks: 1/2 r^T K_r r and the dense kinetic energy 1/2 v^T M_r v in place of
  // the diagonal term counted above (torsion: the elastic part in relative angles; the kinetic
  // part without the prescribed driven inertia, as for the full model's driven elements).
  for (const ReducedBlock& b : m.reduced_blocks) {
    std::vector<double> rq(b.size), rv(b.size);
    for (int dir = 0; dir < (b.lateral ? 2 : 1); ++dir) {
      reduced_coordinates(b, dir, t, q, v, ws, rq.data(), rv.data());
      const int at = b.offset + dir, stride = b.stride();
      for (int i = 0; i < b.size; ++i) {
        const double vi = v[at + i * stride];
        energy -= 0.5 * vi * vi / m.inv_inertia[at + i * stride];
        for (int j = 0; j < b.size; ++j) {
          const double vj = v[at + j * stride];
          energy += 0.5 * (rq[i] * b.stiffness(i, j) * rq[j] + vi * b.mass(i, j) * vj);
        }
      }
      if (b.driven) {  // the interior's share of the rigid spin: (T v + t_d w)^T M (T v + t_d w) / 2
        const double w = ws.drive.omega(t);
        for (int i = 0; i < b.size; ++i) energy += w * b.driven_inertia[i] * v[at + i];
        energy += 0.5 * w * w * b.driven_self_inertia;
      }
    }
  }
  return energy;
}

}  // namespace rotordem::core
