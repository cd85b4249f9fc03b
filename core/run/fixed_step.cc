// The fixed-step run loop: central differences, leapfrog, RK4 (core/run/run_loop.h).
//
// Stages: choose the step (given, or from the stability limit with the accuracy pilot of
// `automatic`), start, then per step: its length (landing on the next section), the step, a
// refinement the step asked for, a fault, the exact grid time, recording, the sections (with
// the on-attractor checks of `automatic`), polling; at the end the dt vs dt/2 check.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/run/integrators/dopri5.h"
#include "core/run/integrators/integrator.h"
#include "core/run/integrators/traits.h"
#include "core/run/recorder.h"
#include "core/run/run_loop.h"
#include "core/run/stability.h"
#include "core/run/timeline.h"

namespace rotordem::core::detail {

namespace {

// Refinements allowed before a run that keeps asking for smaller steps is called diverged
// (each makes the step at least kMinRefinement smaller: 0.7^40 = 6e-7).
constexpr int kMaxRefinements = 40;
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
// The checks on the attractor run dt vs dt/2 over this many revolutions: the error of the map's
// fixed point gathers the one-revolution error of every revolution before, contracted by the
// multiplier mu (e / (1 - mu): 1.9x for mu = 0.5), so the largest difference after 1..4
// revolutions is the estimate of the attractor's error the tolerance is held to.
constexpr int kAttractorRevolutions = 4;
// The map expands (chaotic motion, or a transient still leaving): the differences after
// revolutions 3-4 exceed this many times those after 1-2 (a neutral map's grow linearly: 2x).
// There is no pointwise attractor error then; the tolerance holds the one-revolution errors.
constexpr double kExpansionFactor = 8.0;
// A refinement that did not bring the estimate below this fraction of the previous one (an
// order-p method should gain grow^p) has reached the round-off floor of the h vs h/2 check.
constexpr double kRoundOffGain = 0.5;
// After a refinement at the last check, the transient goes on for this many revolutions so the
// window starts on the refined step's attractor (a 1e-7 shift decays by mu^20).
constexpr std::int64_t kSettleRevolutions = 20;
// A refinement makes the step at least this much smaller, for what was seen plus a margin
// (eccentricity; a penetration is doubled).
constexpr double kMinRefinement = 0.7;
constexpr double kRefineMargin = 0.02;
// Fixed steps: the h vs h/2 check over one revolution flags the run above this error, in units
// of the length scale (1e-3 of a clearance: the Poincare points are no longer trustworthy).
constexpr double kUnderResolved = 1e-3;
constexpr const char* kUnderResolvedWarning = "under-resolved:";
constexpr const char* kToleranceNotMetWarning = "tolerance not met:";
constexpr double kResolutionRevolutions = 4.0;
// The safety factor on the stability limit when the request gives none.
constexpr double kDefaultSafety = 0.5;
// A steady-speed step is shortened to land on the next section when the remaining time is
// not an integer number of nominal steps within this fraction.
constexpr double kGridMismatch = 1e-6;
constexpr double kGridRounding = 1e-9;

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

int method_order(IntegratorKind kind) { return integrator_traits(kind).order; }

// Steps per revolution after an accuracy check found `err` (the revolution's, or the
// attractor's) above `tolerance`: the method's order says how much finer, with a margin, at
// least kPilotMinGrowth; x2 if unstable.
int refined_steps(int spr, double err, double tolerance, IntegratorKind kind) {
  const double grow =
      std::isfinite(err)
          ? std::max(kPilotMinGrowth,
                     kPilotMargin * std::pow(err / tolerance, 1.0 / method_order(kind)))
          : 2.0;
  return static_cast<int>(std::min(std::ceil(spr * grow), kMaxStepsPerRevolution));
}

// Resolution check of a fixed step (h vs h/2): `steps` steps of dt from `start`, and twice as
// many of dt/2, compared at the ends of `segments` equal parts (revolutions) of the span. The
// Richardson estimate of the position error of the dt run, max over the translational DOFs, in
// units of L, after each part (`after`: size `segments`) and its max (`max`). +inf if a run fails
// (non-finite: the step is unstable); NaN when `stop` says stop (cancelled or over the budget).
struct HalvingError {
  double max = 0.0;
  std::vector<double> after;
};

HalvingError step_halving_error(const Model& m, IntegratorKind kind, const DriveProfile& drive,
                                double dt, int steps, const State& start, double length,
                                StopCheck& stop, int segments = 1) {
  segments = std::max(1, std::min(segments, steps));
  HalvingError out;
  out.after.assign(static_cast<std::size_t>(segments), kInf);
  const auto fail = [&out](double value) {
    out.max = value;
    std::fill(out.after.begin(), out.after.end(), value);
    return out;
  };
  std::vector<Eigen::VectorXd> ends[2];
  for (int pass = 0; pass < 2; ++pass) {
    const int factor = 1 << pass;
    const double h = dt / factor;
    State x = start;
    Workspace w(m);
    w.drive = drive;
    start_integration(m, kind, h, x, w, false);
    const double t0 = x.t;
    const std::int64_t k0 = x.step;
    int next_end = 1;
    for (int i = 0; i < steps * factor; ++i) {
      if ((i + 1) % kPollSteps == 0) {
        stop.steps += static_cast<double>(kPollSteps);
        if (stop.stop()) return fail(std::numeric_limits<double>::quiet_NaN());
      }
      if (!step(m, x, w) && w.fault != StepFault::none) return fail(kInf);
      w.refine = RefineReason::none;
      x.t = t0 + static_cast<double>(x.step - k0) * h;
      // Part ends: step counts of dt rounded down, so both passes end each part at one time.
      if (next_end <= segments &&
          i + 1 == factor * static_cast<int>(static_cast<std::int64_t>(steps) * next_end /
                                             segments)) {
        ends[pass].push_back(x.q.head(m.num_translational_dof));
        ++next_end;
      }
    }
    stop.steps += static_cast<double>((steps * factor) % kPollSteps);
  }
  // Positions only: an unstable or under-resolved step shows there within one revolution,
  // while velocities of barely resolved stiff modes (a shaft's) differ without consequence.
  const double richardson = std::ldexp(1.0, method_order(kind));
  for (int j = 0; j < segments; ++j) {
    double diff = 0.0;
    for (Eigen::Index d = 0; d < ends[0][j].size(); ++d) {
      const double e = std::fabs(ends[0][j][d] - ends[1][j][d]) / length;
      diff = std::isfinite(e) ? std::max(diff, e) : kInf;
      if (!std::isfinite(diff)) break;
    }
    out.after[j] = std::isfinite(diff) ? diff * richardson / (richardson - 1.0) : kInf;
    out.max = std::max(out.max, out.after[j]);
  }
  return out;
}

// The estimate of the attractor's error from a check on it (step_halving_error over
// kAttractorRevolutions revolutions): the largest difference, or when the map expands
// (`expanding`) the larger of those after revolutions 1 and 2: the map's own error.
struct AttractorError {
  double value = 0.0;
  double over_revolutions = 0.0;  // the largest difference after 1..kAttractorRevolutions
  bool expanding = false;
};

AttractorError attractor_error(const HalvingError& h) {
  AttractorError out;
  out.over_revolutions = h.max;
  out.value = h.max;
  const std::size_t n = h.after.size();
  if (n < 4 || !std::isfinite(h.max)) return out;
  const double early = std::max(h.after[0], h.after[1]);
  const double late = std::max(h.after[n - 2], h.after[n - 1]);
  if (late > kExpansionFactor * early) {
    out.expanding = true;
    out.value = early;
  }
  return out;
}

struct FixedStep {
  double dt = 0.0;  // [s] nominal step (period / spr when revolving)
  int spr = 0;      // steps per revolution (0 without a drive)
  bool stopped = false;  // the pilot was stopped (cancel flag or step budget): status set
};

// The step of a request that gives one (dt or steps_per_revolution): an integer number of
// steps per revolution when the drive turns.
FixedStep given_step(const RunContext& ctx) {
  const RunConfig& cfg = ctx.cfg;
  FixedStep out;
  if (cfg.steps_per_revolution > 0 && ctx.revolving) {
    out.spr = cfg.steps_per_revolution;
    out.dt = ctx.period / out.spr;
    return out;
  }
  out.dt = cfg.dt;
  if (ctx.revolving) {
    out.spr = std::max(1, static_cast<int>(std::lround(ctx.period / cfg.dt)));
    out.dt = ctx.period / out.spr;
    if (std::fabs(out.dt - cfg.dt) > 1e-9 * cfg.dt) {
      ctx.r.warnings.push_back("dt " + fmt(cfg.dt) + " s rounded to " + fmt(out.dt) +
                               " s: an integer number of steps per revolution (" +
                               std::to_string(out.spr) + ")");
    }
  }
  return out;
}

// The automatic step: the stability limit of the scene, the accuracy floor, and for
// `automatic` the pilot: one revolution from the start with dt and dt/2, refined until the
// error per step (the revolution's error / steps) is within the tolerance (units of the length
// scale). The start is a transient (a cold start's first revolution is not the attractor's):
// the pilot only makes the step resolve it; the checks on the attractor (verify_on_attractor)
// then hold the attractor's error to the tolerance.
FixedStep automatic_step(RunContext& ctx, double safety) {
  const RunConfig& cfg = ctx.cfg;
  FixedStep out;
  const StepLimits lim = estimate_step(ctx.m, ctx.omega, safety, ctx.kind);
  ctx.r.step_limited_by = lim.limited_by;
  const bool pilot = cfg.integrator == IntegratorKind::automatic && ctx.revolving;
  if (ctx.revolving) {
    const double n = std::isfinite(lim.dt) ? std::ceil(ctx.period / lim.dt) : 0.0;
    const double floor = pilot ? kPilotMinSteps : cfg.min_steps_per_revolution;
    out.spr = static_cast<int>(std::min(std::max<double>(n, floor), kMaxStepsPerRevolution));
    out.dt = ctx.period / out.spr;
  } else {
    out.dt = std::isfinite(lim.dt) ? lim.dt : cfg.duration / 1000.0;
  }
  if (!pilot) return out;
  const State probe = ctx.start_state();
  const double tolerance = tolerance_of(cfg);
  const double length = error_length_scale(ctx.m);
  for (int it = 0; it < kPilotIterations; ++it) {
    const double err = step_halving_error(ctx.m, ctx.kind, ctx.ws.drive, out.dt, out.spr, probe,
                                          length, ctx.stop)
                           .max /
                       out.spr;
    if (ctx.stop.stop()) {
      stopped(ctx.stop, ctx.ws, probe, out.spr, ctx.r);
      out.stopped = true;
      return out;
    }
    if (err <= tolerance || out.spr >= static_cast<int>(kMaxStepsPerRevolution)) break;
    out.spr = refined_steps(out.spr, err, tolerance, ctx.kind);
    out.dt = ctx.period / out.spr;
    ctx.r.step_limited_by = "accuracy (h vs h/2 pilot)";
  }
  return out;
}

// One fixed-step run after its step was chosen: the state, the section time line, the
// recorder, and the stages of the loop as member functions.
class FixedStepRun {
 public:
  FixedStepRun(RunContext& ctx, const FixedStep& step, double safety)
      : ctx_(ctx),
        m_(ctx.m),
        cfg_(ctx.cfg),
        ws_(ctx.ws),
        r_(ctx.r),
        kind_(ctx.kind),
        safety_(safety),
        auto_dt_(ctx.cfg.dt <= 0.0 && ctx.cfg.steps_per_revolution <= 0),
        dt_nominal_(step.dt),
        spr_(step.spr),
        t_stop_(ctx.revolving ? 0.0 : std::max(ctx.cfg.duration, 0.0)),
        s_(start_state(ctx, step.dt)),
        backup_(s_),
        line_(ctx.cfg, ctx.hooks, ctx.ws.drive, s_.t, ctx.revolving,
              kLandingTolerance * step.dt),
        rec_(ctx.m, ctx.cfg, step.spr, ctx.r),
        verify_(auto_dt_ && ctx.revolving && ctx.cfg.integrator == IntegratorKind::automatic),
        verified_(!verify_),
        tolerance_(tolerance_of(ctx.cfg)),
        final_check_(line_.last_transient_section()),
        verify_k_(std::min(final_check_, line_.first_section() + kEarlyChecks[0])) {
    apply_bounds(dt_nominal_);
    seg_t0_ = s_.t;
    seg_dt_ = dt_nominal_;
    seg_step0_ = s_.step;
    have_check_ = !ctx.revolving;
    if (!ctx.revolving) check_start_ = s_;
    at_section_ = s_;
  }

