#include "core/forces/dynamics.h"

#include <cassert>
#include <cmath>

#include "core/forces/bending.h"
#include "core/forces/gravity.h"
#include "core/forces/hertz_contact.h"
#include "core/forces/oil_film.h"
#include "core/forces/support.h"
#include "core/forces/torsion.h"
#include "core/forces/unbalance.h"
#include "core/run/stability.h"

namespace rotordem::core {

namespace {

// Re-synchronise the drive rotation recurrence with a direct sin/cos this often, so that
// round-off of the recurrence (~1e-16 per step) never accumulates beyond ~1e-12.
constexpr int kTrigResyncSteps = 4096;

struct Kinematics {
  double x, y, vx, vy;
};

inline Kinematics kinematics(const Model& m, int e, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& v) {
  const int d = m.dof[e];
  if (d < 0) return {m.rest_position[e][0], m.rest_position[e][1], 0.0, 0.0};
  return {q[d], q[d + 1], v[d], v[d + 1]};
}

inline void add_force(const Model& m, int e, double fx, double fy, Eigen::VectorXd& f) {
  const int d = m.dof[e];
  if (d < 0) return;
  f[d] += fx;
  f[d + 1] += fy;
}

inline void add_torque(const Model& m, int e, double torque, Workspace& ws, Eigen::VectorXd& f) {
  if (m.spin_dof[e] >= 0) {
    f[m.spin_dof[e]] += torque;
  } else if (m.spin[e] == SpinMode::driven) {
    ws.drive_torque -= torque;  // the drive holds the speed against this moment
  }
}

// cos and sin of the drive phase at t, by rotation recurrence when t advances by the fixed
// step (or half of it) at constant speed; direct otherwise.
inline void drive_trig(Workspace& ws, double t, double* c, double* s) {
  if (t == ws.trig_t) {
    *c = ws.trig_c;
    *s = ws.trig_s;
    return;
  }
  const bool steady = ws.trig_t >= 0.0 && ws.drive.constant_at(ws.trig_t);
  if (steady && ws.trig_steps_since_sync < kTrigResyncSteps) {
    if (t == ws.trig_t + ws.dt) {
      const double nc = ws.trig_c * ws.rot_step_c - ws.trig_s * ws.rot_step_s;
      const double ns = ws.trig_s * ws.rot_step_c + ws.trig_c * ws.rot_step_s;
      ws.trig_c = nc;
      ws.trig_s = ns;
      ws.trig_t = t;
      ++ws.trig_steps_since_sync;
      *c = nc;
      *s = ns;
      return;
    }
    if (t == ws.trig_t + 0.5 * ws.dt) {
      *c = ws.trig_c * ws.rot_half_c - ws.trig_s * ws.rot_half_s;
      *s = ws.trig_s * ws.rot_half_c + ws.trig_c * ws.rot_half_s;
      return;
    }
  }
  const double phase = ws.drive.phase(t);
  ws.trig_c = std::cos(phase);
  ws.trig_s = std::sin(phase);
  ws.trig_t = t;
  ws.trig_steps_since_sync = 0;
  *c = ws.trig_c;
  *s = ws.trig_s;
}

}  // namespace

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

void evaluate_forces(const Model& m, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                     const std::vector<ContactHistory>& committed, double slip_dt, Workspace& ws,
                     Eigen::VectorXd& f) {
  // The workspace is sized by this model and the state belongs to it (Workspace(const Model&)).
  assert(q.size() == m.num_dof && v.size() == m.num_dof);
  assert(committed.size() == m.contacts.size() && ws.contact_eval.size() == m.contacts.size());
  assert(ws.film_eval.size() == m.bearings.size());
  ++ws.force_evaluations;
  ws.drive_torque = 0.0;
  f = m.gravity_force;  // gravity (core/forces/gravity.h), precomputed per DOF

  const double w_drive = m.has_driven ? ws.drive.omega(t) : 0.0;
  auto rate = [&](int e) {
    switch (m.spin[e]) {
      case SpinMode::driven:
        return w_drive;
      case SpinMode::free:
        return v[m.spin_dof[e]];
      case SpinMode::none:
        break;
    }
    return 0.0;
  };

  for (const SupportSpring& s : m.supports) {
    const Kinematics k = kinematics(m, s.element, q, v);
    double fx = 0.0, fy = 0.0;
    support_force(s, k.x, k.y, k.vx, k.vy, &fx, &fy);
    add_force(m, s.element, fx, fy, f);
  }

  for (const BendingLink& l : m.bending) {
    const Kinematics a = kinematics(m, l.a, q, v);
    const Kinematics b = kinematics(m, l.b, q, v);
    double fx = 0.0, fy = 0.0;
    bending_force(l, a.x - b.x, a.y - b.y, a.vx - b.vx, a.vy - b.vy, &fx, &fy);
    add_force(m, l.a, fx, fy, f);
    add_force(m, l.b, -fx, -fy, f);
  }

  for (const ShaftOperator& s : m.shafts) {
    const int n = static_cast<int>(s.nodes.size());
    for (int dir = 0; dir < 2; ++dir) {
      for (int k = 0; k < n; ++k) {
        const int e = s.nodes[k];
        ws.shaft_w[k] = m.dof[e] >= 0 ? q[m.dof[e] + dir] : m.rest_position[e][dir];
      }
      s.beam.apply(ws.shaft_w.data(), ws.shaft_f.data(), ws.shaft_scratch.data());
      for (int k = 0; k < n; ++k) {
        const int d = m.dof[s.nodes[k]];
        if (d >= 0) f[d + dir] += ws.shaft_f[k];
      }
      if (s.beta > 0.0) {
        for (int k = 0; k < n; ++k) {
          const int d = m.dof[s.nodes[k]];
          ws.shaft_w[k] = d >= 0 ? v[d + dir] : 0.0;
        }
        s.beam.apply(ws.shaft_w.data(), ws.shaft_f.data(), ws.shaft_scratch.data());
        for (int k = 0; k < n; ++k) {
          const int d = m.dof[s.nodes[k]];
          if (d >= 0) f[d + dir] += s.beta * ws.shaft_f[k];
        }
      }
    }
  }

  for (const TorsionLink& l : m.torsion) {
    const double dphi = spin_angle(m, ws, l.a, t, q) - spin_angle(m, ws, l.b, t, q);
    const double moment = torsion_moment(l, dphi, rate(l.a) - rate(l.b));
    add_torque(m, l.a, moment, ws, f);
    add_torque(m, l.b, -moment, ws, f);
  }

  if (!m.unbalances.empty()) {
    double cd = 1.0, sd = 0.0;
    if (m.has_driven) drive_trig(ws, t, &cd, &sd);
    const double a_drive = ws.drive.accel(t);
    for (const Unbalance& u : m.unbalances) {
      double c = 0.0, s = 0.0, w = 0.0, a = 0.0;
      if (m.spin[u.element] == SpinMode::driven) {
        c = cd * u.cos_phase - sd * u.sin_phase;
        s = sd * u.cos_phase + cd * u.sin_phase;
        w = w_drive;
        a = a_drive;
      } else {  // free spin (compile() rejects unbalance on non-spinning elements)
        const double theta = q[m.spin_dof[u.element]] + u.phase;
        c = std::cos(theta);
        s = std::sin(theta);
        w = v[m.spin_dof[u.element]];
        a = ws.spin_accel[u.element];
      }
      double fx = 0.0, fy = 0.0;
      unbalance_force(u, c, s, w, a, &fx, &fy);
      add_force(m, u.element, fx, fy, f);
    }
  }

  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    const ContactPair& c = m.contacts[i];
    const Kinematics in = kinematics(m, c.inner, q, v);
    const Kinematics out = kinematics(m, c.outer, q, v);
    ContactEval& ev = ws.contact_eval[i];
    const double surface = rate(c.inner) * c.r_inner - rate(c.outer) * c.r_outer;
    if (!evaluate_contact(c, in.x - out.x, in.y - out.y, in.vx - out.vx, in.vy - out.vy, surface,
                          committed[i], slip_dt, &ws.trial_contacts[i], &ev)) {
      continue;
    }
    add_force(m, c.inner, ev.fx, ev.fy, f);
    add_force(m, c.outer, -ev.fx, -ev.fy, f);
    add_torque(m, c.inner, ev.torque_inner, ws, f);
    add_torque(m, c.outer, ev.torque_outer, ws, f);
    if (ev.penetration > ws.penetration_bound[i] && ws.refine == RefineReason::none) {
      ws.refine = RefineReason::penetration;
      ws.refine_index = static_cast<int>(i);
      ws.refine_value = ev.penetration;
    }
    if (ev.penetration > c.max_penetration && ws.fault == StepFault::none) {
      ws.fault = StepFault::penetration;
      ws.fault_element = c.inner;
      ws.fault_contact = static_cast<int>(i);
    }
  }

