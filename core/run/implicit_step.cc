// The implicit run loop: BDF through the registered stiff solver (core/run/run_loop.h,
// core/run/integrators/implicit.h).
//
// Stages: the solver (tolerances per component, the largest step), the sections at the start,
// then per solver step: the step towards the next section (every section is a step end: the
// solver's stop time), a failure, the evaluation at the step end (committed tangential
// histories, a penetration fault), the recording (rub statistics and the evaluation series at
// the step end, the state series on its uniform grid from the solver's dense output), the
// sections, a restart at a contact onset or separation (root finding: the force has a kink
// there), polling; at the end the statistics.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/forces/dynamics.h"
#include "core/run/integrators/implicit.h"
#include "core/run/integrators/integrator.h"
#include "core/run/recorder.h"
#include "core/run/run_loop.h"
#include "core/run/stability.h"
#include "core/run/timeline.h"

namespace rotordem::core::detail {

namespace {

// The local tolerance given to the solver, as a fraction of the requested one. The request is
// read as the Poincare error; BDF's global error is 10-400x its local tolerance on the journal
// rotors of tests/bench (light 12000 rpm: local 1e-6 -> 1.5e-4 C, 1e-7 -> 3.9e-5, 1e-8 -> 1.1e-6;
// heavy: 10x); 1e-3 keeps every rung of the light rotor's ladder within the request.
constexpr double kBdfLocalFraction = 1e-3;

bool finite_state(const State& s) { return std::isfinite(s.q.sum() + s.v.sum()); }

class ImplicitRun {
 public:
  ImplicitRun(RunContext& ctx, StiffSolverFactory factory)
      : ctx_(ctx),
        m_(ctx.m),
        cfg_(ctx.cfg),
        ws_(ctx.ws),
        r_(ctx.r),
        factory_(factory),
        t_stop_(ctx.revolving ? 0.0 : std::max(ctx.cfg.duration, 0.0)),
        span_(ctx.revolving ? ctx.period : t_stop_),
        t_tol_(kLandingTolerance * kAdaptiveMinStepFraction * span_),
        sys_(ctx.m, ctx.ws) {}

  void run() {
    s_ = ctx_.start_state();
    if (s_.contacts.size() != m_.contacts.size()) s_.contacts.assign(m_.contacts.size(), {});
    s_.v_half.resize(0);
    ws_.set_step(0.0);  // no rotation recurrence: step times are not on a grid
    ws_.integrator = IntegratorKind::bdf;
    if (!start()) return;
    const double t_begin = s_.t;
    Timeline line(cfg_, ctx_.hooks, ws_.drive, s_.t, ctx_.revolving, 1e-9 * span_);
    Recorder rec(m_, cfg_, 0, r_);
    line_ = &line;
    rec_ = &rec;
    r_.record_start_time = s_.t;
    out_t0_ = s_.t;
    dense_ = s_;
    if (ctx_.revolving) {
      while (line.time(line.next_k) <= s_.t + t_tol_) {
        section(s_, s_.t, line.next_k);
        ++line.next_k;
      }
    } else {
      rec.begin(s_, ws_);
    }
    std::int64_t polls = 0;
    double first_step = 0.0;
    while (!finished()) {
      const double t_target = ctx_.revolving ? line.time(line.next_k) : t_stop_;
      const double t0 = s_.t;
      double t1 = t0;
      const StiffStepStatus st = solver_->step(t_target, &t1, y_.data());
      if (st == StiffStepStatus::failure) {
        on_failure(t0);
        break;
      }
      if (first_step == 0.0) first_step = t1 - t0;
      sys_.unpack(y_.data(), t1, s_);
      ++s_.step;
      if (!finite_state(s_)) {
        diverge_at(r_, ws_, s_, std::string(), "non-finite state (numerical instability)", 0.0);
        break;
      }
      if (!evaluate_step_end(t1 - t0)) break;
      if (line.recording) record_step(t1, t1 - t0);
      process_sections(t1);
      if (st == StiffStepStatus::root && !restart()) break;
      if (++polls % kPollSteps == 0 &&
          cancelled(ctx_.stop, ws_, s_, 0, r_,
                    ctx_.revolving ? line.progress() : s_.t / t_stop_)) {
        break;
      }
    }
    rec.finish(static_cast<double>(line.keep()));
    const double revolutions = ctx_.revolving ? (s_.t - t_begin) / ctx_.period : 0.0;
    r_.dt = first_step;
    r_.steps_per_revolution =
        revolutions > 0.0
            ? static_cast<int>(std::lround(static_cast<double>(s_.step) / revolutions))
            : 0;
    finish_result(ctx_, s_);
  }

