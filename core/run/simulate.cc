#include "core/run/simulate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/forces/dynamics.h"
#include "core/run/integrators/dopri5.h"
#include "core/run/integrators/implicit.h"
#include "core/run/integrators/integrator.h"
#include "core/run/integrators/select.h"
#include "core/run/stability.h"
#include "core/model/workspace.h"

namespace rotordem::core {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Refinements allowed before a run that keeps asking for smaller steps is called diverged
// (each makes the step at least kMinRefinement smaller: 0.7^40 = 6e-7).
constexpr int kMaxRefinements = 40;
// A step "lands" on a section time within this fraction of a step (round-off only).
constexpr double kLandingTolerance = 1e-7;
// Cancellation and progress are looked at every this many steps.
constexpr std::int64_t kPollSteps = 4096;
// Steps per revolution are capped: beyond this a run is not a sensible request.
constexpr double kMaxStepsPerRevolution = 1e7;
// automatic fixed steps (RK4): fewest steps per revolution, and the pilot that refines them
// until one revolution with dt and dt/2 agrees within the tolerance (growth per iteration from
// the error and the method's order, with a margin, at least kPilotMinGrowth).
constexpr double kPilotMinSteps = 16;
constexpr int kPilotIterations = 12;
constexpr double kPilotMargin = 1.1;
constexpr double kPilotMinGrowth = 1.25;
constexpr int kNumEarlyChecks = 2;
constexpr std::int64_t kEarlyChecks[kNumEarlyChecks] = {2, 20};
// A refinement makes the step at least this much smaller, for what was seen plus a margin
// (eccentricity; a penetration is doubled).
constexpr double kMinRefinement = 0.7;
constexpr double kRefineMargin = 0.02;
// Fixed steps: the h vs h/2 check over one revolution flags the run above this error, in units
// of the length scale (1e-3 of a clearance: the Poincare points are no longer trustworthy).
constexpr double kUnderResolved = 1e-3;
constexpr const char* kUnderResolvedWarning = "under-resolved:";
constexpr double kResolutionRevolutions = 4.0;
// Adaptive runs: orbit samples per revolution when the request gives none (the decimation
// divides it), largest and first step and the step below which the run is called diverged,
// each as a fraction of a revolution (of the duration when the drive speed is zero).
constexpr int kAdaptiveOrbitSamples = 64;
constexpr double kAdaptiveMaxStepFraction = 1.0 / 16.0;
constexpr double kAdaptiveInitialStepFraction = 1.0 / 64.0;
constexpr double kAdaptiveMinStepFraction = 1e-12;
// Contact events closer to the step start than this fraction of the step are not located again
// (the step starts at the event), and a step is truncated at most this often.
constexpr double kEventMinTheta = 1e-6;
constexpr int kMaxEventTruncations = 3;
// bdf: the local tolerance given to the solver, as a fraction of the requested one. The request
// is read as the Poincare error; BDF's global error is 10-400x its local tolerance on the journal
// rotors of tests/bench (light 12000 rpm: local 1e-6 -> 1.5e-4 C, 1e-7 -> 3.9e-5, 1e-8 -> 1.1e-6;
// heavy: 10x); 1e-3 keeps every rung of the light rotor's ladder within the request.
constexpr double kBdfLocalFraction = 1e-3;
// More rejected than this fraction of the accepted steps: the scene is stiff for dopri5.
constexpr double kRejectedWarningFraction = 0.2;

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

const char* refine_name(RefineReason r) {
  switch (r) {
    case RefineReason::film:
      return "oil-film eccentricity beyond the stability bound of the step";
    case RefineReason::penetration:
      return "contact penetration beyond the stability bound of the step";
    case RefineReason::impact:
      return "impact shorter than 30 steps";
    case RefineReason::none:
      break;
  }
  return "";
}

// Series, samples and statistics of the recorded window.
class Recorder {
 public:
  Recorder(const Model& m, const RunConfig& cfg, int steps_per_revolution, RunResult& r)
      : m_(m), r_(r) {
    decimation_ = std::max(1, cfg.outputs.orbit_decimation);
    if (cfg.outputs.orbit_samples_per_revolution > 0 && steps_per_revolution > 0) {
      decimation_ = std::max(1, steps_per_revolution / cfg.outputs.orbit_samples_per_revolution);
    }
    for (const std::string& name : cfg.outputs.orbit_elements) {
      const int e = m.element_index(name);
      if (e >= 0) orbit_.push_back(e);
    }
    for (const std::string& name : cfg.outputs.poincare_elements) {
      const int e = m.element_index(name);
      if (e >= 0) poincare_.push_back(e);
    }
    samples_per_rev_ = cfg.outputs.orbit_samples_per_revolution;
    contacts_ = cfg.outputs.contact_forces;
    bearings_ = cfg.outputs.bearing_forces;
    clear();
  }

  void clear() {
    r_.orbits.clear();
    for (int e : orbit_) r_.orbits.push_back({m_.element_names[e], {}, {}, {}, {}, {}, {}, {}});
    r_.poincare.clear();
    for (int e : poincare_) r_.poincare.push_back({m_.element_names[e], {}, {}, {}, {}, {}});
    r_.contacts.clear();
    if (contacts_) {
      for (const ContactPair& c : m_.contacts) r_.contacts.push_back({c.name, {}, {}, {}, {}, {}});
    }
    r_.bearings.clear();
    if (bearings_) {
      for (const Bearing& b : m_.bearings) r_.bearings.push_back({b.name, {}, {}, {}, {}});
    }
    r_.extremes.clear();
    for (int e = 0; e < m_.num_elements; ++e) {
      if (m_.dof[e] < 0) continue;
      ElementExtremes x;
      x.element = m_.element_names[e];
      x.min_x = x.min_y = kInf;
      x.max_x = x.max_y = -kInf;
      r_.extremes.push_back(x);
    }
    rub_.assign(m_.contacts.size(), {});
    steps_ = 0;
    recorded_time_ = 0.0;
  }

  // After a refinement: keep about the same number of samples per revolution.
  void retune(int steps_per_revolution) {
    if (samples_per_rev_ > 0) decimation_ = std::max(1, steps_per_revolution / samples_per_rev_);
  }

  // The state at the start of the window (orbit sample only).
  void begin(const State& s, const Workspace& ws) {
    for (std::size_t i = 0; i < orbit_.size(); ++i) push_orbit(r_.orbits[i], orbit_[i], s, ws);
    steps_ = 1;
  }

  // The state after a step of length dt; ws holds the evaluation at the step's start.
  void step(const State& s, const Workspace& ws, double dt) {
    const bool sample = steps_ % decimation_ == 0;
    ++steps_;
    recorded_time_ += dt;
    if (sample) {
      sample_orbit(s, ws);
      sample_forces(s.t - dt, ws);
    }
    extremes(s);
    for (std::size_t i = 0; i < rub_.size(); ++i) {
      const ContactEval& ev = ws.contact_eval[i];
      const bool in = ev.penetration > 0.0;
      rub(i, in, in ? ev.normal_force : 0.0, ev.penetration, ev.phase == ContactPhase::slip,
          in ? ev.normal_force * dt : 0.0, dt);
    }
  }

  // An accepted implicit step of length h (bdf): rub statistics from the evaluation at its end
  // in ws (contact onsets are step ends: the solver's root finding stops there).
  void implicit_step(const State& s, const Workspace& ws, double h) {
    recorded_time_ += h;
    extremes(s);
    for (std::size_t i = 0; i < rub_.size(); ++i) {
      const ContactEval& ev = ws.contact_eval[i];
      const bool in = ev.penetration > 0.0;
      rub(i, in, in ? ev.normal_force : 0.0, ev.penetration, ev.phase == ContactPhase::slip,
          in ? ev.normal_force * h : 0.0, h);
    }
  }

  // An accepted adaptive step of length h (dopri5): rub statistics from its stages.
  void adaptive_step(const State& s, const Workspace& ws, double h) {
    recorded_time_ += h;
    extremes(s);
    for (std::size_t i = 0; i < rub_.size(); ++i) {
      const ContactStepSummary c = dopri5_contact_summary(ws, h, static_cast<int>(i));
      rub(i, c.in_contact, c.peak_force, c.peak_penetration, c.slipping, c.impulse, h);
    }
  }

