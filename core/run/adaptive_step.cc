// The adaptive run loop: Dormand-Prince 5(4) with dense output (core/run/run_loop.h).
//
// Stages: the error weights and the first step, the sections at the start, then per attempt
// one error-controlled step (try_adaptive_step, shared with RevolutionAdvancer): rejected,
// truncated at a contact onset, or accepted; after an accepted step the impact limit on the
// next step, the recording (forces at the step end, the orbit on its uniform grid from the
// dense output), the sections inside the step, polling; at the end the statistics.
#include <algorithm>
#include <cmath>
#include <string>

#include "core/run/integrators/dopri5.h"
#include "core/run/integrators/integrator.h"
#include "core/run/recorder.h"
#include "core/run/run_loop.h"
#include "core/run/stability.h"
#include "core/run/timeline.h"

namespace rotordem::core::detail {

namespace {

// More rejected than this fraction of the accepted steps: the scene is stiff for dopri5.
constexpr double kRejectedWarningFraction = 0.2;

}  // namespace

AdaptiveStepResult try_adaptive_step(const Model& m, State& s, Workspace& ws,
                                     AdaptiveControl& c, double t_limit,
                                     bool check_penetration) {
  AdaptiveStepResult out;
  double hh = std::min(c.h, c.h_max);
  // Land exactly on t_limit (the end of the window or of a revolution).
  if (s.t + hh >= t_limit - c.t_tol) {
    hh = t_limit - s.t;
    out.land = true;
  }
  out.h = hh;
  const double err = dopri5_trial(m, s, ws, hh);
  if (!(err <= 1.0)) {
    c.h = c.control.next(hh, err, false);
    out.outcome = c.h < c.h_min ? AdaptiveOutcome::step_too_small : AdaptiveOutcome::rejected;
    return out;
  }
  if (check_penetration) {
    if (const int contact = dopri5_penetration_fault(m, ws); contact >= 0) {
      out.outcome = AdaptiveOutcome::penetration;
      out.contact = contact;
      return out;
    }
  }
  // Contact-aware control: no step straddles a change of contact state.
  if (!m.contacts.empty() && c.truncations < kMaxEventTruncations) {
    double theta = 1.0;
    if (dopri5_contact_event(m, ws, hh, kEventMinTheta, &theta) >= 0) {
      ++c.truncations;
      c.h = theta * hh;  // retaken from the same start: stage 0 is still valid
      out.outcome = AdaptiveOutcome::truncated;
      return out;
    }
  }
  c.truncations = 0;
  out.t0 = s.t;
  out.h_next = c.control.next(hh, err, true);
  dopri5_accept(m, s, ws, hh);
  if (out.land) s.t = t_limit;
  out.outcome = AdaptiveOutcome::accepted;
  return out;
}

namespace {

class AdaptiveRun {
 public:
  explicit AdaptiveRun(RunContext& ctx)
      : ctx_(ctx),
        m_(ctx.m),
        cfg_(ctx.cfg),
        ws_(ctx.ws),
        r_(ctx.r),
        t_stop_(ctx.revolving ? 0.0 : std::max(ctx.cfg.duration, 0.0)),
        span_(ctx.revolving ? ctx.period : t_stop_) {}