  void run() {
    r_.record_start_time = s_.t;
    if (ctx_.revolving) {
      process_sections(false);  // a section at the very start
    } else {
      rec_.begin(s_, ws_);
    }
    std::int64_t polls = 0;
    while (!finished()) {
      if (r_.status != RunStatus::completed) break;  // stopped inside a check on the attractor
      const bool steady = ws_.drive.constant_at(s_.t);
      set_dt(step_length(steady));
      const bool backed_up = need_backup_always_ || !steady;
      if (backed_up) backup_ = s_;
      const bool ok = step(m_, s_, ws_);
      if (ws_.refine != RefineReason::none) {
        const Refinement next = on_refinement_request(backed_up);
        if (next == Refinement::retake) continue;
        if (next == Refinement::stop) break;
      }
      if (!ok) {
        on_fault(backed_up);
        break;
      }
      s_.t = seg_t0_ + static_cast<double>(s_.step - seg_step0_) * seg_dt_;  // exact grid
      if (line_.recording) rec_.step(s_, ws_, ws_.dt);
      process_sections(backed_up);
      if (++polls % kPollSteps == 0 &&
          cancelled(ctx_.stop, ws_, s_, spr_, r_,
                    ctx_.revolving ? line_.progress() : s_.t / t_stop_)) {
        break;
      }
    }
    rec_.finish(static_cast<double>(line_.keep()));
    r_.dt = dt_nominal_;
    r_.steps_per_revolution = spr_;
    if (r_.status == RunStatus::completed && have_check_ && !(verify_ && verified_)) {
      check_resolution();
    }
    finish_result(ctx_, s_);  // the check's evaluations are not the run's
  }