  // Orbit samples of the requested elements at state s.
  void sample_orbit(const State& s, const Workspace& ws) {
    for (std::size_t i = 0; i < orbit_.size(); ++i) push_orbit(r_.orbits[i], orbit_[i], s, ws);
  }
  bool wants_forces() const { return !r_.contacts.empty() || !r_.bearings.empty(); }
  bool wants_orbit() const { return !orbit_.empty(); }

  // Contact and bearing series from the evaluation in ws (made at time t).
  void sample_forces(double t, const Workspace& ws) {
    for (std::size_t i = 0; i < r_.contacts.size(); ++i) {
      const ContactEval& ev = ws.contact_eval[i];
      ContactSeries& c = r_.contacts[i];
      c.t.push_back(t);
      c.normal_force.push_back(ev.normal_force);
      c.tangential_force.push_back(ev.tangential_force);
      c.penetration.push_back(std::max(ev.penetration, 0.0));
      c.phase.push_back(static_cast<std::int8_t>(ev.phase));
    }
    for (std::size_t i = 0; i < r_.bearings.size(); ++i) {
      const FilmEval& ev = ws.film_eval[i];
      BearingSeries& b = r_.bearings[i];
      b.t.push_back(t);
      b.force_x.push_back(ev.fx);
      b.force_y.push_back(ev.fy);
      b.eccentricity.push_back(ev.eccentricity);
    }
  }

  void extremes(const State& s) {
    std::size_t k = 0;
    for (int e = 0; e < m_.num_elements; ++e) {
      const int d = m_.dof[e];
      if (d < 0) continue;
      ElementExtremes& x = r_.extremes[k++];
      const double px = s.q[d], py = s.q[d + 1];
      x.min_x = std::min(x.min_x, px);
      x.max_x = std::max(x.max_x, px);
      x.min_y = std::min(x.min_y, py);
      x.max_y = std::max(x.max_y, py);
      const double rx = px - m_.rest_position[e][0], ry = py - m_.rest_position[e][1];
      x.max_radius = std::max(x.max_radius, rx * rx + ry * ry);  // squared until finish()
    }
  }

  void section(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double t) {
    for (std::size_t i = 0; i < poincare_.size(); ++i) {
      const int d = m_.dof[poincare_[i]];
      PoincareSeries& p = r_.poincare[i];
      p.t.push_back(t);
      p.x.push_back(d >= 0 ? q[d] : m_.rest_position[poincare_[i]][0]);
      p.y.push_back(d >= 0 ? q[d + 1] : m_.rest_position[poincare_[i]][1]);
      p.vx.push_back(d >= 0 ? v[d] : 0.0);
      p.vy.push_back(d >= 0 ? v[d + 1] : 0.0);
    }
  }

  void finish(double revolutions) {
    r_.rub.clear();
    for (std::size_t i = 0; i < rub_.size(); ++i) {
      Rub& rb = rub_[i];
      if (rb.in_contact) rb.impulse_total += rb.impulse_current;
      RubStats st;
      st.name = m_.contacts[i].name;
      st.impacts = rb.impacts;
      st.impacts_per_revolution = revolutions > 0.0 ? static_cast<double>(rb.impacts) / revolutions : 0.0;
      st.contact_time_fraction = recorded_time_ > 0.0 ? rb.contact_time / recorded_time_ : 0.0;
      st.sliding_fraction = rb.contact_time > 0.0 ? rb.slip_time / rb.contact_time : 0.0;
      st.peak_normal_force = rb.peak_force;
      st.mean_impulse_per_impact = rb.impacts > 0 ? rb.impulse_total / static_cast<double>(rb.impacts) : 0.0;
      st.peak_penetration = rb.peak_penetration;
      r_.rub.push_back(st);
    }
    for (ElementExtremes& x : r_.extremes) {
      if (!std::isfinite(x.min_x)) x.min_x = x.max_x = x.min_y = x.max_y = 0.0;
      x.max_radius = std::sqrt(x.max_radius);
    }
  }

 private:
  struct Rub {
    std::int64_t impacts = 0;
    bool in_contact = false;
    double contact_time = 0.0, slip_time = 0.0;
    double impulse_current = 0.0, impulse_total = 0.0;
    double peak_force = 0.0, peak_penetration = 0.0;
  };

  // One step of contact i: in contact or not, its peak normal force and penetration, sliding,
  // the normal impulse it carried [N s] and its length [s].
  void rub(std::size_t i, bool in, double peak_force, double peak_penetration, bool slip,
           double impulse, double dt) {
    Rub& rb = rub_[i];
    if (in && !rb.in_contact) {
      ++rb.impacts;
      rb.impulse_current = 0.0;
    }
    if (!in && rb.in_contact) rb.impulse_total += rb.impulse_current;
    rb.in_contact = in;
    if (!in) return;
    rb.contact_time += dt;
    if (slip) rb.slip_time += dt;
    rb.impulse_current += impulse;
    rb.peak_force = std::max(rb.peak_force, peak_force);
    rb.peak_penetration = std::max(rb.peak_penetration, peak_penetration);
  }

  void push_orbit(OrbitSeries& o, int e, const State& s, const Workspace& ws) const {
    const int d = m_.dof[e];
    o.spin_angle.push_back(spin_angle(m_, ws, e, s.t, s.q));
    o.spin_rate.push_back(spin_rate(m_, ws, e, s.t, s.v));
    o.t.push_back(s.t);
    o.x.push_back(d >= 0 ? s.q[d] : m_.rest_position[e][0]);
    o.y.push_back(d >= 0 ? s.q[d + 1] : m_.rest_position[e][1]);
    o.vx.push_back(d >= 0 ? s.v[d] : 0.0);
    o.vy.push_back(d >= 0 ? s.v[d + 1] : 0.0);
  }

  const Model& m_;
  RunResult& r_;
  int decimation_ = 1;
  int samples_per_rev_ = 0;
  std::vector<int> orbit_, poincare_;
  bool contacts_ = false, bearings_ = false;
  std::vector<Rub> rub_;
  std::int64_t steps_ = 0;
  double recorded_time_ = 0.0;
};

// Cubic Hermite interpolation of (q, v) between two states, at fraction theta of the step.
void hermite(const State& a, const State& b, double theta, Eigen::VectorXd& q, Eigen::VectorXd& v) {
  const double h = b.t - a.t;
  const double t2 = theta * theta, t3 = t2 * theta;
  q = (2 * t3 - 3 * t2 + 1) * a.q + (t3 - 2 * t2 + theta) * h * a.v + (-2 * t3 + 3 * t2) * b.q +
      (t3 - t2) * h * b.v;
  v = ((6 * t2 - 6 * theta) / h) * a.q + (3 * t2 - 4 * theta + 1) * a.v +
      ((-6 * t2 + 6 * theta) / h) * b.q + (3 * t2 - 2 * theta) * b.v;
}


// The once-per-revolution time line and the recorded window, shared by the fixed-step and the
// adaptive loop. Sections k = 0, 1, ... are at drive phase section_phase + 2 pi k; the window
// starts after the discarded revolutions (or when the transient monitor says so) and keeps
// `keep` sections. A refinement restarts it at the next section.
class Timeline {
 public:
  Timeline(const RunConfig& cfg, const RunHooks& hooks, const DriveProfile& drive, double t0,
           bool revolving, double tolerance)
      : hooks_(hooks), drive_(drive) {
    phase0_ = cfg.section_phase - kTwoPi * std::floor(cfg.section_phase / kTwoPi);
    discard_ = revolving ? std::llround(std::max(0.0, cfg.discard_revolutions)) : 0;
    keep_ = revolving ? std::max<std::int64_t>(1, std::llround(cfg.revolutions)) : 0;
    while (revolving && time(next_k) < t0 - tolerance) ++next_k;
    first_k_ = next_k;  // sections are counted from the start state
    discard_k_ = first_k_ + discard_;
    record_k_ = hooks.transient_done ? -1 : discard_k_;  // -1: decided by the monitor
    max_discard_ = hooks.transient_done
                       ? std::max(hooks.max_discard_revolutions, static_cast<double>(discard_))
                       : static_cast<double>(discard_);
    recording = !revolving;
  }