  for (std::size_t i = 0; i < m.bearings.size(); ++i) {
    const Bearing& b = m.bearings[i];
    const Kinematics j = kinematics(m, b.journal, q, v);
    const Kinematics h = kinematics(m, b.housing, q, v);
    const double dx = j.x - h.x, dy = j.y - h.y;
    FilmEval& ev = ws.film_eval[i];
    if (dx * dx + dy * dy >= b.clearance * b.clearance) {
      ev = FilmEval{};  // film broken: the metal contact pair carries the load
      ev.eccentricity = std::sqrt(dx * dx + dy * dy) / b.clearance;
      continue;
    }
    ev = evaluate_film(b, dx, dy, j.vx - h.vx, j.vy - h.vy, rate(b.journal), rate(b.housing));
    if (ev.clamped) ++ws.film_clamped_evaluations;
    if (ev.eccentricity > ws.film_eccentricity_bound[i] && ws.refine == RefineReason::none) {
      ws.refine = RefineReason::film;
      ws.refine_index = static_cast<int>(i);
      ws.refine_value = ev.eccentricity;
    }
    add_force(m, b.journal, ev.fx, ev.fy, f);
    add_force(m, b.housing, -ev.fx, -ev.fy, f);
    add_torque(m, b.journal, ev.torque_journal, ws, f);
    add_torque(m, b.housing, ev.torque_housing, ws, f);
  }

  if (m.has_free_spin) {
    for (int e = 0; e < m.num_elements; ++e) {
      const int d = m.spin_dof[e];
      if (d >= 0) ws.spin_accel[e] = f[d] * m.inv_inertia[d];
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
  return energy;
}

}  // namespace rotordem::core