 private:
  // The solver: absolute tolerances per component (the error norm of dopri5, in units of the
  // length scale; velocities with the reference speed), the largest step; started at s_.
  bool start() {
    const double tolerance = tolerance_of(cfg_);
    const double length = error_length_scale(m_);
    const double w_ref = reference_omega(m_, ctx_.omega, cfg_.duration);
    sys_.committed = s_.contacts;
    sys_.typical_q = length;
    sys_.typical_v = length * w_ref;
    StiffOptions opt;
    opt.rtol = 0.0;
    opt.atol.resize(sys_.size());
    const double local = kBdfLocalFraction * tolerance;
    for (int d = 0; d < m_.num_dof; ++d) {
      const double unit = d < m_.num_translational_dof ? length : 1.0;
      opt.atol[d] = local * unit;
      opt.atol[m_.num_dof + d] = local * unit * w_ref;
    }
    opt.h_max = kAdaptiveMaxStepFraction * span_;
    solver_ = factory_(sys_, opt);
    y_.resize(sys_.size());
    yd_.resize(sys_.size());
    sys_.pack(s_, y_.data());
    if (!solver_->reset(s_.t, y_.data())) {
      r_.status = RunStatus::diverged;
      r_.divergence.reason = "the stiff solver could not start: " + solver_->last_error();
      return false;
    }
    r_.step_limited_by = "accuracy (BDF local error control)";
    // Output grid of the state series: uniform in time from the window start (the spectrum
    // needs it); the evaluation series are taken at the step ends.
    const int per_rev = cfg_.outputs.orbit_samples_per_revolution > 0
                            ? cfg_.outputs.orbit_samples_per_revolution
                            : std::max(1, kAdaptiveOrbitSamples /
                                              std::max(1, cfg_.outputs.orbit_decimation));
    out_dt_ = ctx_.period / per_rev;
    return true;
  }

  bool finished() const {
    if (ctx_.revolving) return line_->recording && s_.t >= line_->end_time() - t_tol_;
    return s_.t >= t_stop_ - t_tol_;
  }

  // The solver gave up (repeated error-test or Newton failures at its smallest step): a limit
  // of the method, unless the state itself is no longer finite.
  void on_failure(double t0) {
    sys_.unpack(y_.data(), t0, s_);
    const bool finite = finite_state(s_);
    diverge_at(r_, ws_, s_, std::string(),
               (finite ? "the implicit solver reached its limit (the motion was still finite): "
                       : "non-finite state in the implicit solver: ") +
                   solver_->last_error(),
               0.0);
    if (finite) r_.status = RunStatus::step_limit;
  }

  // The evaluation at the step end: committed tangential histories, the rub statistics and the
  // evaluation series. False (diverged) on a penetration beyond a contact's bound.
  bool evaluate_step_end(double h) {
    if (m_.contacts.empty() && !(line_->recording && rec_->wants(SeriesRate::evaluation))) {
      return true;
    }
    ws_.fault = StepFault::none;
    evaluate_forces(m_, s_.t, s_.q, s_.v, s_.contacts, h, ws_, ws_.force);
    if (ws_.fault == StepFault::penetration) {
      const ContactPair& c = m_.contacts[ws_.fault_contact];
      diverge_at(r_, ws_, s_, m_.element_names[c.inner],
                 "penetration of contact " + c.name + " beyond " + fmt(c.max_penetration) +
                     " m: the contact cannot carry the load (stiffer law or softer impact)",
                 0.0);
      return false;
    }
    s_.contacts = ws_.trial_contacts;
    sys_.committed = s_.contacts;
    return true;
  }

