// Adaptive Dormand-Prince 5(4) with dense output and contact-aware step control.
//
// Method (Dormand & Prince, J. Comput. Appl. Math. 6 (1980) 19; Hairer, Norsett & Wanner,
// Solving ODEs I, §II.4-II.6, code DOPRI5): seven stages, the last one at (t + h, y_{n+1})
// (FSAL: it is the first stage of the next step), a 5th-order solution y_{n+1}, an embedded
// 4th-order one for the error estimate, and a 4th-order continuous extension (Shampine's dense
// output) used to sample the once-per-revolution sections and the output series at exact times.
//
// The system is q' = v, v' = M^-1 F(t, q, v) with the tangential-spring forces as extra states:
//   stage i sees F_t,i = F_t,n + h sum_j a_ij r_j  (r_j = -K_s v_t, the spring rate of stage j),
//   frozen: nothing is committed inside a step; on acceptance
//   F_t,n+1 = cap(F_t,n + h sum_i b_i r_i)  with the Coulomb cap of the last stage, and the
//   history is cleared if the last stage is separated (core/forces/hertz_contact.h).
//
// Error norm: max over DOFs of |y5 - y4| / atol, with atol = tol L for positions, tol L w_ref
// for velocities (L the length scale, e.g. the bearing clearance, w_ref the drive speed), tol
// rad and tol w_ref for spin angles and rates, and for a tangential spring that sticks over
// the step, its force error divided by K_s (a displacement) against tol L. A step is accepted
// when the norm is <= 1.
// Step-size control: Gustafsson's PI controller with Hairer's DOPRI5 constants.
//
// Contact-aware control (the run loop, core/run/simulate.cc, uses these helpers): a step during
// which a pair that was open at the step start penetrates (at any stage or at the end), and
// whose impact it would resolve by fewer than kAdaptiveStepsPerImpact steps, overshoots: it is
// rejected, the onset is located on the dense output by bisection on the gap and the step is
// retaken to end just before it; the next step starts at the onset with
// h <= t_c / kAdaptiveStepsPerImpact. Separations and slow touches are left to the error
// control (a settling contact bounces ever smaller: locating every bounce would never end).
//
// Layout of the Workspace scratch used here: stage_q[i], stage_v[i] are the stage derivatives
// k_i of q and v (i = 0..6); q_start, v_start the step start; q_trial, v_trial the 5th-order
// solution; stage_hist the per-stage tangential histories; stage_contact[i] the contact
// results of stage i. Nothing allocates after the Workspace is built.
#pragma once

#include "core/model/model.h"
#include "core/model/state.h"
#include "core/model/workspace.h"

namespace rotordem::core {

// Fewest adaptive steps over one impact at its start (the error control may then grow it).
inline constexpr double kAdaptiveStepsPerImpact = 8.0;

// Per-DOF absolute tolerances (see the header comment) into ws.error_weight (1 / atol).
void set_error_weights(const Model& m, double tolerance, double length_scale, double omega_ref,
                       Workspace& ws);

// Length scale of the error norm: the smallest bearing clearance or contact gap [m], a gap
// counting at most 1e-2 of its disk's radius (1e-3 of the smallest radius when the scene has
// neither).
double error_length_scale(const Model& m);

// One trial step of length h from s (s is not changed). The 5th-order solution goes to
// ws.q_trial/v_trial. Returns the error norm (<= 1: acceptable); +inf when a stage left a
// non-finite state (ws.fault). The first stage
// is reused after an accepted step (FSAL) or a rejected one; a caller that changes the state
// in between clears ws.fsal_valid and ws.fsal_pending. Allocates nothing, throws nothing.
double dopri5_trial(const Model& m, const State& s, Workspace& ws, double h);

// Accepts the last trial: s <- (t + h, q_trial, v_trial, committed histories). Dense output
// of the accepted step stays available until the next trial.
void dopri5_accept(const Model& m, State& s, Workspace& ws, double h);

// The contact whose penetration at the end of the last trial is beyond its bound (the run is
// diverged: the contact cannot carry the load), -1 if none.
int dopri5_penetration_fault(const Model& m, const Workspace& ws);

// Dense output of the last trial (accepted or not) at fraction theta in [0, 1] of its step.
void dopri5_dense(Workspace& ws, double h, double theta, Eigen::VectorXd& q, Eigen::VectorXd& v);

// Index of the contact pair whose first penetration the last trial step overshoots: open at
// the step start, penetrating at some stage, at an approach speed whose impact (Hertz t_c)
// lasts fewer than kAdaptiveStepsPerImpact steps of this length. *theta is the fraction of the
// step just before the onset (bisection on the dense output). -1 if none. Onsets closer to the
// step start than min_theta are ignored (the step already starts at the onset).
int dopri5_contact_event(const Model& m, Workspace& ws, double h, double min_theta,
                         double* theta);

// Approach speed of pair c at (q, v): the rate at which the centre distance grows [m/s].
double approach_speed(const Model& m, const ContactPair& c, const Eigen::VectorXd& q,
                      const Eigen::VectorXd& v);

// What one accepted step did at contact pair c (for the rub statistics): in contact at some
// stage, sliding at the end, the largest stage normal force and penetration, and the normal
// impulse h sum_i b_i F_n,i [N s]. Valid until the next trial.
struct ContactStepSummary {
  bool in_contact = false;
  bool slipping = false;
  double peak_force = 0.0;        // [N]
  double peak_penetration = 0.0;  // [m]
  double impulse = 0.0;           // [N s]
};
ContactStepSummary dopri5_contact_summary(const Workspace& ws, double h, int c);

// Step-size controller (PI, Hairer's DOPRI5: beta = 0.04, safety 0.9, factors 0.2 .. 10).
class StepController {
 public:
  // The next step after a trial with error norm err (accepted when err <= 1).
  double next(double h, double err, bool accepted);
  void reset() { err_old_ = 1e-4, rejected_ = false; }

 private:
  double err_old_ = 1e-4;
  bool rejected_ = false;
};

}  // namespace rotordem::core
