#include "core/study/sweep.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>
#include <thread>

#include "core/analysis/poincare.h"
#include "core/run/integrators/dopri5.h"
#include "core/run/integrators/integrator.h"
#include "core/run/integrators/select.h"
#include "core/run/integrators/traits.h"
#include "core/run/recorder.h"
#include "core/run/run_loop.h"
#include "core/run/series.h"
#include "core/run/simulate.h"
#include "core/run/stability.h"
#include "core/run/variational.h"
#include "core/model/workspace.h"

namespace rotordem::core {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Transient monitor: the window of Poincare points handed to analysis::converged() ...
constexpr int kConvergenceWindow = 128;
// ... looked at every this many revolutions (converged() clusters the window: O(window^2)).
constexpr int kConvergenceStride = 16;
// A window without period whose best Period-n mismatch is within this factor of the tolerance
// is nearly periodic: a slowly converging orbit next to a flip (multiplier ~ -1), not a torus
// or chaos. The monitor keeps it running instead of calling it stationary.
constexpr double kNearlyPeriodicFactor = 1e3;
// Orbit samples per revolution for the spectrum (docs/physics.md §5.2(c): >= 8).
constexpr int kSpectrumSamplesPerRevolution = 16;
// Benettin settings per speed, in revolutions: shorter than docs/physics.md's 100 + 1000 because it
// runs only when the Poincare test alone cannot decide (see classify_speed); the block spread
// tells whether the estimate is resolved.
constexpr int kLyapunovTransient = 50;
constexpr int kLyapunovIntervals = 300;
constexpr int kLyapunovBlocks = 10;
// From the recorded window (lyapunov_exponent): at least this many averaged intervals, else the
// exponent is computed from the final state with kLyapunovIntervals.
constexpr int kLyapunovMinWindowIntervals = 100;
// A converged period-1 or period-2 classified with at least this confidence needs no Lyapunov
// exponent (the two extra trajectories would not change the regime).
constexpr double kConfidentWithoutLyapunov = 0.9;
// Separation of the perturbed trajectory, in units of the length scale (docs/physics.md §5.2(a)).
constexpr double kLyapunovSeparation = 1e-9;
// bdf without a tangent-capable solver (no replay of a step sequence): the tolerance of both
// trajectories, 1e-3 of the separation.
constexpr double kBdfLyapunovTolerance = 1e-12;
// bdf's variational exponent (variational_lyapunov): the state at the run's local tolerance
// (core/run/implicit_step.cc's 1e-3 of the request), the unit tangent at this absolute one.
constexpr double kBdfLyapunovStateFraction = 1e-3;
constexpr double kBdfLyapunovTangentTolerance = 1e-8;
// BDF steps per revolution in the cost estimate (the light/heavy journal rotors at 1e-6: 150-400).
constexpr double kBdfEstimatedStepsPerRevolution = 400.0;
// Cost model of estimate_cost: seconds per force evaluation and term (an element, a support,
// a link, a contact, a bearing, an unbalance, a shaft node: every loop of the evaluation),
// measured on the 2-core CI machine class (tests/bench/SCALE.md: 23-27 ns per element and
// leapfrog step, the other terms alike).
constexpr double kSecondsPerTermEvaluation = 2.0e-8;
// An unbalance (a sin/cos pair and two adds) costs a fraction of that: 1001 unbalances on the
// Adiletta rig ran 18x the rig with one (tests/api/cost_estimate_test.cc).
constexpr double kUnbalanceTermWeight = 0.2;
// Steps of the dt vs dt/2 checks of a fixed-step run, in revolutions of its step, each 3x its
// span: automatic's pilot and two early checks (one revolution each) and the last check on the
// attractor (4 revolutions), or the final 4-revolution check of a given step.
constexpr double kCheckRevolutions = 21.0;
// A run's step budget (RunHooks::max_steps): this many times its estimated steps, at least
// kStepBudgetFloor. Refinements of a legitimate run stay well inside (the pilot's accuracy
// refinement of the Adiletta rig is 2-4x the stability estimate); a run that needs 20x more
// steps than estimated ends diverged with the budget as the reason instead of running on.
constexpr double kStepBudgetFactor = 20.0;
constexpr double kStepBudgetFloor = 2.0e6;

// The map error of an adaptive run (dopri5, bdf; map_error): one revolution at the run's
// tolerance against one at kMapErrorTightening times tighter, from kMapErrorRevolutions
// consecutive states of the attractor. Their step sequences change from revolution to
// revolution, so the sections scatter by this error instead of repeating to round-off.
constexpr int kMapErrorRevolutions = 4;
constexpr double kMapErrorTightening = 100.0;
// The period test's tolerance is at least this many map errors: a section point carries the
// error of every revolution before it, contracted by the orbit's multiplier mu (e / (1 - |mu|)),
// and a mismatch is the difference of two of them. On the rub Jeffcott with tangential springs
// (tests/stiff/adaptive_period_test.cc, dopri5 at 1e-6) the periodic orbits' mismatches are 6-28
// map errors (1.20 omega_n: P1, 5.0e-4 = 7 map errors, tolerance 2.2e-3); the quasi-periodic and
// chaotic ones' 0.04-1.2, at least 10x their tolerance.
constexpr double kMapErrorsPerTolerance = 30.0;

// The estimate of one speed (estimate_cost sums them; run_speed's step budget).
struct SpeedCost {
  double revolutions = 0.0;
  double steps = 0.0;  // the run's and its checks'
  double force_evaluations = 0.0;
  double output_points = 0.0;
};
SpeedCost speed_cost(const JobDesc& job, const Model& model, double rpm);

int observed_element(const JobDesc& job, const Model& m) {
  if (!job.analysis.element.empty()) return m.element_index(job.analysis.element);
  if (!m.bearings.empty()) return m.bearings.front().journal;
  if (!m.unbalances.empty()) return m.unbalances.front().element;
  for (int e = 0; e < m.num_elements; ++e) {
    if (m.dof[e] >= 0) return e;
  }
  return -1;
}

// Clearance of the observed element's bearing, else the smallest gap of its contacts.
double length_scale_of(const Model& m, int e) {
  for (const Bearing& b : m.bearings) {
    if (b.journal == e || b.housing == e) return b.clearance;
  }
  double gap = 0.0;
  for (const ContactPair& c : m.contacts) {
    if ((c.inner == e || c.outer == e) && c.gap > 0.0) gap = gap > 0.0 ? std::min(gap, c.gap) : c.gap;
  }
  return gap;
}

// Poincare points of one series, nondimensional: (x/L, y/L, vx/(L w), vy/(L w)) around the
// mean position (the absolute offset carries no information about the motion).
Eigen::MatrixXd section_points(const PoincareSeries& p, double length, double omega) {
  const Eigen::Index n = static_cast<Eigen::Index>(p.x.size());
  Eigen::MatrixXd pts(n, 4);
  const double vscale = length * std::max(omega, 1e-12);
  for (Eigen::Index k = 0; k < n; ++k) {
    pts(k, 0) = p.x[k] / length;
    pts(k, 1) = p.y[k] / length;
    pts(k, 2) = p.vx[k] / vscale;
    pts(k, 3) = p.vy[k] / vscale;
  }
  return pts;
}

}  // namespace

