// simulate(): sets up a run (speed, drive, method) and hands it to the run loop of the
// method's family (core/run/run_loop.h); initial_state(); RevolutionAdvancer.
#include "core/run/simulate.h"

#include <cassert>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "core/run/integrators/dopri5.h"
#include "core/run/integrators/implicit.h"
#include "core/run/integrators/integrator.h"
#include "core/run/integrators/select.h"
#include "core/run/integrators/traits.h"
#include "core/run/run_loop.h"

namespace rotordem::core {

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
  period_ = detail::kTwoPi / omega;
  dt_ = period_ / steps_;
  h_ = detail::kAdaptiveInitialStepFraction * period_;
  if (kind_ == IntegratorKind::dopri5) {
    set_error_weights(m, tolerance > 0.0 ? tolerance : detail::kDefaultTolerance,
                      error_length_scale(m), omega, ws_);
    ws_.set_step(0.0);
  }
  if (kind_ == IntegratorKind::bdf && stiff_solver_factory() != nullptr) {
    ws_.set_step(0.0);
    const double tol = tolerance > 0.0 ? tolerance : detail::kDefaultTolerance;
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
    opt.h_max = detail::kAdaptiveMaxStepFraction * period_;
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
      if (t >= t_end - detail::kLandingTolerance * detail::kAdaptiveMinStepFraction * period_) {
        break;
      }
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
  detail::AdaptiveControl control;
  control.h = h_;
  control.h_max = detail::kAdaptiveMaxStepFraction * period_;
  control.h_min = detail::kAdaptiveMinStepFraction * period_;
  control.t_tol = detail::kLandingTolerance * control.h_min;
  while (s.t < t_end - control.t_tol) {
    const detail::AdaptiveStepResult r =
        detail::try_adaptive_step(m_, s, ws_, control, t_end, /*check_penetration=*/false);
    switch (r.outcome) {
      case detail::AdaptiveOutcome::accepted:
        replay_.push_back(r.h);
        if (!r.land) control.h = r.h_next;
        break;
      case detail::AdaptiveOutcome::rejected:
      case detail::AdaptiveOutcome::truncated:
        break;
      case detail::AdaptiveOutcome::step_too_small:
      case detail::AdaptiveOutcome::penetration:
        h_ = control.h;
        return false;
    }
  }
  h_ = control.h;
  return true;
}

namespace {

// The run loop of the method's family.
void run_loop(detail::RunContext& ctx) {
  switch (integrator_traits(ctx.kind).loop) {
    case RunLoop::fixed_step:
      detail::run_fixed_steps(ctx);
      break;
    case RunLoop::adaptive:
      detail::run_adaptive_steps(ctx);
      break;
    case RunLoop::implicit:
      detail::run_implicit_steps(ctx);
      break;
    case RunLoop::none:
      assert(false && "choose_integrator() returns a method");
      ctx.r.status = RunStatus::diverged;
      ctx.r.divergence.reason =
          std::string("no run loop for integrator ") + integrator_name(ctx.kind);
      break;
  }
}

}  // namespace

RunResult simulate(const Model& m, const RunConfig& cfg, const State* start, const RunHooks& hooks) {
  RunResult r;
  Workspace ws(m);
  IntegratorKind kind = cfg.integrator;
  detail::RunContext ctx{m,  cfg, start, hooks, kind, 0.0, 0.0, 0.0, false,
                         std::chrono::steady_clock::now(), ws, r, detail::StopCheck{hooks}};
  // ---- the speed and the drive ----
  ctx.rpm = cfg.speed_rpm.value_or(m.drive.speed_rpm);
  r.speed_rpm = ctx.rpm;
  ctx.omega = rpm_to_rad_s(ctx.rpm);
  ctx.revolving = ctx.omega > 0.0;
  ctx.period = ctx.revolving ? detail::kTwoPi / ctx.omega : 0.0;
  ws.drive.omega_run = ctx.omega;
  ws.drive.omega_start = rpm_to_rad_s(m.drive.run_up_from_rpm);
  ws.drive.ramp_time = m.drive.run_up_duration;
  // ---- the method ----
  if (cfg.integrator == IntegratorKind::automatic) {
    const IntegratorChoice choice = choose_integrator(m, cfg, ctx.omega);
    kind = choice.kind;
    r.integrator_reason = choice.reason;
  } else {
    r.integrator_reason = "requested";
  }
  ctx.kind = kind;
  r.integrator = kind;
  // ---- the run loop of its family ----
  run_loop(ctx);
  // ---- automatic never ends on a step limit of its explicit method while an implicit one
  // exists: the run is repeated with bdf (a budget of its own), and says so ----
  if (cfg.integrator == IntegratorKind::automatic && r.status == RunStatus::step_limit &&
      integrator_traits(kind).loop != RunLoop::implicit && stiff_solver_factory() != nullptr &&
      m.reduced_blocks.empty()) {
    const std::string first =
        std::string(integrator_name(kind)) + ": " + r.divergence.reason;
    RunResult again;
    again.speed_rpm = r.speed_rpm;
    again.integrator = IntegratorKind::bdf;
    again.integrator_reason = r.integrator_reason + "; switched to bdf after " + first;
    Workspace ws2(m);
    ws2.drive = ws.drive;
    detail::RunContext retry{m,   cfg,       start,     hooks, IntegratorKind::bdf,
                             ctx.rpm, ctx.omega, ctx.period, ctx.revolving,
                             ctx.wall_start, ws2, again,
                             detail::StopCheck{hooks}};
    run_loop(retry);
    again.force_evaluations += r.force_evaluations;
    return again;
  }
  return r;
}

}  // namespace rotordem::core