  double time(std::int64_t k) const {
    return drive_.time_of_phase(phase0_ + kTwoPi * static_cast<double>(k));
  }
  // End of the recorded window (+inf until it has started).
  double end_time() const { return recording ? time(record_k_ + keep_) : kInf; }
  // Every recorded sample must come from the final step: restart at the next section.
  void restart() {
    if (!recording) return;
    recording = false;
    record_k_ = -2;
  }
  // The last discarded section (the first section when nothing is discarded).
  std::int64_t last_transient_section() const { return std::max(first_k_, discard_k_ - 1); }
  std::int64_t first_section() const { return first_k_; }
  double progress() const {
    const std::int64_t end_k = (record_k_ >= 0 ? record_k_ : discard_k_) + keep_;
    return std::min(1.0, static_cast<double>(next_k - first_k_) /
                             static_cast<double>(std::max<std::int64_t>(1, end_k - first_k_)));
  }
  std::int64_t keep() const { return keep_; }

  // Section k with state `at` (time ts): maybe start recording; record the point. Returns true
  // when the recording started here.
  bool on_section(const State& at, double ts, std::int64_t k, Recorder& rec, const Workspace& ws,
                  RunResult& r) {
    bool started = false;
    if (!recording) {
      bool start_now = false;
      if (record_k_ == -2) {
        start_now = true;
      } else if (hooks_.transient_done) {
        if (k >= discard_k_) {
          if (static_cast<double>(k - first_k_) >= max_discard_) {
            start_now = true;
            if (max_discard_ > static_cast<double>(discard_)) {
              r.warnings.push_back("transient not converged after " + fmt(max_discard_) +
                                   " revolutions: recording anyway");
            }
          } else {
            start_now = hooks_.transient_done(static_cast<int>(k), at);
          }
        }
      } else {
        start_now = k >= record_k_;
      }
      if (start_now) {
        recording = true;
        started = true;
        record_k_ = k;
        rec.clear();
        rec.begin(at, ws);
        r.record_start_time = ts;
      }
    }
    if (recording && k < record_k_ + keep_) rec.section(at.q, at.v, ts);
    return started;
  }

  std::int64_t next_k = 0;  // next section to process
  bool recording = false;

 private:
  const RunHooks& hooks_;
  const DriveProfile& drive_;
  double phase0_ = 0.0;
  std::int64_t discard_ = 0, keep_ = 0, first_k_ = 0, discard_k_ = 0, record_k_ = 0;
  double max_discard_ = 0.0;
};

// Order of accuracy of a fixed-step method on this scene's forces (central differences are
// first order once forces depend on the velocity, physics.md §4.3).
int method_order(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::central_difference:
      return 1;
    case IntegratorKind::leapfrog:
      return 2;
    case IntegratorKind::rk4:
      return 4;
    case IntegratorKind::automatic:
    case IntegratorKind::dopri5:
    case IntegratorKind::bdf:
      break;
  }
  return 5;
}

// Steps per revolution after an accuracy check found `err` (per step) above `tolerance`: the
// method's order says how much finer, with a margin, at least kPilotMinGrowth; x2 if unstable.
int refined_steps(int spr, double err, double tolerance, IntegratorKind kind) {
  const double grow =
      std::isfinite(err)
          ? std::max(kPilotMinGrowth,
                     kPilotMargin * std::pow(err / tolerance, 1.0 / method_order(kind)))
          : 2.0;
  return static_cast<int>(std::min(std::ceil(spr * grow), kMaxStepsPerRevolution));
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

// Resolution check of a fixed step (h vs h/2): `steps` steps of dt from `start`, and twice as
// many of dt/2; returns the Richardson estimate of the position error of the dt run, max over
// the translational DOFs, in units of L. +inf if a run fails (non-finite: the step is
// unstable); NaN when `stop` says stop (cancelled or over the step budget).
double step_halving_error(const Model& m, IntegratorKind kind, const DriveProfile& drive,
                          double dt, int steps, const State& start, double length,
                          StopCheck& stop) {
  State end[2];
  for (int pass = 0; pass < 2; ++pass) {
    const int factor = 1 << pass;
    const double h = dt / factor;
    State x = start;
    Workspace w(m);
    w.drive = drive;
    start_integration(m, kind, h, x, w, false);
    const double t0 = x.t;
    const std::int64_t k0 = x.step;
    for (int i = 0; i < steps * factor; ++i) {
      if ((i + 1) % kPollSteps == 0) {
        stop.steps += static_cast<double>(kPollSteps);
        if (stop.stop()) return std::numeric_limits<double>::quiet_NaN();
      }
      if (!step(m, x, w) && w.fault != StepFault::none) return kInf;
      w.refine = RefineReason::none;
      x.t = t0 + static_cast<double>(x.step - k0) * h;
    }
    stop.steps += static_cast<double>((steps * factor) % kPollSteps);
    end[pass] = std::move(x);
  }
  // Positions only: an unstable or under-resolved step shows there within one revolution,
  // while velocities of barely resolved stiff modes (a shaft's) differ without consequence.
  double diff = 0.0;
  for (int d = 0; d < m.num_translational_dof; ++d) {
    diff = std::max(diff, std::fabs(end[0].q[d] - end[1].q[d]) / length);
  }
  const double richardson = std::ldexp(1.0, method_order(kind));
  return std::isfinite(diff) ? diff * richardson / (richardson - 1.0) : kInf;
}

// Reference angular speed of the velocity scale: the drive, else the structural limit.
double reference_omega(const Model& m, double omega, double duration) {
  if (omega > 0.0) return omega;
  const StepLimits lim = estimate_step(m, 0.0, 1.0, IntegratorKind::leapfrog);
  if (std::isfinite(lim.dt_stable) && lim.dt_stable > 0.0) return 1.0 / lim.dt_stable;
  return duration > 0.0 ? 1.0 / duration : 1.0;
}

// What both loops share: the run's speed and the wall clock.
struct RunSetup {
  double rpm = 0.0, omega = 0.0, period = 0.0;
  bool revolving = false;
  std::chrono::steady_clock::time_point wall_start;
};

void finish_result(const RunSetup& setup, const Workspace& ws, const State& s,
                   const RunHooks& hooks, RunResult& r) {
  r.steps = s.step;
  r.force_evaluations = ws.force_evaluations;
  r.end_time = s.t;
  if (ws.film_clamped_evaluations > 0) {
    r.warnings.push_back("oil film evaluated at max_film_eccentricity in " +
                         std::to_string(ws.film_clamped_evaluations) +
                         " force evaluations (the journal came closer to the wall)");
  }
  r.final_state = s;
  r.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - setup.wall_start).count();
  if (hooks.progress && r.status == RunStatus::completed) hooks.progress(1.0);
}

void diverge_at(RunResult& r, const Workspace& ws, const State& s, const std::string& element,
                const std::string& reason, double suggested) {
  r.status = RunStatus::diverged;
  r.divergence.time = s.t;
  r.divergence.revolution = ws.drive.omega_run > 0.0 ? ws.drive.phase(s.t) / kTwoPi : 0.0;
  r.divergence.element = element;
  r.divergence.reason = reason;
  r.divergence.suggested_dt = suggested;
}

// After `stop` said stop: the run is cancelled, or diverged on its step budget.
void stopped(const StopCheck& stop, const Workspace& ws, const State& s, int steps_per_revolution,
             RunResult& r) {
  if (stop.cancel_requested()) {
    r.status = RunStatus::cancelled;
    return;
  }
  diverge_at(r, ws, s, std::string(),
             "the step budget of " + fmt(stop.hooks.max_steps) +
                 " steps (from the cost estimate, dt vs dt/2 checks included) is used up" +
                 (steps_per_revolution > 0
                      ? " at " + std::to_string(steps_per_revolution) + " steps per revolution"
                      : std::string()) +
                 ": the motion needs a far smaller step than estimated (an impact, a film or a "
                 "force too stiff for the step); check the scene or give a step",
             ws.dt);
}

// Polled every kPollSteps steps: reports progress; true (and the status set) when the run must
// stop.
bool cancelled(StopCheck& stop, const Workspace& ws, const State& s, int steps_per_revolution,
               RunResult& r, double fraction) {
  stop.steps += static_cast<double>(kPollSteps);
  if (stop.stop()) {
    stopped(stop, ws, s, steps_per_revolution, r);
    return true;
  }
  if (stop.hooks.progress) stop.hooks.progress(fraction);
  return false;
}