// See sweep.h (the constants: kMapErrorRevolutions, kMapErrorTightening).
MapError map_error(const Model& m, IntegratorKind kind, int steps_per_revolution, const State& at,
                   int obs, double omega, double length, double tolerance) {
  MapError out;
  if ((kind != IntegratorKind::dopri5 && kind != IntegratorKind::bdf) || obs < 0 ||
      !(omega > 0.0) || at.q.size() == 0) {
    return out;
  }
  const double tol = tolerance > 0.0 ? tolerance : detail::kDefaultTolerance;
  RevolutionAdvancer at_run(m, kind, steps_per_revolution, omega, tol);
  RevolutionAdvancer tight(m, kind, steps_per_revolution, omega, tol / kMapErrorTightening);
  const double scale = error_length_scale(m), vscale = length * omega;
  const int d = m.dof[obs];
  State x = at;
  tight.prepare(x);
  double poincare = 0.0, position = 0.0;
  for (int r = 0; r < kMapErrorRevolutions; ++r) {
    State a = x;
    at_run.prepare(a);
    if (!at_run.advance(a) || !tight.advance(x)) return out;
    for (int k = 0; k < m.num_translational_dof; ++k) {
      position = std::max(position, std::fabs(a.q[k] - x.q[k]) / scale);
    }
    if (d >= 0) {
      for (int k = 0; k < 2; ++k) {
        poincare = std::max({poincare, std::fabs(a.q[d + k] - x.q[d + k]) / length,
                             std::fabs(a.v[d + k] - x.v[d + k]) / vscale});
      }
    }
  }
  out.poincare = poincare;
  out.position = position;
  return out;
}

