// Time integrators behind one interface. Each method lives in its own file:
//   leapfrog.cc   central differences as the paper writes them (eq. 33-36) and the leapfrog
//                 with a predicted velocity for velocity-dependent forces
//   rk4.cc        classic fixed-step Runge-Kutta
//   dopri5.cc     adaptive Dormand-Prince 5(4) with dense output (core/run/integrators/dopri5.h);
//                 its steps are driven by the run loop (core/run/simulate.cc), not by step()
//   select.cc     what `automatic` picks for a scene (core/run/integrators/select.h)
//
// Tangential-spring history is frozen over the stages of a step and committed only when the
// step is accepted: the leapfrog family advances it once per step with the slip of its one
// evaluation; Runge-Kutta stage i sees F_t,n + h sum_j a_ij r_j (the spring force treated as
// one more state with rate r = -K_s v_t), and the accepted step commits
// cap(F_t,n + h sum_i b_i r_i).
#pragma once

#include "core/model/model.h"
#include "core/run/run.h"
#include "core/model/state.h"
#include "core/model/workspace.h"

namespace rotordem::core {

// Prepares `s` and `ws` for fixed steps of `dt` with `kind` (not `automatic`): the drive
// trigonometry cache and, for the leapfrog family, the half-step velocity. With resume = true
// an existing v_half of the right size is kept (exact restart with the same dt).
void start_integration(const Model& m, IntegratorKind kind, double dt, State& s, Workspace& ws,
                       bool resume = false);

// One step of ws.integrator with ws.dt. Allocates nothing, throws nothing. Returns false when
// the step left a fault in ws.fault (non-finite state or penetration beyond its bound).
bool step(const Model& m, State& s, Workspace& ws);

// Method name as in the JSON ("central_difference", "leapfrog", "rk4", "dopri5").
const char* integrator_name(IntegratorKind kind);

namespace detail {
bool step_leapfrog(const Model& m, State& s, Workspace& ws, bool predicted_velocity);
bool step_rk4(const Model& m, State& s, Workspace& ws);
bool finite_state(const Model& m, const State& s, Workspace& ws);
// Runge-Kutta stage i: the tangential histories it sees, F_t,n + h sum_{j<i} a[j] r_j (r_j the
// spring rates of the earlier stages, ws.stage_slip), go to ws.stage_hist.
void stage_histories(const Model& m, const State& s, Workspace& ws, const double* a, int i,
                     double h);
// ws.closed_at_start from the evaluation at the step start (ws.contact_eval).
void mark_closed_at_start(const Model& m, Workspace& ws);
}  // namespace detail

}  // namespace rotordem::core