 private:
  enum class Refinement { go_on, retake, stop };

  // A given start state may come from another speed or step: the leapfrog's half-step
  // velocity is always rebuilt from (q, v) (second-order start).
  static State start_state(RunContext& ctx, double dt) {
    State s = ctx.start_state();
    start_integration(ctx.m, ctx.kind, dt, s, ctx.ws, false);
    return s;
  }

  void apply_bounds(double dt) {
    const ResolutionBounds b = resolution_bounds(m_, ctx_.omega, dt, safety_, kind_);
    ws_.film_eccentricity_bound = b.film_eccentricity;
    ws_.penetration_bound = b.penetration;
  }

  bool finished() const {
    if (ctx_.revolving) {
      return line_.recording && s_.t >= line_.end_time() - kLandingTolerance * ws_.dt;
    }
    return s_.t >= t_stop_ - kLandingTolerance * ws_.dt;
  }

  // The step length: the nominal step, shortened to land on the next section at steady speed
  // (or on the end of a run without a drive).
  double step_length(bool steady) const {
    double dt = dt_nominal_;
    if (ctx_.revolving && steady) {
      const double remaining = line_.time(line_.next_k) - s_.t;
      const double n = remaining / dt_nominal_;
      const double n_round = std::round(n);
      if (std::fabs(n - n_round) > kGridMismatch || n_round < 1.0) {
        dt = remaining / std::max(1.0, std::ceil(n - kGridRounding));
      }
    } else if (!ctx_.revolving) {
      dt = std::min(dt_nominal_, t_stop_ - s_.t);
    }
    return dt;
  }