// ---- Fixed steps: central differences, leapfrog, RK4 ----
void run_fixed(const Model& m, const RunConfig& cfg, const State* start, const RunHooks& hooks,
               IntegratorKind kind, const RunSetup& setup, Workspace& ws, RunResult& r) {
  const double omega = setup.omega, period = setup.period;
  const bool revolving = setup.revolving;
  const bool auto_dt = cfg.dt <= 0.0 && cfg.steps_per_revolution <= 0;
  const double safety = cfg.safety_factor > 0.0 ? cfg.safety_factor : 0.5;
  StopCheck stop{hooks};
  double dt_nominal = 0.0;
  int spr = 0;
  if (!auto_dt && cfg.steps_per_revolution > 0 && revolving) {
    spr = cfg.steps_per_revolution;
    dt_nominal = period / spr;
  } else if (!auto_dt && cfg.dt > 0.0) {
    dt_nominal = cfg.dt;
    if (revolving) {
      spr = std::max(1, static_cast<int>(std::lround(period / cfg.dt)));
      dt_nominal = period / spr;
      if (std::fabs(dt_nominal - cfg.dt) > 1e-9 * cfg.dt) {
        r.warnings.push_back("dt " + fmt(cfg.dt) + " s rounded to " + fmt(dt_nominal) +
                             " s: an integer number of steps per revolution (" +
                             std::to_string(spr) + ")");
      }
    }
  } else {
    const StepLimits lim = estimate_step(m, omega, safety, kind);
    r.step_limited_by = lim.limited_by;
    // automatic (RK4 for smooth scenes): the accuracy floor is the h vs h/2 pilot below.
    const bool pilot = cfg.integrator == IntegratorKind::automatic && revolving;
    if (revolving) {
      const double n = std::isfinite(lim.dt) ? std::ceil(period / lim.dt) : 0.0;
      const double floor = pilot ? kPilotMinSteps : cfg.min_steps_per_revolution;
      spr = static_cast<int>(std::min(std::max<double>(n, floor), kMaxStepsPerRevolution));
      dt_nominal = period / spr;
    } else {
      dt_nominal = std::isfinite(lim.dt) ? lim.dt : cfg.duration / 1000.0;
    }
    if (pilot) {
      // One revolution from the start with dt and dt/2: refine until the error per step (the
      // revolution's error / steps: the local-error meaning of dopri5's tolerance) is within
      // the tolerance (units of the length scale).
      const State probe = start ? *start : initial_state(m, cfg);
      const double tolerance = cfg.tolerance > 0.0 ? cfg.tolerance : 1e-6;
      const double length = error_length_scale(m);
      for (int it = 0; it < kPilotIterations; ++it) {
        const double err =
            step_halving_error(m, kind, ws.drive, dt_nominal, spr, probe, length, stop) / spr;
        if (stop.stop()) {
          stopped(stop, ws, probe, spr, r);
          finish_result(setup, ws, probe, hooks, r);
          return;
        }
        if (err <= tolerance) break;
        spr = refined_steps(spr, err, tolerance, kind);
        dt_nominal = period / spr;
        r.step_limited_by = "accuracy (h vs h/2 pilot)";
      }
    }
  }
  if (!(dt_nominal > 0.0) || !std::isfinite(dt_nominal)) {
    r.status = RunStatus::diverged;
    r.divergence.reason = "no time step could be chosen (no drive speed, no duration, no stiffness)";
    return;
  }

  State s = start ? *start : initial_state(m, cfg);
  State backup = s;
  // A given start state may come from another speed or step: the leapfrog's half-step
  // velocity is always rebuilt from (q, v) (second-order start).
  start_integration(m, kind, dt_nominal, s, ws, false);
  auto apply_bounds = [&](double dt) {
    const ResolutionBounds b = resolution_bounds(m, omega, dt, safety, kind);
    ws.film_eccentricity_bound = b.film_eccentricity;
    ws.penetration_bound = b.penetration;
  };
  apply_bounds(dt_nominal);
  r.dt = dt_nominal;
  r.steps_per_revolution = spr;

  const double t_stop_fixed = revolving ? 0.0 : std::max(cfg.duration, 0.0);
  if (!revolving && !(t_stop_fixed > 0.0)) {
    r.status = RunStatus::diverged;
    r.divergence.reason = "the drive speed is zero: give a duration";
    return;
  }
  Timeline line(cfg, hooks, ws.drive, s.t, revolving, kLandingTolerance * dt_nominal);

  Recorder rec(m, cfg, spr, r);
  r.record_start_time = s.t;
  double seg_t0 = s.t, seg_dt = dt_nominal;
  std::int64_t seg_step0 = s.step;
  int refinements = 0;
  std::vector<bool> warned_fixed(4, false);
  // A step that exceeded a stability bound is rejected and retaken (never kept): its start is
  // kept whenever a film or a contact can ask for a refinement.
  const bool need_backup_always = !m.contacts.empty() || !m.bearings.empty();
  State check_start;  // the state at the start of the recorded window (resolution check)
  bool have_check = !revolving;
  if (!revolving) check_start = s;

  auto set_dt = [&](double dt) {
    if (dt == ws.dt) return;
    start_integration(m, kind, dt, s, ws, false);
    seg_t0 = s.t;
    seg_step0 = s.step;
    seg_dt = dt;
  };
  // automatic: the pilot saw the start; the motion is checked again 2 and 20 revolutions into
  // the transient (a cold start's first revolutions are quiet, and a transient run at a step
  // that does not resolve it can settle on another attractor) and one revolution before the
  // transient ends (before the monitor or the window sees a section: oil whip grows late). The
  // step is refined until a check passes, at consecutive sections.
  const bool verify = auto_dt && revolving && cfg.integrator == IntegratorKind::automatic;
  const double tolerance = cfg.tolerance > 0.0 ? cfg.tolerance : 1e-6;
  int verifications = 0;
  bool verified = !verify;
  const std::int64_t final_check = line.last_transient_section();
  int checkpoint = 0;  // kEarlyChecks[checkpoint] revolutions into the run, then final_check
  std::int64_t verify_k = std::min(final_check, line.first_section() + kEarlyChecks[0]);
  std::int64_t window_k = 0;       // the section the recorded window started at
  bool sections_on_steps = false;  // OutputRequest::section_states: all of them so far
  auto section = [&](const State& at, double ts, std::int64_t k) {
    if (!verified && k >= verify_k) {
      const double err = step_halving_error(m, kind, ws.drive, dt_nominal, spr, at,
                                            error_length_scale(m), stop) /
                         spr;
      if (stop.stop()) {
        stopped(stop, ws, at, spr, r);  // the run loop ends at its next turn
        return;
      }
      if (err <= tolerance || verifications >= kPilotIterations) {
        r.resolution_error = std::isfinite(err) ? err * spr : -1.0;  // over the revolution
        if (k >= final_check || verifications >= kPilotIterations) {
          verified = true;
        } else {
          ++checkpoint;
          verify_k = checkpoint < kNumEarlyChecks
                         ? std::min(final_check, line.first_section() + kEarlyChecks[checkpoint])
                         : final_check;
        }
      } else {
        ++verifications;
        verify_k = k + 1;
        const int old_spr = spr;
        spr = refined_steps(spr, err, tolerance, kind);
        dt_nominal = period / spr;
        apply_bounds(dt_nominal);
        rec.retune(spr);
        r.step_limited_by = "accuracy (h vs h/2 on the attractor)";
        r.warnings.push_back("step refined at t = " + fmt(ts) +
                             " s (dt vs dt/2 on the attractor: " + fmt(err) +
                             " per step > tolerance " + fmt(tolerance) + "): " +
                             std::to_string(old_spr) + " -> " + std::to_string(spr) +
                             " steps/rev");
        line.restart();
      }
    }
    if (line.on_section(at, ts, k, rec, ws, r)) {
      check_start = at;
      check_start.t = ts;
      have_check = true;
      r.section_states.clear();  // the window (re)starts here
      window_k = k;
    }
  };
  State at_section = s;
  // OutputRequest::section_states: the window's sections as step states (an interpolated one
  // would not be a state of the discrete map, so then none are kept).
  auto keep_section_state = [&](bool on_step) {
    if (!cfg.outputs.section_states || !line.recording) return;
    const std::int64_t k = line.next_k;
    if (k - window_k >= line.keep()) return;
    if (k == window_k) sections_on_steps = true;
    if (!on_step || static_cast<std::int64_t>(r.section_states.size()) != k - window_k) {
      sections_on_steps = false;  // an interpolated section, or one missed
    }
    if (!sections_on_steps) {
      r.section_states.clear();
      return;
    }
    r.section_states.push_back(s);
    r.section_states.back().t = line.time(k);
  };
  auto process_sections = [&](bool have_previous) {
    while (revolving) {
      const double ts = line.time(line.next_k);
      if (ts > s.t + kLandingTolerance * ws.dt) break;
      const bool on_step = std::fabs(ts - s.t) <= kLandingTolerance * ws.dt;
      if (on_step) {
        section(s, ts, line.next_k);
      } else if (have_previous) {
        at_section.t = ts;
        at_section.contacts = s.contacts;
        hermite(backup, s, (ts - backup.t) / (s.t - backup.t), at_section.q, at_section.v);
        section(at_section, ts, line.next_k);
      }
      keep_section_state(on_step);
      ++line.next_k;
    }
  };
  if (revolving) {
    process_sections(false);  // a section at the very start
  } else {
    rec.begin(s, ws);
  }

  std::int64_t polls = 0;
  while (true) {
    // ---- termination ----
    if (r.status != RunStatus::completed) break;  // stopped inside a check on the attractor
    if (revolving) {
      if (line.recording && s.t >= line.end_time() - kLandingTolerance * ws.dt) break;
    } else if (s.t >= t_stop_fixed - kLandingTolerance * ws.dt) {
      break;
    }
    // ---- the step length: land on the next section at steady speed ----
    double dt = dt_nominal;
    const bool steady = ws.drive.constant_at(s.t);
    if (revolving && steady) {
      const double remaining = line.time(line.next_k) - s.t;
      const double n = remaining / dt_nominal;
      const double n_round = std::round(n);
      if (std::fabs(n - n_round) > 1e-6 || n_round < 1.0) {
        dt = remaining / std::max(1.0, std::ceil(n - 1e-9));
      }
    } else if (!revolving) {
      dt = std::min(dt_nominal, t_stop_fixed - s.t);
    }
    set_dt(dt);

    const bool backed_up = need_backup_always || !steady;
    if (backed_up) backup = s;
    const bool ok = step(m, s, ws);
    if (ws.refine != RefineReason::none) {
      const RefineReason why = ws.refine;
      const double value = ws.refine_value;
      const int index = ws.refine_index;
      ws.refine = RefineReason::none;
      const std::string where = why == RefineReason::film ? m.bearings[index].name
                                                          : m.contacts[index].name;
      // The step that resolves what was seen (with a margin), at least kMinRefinement smaller.
      double wanted = 0.5 * ws.dt;
      if (why == RefineReason::impact) {
        wanted = std::min(wanted, value / kStepsPerImpact);
      } else if (why == RefineReason::film) {
        wanted = std::min(kMinRefinement * ws.dt,
                          step_for_film(m, index, value + kRefineMargin, omega, safety, kind));
      } else {
        wanted = std::min(kMinRefinement * ws.dt,
                          step_for_penetration(m, index, 2.0 * value, omega, safety, kind));
      }
      const bool at_cap = revolving && spr >= static_cast<int>(kMaxStepsPerRevolution);
      if (auto_dt && refinements < kMaxRefinements && !at_cap) {
        ++refinements;
        // Reject the offending step (an impact overshoot, or a film eccentricity or penetration
        // beyond the stability bound of dt: its state may already carry the instability).
        s = backup;
        const double old_dt = dt_nominal;
        if (revolving) {
          spr = static_cast<int>(std::min(std::max(spr + 1.0, std::ceil(period / wanted)),
                                          kMaxStepsPerRevolution));
          dt_nominal = period / spr;
        } else {
          dt_nominal = std::min(0.5 * dt_nominal, wanted);
        }
        apply_bounds(dt_nominal);
        rec.retune(spr);
        r.warnings.push_back("step refined at t = " + fmt(s.t) + " s (" + refine_name(why) + ", " +
                             where + "): dt " + fmt(old_dt) + " -> " + fmt(dt_nominal) + " s");
        line.restart();
        seg_t0 = s.t;
        seg_step0 = s.step;
        seg_dt = ws.dt;
        continue;
      } else if (auto_dt) {
        diverge_at(r, ws, s,
                   m.element_names[why == RefineReason::film ? m.bearings[index].journal
                                                             : m.contacts[index].inner],
                   std::string("step limit reached (") +
                       (at_cap ? "the cap of " + fmt(kMaxStepsPerRevolution) + " steps/rev"
                               : std::to_string(kMaxRefinements) + " refinements") +
                       "), the motion still finite: the step cannot be refined further: " +
                       refine_name(why) + " at " + where,
                   wanted);
        r.status = RunStatus::step_limit;  // a limit of the method, not a divergence
        if (backed_up) s = backup;
        break;
      } else if (!warned_fixed[static_cast<int>(why)]) {
        warned_fixed[static_cast<int>(why)] = true;
        r.warnings.push_back(std::string("the fixed step under-resolves the motion: ") +
                             refine_name(why) + " at " + where + " (t = " + fmt(s.t) +
                             " s); a step of " + fmt(wanted) + " s would resolve it");
      }
    }
    if (!ok) {
      if (ws.fault == StepFault::penetration) {
        const ContactPair& c = m.contacts[ws.fault_contact];
        diverge_at(r, ws, s, m.element_names[c.inner],
                   "penetration of contact " + c.name + " beyond " + fmt(c.max_penetration) +
                       " m: the contact cannot carry the load (stiffer law or smaller step)",
                   0.25 * ws.dt);
      } else {
        diverge_at(r, ws, s,
                   ws.fault_element >= 0 ? m.element_names[ws.fault_element] : std::string(),
                   "non-finite state (numerical instability)", 0.25 * ws.dt);
      }
      if (backed_up) s = backup;
      break;
    }
    s.t = seg_t0 + static_cast<double>(s.step - seg_step0) * seg_dt;  // exact grid, no drift

    if (line.recording) rec.step(s, ws, ws.dt);
    process_sections(backed_up);

    if (++polls % kPollSteps == 0 &&
        cancelled(stop, ws, s, spr, r, revolving ? line.progress() : s.t / t_stop_fixed)) {
      break;
    }
  }

  rec.finish(static_cast<double>(line.keep()));
  r.dt = dt_nominal;
  r.steps_per_revolution = spr;
  // ---- resolution check of the final step: h vs h/2 over one revolution ----
  if (r.status == RunStatus::completed && have_check && !(verify && verified)) {
    const double length = error_length_scale(m);
    const double w_ref = reference_omega(m, omega, cfg.duration);
    // Several revolutions: the error of a contracting map's fixed point is the one-revolution
    // error / (1 - mu), up to ~20 times larger next to a flip (Period-2 at 4600 rpm).
    const double span = revolving ? kResolutionRevolutions * period
                                  : std::min(t_stop_fixed, kTwoPi / w_ref);
    const int steps = static_cast<int>(std::min(kResolutionRevolutions * kMaxStepsPerRevolution,
                                                std::round(span / dt_nominal)));
    const double err = step_halving_error(m, kind, ws.drive, dt_nominal, std::max(1, steps),
                                          check_start, length, stop);
    r.resolution_error = std::isfinite(err) ? err : -1.0;
    if (stop.cancel_requested()) {
      r.status = RunStatus::cancelled;
    } else if (stop.over_budget()) {
      r.warnings.push_back("the final dt vs dt/2 check was not completed: the step budget of " +
                           fmt(hooks.max_steps) + " steps is used up");
    } else if (!(err <= kUnderResolved)) {
      const double p = method_order(kind);
      const double suggested =
          std::isfinite(err) ? dt_nominal * std::pow(0.5 * kUnderResolved / err, 1.0 / p)
                             : 0.25 * dt_nominal;
      r.warnings.push_back(
          std::string(kUnderResolvedWarning) +
          (std::isfinite(err) ? " " + std::to_string(static_cast<int>(kResolutionRevolutions)) +
                                    " revolutions with dt and dt/2 differ by " + fmt(err) +
                                    " (positions, units of the length scale " + fmt(length) + " m)"
                              : std::string(" the step is unstable (dt or dt/2 diverges)")) +
          "; a step of " + fmt(suggested) + " s would resolve it");
    }
  }
  finish_result(setup, ws, s, hooks, r);  // the check's evaluations are not the run's
}

