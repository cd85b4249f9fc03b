// run_sweep(): a job's speeds, run and analysed (issue: motion analysis and speed sweeps).
//
// Cold sweeps spread the speeds over a pool of threads; every speed owns its State and
// Workspace and shares the one immutable Model, so the result does not depend on the number
// of threads (speeds are independent and each one is deterministic). Continuation sweeps run
// the speeds in order (each starts from the previous final state) on one thread; they can hide
// coexisting attractors, which the result says in a warning.
//
// Per speed: the transient is discarded (fixed count, or until the Poincare map of the
// observed element has converged, with a cap), the recorded window is classified
// (core/analysis/classify.h) with the Poincare points, the spectrum of the orbit and, when
// asked, the largest Lyapunov exponent from a second trajectory perturbed by 1e-9 of the
// clearance and renormalised every revolution.
#pragma once

#include <atomic>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/analysis/classify.h"
#include "core/study/job.h"
#include "core/model/model.h"
#include "core/run/run.h"

namespace rotordem::core {

struct SpeedResult {
  double speed_rpm = 0.0;
  RunResult run;
  analysis::Classification classification;
  std::string observed_element;           // element the analysis looked at
  double length_scale = 0.0;              // [m] nondimensionalisation (clearance of the
                                          // observed element's bearing or contact)
  double transient_revolutions = 0.0;     // revolutions discarded before recording
  bool transient_converged = false;       // converged mode: the map converged before the cap
};

struct SweepResult {
  std::vector<SpeedResult> speeds;  // in the job's speed order
  std::vector<std::string> warnings;
  int threads = 1;
  double wall_time_s = 0.0;
  bool cancelled = false;
};

struct SweepHooks {
  const std::atomic<bool>* cancel = nullptr;
  // Called from worker threads (serialise inside if needed): speeds done, total, last speed.
  std::function<void(int done, int total, double last_rpm)> progress;
  // Called from worker threads as each speed finishes, before `progress`, with the speed's
  // index in the job's order (the server persists partial results from it).
  std::function<void(int index, const SpeedResult& speed)> speed_done;
};

// Runs every speed of `job` with `model` (compiled from job.scene). threads <= 0: one per core.
SweepResult run_sweep(const JobDesc& job, std::shared_ptr<const Model> model, int threads,
                      const SweepHooks& hooks = {});

// The RunConfig the sweep uses at one speed (numerics, outputs and run length of the job).
RunConfig speed_run_config(const JobDesc& job, double speed_rpm);

// Cost of a job before it runs (server limits): speeds, revolutions and steps in total,
// stored output points; the step count uses the automatic step estimate at each speed.
struct JobCost {
  int speeds = 0;
  double revolutions = 0.0;       // upper bound (transient cap + kept), all speeds
  double steps = 0.0;             // upper bound, all speeds
  double force_evaluations = 0.0; // upper bound, all speeds (per method: RK4 4 per step, ...)
  double output_points = 0.0;     // stored samples (orbit, contact, bearing, Poincare), all speeds
  double estimated_seconds = 0.0; // from a per-step cost constant of this machine class
};
JobCost estimate_cost(const JobDesc& job, const Model& model);

// The one-revolution error of a dopri5 or bdf run (method `kind`) on its attractor: from `at`,
// 4 revolutions at `tolerance` (<= 0: the default) against 4 at 100x tighter, each revolution
// restarted from the tighter one's state; the max difference of the observed element `obs` in
// Poincare units (positions / length, velocities / (length omega)) and of every translational
// position in error_length_scale units. NaN when a revolution failed or the method is not
// adaptive. The sweep widens its period test and its transient monitor to 30 map errors.
struct MapError {
  double poincare = std::numeric_limits<double>::quiet_NaN();  // Poincare units, max norm
  double position = std::numeric_limits<double>::quiet_NaN();  // error_length_scale units
};
MapError map_error(const Model& m, IntegratorKind kind, int steps_per_revolution, const State& at,
                   int obs, double omega, double length, double tolerance);

// Largest Lyapunov exponent per revolution of a completed run at omega [rad/s] (the sweep's
// classifier input; Benettin, kLyapunovSeparation = 1e-9 of `length` [m], the observed element's
// length scale). A constant-speed RK4 run that kept its window's section states
// (OutputRequest::section_states) is the reference trajectory and only the perturbed one is
// integrated; otherwise both are, from the run's final state. A bdf run, and a dopri5 run
// without tangential contact springs, when a stiff solver with a tangent is registered: the
// variational equations instead (core/run/variational.h: a tangent integrated by the stiff solver with the
// state, the saltation jump at contact roots), the same norm and statistics. `tolerance`:
// dopri5's (bdf: the state's, 1e-3 of it locally as in the run).
analysis::LyapunovResult lyapunov_exponent(const Model& m, const RunResult& run, double omega,
                                           double length, double tolerance);

}  // namespace rotordem::core