  void set_dt(double dt) {
    if (dt == ws_.dt) return;
    start_integration(m_, kind_, dt, s_, ws_, false);
    seg_t0_ = s_.t;
    seg_step0_ = s_.step;
    seg_dt_ = dt;
  }

  // The step asked for a smaller one (ws.refine): an automatic step is refined and the offending
  // step retaken (an impact overshoot, or a film eccentricity or penetration beyond the
  // stability bound of dt: its state may already carry the instability); at the refinement or
  // steps-per-revolution cap the run ends `step_limit`. A user's step gets one warning per reason.
  Refinement on_refinement_request(bool backed_up) {
    const RefineReason why = ws_.refine;
    const double value = ws_.refine_value;
    const int index = ws_.refine_index;
    ws_.refine = RefineReason::none;
    const std::string where =
        why == RefineReason::film ? m_.bearings[index].name : m_.contacts[index].name;
    // The step that resolves what was seen (with a margin), at least kMinRefinement smaller.
    double wanted = 0.5 * ws_.dt;
    if (why == RefineReason::impact) {
      wanted = std::min(wanted, value / kStepsPerImpact);
    } else if (why == RefineReason::film) {
      wanted = std::min(kMinRefinement * ws_.dt, step_for_film(m_, index, value + kRefineMargin,
                                                               ctx_.omega, safety_, kind_));
    } else {
      wanted = std::min(kMinRefinement * ws_.dt,
                        step_for_penetration(m_, index, 2.0 * value, ctx_.omega, safety_, kind_));
    }
    const bool at_cap = ctx_.revolving && spr_ >= static_cast<int>(kMaxStepsPerRevolution);
    if (auto_dt_ && refinements_ < kMaxRefinements && !at_cap) {
      ++refinements_;
      s_ = backup_;  // reject the offending step (kept: need_backup_always_)
      const double old_dt = dt_nominal_;
      if (ctx_.revolving) {
        spr_ = static_cast<int>(std::min(std::max(spr_ + 1.0, std::ceil(ctx_.period / wanted)),
                                         kMaxStepsPerRevolution));
        dt_nominal_ = ctx_.period / spr_;
      } else {
        dt_nominal_ = std::min(0.5 * dt_nominal_, wanted);
      }
      apply_bounds(dt_nominal_);
      rec_.retune(spr_);
      r_.warnings.push_back("step refined at t = " + fmt(s_.t) + " s (" + refine_name(why) +
                            ", " + where + "): dt " + fmt(old_dt) + " -> " + fmt(dt_nominal_) +
                            " s");
      line_.restart();
      seg_t0_ = s_.t;
      seg_step0_ = s_.step;
      seg_dt_ = ws_.dt;
      return Refinement::retake;
    }
    if (auto_dt_) {
      diverge_at(r_, ws_, s_,
                 m_.element_names[why == RefineReason::film ? m_.bearings[index].journal
                                                            : m_.contacts[index].inner],
                 std::string("step limit reached (") +
                     (at_cap ? "the cap of " + fmt(kMaxStepsPerRevolution) + " steps/rev"
                             : std::to_string(kMaxRefinements) + " refinements") +
                     "), the motion still finite: the step cannot be refined further: " +
                     refine_name(why) + " at " + where,
                 wanted);
      r_.status = RunStatus::step_limit;  // a limit of the method, not a divergence
      if (backed_up) s_ = backup_;
      return Refinement::stop;
    }
    if (!warned_fixed_[static_cast<int>(why)]) {
      warned_fixed_[static_cast<int>(why)] = true;
      r_.warnings.push_back(std::string("the fixed step under-resolves the motion: ") +
                            refine_name(why) + " at " + where + " (t = " + fmt(s_.t) +
                            " s); a step of " + fmt(wanted) + " s would resolve it");
    }
    return Refinement::go_on;
  }

