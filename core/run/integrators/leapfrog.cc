// Central differences (paper eq. 33-36) and leapfrog with a predicted velocity.
//
// Both store x_n in State::q and v_{n-1/2} in State::v_half, and take one force evaluation
// per step:
//   F_n       = F(t_n, x_n, u_n)
//   v_{n+1/2} = v_{n-1/2} + dt M^-1 F_n                         eq. (33)-(34)
//   x_{n+1}   = x_n + dt v_{n+1/2}                              eq. (35)-(36)
// They differ only in the velocity u_n the velocity-dependent forces (oil film, dampers,
// contact damping and slip) see:
//   central_difference  u_n = v_{n-1/2}: the paper's increments du = xdot dt of eq. (12), (20);
//                       first order in the damping terms.
//   leapfrog            u_n = v_{n-1/2} + dt/2 a_{n-1}: a second-order prediction of v_n, at
//                       no extra force evaluation.
// After the step State::v = v_{n+1/2} + dt/2 a_n, the predicted synchronous velocity used for
// outputs, Poincare samples and the next prediction.
#include <cmath>

#include "core/forces/dynamics.h"
#include "core/run/integrators/integrator.h"

namespace rotordem::core::detail {

bool step_leapfrog(const Model& m, State& s, Workspace& ws, bool predicted_velocity) {
  const double dt = ws.dt;
  const Eigen::VectorXd& u = predicted_velocity ? s.v : s.v_half;
  evaluate_forces(m, s.t, s.q, u, s.contacts, dt, ws, ws.force);
  if (!m.contacts.empty()) mark_closed_at_start(m, ws);
  accelerations(m, ws.force, ws.acc);
  s.v_half += dt * ws.acc;
  s.q += dt * s.v_half;
  s.v = s.v_half + (0.5 * dt) * ws.acc;
  s.contacts = ws.trial_contacts;  // same size: element-wise copy, no allocation
  s.t += dt;
  ++s.step;
  if (!m.contacts.empty()) check_impacts(m, s, ws);
  return finite_state(m, s, ws) && ws.fault == StepFault::none;
}

}  // namespace rotordem::core::detail
