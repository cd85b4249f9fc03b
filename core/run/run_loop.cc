#include "core/run/run_loop.h"

#include <cmath>
#include <sstream>

#include "core/run/stability.h"

namespace rotordem::core::detail {

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

void hermite(const State& a, const State& b, double theta, Eigen::VectorXd& q, Eigen::VectorXd& v) {
  const double h = b.t - a.t;
  const double t2 = theta * theta, t3 = t2 * theta;
  q = (2 * t3 - 3 * t2 + 1) * a.q + (t3 - 2 * t2 + theta) * h * a.v + (-2 * t3 + 3 * t2) * b.q +
      (t3 - t2) * h * b.v;
  v = ((6 * t2 - 6 * theta) / h) * a.q + (3 * t2 - 4 * theta + 1) * a.v +
      ((-6 * t2 + 6 * theta) / h) * b.q + (3 * t2 - 2 * theta) * b.v;
}

double reference_omega(const Model& m, double omega, double duration) {
  if (omega > 0.0) return omega;
  const StepLimits lim = estimate_step(m, 0.0, 1.0, IntegratorKind::leapfrog);
  if (std::isfinite(lim.dt_stable) && lim.dt_stable > 0.0) return 1.0 / lim.dt_stable;
  return duration > 0.0 ? 1.0 / duration : 1.0;
}

void finish_result(const RunContext& ctx, const State& s) {
  RunResult& r = ctx.r;
  const Workspace& ws = ctx.ws;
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
      std::chrono::duration<double>(std::chrono::steady_clock::now() - ctx.wall_start).count();
  if (ctx.hooks.progress && r.status == RunStatus::completed) ctx.hooks.progress(1.0);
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

}  // namespace rotordem::core::detail