  // The step failed (ws.fault): the run diverged, with the state before the step if kept.
  void on_fault(bool backed_up) {
    if (ws_.fault == StepFault::penetration) {
      const ContactPair& c = m_.contacts[ws_.fault_contact];
      diverge_at(r_, ws_, s_, m_.element_names[c.inner],
                 "penetration of contact " + c.name + " beyond " + fmt(c.max_penetration) +
                     " m: the contact cannot carry the load (stiffer law or smaller step)",
                 0.25 * ws_.dt);
    } else {
      diverge_at(r_, ws_, s_,
                 ws_.fault_element >= 0 ? m_.element_names[ws_.fault_element] : std::string(),
                 "non-finite state (numerical instability)", 0.25 * ws_.dt);
    }
    if (backed_up) s_ = backup_;
  }

  // Every section the step reached: on the step itself, or Hermite-interpolated inside it
  // (when the state before the step was kept).
  void process_sections(bool have_previous) {
    while (ctx_.revolving) {
      const double ts = line_.time(line_.next_k);
      if (ts > s_.t + kLandingTolerance * ws_.dt) break;
      const bool on_step = std::fabs(ts - s_.t) <= kLandingTolerance * ws_.dt;
      if (on_step) {
        section(s_, ts, line_.next_k);
      } else if (have_previous) {
        at_section_.t = ts;
        at_section_.contacts = s_.contacts;
        hermite(backup_, s_, (ts - backup_.t) / (s_.t - backup_.t), at_section_.q,
                at_section_.v);
        section(at_section_, ts, line_.next_k);
      }
      keep_section_state(on_step);
      ++line_.next_k;
    }
  }

