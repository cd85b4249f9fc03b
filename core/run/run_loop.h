// The run loops behind simulate() (internal to core/run/).
//
// simulate() (simulate.cc) sets up a RunContext (the speed, the drive, the method) and hands
// it to the loop of the method's family, from the integrator traits (integrators/traits.h):
//   run_fixed_steps()     fixed_step.cc     central differences, leapfrog, RK4
//   run_adaptive_steps()  adaptive_step.cc  dopri5
//   run_implicit_steps()  implicit_step.cc  bdf (the stiff solver, integrators/implicit.h)
// Each loop reads as a list of stages: choose the step, start, then per step: the step length,
// the step, refinement requests, faults, the grid time, recording, sections, polling; at the
// end the resolution check and finish_result(). What the loops share is here: the section
// time line and recorded window (timeline.h), the recorder (recorder.h), and the helpers below.
//
// A new family of methods adds its RunLoop value, a run_*_steps(RunContext&) of the same shape
// (as the implicit one did), and uses Timeline/Recorder for sections and series,
// finish_result() for the bookkeeping, diverge_at() for a diverged run and cancelled() (the
// cancel flag and the step budget, StopCheck) every kPollSteps steps.
#pragma once

#include <chrono>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>

#include "core/model/model.h"
#include "core/model/state.h"
#include "core/model/workspace.h"
#include "core/run/integrators/dopri5.h"
#include "core/run/run.h"
#include "core/run/simulate.h"

namespace rotordem::core::detail {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
inline constexpr double kInf = std::numeric_limits<double>::infinity();
// A step "lands" on a section time within this fraction of a step (round-off only).
inline constexpr double kLandingTolerance = 1e-7;
// Cancellation and progress are looked at every this many steps.
inline constexpr std::int64_t kPollSteps = 4096;
// Local error tolerance of adaptive methods and accuracy pilots when the request gives none,
// in units of the length scale (RunConfig::tolerance's default).
inline constexpr double kDefaultTolerance = 1e-6;
// Adaptive runs: largest and first step and the step below which the run is called diverged,
// each as a fraction of a revolution (of the duration when the drive speed is zero).
inline constexpr double kAdaptiveMaxStepFraction = 1.0 / 16.0;
inline constexpr double kAdaptiveInitialStepFraction = 1.0 / 64.0;
inline constexpr double kAdaptiveMinStepFraction = 1e-12;
// Contact events closer to the step start than this fraction of the step are not located again
// (the step starts at the event), and a step is truncated at most this often.
inline constexpr double kEventMinTheta = 1e-6;
inline constexpr int kMaxEventTruncations = 3;
// Adaptive and implicit runs: orbit samples per revolution when the request gives none (the
// decimation divides it).
inline constexpr int kAdaptiveOrbitSamples = 64;

// The tolerance of a request (kDefaultTolerance when it gives none).
inline double tolerance_of(const RunConfig& cfg) {
  return cfg.tolerance > 0.0 ? cfg.tolerance : kDefaultTolerance;
}

// What ends a run from outside: the cancel flag and the step budget (RunHooks::max_steps),
// polled every kPollSteps steps by every loop that can run long (the run loops and the dt vs
// dt/2 checks: the pilot, the checks on the attractor and the final one).
struct StopCheck {
  const RunHooks& hooks;
  double steps = 0.0;  // taken so far, the checks' included (counted at the polls)

  bool cancel_requested() const {
    return hooks.cancel && hooks.cancel->load(std::memory_order_relaxed);
  }
  bool over_budget() const { return hooks.max_steps > 0.0 && steps > hooks.max_steps; }
  bool stop() const { return cancel_requested() || over_budget(); }
};

// One run at one speed, as the loops see it.
struct RunContext {
  const Model& m;
  const RunConfig& cfg;
  const State* start;  // null: initial_state()
  const RunHooks& hooks;
  IntegratorKind kind;  // the method actually run (never `automatic`)
  double rpm = 0.0, omega = 0.0, period = 0.0;  // [rpm], [rad/s], [s] (period 0: no drive)
  bool revolving = false;                       // omega > 0: a revolution grid exists
  std::chrono::steady_clock::time_point wall_start;
  Workspace& ws;
  RunResult& r;
  StopCheck stop;  // the cancel flag and the step budget, shared by the run and its checks

  State start_state() const { return start ? *start : initial_state(m, cfg); }
};

void run_fixed_steps(RunContext& ctx);
void run_adaptive_steps(RunContext& ctx);
void run_implicit_steps(RunContext& ctx);

// ---- one error-controlled dopri5 step (the run loop and RevolutionAdvancer) ----
struct AdaptiveControl {
  StepController control;
  double h = 0.0;      // [s] the next step to try
  double h_max = 0.0;  // [s]
  double h_min = 0.0;  // [s] below this the step cannot go on
  double t_tol = 0.0;  // [s] landing tolerance
  int truncations = 0; // consecutive truncations at contact onsets
};

enum class AdaptiveOutcome {
  accepted,        // s advanced by h (to t_limit exactly when it landed)
  rejected,        // error above the tolerance: retry with control.h
  truncated,       // a contact onset inside the step: retry with the shorter control.h
  step_too_small,  // rejected and the next step would be below h_min
  penetration,     // a contact beyond its penetration bound (only with check_penetration)
};

struct AdaptiveStepResult {
  AdaptiveOutcome outcome = AdaptiveOutcome::rejected;
  double t0 = 0.0;      // [s] start of the accepted step
  double h = 0.0;       // [s] the step tried
  double h_next = 0.0;  // [s] accepted: the controller's next step (the caller commits it)
  bool land = false;    // the step ends on t_limit
  int contact = -1;     // penetration: the contact
};

// One attempt from s towards t_limit with the step control.h (at most h_max, shortened to
// land on t_limit): trial, error control, penetration check, contact-onset truncation, accept.
AdaptiveStepResult try_adaptive_step(const Model& m, State& s, Workspace& ws, AdaptiveControl& c,
                                     double t_limit, bool check_penetration);

std::string fmt(double x);  // 6 significant digits

// Cubic Hermite interpolation of (q, v) between two states, at fraction theta of the step.
void hermite(const State& a, const State& b, double theta, Eigen::VectorXd& q, Eigen::VectorXd& v);

// Reference angular speed of the velocity scale: the drive, else the structural limit.
double reference_omega(const Model& m, double omega, double duration);

// Steps, evaluations, end time, the film-clamp warning, the final state, the wall time.
void finish_result(const RunContext& ctx, const State& s);

// Marks the run diverged at state s with the element, the reason and a suggested step.
void diverge_at(RunResult& r, const Workspace& ws, const State& s, const std::string& element,
                const std::string& reason, double suggested);

// After `stop` said stop: the run is cancelled, or diverged on its step budget.
void stopped(const StopCheck& stop, const Workspace& ws, const State& s, int steps_per_revolution,
             RunResult& r);

// Polled every kPollSteps steps: counts them against the budget, reports progress; true (and
// the status set by stopped()) when the run must stop.
bool cancelled(StopCheck& stop, const Workspace& ws, const State& s, int steps_per_revolution,
               RunResult& r, double fraction);

}  // namespace rotordem::core::detail
