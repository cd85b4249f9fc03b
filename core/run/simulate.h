// simulate(): one run of a compiled model at one speed.
//
// The run loop owns the time grid. With a drive speed omega > 0 the step is T/n (T one
// revolution, n an integer) so that the once-per-revolution samples at the section phase land
// exactly on steps; after a run-up, or after the step has been refined, a few equal shorter
// steps re-align the grid with the next section. Automatic step selection estimates the
// stability limit at the start (core/run/stability.h) and refines the step at run time when a film
// eccentricity or a contact penetration exceeds the bound of the current step, or when an
// impact would be resolved by fewer than kStepsPerImpact steps (the step is then rejected and
// retaken). A refinement inside the recorded window restarts the window, so that every
// recorded sample comes from the final step. A user-fixed step is never changed: the same
// checks produce warnings with the step that would resolve them.
//
// A diverged run (non-finite state, penetration beyond its bound) stops and reports the time,
// revolution, element and a suggested step; nothing non-finite is ever stored. A completed
// fixed-step run checks its step once: four revolutions from the start of the recorded window
// with dt and with dt/2; a position difference beyond 1e-3 of the length scale adds a warning
// that starts with "under-resolved:" and suggests a step.
//
// Adaptive runs (dopri5, core/run/integrators/dopri5.h) take steps of their own: the sections and
// the orbit series (orbit_samples_per_revolution, default 64 / orbit_decimation, uniform in
// time) come from the dense output at exact times; the contact and bearing series are taken at
// every accepted step; the window ends exactly on its last section. `dt` in the result is the
// first step and `steps_per_revolution` the mean number of accepted steps per revolution.
//
// integrator = automatic runs the method core/run/integrators/select.h picks for the scene.
#pragma once

#include <atomic>
#include <functional>
#include <vector>

#include "core/model/model.h"
#include "core/run/run.h"
#include "core/model/state.h"
#include "core/model/workspace.h"

namespace rotordem::core {

struct RunHooks {
  const std::atomic<bool>* cancel = nullptr;      // checked every few thousand steps
  std::function<void(double fraction)> progress;  // 0..1, called a few hundred times per run
  // Transient control: called at every section during the discarded revolutions, once the
  // minimum has been discarded, with the section state; returning true starts the recording.
  std::function<bool(int revolution, const State& at_section)> transient_done;
  double max_discard_revolutions = 0.0;  // cap when transient_done is set (0: no extension)
};

// The initial State of a model (positions, velocities, free spins at the drive's start speed
// unless the scene gives them, contacts open).
State initial_state(const Model& m, const RunConfig& cfg);

// Runs `cfg` from `start` (or initial_state() when null).
RunResult simulate(const Model& m, const RunConfig& cfg, const State* start = nullptr,
                   const RunHooks& hooks = {});

// Advances a state by whole revolutions at constant drive speed with a run's method: the
// second trajectories of the Lyapunov exponent and of Floquet shooting. Fixed-step methods
// take `steps_per_revolution` steps; dopri5 controls its own steps at `tolerance` (units of
// the length scale) and `replay = true` repeats exactly the steps of the last non-replay call,
// so that a nearby trajectory sees the same discretisation instead of the noise of a different
// step sequence (which at tolerance >> 1e-9 would swamp a 1e-9 separation).
class RevolutionAdvancer {
 public:
  RevolutionAdvancer(const Model& m, IntegratorKind kind, int steps_per_revolution, double omega,
                     double tolerance);
  // Before the first advance of a state (leapfrog family: the half-step velocity).
  void prepare(State& s);
  // One revolution; false when the state diverged.
  bool advance(State& s, bool replay = false);
  IntegratorKind kind() const { return kind_; }

 private:
  const Model& m_;
  Workspace ws_;
  IntegratorKind kind_;
  int steps_ = 0;
  double period_ = 0.0, dt_ = 0.0, h_ = 0.0;
  std::vector<double> replay_;  // accepted dopri5 steps of the last non-replay revolution
};

// rpm -> rad/s.
inline double rpm_to_rad_s(double rpm) { return rpm * 0.10471975511965977; }

}  // namespace rotordem::core