  void section(const State& at, double ts, std::int64_t k) {
    if (!verified_ && k >= verify_k_ && !verify_on_attractor(at, ts, k)) return;
    if (line_.on_section(at, ts, k, rec_, ws_, r_)) {
      check_start_ = at;
      check_start_.t = ts;
      have_check_ = true;
      r_.section_states.clear();  // the window (re)starts here
      window_k_ = k;
    }
  }

  // automatic: the pilot saw the start; the motion is checked again 2 and 20 revolutions into
  // the transient (a cold start's first revolutions are quiet, and a transient run at a step
  // that does not resolve it can settle on another attractor) and one revolution before the
  // transient ends (before the monitor or the window sees a section: oil whip grows late). The
  // early checks hold dt vs dt/2 over one revolution to the tolerance, the last one the
  // attractor's error (attractor_error, over kAttractorRevolutions). A check that fails refines
  // the step and is repeated from the same state until it passes (so two estimates differ by
  // the step alone: a refinement that does not reduce it has reached the round-off floor);
  // after a refinement at the last check the transient goes on kSettleRevolutions. At a limit
  // (the steps/rev cap, kPilotIterations refinements, the round-off floor) the run goes on with
  // a warning naming the error reached. False when the check was stopped (cancel flag or step
  // budget: the status is set, the run loop ends at its next turn).
  bool verify_on_attractor(const State& at, double ts, std::int64_t k) {
    const bool last = k >= final_check_;
    // Not longer than the run's window (a 3-revolution run is not checked over 4).
    const int revolutions =
        last ? static_cast<int>(std::clamp<std::int64_t>(line_.keep(), 1, kAttractorRevolutions))
             : 1;
    const int spr0 = spr_;
    double previous = kInf;  // the estimate before this check's last refinement
    for (;;) {
      const HalvingError h =
          step_halving_error(m_, kind_, ws_.drive, dt_nominal_, revolutions * spr_, at,
                             error_length_scale(m_), ctx_.stop, revolutions);
      if (ctx_.stop.stop()) {
        stopped(ctx_.stop, ws_, at, spr_, r_);
        return false;
      }
      const AttractorError e = attractor_error(h);
      const bool met = e.value <= tolerance_;
      const bool at_cap = spr_ >= static_cast<int>(kMaxStepsPerRevolution);
      const bool round_off = std::isfinite(e.value) && e.value > kRoundOffGain * previous;
      if (met || at_cap || round_off || verifications_ >= kPilotIterations) {
        r_.resolution_error = std::isfinite(e.value) ? e.value : -1.0;
        if (!met) {
          tolerance_not_met(e, revolutions, at_cap, round_off, previous);
        } else if (last && e.expanding) {
          r_.warnings.push_back(
              "the motion separates nearby states (dt vs dt/2 grows to " +
              fmt(e.over_revolutions) + " in " + std::to_string(revolutions) +
              " revolutions: chaotic, or still a transient): there is no pointwise attractor "
              "error; the tolerance holds the one-revolution error (" + fmt(e.value) + ")");
        }
        break;
      }
      ++verifications_;
      previous = e.value;
      refined_from_spr_ = spr_;
      spr_ = refined_steps(spr_, e.value, tolerance_, kind_);
      dt_nominal_ = ctx_.period / spr_;
      r_.warnings.push_back(
          "step refined at t = " + fmt(ts) + " s (dt vs dt/2 on the attractor: " + fmt(e.value) +
          (last ? " over " + std::to_string(revolutions) + " revolutions" : " over a revolution") +
          " > tolerance " + fmt(tolerance_) + "): " + std::to_string(refined_from_spr_) +
          " -> " + std::to_string(spr_) + " steps/rev");
    }
    if (spr_ != spr0) {
      apply_bounds(dt_nominal_);
      rec_.retune(spr_);
      r_.step_limited_by = "accuracy (h vs h/2 on the attractor)";
      line_.restart();
      // A run that discards a transient settles on the refined step's attractor first (one
      // that records from its start, discard 0, does not).
      if (last && k > line_.first_section()) line_.defer_recording(k + kSettleRevolutions);
    }
    if (last || verifications_ >= kPilotIterations) {
      verified_ = true;
    } else {
      ++checkpoint_;
      verify_k_ = checkpoint_ < kNumEarlyChecks
                      ? std::min(final_check_, line_.first_section() + kEarlyChecks[checkpoint_])
                      : final_check_;
    }
    return true;
  }

