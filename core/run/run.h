// Run configuration and run result of a single-speed simulation.
//
// RunConfig says how long, with which integrator and which outputs; RunResult holds only the
// series that were asked for (no buffers for outputs nobody asked for). All series are
// columnar (one vector per quantity), SI units, ready for the JSON and HDF5 writers in api/.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/model/state.h"

namespace rotordem::core {

enum class IntegratorKind {
  automatic,           // the cheapest method for the scene (see core/run/integrators/select.h)
  central_difference,  // the paper's scheme, eq. (33)-(36), forces at the half-step-old velocity
  leapfrog,            // central differences with a predicted velocity for velocity-dependent forces
  rk4,                 // classic fixed-step Runge-Kutta
  dopri5,              // adaptive Dormand-Prince 5(4) with dense output
  bdf,                 // implicit variable-order BDF (SUNDIALS CVODE, core/run/integrators/implicit.h)
};

struct OutputRequest {
  std::vector<std::string> orbit_elements;     // elements whose orbit time series is stored
  int orbit_decimation = 1;                    // keep every n-th step of the orbit series
  int orbit_samples_per_revolution = 0;        // > 0: overrides orbit_decimation so that about
                                               // this many samples per revolution are kept
  std::vector<std::string> poincare_elements;  // once-per-revolution samples of these elements
  bool contact_forces = false;                 // per-contact force series (every decimated step)
  bool bearing_forces = false;                 // per-bearing oil-film force series
  // Internal (the sweep's Lyapunov exponent; not in the job schema): keep the full state at
  // every recorded section that falls on a step of a fixed-step run (RunResult::section_states).
  bool section_states = false;
};

struct RunConfig {
  std::optional<double> speed_rpm;     // [rpm] overrides the scene's drive speed
  double revolutions = 100.0;          // recorded revolutions (after the discarded ones)
  double discard_revolutions = 0.0;    // transient revolutions not recorded
  double duration = 0.0;               // [s] run length when the drive speed is zero
  IntegratorKind integrator = IntegratorKind::automatic;
  double dt = 0.0;                     // [s] fixed step; 0 = from the stability limit
  int steps_per_revolution = 0;        // fixed steps per revolution; 0 = from dt / stability
  double tolerance = 1e-6;             // adaptive methods: local error, in units of clearance
  double safety_factor = 0.5;          // fraction of the estimated stability limit used
  int min_steps_per_revolution = 64;   // accuracy floor for fixed-step methods
  double section_phase = 0.0;          // [rad] drive phase of the once-per-revolution samples
  OutputRequest outputs;
};

// step_limit: the run stopped because a step or step-count limit was reached while the motion
// was still bounded (not a divergence of the motion); Divergence says which limit.
enum class RunStatus { completed, diverged, cancelled, step_limit };

struct Divergence {
  double time = 0.0;         // [s]
  double revolution = 0.0;   // [-] drive revolutions since t = 0
  std::string element;       // element (or contact/bearing) where it was detected
  std::string reason;        // human-readable cause
  double suggested_dt = 0.0; // [s] a step that should resolve it (0 = none known)
};

struct OrbitSeries {
  std::string element;
  std::vector<double> t, x, y, vx, vy;  // [s], [m], [m], [m/s], [m/s]
  std::vector<double> spin_angle, spin_rate;  // [rad], [rad/s] (0 for non-spinning elements)
};

// Contact state codes stored per sample.
enum class ContactPhase : std::int8_t { separated = 0, stick = 1, slip = 2 };

struct ContactSeries {
  std::string name;  // "inner:outer"
  std::vector<double> t, normal_force, tangential_force, penetration;  // [s], [N], [N], [m]
  std::vector<std::int8_t> phase;                                      // ContactPhase
};

struct BearingSeries {
  std::string name;  // "journal:housing"
  std::vector<double> t, force_x, force_y, eccentricity;  // [s], [N], [N], [-] (e/C)
};

// Once-per-revolution samples at the fixed drive phase RunConfig::section_phase.
struct PoincareSeries {
  std::string element;
  std::vector<double> t, x, y, vx, vy;
};

// Rub statistics of one contact over the recorded window.
struct RubStats {
  std::string name;
  std::int64_t impacts = 0;            // separated -> contact transitions
  double impacts_per_revolution = 0.0;
  double contact_time_fraction = 0.0;  // [-] time in contact / recorded time
  double sliding_fraction = 0.0;       // [-] time sliding / time in contact
  double peak_normal_force = 0.0;      // [N]
  double mean_impulse_per_impact = 0.0;  // [N s] integral of F_n over an impact, averaged
  double peak_penetration = 0.0;       // [m]
};

struct ElementExtremes {
  std::string element;
  double max_radius = 0.0;  // [m] max distance of the centre from its initial position
  double min_x = 0.0, max_x = 0.0, min_y = 0.0, max_y = 0.0;  // [m]
};

struct RunResult {
  RunStatus status = RunStatus::completed;
  Divergence divergence;               // meaningful when status == diverged
  IntegratorKind integrator = IntegratorKind::automatic;  // the method actually used (a run
                                       // always resolves `automatic`; integrator_name() at the edge)
  std::string integrator_reason;       // why (automatic: the scene's regime and the rule)
  double resolution_error = -1.0;      // fixed step: the last dt vs dt/2 check, positions, units
                                       // of the length scale (< 0: not checked); automatic: the
                                       // attractor's error estimate of its last check (largest
                                       // difference after 1..4 revolutions on the attractor; an
                                       // expanding map: after 1-2); a given step: 4 revolutions
                                       // from the window start;
                                       // dopri5/bdf in a sweep: one revolution at the run's
                                       // tolerance vs 100x tighter (sweep.cc map_error)
  double speed_rpm = 0.0;
  double dt = 0.0;                     // [s] (initial step for adaptive methods)
  int steps_per_revolution = 0;
  std::string step_limited_by;         // interaction that set the automatic step
  std::int64_t steps = 0;
  std::int64_t force_evaluations = 0;
  double record_start_time = 0.0;      // [s]
  double end_time = 0.0;               // [s]
  double wall_time_s = 0.0;
  std::vector<OrbitSeries> orbits;
  std::vector<PoincareSeries> poincare;
  std::vector<ContactSeries> contacts;
  std::vector<BearingSeries> bearings;
  std::vector<RubStats> rub;
  std::vector<ElementExtremes> extremes;
  std::vector<std::string> warnings;
  State final_state;                   // for restart / continuation
  // OutputRequest::section_states: the state at each recorded section, in order, when every one
  // of them is a step of the run's fixed step (else empty).
  std::vector<State> section_states;
};

}  // namespace rotordem::core