namespace {

// The same from a completed run's final state.
MapError map_error(const Model& m, const RunResult& run, int obs, double omega, double length,
                   double tolerance) {
  if (run.status != RunStatus::completed) return MapError{};
  return map_error(m, run.integrator, run.steps_per_revolution, run.final_state, obs, omega,
                   length, tolerance);
}

SpeedResult run_speed(const JobDesc& job, const Model& m, double rpm, const State* start,
                      const std::atomic<bool>* cancel) {
  SpeedResult out;
  out.speed_rpm = rpm;
  const int obs = observed_element(job, m);
  out.observed_element = obs >= 0 ? m.element_names[obs] : std::string();
  double length = obs >= 0 ? length_scale_of(m, obs) : 0.0;
  const double omega = rpm_to_rad_s(rpm);

  RunConfig cfg = speed_run_config(job, rpm);
  const bool user_orbit = std::find(cfg.outputs.orbit_elements.begin(),
                                    cfg.outputs.orbit_elements.end(),
                                    out.observed_element) != cfg.outputs.orbit_elements.end();
  const bool want_spectrum = job.analysis.classify && job.analysis.spectrum && obs >= 0;
  if (want_spectrum && cfg.outputs.orbit_elements.empty()) {
    // Internal only: the spectrum needs the orbit; it is dropped from the result below.
    cfg.outputs.orbit_elements = {out.observed_element};
    cfg.outputs.orbit_samples_per_revolution = kSpectrumSamplesPerRevolution;
  }
  const bool observed_in_poincare =
      std::find(cfg.outputs.poincare_elements.begin(), cfg.outputs.poincare_elements.end(),
                out.observed_element) != cfg.outputs.poincare_elements.end();
  // The observed element's section is always kept: it is the bifurcation-diagram data.
  if (obs >= 0 && !observed_in_poincare) cfg.outputs.poincare_elements.push_back(out.observed_element);

  RunHooks hooks;
  hooks.cancel = cancel;
  if (omega > 0.0) {
    hooks.max_steps =
        std::max(kStepBudgetFloor, kStepBudgetFactor * speed_cost(job, m, rpm).steps);
  }
  std::deque<Eigen::Vector4d> window;
  int checks = 0;
  if (job.run.transient == TransientMode::converged && obs >= 0 && omega > 0.0) {
    hooks.max_discard_revolutions = job.run.max_transient_revolutions;
    const double scale = length > 0.0 ? length : m.radius[obs] * 1e-3;
    const int d = m.dof[obs];
    analysis::PeriodOptions po;
    po.max_period = job.analysis.max_period;
    po.tolerance = job.run.convergence_tolerance;
    // dopri5 and bdf: the sections scatter by the map error (see the period test below), so
    // the monitor's tolerance follows it too, measured once, from the state at its first look
    // (with the fixed tolerance a stable orbit never converged: it ran to the cap).
    const IntegratorKind kind = cfg.integrator == IntegratorKind::automatic
                                    ? choose_integrator(m, cfg, omega).kind
                                    : cfg.integrator;
    const bool adaptive = kind == IntegratorKind::dopri5 || kind == IntegratorKind::bdf;
    const double nearly_periodic = kNearlyPeriodicFactor * po.tolerance;
    hooks.transient_done = [&, d, scale, po, kind, adaptive, nearly_periodic](
                               int, const State& s) mutable {
      if (d < 0) return true;
      window.push_back({s.q[d] / scale, s.q[d + 1] / scale, s.v[d] / (scale * omega),
                        s.v[d + 1] / (scale * omega)});
      if (static_cast<int>(window.size()) > kConvergenceWindow) window.pop_front();
      if (static_cast<int>(window.size()) < kConvergenceWindow) return false;
      if (++checks % kConvergenceStride != 0 && checks != 1) return false;
      if (adaptive && checks == 1) {
        const MapError me = map_error(m, kind, cfg.steps_per_revolution, s, obs, omega, scale,
                                      cfg.tolerance);
        if (std::isfinite(me.poincare)) {
          po.tolerance = std::max(po.tolerance, kMapErrorsPerTolerance * me.poincare);
        }
      }
      Eigen::MatrixXd pts(kConvergenceWindow, 4);
      for (int k = 0; k < kConvergenceWindow; ++k) pts.row(k) = window[k].transpose();
      const analysis::ConvergenceCheck c = analysis::converged(pts, po);
      // Nearly periodic: within kNearlyPeriodicFactor of the job's tolerance (not of a widened
      // one: a torus's or chaos's mismatch, 0.04-1.2, is not a slow convergence).
      if (c.verdict == analysis::ConvergenceVerdict::stationary &&
          c.mismatch < nearly_periodic) {
        return false;  // nearly periodic: still converging
      }
      if (c.converged) out.transient_converged = true;
      return c.converged;
    };
  }
  // The Lyapunov exponent uses the window's section states as its reference trajectory.
  cfg.outputs.section_states = job.analysis.classify && job.analysis.lyapunov && obs >= 0;
  out.run = simulate(m, cfg, start, hooks);
  out.transient_revolutions = omega > 0.0 ? out.run.record_start_time * omega / kTwoPi : 0.0;
  if (start) out.transient_revolutions -= start->t * omega / kTwoPi;
  if (job.run.transient == TransientMode::fixed) out.transient_converged = true;
  if (!(length > 0.0) && obs >= 0) {
    for (const ElementExtremes& x : out.run.extremes) {
      if (x.element == out.observed_element) length = std::max(x.max_x - x.min_x, x.max_y - x.min_y);
    }
    if (!(length > 0.0)) length = m.radius[obs] * 1e-3;
  }
  out.length_scale = length;

  if (job.analysis.classify && obs >= 0) {
    analysis::ClassifyInputs in;
    in.diverged = out.run.status == RunStatus::diverged;
    in.divergence_reason = out.run.divergence.reason;
    const PoincareSeries* ps = nullptr;
    for (const PoincareSeries& p : out.run.poincare) {
      if (p.element == out.observed_element) ps = &p;
    }
    Eigen::MatrixXd pts = ps ? section_points(*ps, length, omega) : Eigen::MatrixXd(0, 4);
    std::vector<double> signal;
    double sample_interval = 0.0;
    for (const OrbitSeries& o : out.run.orbits) {
      if (o.element != out.observed_element || o.t.size() < 2) continue;
      signal.reserve(o.x.size());
      for (double x : o.x) signal.push_back(x / length);
      sample_interval = o.t[1] - o.t[0];
    }
    if (want_spectrum && !signal.empty()) {
      in.orbit.values = signal;
      in.orbit.sample_interval = sample_interval;
      in.orbit.running_frequency = omega / kTwoPi;
    }
    analysis::ClassifyOptions opt;
    opt.period.max_period = job.analysis.max_period;
    opt.period.tolerance = job.run.convergence_tolerance;
    // dopri5 and bdf: the sections scatter by the map error (new step sequence every
    // revolution), so the tolerance follows it; the error is also the run's resolution_error.
    const MapError me = map_error(m, out.run, obs, omega, length, cfg.tolerance);
    if (std::isfinite(me.poincare)) {
      opt.period.tolerance = std::max(opt.period.tolerance, kMapErrorsPerTolerance * me.poincare);
      out.run.resolution_error = me.position;
    }
    opt.zero_one = job.analysis.zero_one_test;
    switch (job.analysis.plane) {
      case PoincarePlane::x_y:  // the classifier's default plane
        break;
      case PoincarePlane::x_vx:
        opt.period.plane_u = 0;
        opt.period.plane_v = 2;
        break;
      case PoincarePlane::y_vy:
        opt.period.plane_u = 1;
        opt.period.plane_v = 3;
        break;
    }
    out.classification = analysis::classify(pts, in, opt);
    // The LLE costs two extra trajectories: computed only when the Poincare test does not
    // settle the regime on its own (not a clean, converged period-1 or period-2).
    const bool clean_low_period = out.classification.regime == "period-1" ||
                                  out.classification.regime == "period-2";
    const bool needs_lle = !(clean_low_period && out.classification.confidence >= kConfidentWithoutLyapunov &&
                             !out.classification.evidence.transient);
    if (job.analysis.lyapunov && needs_lle && out.run.status == RunStatus::completed &&
        omega > 0.0 && !(cancel && cancel->load())) {
      in.lyapunov = lyapunov_exponent(m, out.run, omega, length, cfg.tolerance);
      out.classification = analysis::classify(pts, in, opt);
    }
  }
  out.run.section_states.clear();
  out.run.section_states.shrink_to_fit();
  if (want_spectrum && !user_orbit) {
    std::erase_if(out.run.orbits, [&](const OrbitSeries& o) {
      return std::find(job.numerics.outputs.orbit_elements.begin(),
                       job.numerics.outputs.orbit_elements.end(),
                       o.element) == job.numerics.outputs.orbit_elements.end();
    });
  }
  return out;
}

}  // namespace