// ---- Adaptive steps: Dormand-Prince 5(4) with dense output ----
void run_adaptive(const Model& m, const RunConfig& cfg, const State* start, const RunHooks& hooks,
                  const RunSetup& setup, Workspace& ws, RunResult& r) {
  const double omega = setup.omega, period = setup.period;
  const bool revolving = setup.revolving;
  const double t_stop = revolving ? 0.0 : std::max(cfg.duration, 0.0);
  if (!revolving && !(t_stop > 0.0)) {
    r.status = RunStatus::diverged;
    r.divergence.reason = "the drive speed is zero: give a duration";
    return;
  }
  const double tolerance = cfg.tolerance > 0.0 ? cfg.tolerance : 1e-6;
  const double length = error_length_scale(m);
  const double w_ref = reference_omega(m, omega, cfg.duration);
  set_error_weights(m, tolerance, length, w_ref, ws);
  ws.set_step(0.0);  // no rotation recurrence: stage times are not on a fixed grid
  const double span = revolving ? period : t_stop;
  const double h_max = kAdaptiveMaxStepFraction * span;
  const double h_min = kAdaptiveMinStepFraction * span;
  double h = std::min(h_max, kAdaptiveInitialStepFraction * span);
  {
    const StepLimits lim = estimate_step(m, omega, 1.0, IntegratorKind::dopri5);
    if (std::isfinite(lim.dt) && lim.dt > 0.0) h = std::min(h, lim.dt);
    r.step_limited_by = lim.limited_by;
  }
  r.dt = h;

  State s = start ? *start : initial_state(m, cfg);
  if (s.contacts.size() != m.contacts.size()) s.contacts.assign(m.contacts.size(), {});
  s.v_half.resize(0);
  ws.integrator = IntegratorKind::dopri5;
  ws.fsal_valid = ws.fsal_pending = false;
  const double t_tol = kLandingTolerance * h_min;
  const double t_begin = s.t;

  Timeline line(cfg, hooks, ws.drive, s.t, revolving, 1e-9 * span);
  Recorder rec(m, cfg, 0, r);
  r.record_start_time = s.t;
  // Output grid of the orbit series: uniform in time from the window start (the spectrum
  // needs it); the contact and bearing series are taken at the accepted steps.
  const int per_rev = cfg.outputs.orbit_samples_per_revolution > 0
                          ? cfg.outputs.orbit_samples_per_revolution
                          : std::max(1, kAdaptiveOrbitSamples /
                                            std::max(1, cfg.outputs.orbit_decimation));
  const double out_dt = period / per_rev;
  double out_t0 = s.t;
  std::int64_t out_j = 1;
  State dense = s;
  StepController control;

  auto section = [&](const State& at, double ts, std::int64_t k) {
    if (line.on_section(at, ts, k, rec, ws, r)) {
      out_t0 = ts;
      out_j = 1;
    }
  };
  auto dense_at = [&](double t0, double step_h, double t) {
    dopri5_dense(ws, step_h, (t - t0) / step_h, dense.q, dense.v);
    dense.t = t;
    dense.contacts = s.contacts;
  };
  if (revolving) {
    while (line.time(line.next_k) <= s.t + t_tol) {
      section(s, s.t, line.next_k);
      ++line.next_k;
    }
  } else {
    rec.begin(s, ws);
  }

  int truncations = 0;
  std::int64_t polls = 0, rejected = 0;
  StopCheck stop{hooks};
  while (true) {
    if (revolving) {
      if (line.recording && s.t >= line.end_time() - t_tol) break;
    } else if (s.t >= t_stop - t_tol) {
      break;
    }
    // Land exactly on the end of the window (the final state is a section state).
    const double t_limit = revolving ? line.end_time() : t_stop;
    double hh = std::min(h, h_max);
    bool land = false;
    if (s.t + hh >= t_limit - t_tol) {
      hh = t_limit - s.t;
      land = true;
    }
    const double err = dopri5_trial(m, s, ws, hh);
    if (!(err <= 1.0)) {
      ++rejected;
      h = control.next(hh, err, false);
      if (h < h_min) {
        diverge_at(r, ws, s,
                   ws.fault_element >= 0 ? m.element_names[ws.fault_element] : std::string("?"),
                   "the adaptive step fell below " + fmt(h_min) + " s (" +
                       (ws.fault == StepFault::non_finite ? "non-finite state"
                                                          : "error tolerance not reachable") +
                       ")",
                   h_min);
        break;
      }
      continue;
    }
    if (const int c = dopri5_penetration_fault(m, ws); c >= 0) {
      diverge_at(r, ws, s, m.element_names[m.contacts[c].inner],
                 "penetration of contact " + m.contacts[c].name + " beyond " +
                     fmt(m.contacts[c].max_penetration) +
                     " m: the contact cannot carry the load (stiffer law or softer impact)",
                 hh);
      break;
    }
    // Contact-aware control: no step straddles a change of contact state.
    if (!m.contacts.empty() && truncations < kMaxEventTruncations) {
      double theta = 1.0;
      if (dopri5_contact_event(m, ws, hh, kEventMinTheta, &theta) >= 0) {
        ++truncations;
        h = theta * hh;  // retaken from the same start: stage 0 is still valid
        continue;
      }
    }
    truncations = 0;
    const double t0 = s.t;
    double h_next = control.next(hh, err, true);
    dopri5_accept(m, s, ws, hh);
    if (land) s.t = t_limit;
    // A contact about to close: its impact gets at least kAdaptiveStepsPerImpact steps.
    for (std::size_t c = 0; c < m.contacts.size(); ++c) {
      if (s.contacts[c].in_contact) continue;
      const double vn = approach_speed(m, m.contacts[c], s.q, s.v);
      if (vn > 0.0 && ws.stage_contact[6][c].penetration > -vn * h_next) {
        h_next = std::min(h_next, impact_duration(m.contacts[c], vn) / kAdaptiveStepsPerImpact);
      }
    }
    h = h_next;
    const double t1 = s.t;
    if (line.recording) {
      rec.adaptive_step(s, ws, hh);
      // Contact and bearing series at every accepted step end (adaptive steps are already as
      // coarse as the accuracy allows: no decimation): ws holds the evaluation of the last
      // stage, which is exactly the state at t1 with the committed histories.
      if (rec.wants_forces()) rec.sample_forces(t1, ws);
      if (revolving) {  // orbit series on the uniform grid inside (t0, t1]
        const double t_end = line.end_time();
        while (rec.wants_orbit()) {
          const double to = out_t0 + static_cast<double>(out_j) * out_dt;
          if (to > t1 + t_tol || to > t_end + t_tol) break;
          dense_at(t0, hh, std::min(to, t1));
          rec.sample_orbit(dense, ws);
          rec.extremes(dense);
          ++out_j;
        }
      } else {
        rec.sample_orbit(s, ws);
      }
    }
    // Sections inside (t0, t1] from the dense output (the step end itself when it lands).
    while (revolving) {
      const double ts = line.time(line.next_k);
      if (ts > t1 + t_tol) break;
      if (std::fabs(ts - t1) <= t_tol) {
        section(s, ts, line.next_k);
      } else {
        dense_at(t0, hh, ts);
        section(dense, ts, line.next_k);
      }
      ++line.next_k;
    }
    if (++polls % kPollSteps == 0 &&
        cancelled(stop, ws, s, 0, r, revolving ? line.progress() : s.t / t_stop)) {
      break;
    }
  }
  rec.finish(static_cast<double>(line.keep()));
  const double revolutions = revolving ? (s.t - t_begin) / period : 0.0;
  r.steps_per_revolution =
      revolutions > 0.0 ? static_cast<int>(std::lround(static_cast<double>(s.step) / revolutions))
                        : 0;
  if (rejected > 0 && static_cast<double>(rejected) >
                          kRejectedWarningFraction * static_cast<double>(std::max<std::int64_t>(1, s.step))) {
    r.warnings.push_back(std::to_string(rejected) + " rejected steps for " +
                         std::to_string(s.step) +
                         " accepted (stiff: a fixed-step method may be cheaper)");
  }
  finish_result(setup, ws, s, hooks, r);
}