  // The warning of a check on the attractor that stopped at a limit above the tolerance.
  void tolerance_not_met(const AttractorError& e, int revolutions, bool at_cap, bool round_off,
                         double previous) {
    std::string limit;
    if (!std::isfinite(e.value)) {
      limit = "the step is unstable (dt or dt/2 diverges)";
    } else if (at_cap) {
      limit = "the cap of " + fmt(kMaxStepsPerRevolution) + " steps/rev";
    } else if (round_off) {
      limit = "refining " + std::to_string(refined_from_spr_) + " -> " + std::to_string(spr_) +
              " steps/rev did not reduce it (" + fmt(previous) + " -> " + fmt(e.value) +
              "): the round-off floor";
    } else {
      limit = std::to_string(kPilotIterations) + " refinements";
    }
    r_.warnings.push_back(std::string(kToleranceNotMetWarning) + " the error estimate " +
                          fmt(e.value) + " (dt vs dt/2 over " + std::to_string(revolutions) +
                          (revolutions == 1 ? " revolution" : " revolutions") +
                          ", positions, units of the length scale " +
                          fmt(error_length_scale(m_)) + " m) is above the tolerance " +
                          fmt(tolerance_) + " at " + std::to_string(spr_) +
                          " steps/rev; limit: " + limit);
  }

  // OutputRequest::section_states: the window's sections as step states (an interpolated one
  // would not be a state of the discrete map, so then none are kept).
  void keep_section_state(bool on_step) {
    if (!cfg_.outputs.section_states || !line_.recording) return;
    const std::int64_t k = line_.next_k;
    if (k - window_k_ >= line_.keep()) return;
    if (k == window_k_) sections_on_steps_ = true;
    if (!on_step || static_cast<std::int64_t>(r_.section_states.size()) != k - window_k_) {
      sections_on_steps_ = false;  // an interpolated section, or one missed
    }
    if (!sections_on_steps_) {
      r_.section_states.clear();
      return;
    }
    r_.section_states.push_back(s_);
    r_.section_states.back().t = line_.time(k);
  }

  // The resolution check of the final step: dt vs dt/2 over kResolutionRevolutions from the
  // start of the recorded window; a warning with a suggested step above kUnderResolved.
  void check_resolution() {
    const double length = error_length_scale(m_);
    const double w_ref = reference_omega(m_, ctx_.omega, cfg_.duration);
    // Several revolutions: the error of a contracting map's fixed point is the one-revolution
    // error / (1 - mu), up to ~20 times larger next to a flip (Period-2 at 4600 rpm).
    const double span = ctx_.revolving ? kResolutionRevolutions * ctx_.period
                                       : std::min(t_stop_, kTwoPi / w_ref);
    const int steps = static_cast<int>(std::min(kResolutionRevolutions * kMaxStepsPerRevolution,
                                                std::round(span / dt_nominal_)));
    const double err = step_halving_error(m_, kind_, ws_.drive, dt_nominal_, std::max(1, steps),
                                          check_start_, length, ctx_.stop)
                           .max;
    r_.resolution_error = std::isfinite(err) ? err : -1.0;
    if (ctx_.stop.cancel_requested()) {
      r_.status = RunStatus::cancelled;
      return;
    }
    if (ctx_.stop.over_budget()) {
      r_.warnings.push_back("the final dt vs dt/2 check was not completed: the step budget of " +
                            fmt(ctx_.hooks.max_steps) + " steps is used up");
      return;
    }
    if (err <= kUnderResolved) return;
    const double p = method_order(kind_);
    const double suggested = std::isfinite(err)
                                 ? dt_nominal_ * std::pow(0.5 * kUnderResolved / err, 1.0 / p)
                                 : 0.25 * dt_nominal_;
    r_.warnings.push_back(
        std::string(kUnderResolvedWarning) +
        (std::isfinite(err) ? " " + std::to_string(static_cast<int>(kResolutionRevolutions)) +
                                  " revolutions with dt and dt/2 differ by " + fmt(err) +
                                  " (positions, units of the length scale " + fmt(length) + " m)"
                            : std::string(" the step is unstable (dt or dt/2 diverges)")) +
        "; a step of " + fmt(suggested) + " s would resolve it");
  }