namespace {

// bdf: the largest exponent from the variational equations (core/run/variational.h), from the
// run's final state, with the two-trajectory method's transient, intervals, blocks and stop.
// Empty when the registered stiff solver integrates no tangent.
std::optional<analysis::LyapunovResult> variational_lyapunov(const Model& m, const RunResult& run,
                                                             double omega, double length,
                                                             double tolerance) {
  const double tol = tolerance > 0.0 ? tolerance : detail::kDefaultTolerance;
  VariationalAdvancer tangent(m, omega, length, kBdfLyapunovStateFraction * tol,
                              kBdfLyapunovTangentTolerance);
  if (!tangent.available()) return std::nullopt;
  State s = run.final_state;
  Eigen::VectorXd w = tangent.initial_tangent();
  analysis::LyapunovOptions opt;
  opt.num_transient = kLyapunovTransient;
  opt.num_intervals = kLyapunovIntervals;
  opt.num_blocks = kLyapunovBlocks;
  opt.stop_below = analysis::kPeriodicLle;  // as the two-trajectory method (below)
  analysis::LyapunovResult res =
      analysis::largest_lyapunov_tangent([&] { return tangent.advance(s, w); }, opt);
  if (res.status == analysis::Status::non_finite && !tangent.error().empty()) {
    res.reason += ": " + tangent.error();
  }
  return res;
}

// Which runs get the variational exponent: bdf (its step sequence cannot be replayed), and
// dopri5 unless a contact with a tangential spring touched in the recorded window (its history
// is not part of the tangent; a bearing's metal contact that never closes does not count).
// dopri5's replayed steps give the exponent of its discrete map, and on a stiff scene its step
// sits at the stability bound of the fast modes, where the map's multiplier along them is ~1
// instead of the flow's exp(lambda T) ~ 0: the heavy-journal rotor at 100 Hz (period-1,
// ln max|mu| = -0.154 per revolution by central differences of bdf's map at 1e-12) gave +0.037
// with replayed dopri5 steps, -0.155 from the variational equations. A state on dopri5's
// attractor is a state on the flow's (within its tolerance), and the exponent is the flow's.
bool uses_variational_lyapunov(const Model& m, const RunResult& run) {
  // A shaft-reduced model has a non-diagonal mass (FirstOrderSystem assumes a diagonal one).
  if (m.drive.run_up_duration > 0.0 || !m.reduced_blocks.empty()) return false;
  auto touched = [&](const ContactPair& c) {
    if (!c.tangential_spring) return false;
    for (const RubStats& r : run.rub) {
      if (r.name == c.name) return r.impacts > 0 || r.contact_time_fraction > 0.0;
    }
    return true;  // no statistics: assume it did
  };
  switch (run.integrator) {
    case IntegratorKind::bdf:
      return true;
    case IntegratorKind::dopri5:
      return std::none_of(m.contacts.begin(), m.contacts.end(), touched);
    case IntegratorKind::automatic:
    case IntegratorKind::central_difference:
    case IntegratorKind::leapfrog:
    case IntegratorKind::rk4:
      return false;
  }
  return false;
}

}  // namespace