// ---- Implicit steps: BDF through the registered stiff solver (core/run/integrators/implicit.h) ----
// Every section is a step end (the solver's stop time), the orbit series comes from its dense
// output on a uniform grid, contact onsets and separations are step ends (root finding; the
// solver restarts there: the force has a kink), tangential histories are committed after each
// step from the evaluation at its end, which also gives the contact and bearing series.
void run_implicit(const Model& m, const RunConfig& cfg, const State* start, const RunHooks& hooks,
                  const RunSetup& setup, Workspace& ws, RunResult& r) {
  const double period = setup.period;
  const bool revolving = setup.revolving;
  const double t_stop = revolving ? 0.0 : std::max(cfg.duration, 0.0);
  const StiffSolverFactory factory = stiff_solver_factory();
  if (factory == nullptr) {
    r.status = RunStatus::diverged;
    r.divergence.reason = "integrator bdf needs the stiff solver library (rotordem_stiff, SUNDIALS "
                          "CVODE), which this program does not link";
    return;
  }
  if (!revolving && !(t_stop > 0.0)) {
    r.status = RunStatus::diverged;
    r.divergence.reason = "the drive speed is zero: give a duration";
    return;
  }
  const double tolerance = cfg.tolerance > 0.0 ? cfg.tolerance : 1e-6;
  const double length = error_length_scale(m);
  const double w_ref = reference_omega(m, setup.omega, cfg.duration);
  const double span = revolving ? period : t_stop;
  ws.set_step(0.0);  // no rotation recurrence: step times are not on a grid
  ws.integrator = IntegratorKind::bdf;

  State s = start ? *start : initial_state(m, cfg);
  if (s.contacts.size() != m.contacts.size()) s.contacts.assign(m.contacts.size(), {});
  s.v_half.resize(0);
  FirstOrderSystem sys(m, ws);
  sys.committed = s.contacts;
  sys.typical_q = length;
  sys.typical_v = length * w_ref;
  StiffOptions opt;
  opt.rtol = 0.0;  // absolute per component: the error norm of dopri5 (units of the length scale)
  opt.atol.resize(sys.size());
  const double local = kBdfLocalFraction * tolerance;
  for (int d = 0; d < m.num_dof; ++d) {
    const double unit = d < m.num_translational_dof ? length : 1.0;
    opt.atol[d] = local * unit;
    opt.atol[m.num_dof + d] = local * unit * w_ref;
  }
  opt.h_max = kAdaptiveMaxStepFraction * span;
  std::unique_ptr<StiffSolver> solver = factory(sys, opt);
  std::vector<double> y(sys.size()), yd(sys.size());
  sys.pack(s, y.data());
  if (!solver->reset(s.t, y.data())) {
    r.status = RunStatus::diverged;
    r.divergence.reason = "the stiff solver could not start: " + solver->last_error();
    return;
  }
  r.step_limited_by = "accuracy (BDF local error control)";
  const double t_tol = kLandingTolerance * kAdaptiveMinStepFraction * span;
  const double t_begin = s.t;

  Timeline line(cfg, hooks, ws.drive, s.t, revolving, 1e-9 * span);
  Recorder rec(m, cfg, 0, r);
  r.record_start_time = s.t;
  const int per_rev = cfg.outputs.orbit_samples_per_revolution > 0
                          ? cfg.outputs.orbit_samples_per_revolution
                          : std::max(1, kAdaptiveOrbitSamples /
                                            std::max(1, cfg.outputs.orbit_decimation));
  const double out_dt = period / per_rev;
  double out_t0 = s.t;
  std::int64_t out_j = 1;
  State dense = s;
  auto section = [&](const State& at, double ts, std::int64_t k) {
    if (line.on_section(at, ts, k, rec, ws, r)) {
      out_t0 = ts;
      out_j = 1;
    }
  };
  if (revolving) {
    while (line.time(line.next_k) <= s.t + t_tol) {
      section(s, s.t, line.next_k);
      ++line.next_k;
    }
  } else {
    rec.begin(s, ws);
  }
  const bool contacts = !m.contacts.empty();
  std::int64_t polls = 0;
  StopCheck stop{hooks};
  double first_step = 0.0;
  while (true) {
    if (revolving) {
      if (line.recording && s.t >= line.end_time() - t_tol) break;
    } else if (s.t >= t_stop - t_tol) {
      break;
    }
    const double t_target = revolving ? line.time(line.next_k) : t_stop;
    const double t0 = s.t;
    double t1 = t0;
    const StiffStepStatus st = solver->step(t_target, &t1, y.data());
    if (st == StiffStepStatus::failure) {
      sys.unpack(y.data(), t0, s);
      // The solver gave up (repeated error-test or Newton failures at its smallest step): a
      // limit of the method, unless the state itself is no longer finite.
      const bool finite = std::isfinite(s.q.sum() + s.v.sum());
      diverge_at(r, ws, s, std::string(),
                 (finite ? "the implicit solver reached its limit (the motion was still finite): "
                         : "non-finite state in the implicit solver: ") +
                     solver->last_error(),
                 0.0);
      if (finite) r.status = RunStatus::step_limit;
      break;
    }
    if (first_step == 0.0) first_step = t1 - t0;
    sys.unpack(y.data(), t1, s);
    ++s.step;
    if (!std::isfinite(s.q.sum() + s.v.sum())) {
      diverge_at(r, ws, s, std::string(), "non-finite state (numerical instability)", 0.0);
      break;
    }
    // The evaluation at the step end: committed tangential histories, the rub statistics and
    // the contact and bearing series.
    if (contacts || (line.recording && rec.wants_forces())) {
      ws.fault = StepFault::none;
      evaluate_forces(m, s.t, s.q, s.v, s.contacts, t1 - t0, ws, ws.force);
      if (ws.fault == StepFault::penetration) {
        const ContactPair& c = m.contacts[ws.fault_contact];
        diverge_at(r, ws, s, m.element_names[c.inner],
                   "penetration of contact " + c.name + " beyond " + fmt(c.max_penetration) +
                       " m: the contact cannot carry the load (stiffer law or softer impact)",
                   0.0);
        break;
      }
      s.contacts = ws.trial_contacts;
      sys.committed = s.contacts;
    }
    if (line.recording) {
      rec.implicit_step(s, ws, t1 - t0);
      if (rec.wants_forces()) rec.sample_forces(t1, ws);
      if (revolving) {
        const double t_end = line.end_time();
        while (rec.wants_orbit()) {
          const double to = out_t0 + static_cast<double>(out_j) * out_dt;
          if (to > t1 + t_tol || to > t_end + t_tol) break;
          if (std::fabs(to - t1) <= t_tol || !solver->dense(to, yd.data())) {
            dense.q = s.q;
            dense.v = s.v;
            dense.t = t1;
          } else {
            sys.unpack(yd.data(), to, dense);
          }
          rec.sample_orbit(dense, ws);
          rec.extremes(dense);
          ++out_j;
        }
      } else {
        rec.sample_orbit(s, ws);
      }
    }
    while (revolving) {  // sections are step ends (the stop time)
      const double ts = line.time(line.next_k);
      if (ts > t1 + t_tol) break;
      if (std::fabs(ts - t1) <= t_tol) {
        s.t = ts;
        section(s, ts, line.next_k);
      } else if (solver->dense(ts, yd.data())) {  // not expected: only if the stop was skipped
        sys.unpack(yd.data(), ts, dense);
        dense.contacts = s.contacts;
        section(dense, ts, line.next_k);
      }
      ++line.next_k;
    }
    if (st == StiffStepStatus::root) {  // a contact closes or opens: restart on the new branch
      sys.pack(s, y.data());
      if (!solver->reset(s.t, y.data())) {
        diverge_at(r, ws, s, std::string(), "the stiff solver could not restart: " +
                                                solver->last_error(), 0.0);
        r.status = RunStatus::step_limit;
        break;
      }
    }
    if (++polls % kPollSteps == 0 &&
        cancelled(stop, ws, s, 0, r, revolving ? line.progress() : s.t / t_stop)) {
      break;
    }
  }
  rec.finish(static_cast<double>(line.keep()));
  const double revolutions = revolving ? (s.t - t_begin) / period : 0.0;
  r.dt = first_step;
  r.steps_per_revolution =
      revolutions > 0.0 ? static_cast<int>(std::lround(static_cast<double>(s.step) / revolutions))
                        : 0;
  finish_result(setup, ws, s, hooks, r);
}

}  // namespace