  void run() {
    start();
    s_ = ctx_.start_state();
    if (s_.contacts.size() != m_.contacts.size()) s_.contacts.assign(m_.contacts.size(), {});
    s_.v_half.resize(0);
    ws_.integrator = IntegratorKind::dopri5;
    ws_.fsal_valid = ws_.fsal_pending = false;
    const double t_begin = s_.t;
    Timeline line(cfg_, ctx_.hooks, ws_.drive, s_.t, ctx_.revolving, 1e-9 * span_);
    Recorder rec(m_, cfg_, 0, r_);
    line_ = &line;
    rec_ = &rec;
    r_.record_start_time = s_.t;
    out_t0_ = s_.t;
    dense_ = s_;
    if (ctx_.revolving) {
      while (line.time(line.next_k) <= s_.t + control_.t_tol) {
        section(s_, s_.t, line.next_k);
        ++line.next_k;
      }
    } else {
      rec.begin(s_, ws_);
    }
    std::int64_t polls = 0;
    while (!finished()) {
      const double t_limit = ctx_.revolving ? line.end_time() : t_stop_;
      const AdaptiveStepResult step = try_adaptive_step(m_, s_, ws_, control_, t_limit, true);
      if (!on_outcome(step)) break;
      if (step.outcome != AdaptiveOutcome::accepted) continue;
      control_.h = limit_for_impacts(step.h_next);
      if (line.recording) record_step(step);
      process_sections(step);
      if (++polls % kPollSteps == 0 &&
          cancelled(ctx_.stop, ws_, s_, 0, r_, ctx_.revolving ? line.progress() : s_.t / t_stop_)) {
        break;
      }
    }
    rec.finish(static_cast<double>(line.keep()));
    const double revolutions = ctx_.revolving ? (s_.t - t_begin) / ctx_.period : 0.0;
    r_.steps_per_revolution =
        revolutions > 0.0
            ? static_cast<int>(std::lround(static_cast<double>(s_.step) / revolutions))
            : 0;
    if (rejected_ > 0 && static_cast<double>(rejected_) >
                             kRejectedWarningFraction *
                                 static_cast<double>(std::max<std::int64_t>(1, s_.step))) {
      r_.warnings.push_back(std::to_string(rejected_) + " rejected steps for " +
                            std::to_string(s_.step) +
                            " accepted (stiff: a fixed-step method may be cheaper)");
    }
    finish_result(ctx_, s_);
  }

 private:
  // The error weights and the first step (bounded by the scene's stability estimate).
  void start() {
    const double tolerance = tolerance_of(cfg_);
    const double length = error_length_scale(m_);
    const double w_ref = reference_omega(m_, ctx_.omega, cfg_.duration);
    set_error_weights(m_, tolerance, length, w_ref, ws_);
    ws_.set_step(0.0);  // no rotation recurrence: stage times are not on a fixed grid
    control_.h_max = kAdaptiveMaxStepFraction * span_;
    control_.h_min = kAdaptiveMinStepFraction * span_;
    control_.t_tol = kLandingTolerance * control_.h_min;
    control_.h = std::min(control_.h_max, kAdaptiveInitialStepFraction * span_);
    const StepLimits lim = estimate_step(m_, ctx_.omega, 1.0, IntegratorKind::dopri5);
    if (std::isfinite(lim.dt) && lim.dt > 0.0) control_.h = std::min(control_.h, lim.dt);
    r_.step_limited_by = lim.limited_by;
    r_.dt = control_.h;
    // Output grid of the orbit series: uniform in time from the window start (the spectrum
    // needs it); the contact and bearing series are taken at the accepted steps.
    const int per_rev = cfg_.outputs.orbit_samples_per_revolution > 0
                            ? cfg_.outputs.orbit_samples_per_revolution
                            : std::max(1, kAdaptiveOrbitSamples /
                                              std::max(1, cfg_.outputs.orbit_decimation));
    out_dt_ = ctx_.period / per_rev;
  }

  bool finished() const {
    if (ctx_.revolving) return line_->recording && s_.t >= line_->end_time() - control_.t_tol;
    return s_.t >= t_stop_ - control_.t_tol;
  }

  // Counts a rejection; false (the run diverged) when the step cannot go on.
  bool on_outcome(const AdaptiveStepResult& step) {
    switch (step.outcome) {
      case AdaptiveOutcome::accepted:
      case AdaptiveOutcome::truncated:
        return true;
      case AdaptiveOutcome::rejected:
        ++rejected_;
        return true;
      case AdaptiveOutcome::step_too_small:
        ++rejected_;
        diverge_at(r_, ws_, s_,
                   ws_.fault_element >= 0 ? m_.element_names[ws_.fault_element] : std::string("?"),
                   "the adaptive step fell below " + fmt(control_.h_min) + " s (" +
                       (ws_.fault == StepFault::non_finite ? "non-finite state"
                                                           : "error tolerance not reachable") +
                       ")",
                   control_.h_min);
        return false;
      case AdaptiveOutcome::penetration: {
        const ContactPair& c = m_.contacts[step.contact];
        diverge_at(r_, ws_, s_, m_.element_names[c.inner],
                   "penetration of contact " + c.name + " beyond " + fmt(c.max_penetration) +
                       " m: the contact cannot carry the load (stiffer law or softer impact)",
                   step.h);
        return false;
      }
    }
    return false;
  }