// Largest Lyapunov exponent per revolution. bdf, and dopri5 without tangential springs: from
// the variational equations solved by the stiff solver with the state (variational_lyapunov;
// the two trajectories below only when no solver with a tangent is registered). A fixed-step
// RK4 run at constant speed that kept its window's section states
// (OutputRequest::section_states) is itself the reference: only the perturbed trajectory is
// integrated, from the window's first section, one revolution per interval against the stored
// sections (the same discrete map: the same step on the same grid). Otherwise both
// trajectories are integrated from the run's final state, the perturbed one replaying the
// reference's adaptive steps.
analysis::LyapunovResult lyapunov_exponent(const Model& m, const RunResult& run, double omega,
                                           double length, double tolerance) {
  const IntegratorKind kind = run.integrator;
  if (uses_variational_lyapunov(m, run)) {
    if (auto v = variational_lyapunov(m, run, omega, length, tolerance)) return *std::move(v);
  }
  const std::vector<State>& window = run.section_states;
  const bool from_window = kind == IntegratorKind::rk4 && !(m.drive.run_up_duration > 0.0) &&
                           static_cast<int>(window.size()) >
                               kLyapunovTransient + kLyapunovMinWindowIntervals;
  // bdf: both trajectories at a tolerance far below the separation (its step sequence cannot be
  // replayed; at the run's tolerance the integration error would swamp a 1e-9 separation).
  RevolutionAdvancer stepper(m, kind, run.steps_per_revolution, omega,
                             kind == IntegratorKind::bdf ? kBdfLyapunovTolerance : tolerance);
  State reference = from_window ? window.front() : run.final_state;
  stepper.prepare(reference);
  State perturbed = reference;
  const double vscale = length * omega;
  // Perturb every translational coordinate equally (nondimensional).
  for (int d = 0; d < m.num_translational_dof; ++d) {
    perturbed.q[d] += kLyapunovSeparation * length;
  }
  std::size_t next_section = 1;  // from_window: the reference's next state
  bool failed = false;
  bool reference_turn = true;  // largest_lyapunov advances the reference, then the perturbed
  auto advance = [&](State& s) {
    if (reference_turn && from_window) {
      if (next_section < window.size()) {
        s = window[next_section++];
      } else {
        failed = true;
      }
    } else if (!stepper.advance(s, !reference_turn)) {
      failed = true;
    }
    reference_turn = !reference_turn;
  };
  auto distance = [&](const State& a, const State& b) {
    if (failed) return std::numeric_limits<double>::quiet_NaN();
    double sum = 0.0;
    for (int d = 0; d < m.num_translational_dof; ++d) {
      const double dq = (a.q[d] - b.q[d]) / length, dv = (a.v[d] - b.v[d]) / vscale;
      sum += dq * dq + dv * dv;
    }
    return std::sqrt(sum);
  };
  auto rescale = [](State& p, const State& r, double factor) {
    p.q = r.q + factor * (p.q - r.q);
    p.v = r.v + factor * (p.v - r.v);
    if (p.v_half.size() == r.v_half.size() && r.v_half.size() > 0) {
      p.v_half = r.v_half + factor * (p.v_half - r.v_half);
    }
  };
  analysis::LyapunovOptions opt;
  opt.initial_separation = kLyapunovSeparation;
  opt.num_transient = kLyapunovTransient;
  opt.num_intervals = from_window ? static_cast<int>(window.size()) - 1 - kLyapunovTransient
                                  : kLyapunovIntervals;
  opt.num_blocks = kLyapunovBlocks;
  // Stop once the exponent is settled below the classifier's periodic threshold (a contracting
  // periodic attractor). Not above the chaos threshold: on a torus next to a resonance the block
  // means wander (5930 rpm on the rig: 0.033 +- 0.006 /rev after 120 intervals, 0.0013 after 300).
  opt.stop_below = analysis::kPeriodicLle;
  return analysis::largest_lyapunov(reference, perturbed, advance, distance, rescale, opt);
}