State initial_state(const Model& m, const RunConfig& cfg) {
  State s;
  s.q = m.q0;
  s.v = m.v0;
  const double rpm = cfg.speed_rpm.value_or(m.drive.speed_rpm);
  const double w0 = rpm_to_rad_s(m.drive.run_up_duration > 0.0 ? m.drive.run_up_from_rpm : rpm);
  for (int d : m.spin_rate_from_drive) s.v[d] = w0;
  s.contacts.assign(m.contacts.size(), {});
  return s;
}

RevolutionAdvancer::RevolutionAdvancer(const Model& m, IntegratorKind kind,
                                       int steps_per_revolution, double omega, double tolerance)
    : m_(m), ws_(m), kind_(kind), steps_(std::max(1, steps_per_revolution)) {
  ws_.drive.omega_run = omega;
  ws_.drive.omega_start = omega;
  period_ = kTwoPi / omega;
  dt_ = period_ / steps_;
  h_ = kAdaptiveInitialStepFraction * period_;
  if (kind_ == IntegratorKind::dopri5) {
    set_error_weights(m, tolerance > 0.0 ? tolerance : 1e-6, error_length_scale(m), omega, ws_);
    ws_.set_step(0.0);
  }
  if (kind_ == IntegratorKind::bdf && stiff_solver_factory() != nullptr) {
    ws_.set_step(0.0);
    const double tol = tolerance > 0.0 ? tolerance : 1e-6;
    const double length = error_length_scale(m);
    sys_ = std::make_unique<FirstOrderSystem>(m, ws_);
    sys_->typical_q = length;
    sys_->typical_v = length * omega;
    StiffOptions opt;
    opt.atol.resize(sys_->size());
    for (int d = 0; d < m.num_dof; ++d) {
      const double unit = d < m.num_translational_dof ? length : 1.0;
      opt.atol[d] = tol * unit;
      opt.atol[m.num_dof + d] = tol * unit * omega;
    }
    opt.h_max = kAdaptiveMaxStepFraction * period_;
    solver_ = stiff_solver_factory()(*sys_, opt);
    y_.resize(sys_->size());
  }
}