  // The recorded window: rub statistics and the evaluation series at the step end, the state
  // series on the uniform grid inside (t0, t1] from the dense output.
  void record_step(double t1, double h) {
    rec_->implicit_step(s_, ws_, h);
    if (rec_->wants(SeriesRate::evaluation)) rec_->sample_evaluations(t1, ws_);
    if (!ctx_.revolving) {
      rec_->sample_states(s_, ws_);
      return;
    }
    const double t_end = line_->end_time();
    while (rec_->wants(SeriesRate::state)) {
      const double to = out_t0_ + static_cast<double>(out_j_) * out_dt_;
      if (to > t1 + t_tol_ || to > t_end + t_tol_) break;
      if (std::fabs(to - t1) <= t_tol_ || !solver_->dense(to, yd_.data())) {
        dense_.q = s_.q;
        dense_.v = s_.v;
        dense_.t = t1;
      } else {
        sys_.unpack(yd_.data(), to, dense_);
      }
      rec_->sample_states(dense_, ws_);
      rec_->extremes(dense_);
      ++out_j_;
    }
  }

  // Sections are step ends (the stop time); the dense output only if a stop was skipped.
  void process_sections(double t1) {
    while (ctx_.revolving) {
      const double ts = line_->time(line_->next_k);
      if (ts > t1 + t_tol_) break;
      if (std::fabs(ts - t1) <= t_tol_) {
        s_.t = ts;
        section(s_, ts, line_->next_k);
      } else if (solver_->dense(ts, yd_.data())) {
        sys_.unpack(yd_.data(), ts, dense_);
        dense_.contacts = s_.contacts;
        section(dense_, ts, line_->next_k);
      }
      ++line_->next_k;
    }
  }

  // A contact closes or opens: restart on the new branch.
  bool restart() {
    sys_.pack(s_, y_.data());
    if (solver_->reset(s_.t, y_.data())) return true;
    diverge_at(r_, ws_, s_, std::string(),
               "the stiff solver could not restart: " + solver_->last_error(), 0.0);
    r_.status = RunStatus::step_limit;
    return false;
  }

  void section(const State& at, double ts, std::int64_t k) {
    if (line_->on_section(at, ts, k, *rec_, ws_, r_)) {
      out_t0_ = ts;
      out_j_ = 1;
    }
  }

 private:
  RunContext& ctx_;
  const Model& m_;
  const RunConfig& cfg_;
  Workspace& ws_;
  RunResult& r_;
  const StiffSolverFactory factory_;
  const double t_stop_;  // [s] run end without a drive (0 with one)
  const double span_;    // [s] a revolution, or the duration
  const double t_tol_;   // [s] landing tolerance
  FirstOrderSystem sys_;
  std::unique_ptr<StiffSolver> solver_;
  std::vector<double> y_, yd_;
  State s_;
  State dense_;  // a state from the dense output
  Timeline* line_ = nullptr;
  Recorder* rec_ = nullptr;
  double out_dt_ = 0.0, out_t0_ = 0.0;  // the orbit's output grid
  std::int64_t out_j_ = 1;
};

}  // namespace

void run_implicit_steps(RunContext& ctx) {
  if (!ctx.m.reduced_blocks.empty()) {
    ctx.r.status = RunStatus::diverged;
    ctx.r.divergence.reason =
        "integrator bdf does not take a shaft-reduced model (its Jacobian assumes a diagonal "
        "mass): run the full model, or another integrator with the reduction";
    return;
  }
  const StiffSolverFactory factory = stiff_solver_factory();
  if (factory == nullptr) {
    ctx.r.status = RunStatus::diverged;
    ctx.r.divergence.reason =
        "integrator bdf needs the stiff solver library (rotordem_stiff, SUNDIALS CVODE), which "
        "this program does not link";
    return;
  }
  if (!ctx.revolving && !(ctx.cfg.duration > 0.0)) {
    ctx.r.status = RunStatus::diverged;
    ctx.r.divergence.reason = "the drive speed is zero: give a duration";
    return;
  }
  ImplicitRun run(ctx, factory);
  run.run();
}

}  // namespace rotordem::core::detail
