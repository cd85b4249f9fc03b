// Workspace: everything temporary a run needs, sized once from the Model (Box2D's step
// context). Nothing here is needed to restart a run: the State is the whole truth.
//
// The step writes per-interaction results (ContactEval, FilmEval) here so that the run loop
// can record outputs without evaluating anything twice.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/model/drive.h"
#include "core/forces/hertz_contact.h"
#include "core/forces/oil_film.h"
#include "core/model/model.h"
#include "core/run/run.h"
#include "core/model/state.h"

namespace rotordem::core {

// Why the step flagged a problem (checked by the run loop after every step).
enum class StepFault : std::int8_t { none, non_finite, penetration };

// Why the step asks for a smaller step (automatic step selection re-estimates at run time).
enum class RefineReason : std::int8_t {
  none,
  film,         // a film eccentricity beyond the stability bound of the current dt
  penetration,  // a contact penetration beyond the stability bound of the current dt
  impact,       // an impact that would last fewer than kStepsPerImpact steps (step rejected)
};

struct Workspace {
  // ---- run parameters ----
  IntegratorKind integrator = IntegratorKind::leapfrog;
  double dt = 0.0;  // [s]
  DriveProfile drive;

  // ---- scratch, sized by the model ----
  Eigen::VectorXd force;  // generalized force of the last evaluation
  Eigen::VectorXd acc;    // force * inv_inertia
  Eigen::VectorXd q_stage, v_stage;                 // multi-stage methods
  std::vector<Eigen::VectorXd> stage_q, stage_v;    // Runge-Kutta stage derivatives
  std::vector<ContactHistory> trial_contacts;       // tangential history after this step
  std::vector<ContactEval> contact_eval;            // last evaluation of each contact
  std::vector<FilmEval> film_eval;                  // last evaluation of each bearing
  std::vector<double> spin_accel;                   // [rad/s^2] per element, last evaluation
  std::vector<double> shaft_w, shaft_f, shaft_scratch;
  std::vector<double> reduced_q, reduced_v;         // one reduced shaft block's coordinates
  std::vector<std::vector<double>> stage_slip;      // per stage, per contact slip speed [m/s]
  std::vector<unsigned char> closed_at_start;       // per contact: in contact at the step start

  // ---- adaptive methods (core/run/integrators/dopri5.h) ----
  Eigen::VectorXd q_start, v_start;                 // the step start
  Eigen::VectorXd q_trial, v_trial;                 // the 5th-order solution of the trial
  Eigen::VectorXd weight_q, weight_v;               // 1 / atol per DOF
  double atol_length = 0.0;                         // [m] tol * L: stuck tangential springs
  Eigen::VectorXd dense_q[3], dense_v[3];           // continuous-extension coefficients
  Eigen::VectorXd event_q, event_v;                 // dense-output scratch (event location)
  std::vector<ContactHistory> stage_hist;           // tangential history seen by a stage
  std::vector<std::vector<ContactEval>> stage_contact;  // per stage, per contact
  bool fsal_valid = false;                          // stage 0 holds the derivative at the state
  bool fsal_pending = false;                        // stage 6 becomes stage 0 at the next trial
  bool dense_ready = false;                         // dense_q/v hold the last trial's extension

  // ---- drive trigonometry (rotation recurrence at constant speed) ----
  double trig_t = -1.0;           // time of the cached cos/sin of the drive phase
  double trig_c = 1.0, trig_s = 0.0;
  double rot_step_c = 1.0, rot_step_s = 0.0;  // rotation by omega * dt
  double rot_half_c = 1.0, rot_half_s = 0.0;  // rotation by omega * dt / 2
  int trig_steps_since_sync = 0;

  // ---- diagnostics of the last evaluation / step ----
  StepFault fault = StepFault::none;
  int fault_element = -1;          // element index (or contact inner element)
  int fault_contact = -1;
  std::int64_t force_evaluations = 0;
  std::int64_t film_clamped_evaluations = 0;
  double drive_torque = 0.0;       // [N m] moment the drive delivers to driven elements

  // ---- run-time resolution bounds of the current dt (core/run/stability.h) ----
  std::vector<double> film_eccentricity_bound;  // per bearing, +inf if none
  std::vector<double> penetration_bound;        // per contact, +inf if none
  RefineReason refine = RefineReason::none;
  int refine_index = -1;           // bearing or contact index
  double refine_value = 0.0;       // eccentricity [-], penetration [m] or impact duration [s]

  explicit Workspace(const Model& m);
  Workspace() = default;

  // Prepares the drive-trigonometry cache for a fixed step at the run speed.
  void set_step(double step_dt);
};

}  // namespace rotordem::core