RunConfig speed_run_config(const JobDesc& job, double speed_rpm) {
  RunConfig cfg = job.numerics;
  cfg.speed_rpm = speed_rpm;
  cfg.revolutions = job.run.revolutions;
  cfg.discard_revolutions = job.run.discard_revolutions;
  return cfg;
}

SweepResult run_sweep(const JobDesc& job, std::shared_ptr<const Model> model, int threads,
                      const SweepHooks& hooks) {
  const auto wall_start = std::chrono::steady_clock::now();
  SweepResult result;
  const std::vector<double>& speeds = job.sweep.speeds_rpm;
  const int total = static_cast<int>(speeds.size());
  result.speeds.resize(speeds.size());
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const bool continuation = job.sweep.start == SweepStart::continuation;
  if (continuation) {
    threads = 1;
    result.warnings.push_back(
        "continuation sweep: each speed starts from the previous final state; this follows one "
        "attractor and can hide coexisting ones (compare an up and a down sweep)");
  }
  threads = std::max(1, std::min(threads, total));
  result.threads = threads;
  std::mutex progress_mutex;
  int done = 0;
  auto report = [&](int k) {
    if (hooks.speed_done) hooks.speed_done(k, result.speeds[k]);
    if (!hooks.progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    hooks.progress(++done, total, speeds[k]);
  };
  auto cancelled = [&] { return hooks.cancel && hooks.cancel->load(); };

  if (continuation) {
    const State* start = nullptr;
    State carry;
    for (int k = 0; k < total && !cancelled(); ++k) {
      result.speeds[k] = run_speed(job, *model, speeds[k], start, hooks.cancel);
      const RunResult& r = result.speeds[k].run;
      if (r.status == RunStatus::completed) {
        carry = r.final_state;
        // Restart the clock at the section phase so the unbalance angle stays continuous.
        const double omega_next = k + 1 < total ? rpm_to_rad_s(speeds[k + 1]) : 1.0;
        const double phase0 = job.numerics.section_phase -
                              kTwoPi * std::floor(job.numerics.section_phase / kTwoPi);
        carry.t = omega_next > 0.0 ? phase0 / omega_next : 0.0;
        carry.step = 0;
        start = &carry;
      } else {
        start = nullptr;
        result.warnings.push_back("speed " + std::to_string(speeds[k]) +
                                  " rpm did not complete: the next speed starts cold");
      }
      report(k);
    }
  } else {
    std::atomic<int> next{0};
    auto worker = [&] {
      for (int k = next++; k < total; k = next++) {
        if (cancelled()) break;
        result.speeds[k] = run_speed(job, *model, speeds[k], nullptr, hooks.cancel);
        report(k);
      }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
  }
  result.cancelled = cancelled();
  if (result.cancelled) {
    std::erase_if(result.speeds, [](const SpeedResult& s) { return s.run.steps == 0; });
  }
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

namespace {

// Terms of one force evaluation: every loop of the evaluation scales with one of these.
double evaluation_terms(const Model& m) {
  double shaft_nodes = 0.0;
  for (const ShaftOperator& sh : m.shafts) shaft_nodes += static_cast<double>(sh.nodes.size());
  return std::max(1.0, static_cast<double>(m.num_elements) +
                           static_cast<double>(m.supports.size() + m.bending.size() +
                                               m.torsion.size() + m.contacts.size() +
                                               m.bearings.size()) +
                           kUnbalanceTermWeight * static_cast<double>(m.unbalances.size()) +
                           shaft_nodes);
}

SpeedCost speed_cost(const JobDesc& job, const Model& model, double rpm) {
  SpeedCost cost;
  const double transient = job.run.transient == TransientMode::converged
                               ? std::max(job.run.max_transient_revolutions, job.run.discard_revolutions)
                               : job.run.discard_revolutions;
  const double lle = job.analysis.lyapunov ? 2.0 * (kLyapunovTransient + kLyapunovIntervals) : 0.0;
  const double safety = job.numerics.safety_factor > 0.0 ? job.numerics.safety_factor
                                                         : RunConfig{}.safety_factor;
  const OutputRequest& out = job.numerics.outputs;
  const double omega = rpm_to_rad_s(rpm);
  double spr = job.numerics.steps_per_revolution;
  if (spr <= 0 && job.numerics.dt > 0 && omega > 0) spr = std::round(kTwoPi / omega / job.numerics.dt);
  if (spr <= 0 && omega > 0) {
    const StepLimits lim = estimate_step(model, omega, safety);
    spr = std::max<double>(job.numerics.min_steps_per_revolution,
                           std::isfinite(lim.dt) ? std::ceil(kTwoPi / omega / lim.dt) : 0.0);
  }
  const RunConfig cfg = speed_run_config(job, rpm);
  const IntegratorKind kind = cfg.integrator == IntegratorKind::automatic
                                  ? choose_integrator(model, cfg, omega).kind
                                  : cfg.integrator;
  // BDF's steps are set by accuracy, not by the explicit stability limit above; neither it nor
  // dopri5 runs the dt vs dt/2 checks.
  const RunLoop loop = integrator_traits(kind).loop;
  if (loop == RunLoop::implicit) spr = kBdfEstimatedStepsPerRevolution;
  const double checks = loop == RunLoop::fixed_step ? kCheckRevolutions : 0.0;
  const double revs = transient + job.run.revolutions + lle;
  // Force evaluations per step: the traits table (RK4 4, Dormand-Prince 6 (FSAL), the leapfrog
  // family 1); BDF: ~1.5 evaluations per step plus the Jacobian columns (select.cc's cost model).
  const double evals = loop == RunLoop::implicit
                           ? 1.5 + 0.1 * model.num_dof
                           : static_cast<double>(integrator_traits(kind).evaluations_per_step);
  cost.revolutions = revs;
  cost.steps = (revs + checks) * spr;
  cost.force_evaluations = cost.steps * evals;
  const double per_rev_orbit =
      out.orbit_samples_per_revolution > 0 ? out.orbit_samples_per_revolution
                                           : spr / std::max(1, out.orbit_decimation);
  // Stored points per recorded revolution: owners x columns x samples, for every series of the
  // registry the outputs ask for.
  double per_revolution = 0.0;
  for (const SeriesInfo& info : kSeries) {
    const double owners = static_cast<double>(requested_owners(model, out, info.kind).size());
    double samples = 0.0;
    switch (info.rate) {
      case SeriesRate::state:
      case SeriesRate::evaluation:
        samples = per_rev_orbit;
        break;
      case SeriesRate::section:
        samples = 1.0;
        break;
    }
    per_revolution += owners * static_cast<double>(info.num_columns) * samples;
  }
  cost.output_points = job.run.revolutions * per_revolution;
  return cost;
}

}  // namespace

JobCost estimate_cost(const JobDesc& job, const Model& model) {
  JobCost cost;
  cost.speeds = static_cast<int>(job.sweep.speeds_rpm.size());
  for (double rpm : job.sweep.speeds_rpm) {
    const SpeedCost speed = speed_cost(job, model, rpm);
    cost.revolutions += speed.revolutions;
    cost.steps += speed.steps;
    cost.force_evaluations += speed.force_evaluations;
    cost.output_points += speed.output_points;
  }
  cost.estimated_seconds =
      cost.force_evaluations * kSecondsPerTermEvaluation * evaluation_terms(model);
  return cost;
}

}  // namespace rotordem::core
