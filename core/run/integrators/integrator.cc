#include "core/run/integrators/integrator.h"

#include <cmath>

#include "core/forces/dynamics.h"
#include "core/run/integrators/traits.h"

namespace rotordem::core {

const char* integrator_name(IntegratorKind kind) {
  return integrator_traits(kind).name.data();  // the table's literals are NUL-terminated
}

void start_integration(const Model& m, IntegratorKind kind, double dt, State& s, Workspace& ws,
                       bool resume) {
  ws.integrator = kind;
  ws.set_step(dt);
  ws.fault = StepFault::none;
  if (s.contacts.size() != m.contacts.size()) s.contacts.assign(m.contacts.size(), {});
  if (!integrator_traits(kind).half_step_velocity) {
    s.v_half.resize(0);
    return;
  }
  if (resume && s.v_half.size() == m.num_dof) return;
  // v(t - dt/2) = v(t) - dt/2 a(t): the standard second-order start of the leapfrog.
  evaluate_forces(m, s.t, s.q, s.v, s.contacts, 0.0, ws, ws.force);
  accelerations(m, ws.force, ws.acc);
  s.v_half = s.v - 0.5 * dt * ws.acc;
  ws.fault = StepFault::none;
}

bool step(const Model& m, State& s, Workspace& ws) {
  switch (ws.integrator) {
    case IntegratorKind::central_difference:
      return detail::step_leapfrog(m, s, ws, false);
    case IntegratorKind::leapfrog:
    case IntegratorKind::automatic:
      return detail::step_leapfrog(m, s, ws, true);
    case IntegratorKind::rk4:
      return detail::step_rk4(m, s, ws);
    case IntegratorKind::dopri5:
    case IntegratorKind::bdf:
      break;  // adaptive: driven by the run loop (dopri5.h, implicit.h), not by fixed steps
  }
  return false;
}

namespace detail {

bool finite_state(const Model& m, const State& s, Workspace& ws) {
  if (std::isfinite(s.q.sum() + s.v.sum())) return true;
  ws.fault = StepFault::non_finite;
  for (int d = 0; d < m.num_dof; ++d) {
    if (!std::isfinite(s.q[d]) || !std::isfinite(s.v[d])) {
      ws.fault_element = m.dof_element[d];
      break;
    }
  }
  return false;
}

void stage_histories(const Model& m, const State& s, Workspace& ws, const double* a, int i,
                     double h) {
  for (std::size_t c = 0; c < m.contacts.size(); ++c) {
    double f = s.contacts[c].tangential_force;
    for (int j = 0; j < i; ++j) f += h * a[j] * ws.stage_slip[j][c];
    ws.stage_hist[c].tangential_force = f;
    ws.stage_hist[c].in_contact = s.contacts[c].in_contact;
  }
}

void mark_closed_at_start(const Model& m, Workspace& ws) {
  for (std::size_t c = 0; c < m.contacts.size(); ++c) {
    ws.closed_at_start[c] = ws.contact_eval[c].penetration > 0.0 ? 1 : 0;
  }
}

}  // namespace detail
}  // namespace rotordem::core
