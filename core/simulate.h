// simulate(): one run of a compiled model at one speed.
//
// The run loop owns the time grid. With a drive speed omega > 0 the step is T/n (T one
// revolution, n an integer) so that the once-per-revolution samples at the section phase land
// exactly on steps; after a run-up, or after the step has been refined, a few equal shorter
// steps re-align the grid with the next section. Automatic step selection estimates the
// stability limit at the start (core/stability.h) and refines the step at run time when a film
// eccentricity or a contact penetration exceeds the bound of the current step, or when an
// impact would be resolved by fewer than kStepsPerImpact steps (the step is then rejected and
// retaken). A refinement inside the recorded window restarts the window, so that every
// recorded sample comes from the final step. A user-fixed step is never changed: the same
// checks produce warnings with the step that would resolve them.
//
// A diverged run (non-finite state, penetration beyond its bound) stops and reports the time,
// revolution, element and a suggested step; nothing non-finite is ever stored.
#pragma once

#include <atomic>
#include <functional>

#include "core/model.h"
#include "core/run.h"
#include "core/state.h"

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

// rpm -> rad/s.
inline double rpm_to_rad_s(double rpm) { return rpm * 0.10471975511965977; }

}  // namespace rotordem::core