  RunContext& ctx_;
  const Model& m_;
  const RunConfig& cfg_;
  Workspace& ws_;
  RunResult& r_;
  const IntegratorKind kind_;
  const double safety_;
  const bool auto_dt_;
  double dt_nominal_;
  int spr_;
  const double t_stop_;  // [s] run end without a drive (0 with one)
  State s_;
  State backup_;  // the state before the step (rejected steps, interpolated sections)
  Timeline line_;
  Recorder rec_;
  // The current segment of equal steps: s.t = seg_t0 + (s.step - seg_step0) seg_dt.
  double seg_t0_ = 0.0, seg_dt_ = 0.0;
  std::int64_t seg_step0_ = 0;
  int refinements_ = 0;
  std::vector<bool> warned_fixed_ = std::vector<bool>(4, false);  // per RefineReason
  // A step that exceeded a stability bound is rejected and retaken (never kept): its start is
  // kept whenever a film or a contact can ask for a refinement.
  const bool need_backup_always_ = !m_.contacts.empty() || !m_.bearings.empty();
  State check_start_;  // the state at the start of the recorded window (resolution check)
  bool have_check_ = false;
  // The on-attractor checks of `automatic` (verify_on_attractor).
  const bool verify_;
  bool verified_;
  const double tolerance_;
  int verifications_ = 0;
  int refined_from_spr_ = 0;  // the steps/rev before the last refinement
  const std::int64_t final_check_;
  int checkpoint_ = 0;  // kEarlyChecks[checkpoint] revolutions into the run, then final_check
  std::int64_t verify_k_;
  std::int64_t window_k_ = 0;       // the section the recorded window started at
  bool sections_on_steps_ = false;  // OutputRequest::section_states: all of them so far
  State at_section_;                // an interpolated section state
};

}  // namespace

void run_fixed_steps(RunContext& ctx) {
  const RunConfig& cfg = ctx.cfg;
  RunResult& r = ctx.r;
  const bool auto_dt = cfg.dt <= 0.0 && cfg.steps_per_revolution <= 0;
  const double safety = cfg.safety_factor > 0.0 ? cfg.safety_factor : kDefaultSafety;
  FixedStep step;
  if (!auto_dt && ((cfg.steps_per_revolution > 0 && ctx.revolving) || cfg.dt > 0.0)) {
    step = given_step(ctx);
  } else {
    step = automatic_step(ctx, safety);
    if (step.stopped) {
      finish_result(ctx, ctx.start_state());
      return;
    }
  }
  if (!(step.dt > 0.0) || !std::isfinite(step.dt)) {
    r.status = RunStatus::diverged;
    r.divergence.reason = "no time step could be chosen (no drive speed, no duration, no stiffness)";
    return;
  }
  r.dt = step.dt;
  r.steps_per_revolution = step.spr;
  if (!ctx.revolving && !(cfg.duration > 0.0)) {
    r.status = RunStatus::diverged;
    r.divergence.reason = "the drive speed is zero: give a duration";
    return;
  }
  FixedStepRun run(ctx, step, safety);
  run.run();
}

}  // namespace rotordem::core::detail
