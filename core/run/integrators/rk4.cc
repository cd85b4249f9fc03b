// Classic fixed-step Runge-Kutta (RK4) on q' = v, v' = M^-1 F(t, q, v).
//
// Tangential springs are one more state per contact with rate r = -K_s v_t: stage i sees
// F_t,n + h sum_j a_ij r_j (frozen history, no commit inside the step); the step commits
// F_t,n+1 = cap(F_t,n + h (r1 + 2 r2 + 2 r3 + r4)/6) with the friction limit of the last
// stage, or clears it when the last stage is separated.
#include "core/forces/dynamics.h"
#include "core/run/integrators/integrator.h"

namespace rotordem::core::detail {

namespace {

// Rows of the RK4 Butcher matrix (a_ij, j < i).
constexpr double kA[4][3] = {{0, 0, 0}, {0.5, 0, 0}, {0, 0.5, 0}, {0, 0, 1}};

void stage(const Model& m, State& s, Workspace& ws, int i, double t, const Eigen::VectorXd& q,
           const Eigen::VectorXd& v, double h) {
  stage_histories(m, s, ws, kA[i], i, h);
  evaluate_forces(m, t, q, v, ws.stage_hist, 0.0, ws, ws.force);
  ws.stage_q[i] = v;
  accelerations(m, ws.force, ws.stage_v[i]);
  for (std::size_t c = 0; c < m.contacts.size(); ++c) {
    ws.stage_slip[i][c] = ws.contact_eval[c].spring_rate;
  }
}

}  // namespace

bool step_rk4(const Model& m, State& s, Workspace& ws) {
  const double h = ws.dt;
  const double t = s.t;
  stage(m, s, ws, 0, t, s.q, s.v, h);
  if (!m.contacts.empty()) mark_closed_at_start(m, ws);
  ws.q_stage = s.q + (0.5 * h) * ws.stage_q[0];
  ws.v_stage = s.v + (0.5 * h) * ws.stage_v[0];
  stage(m, s, ws, 1, t + 0.5 * h, ws.q_stage, ws.v_stage, h);
  ws.q_stage = s.q + (0.5 * h) * ws.stage_q[1];
  ws.v_stage = s.v + (0.5 * h) * ws.stage_v[1];
  stage(m, s, ws, 2, t + 0.5 * h, ws.q_stage, ws.v_stage, h);
  ws.q_stage = s.q + h * ws.stage_q[2];
  ws.v_stage = s.v + h * ws.stage_v[2];
  stage(m, s, ws, 3, t + h, ws.q_stage, ws.v_stage, h);

  s.q += (h / 6.0) * (ws.stage_q[0] + 2.0 * ws.stage_q[1] + 2.0 * ws.stage_q[2] + ws.stage_q[3]);
  s.v += (h / 6.0) * (ws.stage_v[0] + 2.0 * ws.stage_v[1] + 2.0 * ws.stage_v[2] + ws.stage_v[3]);
  for (std::size_t c = 0; c < m.contacts.size(); ++c) {
    ContactHistory& hist = s.contacts[c];
    if (!ws.trial_contacts[c].in_contact || !m.contacts[c].tangential_spring) {
      hist = ws.trial_contacts[c];
      continue;
    }
    const double rate = (ws.stage_slip[0][c] + 2.0 * ws.stage_slip[1][c] +
                         2.0 * ws.stage_slip[2][c] + ws.stage_slip[3][c]) / 6.0;
    ContactPhase phase = ContactPhase::stick;
    hist.tangential_force =
        coulomb_cap(hist.tangential_force + h * rate, ws.contact_eval[c].friction_cap, &phase);
    hist.in_contact = true;
  }
  s.t += h;
  ++s.step;
  if (!m.contacts.empty()) check_impacts(m, s, ws);
  return finite_state(m, s, ws) && ws.fault == StepFault::none;
}

}  // namespace rotordem::core::detail