  // A contact about to close: its impact gets at least kAdaptiveStepsPerImpact steps.
  double limit_for_impacts(double h_next) const {
    for (std::size_t c = 0; c < m_.contacts.size(); ++c) {
      if (s_.contacts[c].in_contact) continue;
      const double vn = approach_speed(m_, m_.contacts[c], s_.q, s_.v);
      if (vn > 0.0 && ws_.stage_contact[6][c].penetration > -vn * h_next) {
        h_next = std::min(h_next, impact_duration(m_.contacts[c], vn) / kAdaptiveStepsPerImpact);
      }
    }
    return h_next;
  }

  void dense_at(double t0, double step_h, double t) {
    dopri5_dense(ws_, step_h, (t - t0) / step_h, dense_.q, dense_.v);
    dense_.t = t;
    dense_.contacts = s_.contacts;
  }

  // The recorded window: rub statistics, the evaluation series at the step end (adaptive steps
  // are already as coarse as the accuracy allows: no decimation; ws holds the evaluation of the
  // last stage, exactly the state at t1 with the committed histories), the state series on the
  // uniform grid inside (t0, t1].
  void record_step(const AdaptiveStepResult& step) {
    const double t1 = s_.t;
    rec_->adaptive_step(s_, ws_, step.h);
    if (rec_->wants(SeriesRate::evaluation)) rec_->sample_evaluations(t1, ws_);
    if (!ctx_.revolving) {
      rec_->sample_states(s_, ws_);
      return;
    }
    const double t_end = line_->end_time();
    while (rec_->wants(SeriesRate::state)) {
      const double to = out_t0_ + static_cast<double>(out_j_) * out_dt_;
      if (to > t1 + control_.t_tol || to > t_end + control_.t_tol) break;
      dense_at(step.t0, step.h, std::min(to, t1));
      rec_->sample_states(dense_, ws_);
      rec_->extremes(dense_);
      ++out_j_;
    }
  }

  // Sections inside (t0, t1] from the dense output (the step end itself when it lands).
  void process_sections(const AdaptiveStepResult& step) {
    const double t1 = s_.t;
    while (ctx_.revolving) {
      const double ts = line_->time(line_->next_k);
      if (ts > t1 + control_.t_tol) break;
      if (std::fabs(ts - t1) <= control_.t_tol) {
        section(s_, ts, line_->next_k);
      } else {
        dense_at(step.t0, step.h, ts);
        section(dense_, ts, line_->next_k);
      }
      ++line_->next_k;
    }
  }

  void section(const State& at, double ts, std::int64_t k) {
    if (line_->on_section(at, ts, k, *rec_, ws_, r_)) {
      out_t0_ = ts;
      out_j_ = 1;
    }
  }

  RunContext& ctx_;
  const Model& m_;
  const RunConfig& cfg_;
  Workspace& ws_;
  RunResult& r_;
  const double t_stop_;  // [s] run end without a drive (0 with one)
  const double span_;    // [s] a revolution, or the duration
  AdaptiveControl control_;
  State s_;
  State dense_;          // a state from the dense output
  Timeline* line_ = nullptr;
  Recorder* rec_ = nullptr;
  double out_dt_ = 0.0, out_t0_ = 0.0;  // the orbit's output grid
  std::int64_t out_j_ = 1;
  std::int64_t rejected_ = 0;
};

}  // namespace

void run_adaptive_steps(RunContext& ctx) {
  if (!ctx.revolving && !(ctx.cfg.duration > 0.0)) {
    ctx.r.status = RunStatus::diverged;
    ctx.r.divergence.reason = "the drive speed is zero: give a duration";
    return;
  }
  AdaptiveRun run(ctx);
  run.run();
}

}  // namespace rotordem::core::detail