RevolutionAdvancer::~RevolutionAdvancer() = default;

void RevolutionAdvancer::prepare(State& s) {
  if (kind_ != IntegratorKind::dopri5 && kind_ != IntegratorKind::bdf) {
    start_integration(m_, kind_, dt_, s, ws_, false);
  } else {
    s.v_half.resize(0);
  }
}

bool RevolutionAdvancer::advance(State& s, bool replay) {
  const double t0 = s.t;
  const std::int64_t k0 = s.step;
  if (kind_ == IntegratorKind::bdf) {
    if (!solver_) return false;
    sys_->committed = s.contacts;
    sys_->pack(s, y_.data());
    if (!solver_->reset(t0, y_.data())) return false;
    const double t_end = t0 + period_;
    double t = t0;
    while (t < t_end) {
      const StiffStepStatus st = solver_->step(t_end, &t, y_.data());
      if (st == StiffStepStatus::failure) return false;
      if (st == StiffStepStatus::root && !solver_->reset(t, y_.data())) return false;
      if (t >= t_end - kLandingTolerance * kAdaptiveMinStepFraction * period_) break;
    }
    sys_->unpack(y_.data(), t_end, s);
    return std::isfinite(s.q.sum() + s.v.sum());
  }
  if (kind_ != IntegratorKind::dopri5) {
    for (int i = 0; i < steps_; ++i) {
      if (!step(m_, s, ws_)) return false;
      ws_.refine = RefineReason::none;
      s.t = t0 + static_cast<double>(s.step - k0) * dt_;
    }
    return true;
  }
  ws_.fsal_valid = ws_.fsal_pending = false;  // the state may have been changed outside
  if (replay) {
    for (double h : replay_) {
      if (!std::isfinite(dopri5_trial(m_, s, ws_, h))) return false;
      dopri5_accept(m_, s, ws_, h);
    }
    s.t = t0 + period_;
    return true;
  }
  replay_.clear();
  const double t_end = t0 + period_;
  const double h_min = kAdaptiveMinStepFraction * period_;
  StepController control;
  int truncations = 0;
  while (s.t < t_end - kLandingTolerance * h_min) {
    double hh = std::min(h_, kAdaptiveMaxStepFraction * period_);
    const bool land = s.t + hh >= t_end - kLandingTolerance * h_min;
    if (land) hh = t_end - s.t;
    const double err = dopri5_trial(m_, s, ws_, hh);
    if (!(err <= 1.0)) {
      h_ = control.next(hh, err, false);
      if (h_ < h_min) return false;
      continue;
    }
    double theta = 1.0;
    if (!m_.contacts.empty() && truncations < kMaxEventTruncations &&
        dopri5_contact_event(m_, ws_, hh, kEventMinTheta, &theta) >= 0) {
      ++truncations;
      h_ = theta * hh;
      continue;
    }
    truncations = 0;
    const double next = control.next(hh, err, true);
    dopri5_accept(m_, s, ws_, hh);
    replay_.push_back(hh);
    if (land) {
      s.t = t_end;
    } else {
      h_ = next;
    }
  }
  return true;
}

RunResult simulate(const Model& m, const RunConfig& cfg, const State* start, const RunHooks& hooks) {
  RunSetup setup;
  setup.wall_start = std::chrono::steady_clock::now();
  RunResult r;
  setup.rpm = cfg.speed_rpm.value_or(m.drive.speed_rpm);
  r.speed_rpm = setup.rpm;
  setup.omega = rpm_to_rad_s(setup.rpm);
  setup.revolving = setup.omega > 0.0;
  setup.period = setup.revolving ? kTwoPi / setup.omega : 0.0;

  Workspace ws(m);
  ws.drive.omega_run = setup.omega;
  ws.drive.omega_start = rpm_to_rad_s(m.drive.run_up_from_rpm);
  ws.drive.ramp_time = m.drive.run_up_duration;

  IntegratorKind kind = cfg.integrator;
  if (cfg.integrator == IntegratorKind::automatic) {
    const IntegratorChoice choice = choose_integrator(m, cfg, setup.omega);
    kind = choice.kind;
    r.integrator_reason = choice.reason;
  } else {
    r.integrator_reason = "requested";
  }
  r.integrator = integrator_name(kind);
  if (kind == IntegratorKind::dopri5) {
    run_adaptive(m, cfg, start, hooks, setup, ws, r);
  } else if (kind == IntegratorKind::bdf) {
    run_implicit(m, cfg, start, hooks, setup, ws, r);
  } else {
    run_fixed(m, cfg, start, hooks, kind, setup, ws, r);
  }
  // automatic never ends on a step limit of its explicit method while an implicit one exists:
  // the run is repeated with BDF, and says so.
  if (cfg.integrator == IntegratorKind::automatic && r.status == RunStatus::step_limit &&
      kind != IntegratorKind::bdf && stiff_solver_factory() != nullptr) {
    const std::string first = r.integrator + ": " + r.divergence.reason;
    RunResult again;
    again.speed_rpm = r.speed_rpm;
    again.integrator = integrator_name(IntegratorKind::bdf);
    again.integrator_reason = r.integrator_reason + "; switched to bdf after " + first;
    Workspace ws2(m);
    ws2.drive = ws.drive;
    run_implicit(m, cfg, start, hooks, setup, ws2, again);
    again.force_evaluations += r.force_evaluations;
    return again;
  }
  return r;
}

}  // namespace rotordem::core
