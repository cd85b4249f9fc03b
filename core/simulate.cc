#include "core/simulate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/dynamics.h"
#include "core/integrators/integrator.h"
#include "core/stability.h"
#include "core/workspace.h"

namespace rotordem::core {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Refinements allowed before a run that keeps asking for smaller steps is called diverged
// (2^12: a step 4096 times smaller than the start).
constexpr int kMaxRefinements = 12;
// A step "lands" on a section time within this fraction of a step (round-off only).
constexpr double kLandingTolerance = 1e-7;
// Cancellation and progress are looked at every this many steps.
constexpr std::int64_t kPollSteps = 4096;
// Steps per revolution are capped: beyond this a run is not a sensible request.
constexpr double kMaxStepsPerRevolution = 1e7;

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
      for (std::size_t i = 0; i < orbit_.size(); ++i) push_orbit(r_.orbits[i], orbit_[i], s, ws);
      for (std::size_t i = 0; i < r_.contacts.size(); ++i) {
        const ContactEval& ev = ws.contact_eval[i];
        ContactSeries& c = r_.contacts[i];
        c.t.push_back(s.t - dt);
        c.normal_force.push_back(ev.normal_force);
        c.tangential_force.push_back(ev.tangential_force);
        c.penetration.push_back(std::max(ev.penetration, 0.0));
        c.phase.push_back(static_cast<std::int8_t>(ev.phase));
      }
      for (std::size_t i = 0; i < r_.bearings.size(); ++i) {
        const FilmEval& ev = ws.film_eval[i];
        BearingSeries& b = r_.bearings[i];
        b.t.push_back(s.t - dt);
        b.force_x.push_back(ev.fx);
        b.force_y.push_back(ev.fy);
        b.eccentricity.push_back(ev.eccentricity);
      }
    }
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
      x.max_radius = std::max(x.max_radius, std::hypot(px - m_.rest_position[e][0],
                                                       py - m_.rest_position[e][1]));
    }
    for (std::size_t i = 0; i < rub_.size(); ++i) {
      const ContactEval& ev = ws.contact_eval[i];
      Rub& rb = rub_[i];
      const bool in = ev.penetration > 0.0;
      if (in && !rb.in_contact) {
        ++rb.impacts;
        rb.impulse_current = 0.0;
      }
      if (!in && rb.in_contact) rb.impulse_total += rb.impulse_current;
      rb.in_contact = in;
      if (in) {
        rb.contact_time += dt;
        if (ev.phase == ContactPhase::slip) rb.slip_time += dt;
        rb.impulse_current += ev.normal_force * dt;
        rb.peak_force = std::max(rb.peak_force, ev.normal_force);
        rb.peak_penetration = std::max(rb.peak_penetration, ev.penetration);
      }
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

RunResult simulate(const Model& m, const RunConfig& cfg, const State* start, const RunHooks& hooks) {
  const auto wall_start = std::chrono::steady_clock::now();
  RunResult r;
  const double rpm = cfg.speed_rpm.value_or(m.drive.speed_rpm);
  r.speed_rpm = rpm;
  const double omega = rpm_to_rad_s(rpm);
  const bool revolving = omega > 0.0;
  const double period = revolving ? kTwoPi / omega : 0.0;

  Workspace ws(m);
  ws.drive.omega_run = omega;
  ws.drive.omega_start = rpm_to_rad_s(m.drive.run_up_from_rpm);
  ws.drive.ramp_time = m.drive.run_up_duration;

  IntegratorKind kind = cfg.integrator;
  if (kind == IntegratorKind::automatic || kind == IntegratorKind::dopri5) {
    kind = IntegratorKind::leapfrog;  // TODO(issue 6): automatic selection and dopri5
  }
  r.integrator = integrator_name(kind);

  // ---- the step ----
  const bool auto_dt = cfg.dt <= 0.0 && cfg.steps_per_revolution <= 0;
  const double safety = cfg.safety_factor > 0.0 ? cfg.safety_factor : 0.5;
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
    const StepLimits lim = estimate_step(m, omega, safety);
    r.step_limited_by = lim.limited_by;
    if (revolving) {
      const double n = std::isfinite(lim.dt) ? std::ceil(period / lim.dt) : 0.0;
      spr = static_cast<int>(std::min(std::max<double>(n, cfg.min_steps_per_revolution),
                                      kMaxStepsPerRevolution));
      dt_nominal = period / spr;
    } else {
      dt_nominal = std::isfinite(lim.dt) ? lim.dt : cfg.duration / 1000.0;
    }
  }
  if (!(dt_nominal > 0.0) || !std::isfinite(dt_nominal)) {
    r.status = RunStatus::diverged;
    r.divergence.reason = "no time step could be chosen (no drive speed, no duration, no stiffness)";
    return r;
  }

  State s = start ? *start : initial_state(m, cfg);
  State backup = s;
  // A given start state may come from another speed or step: the leapfrog's half-step
  // velocity is always rebuilt from (q, v) (second-order start).
  start_integration(m, kind, dt_nominal, s, ws, false);
  auto apply_bounds = [&](double dt) {
    const ResolutionBounds b = resolution_bounds(m, omega, dt, safety);
    ws.film_eccentricity_bound = b.film_eccentricity;
    ws.penetration_bound = b.penetration;
  };
  apply_bounds(dt_nominal);
  r.dt = dt_nominal;
  r.steps_per_revolution = spr;

  // ---- the time line: sections k = 0, 1, ... at drive phase section_phase + 2 pi k ----
  const double phase0 = cfg.section_phase - kTwoPi * std::floor(cfg.section_phase / kTwoPi);
  auto section_time = [&](std::int64_t k) {
    return ws.drive.time_of_phase(phase0 + kTwoPi * static_cast<double>(k));
  };
  const std::int64_t discard = revolving ? std::llround(std::max(0.0, cfg.discard_revolutions)) : 0;
  const std::int64_t keep = revolving ? std::max<std::int64_t>(1, std::llround(cfg.revolutions)) : 0;
  std::int64_t next_k = 0;
  while (revolving && section_time(next_k) < s.t - kLandingTolerance * dt_nominal) ++next_k;
  const std::int64_t first_k = next_k;            // sections are counted from the start state
  const std::int64_t discard_k = first_k + discard;
  std::int64_t record_k = discard_k;               // first recorded section
  const double max_discard = hooks.transient_done ? std::max(hooks.max_discard_revolutions,
                                                             static_cast<double>(discard))
                                                  : static_cast<double>(discard);
  bool recording = !revolving;
  if (revolving && hooks.transient_done) record_k = -1;  // decided by the monitor
  const double t_stop_fixed = revolving ? 0.0 : std::max(cfg.duration, 0.0);
  if (!revolving && !(t_stop_fixed > 0.0)) {
    r.status = RunStatus::diverged;
    r.divergence.reason = "the drive speed is zero: give a duration";
    return r;
  }

  Recorder rec(m, cfg, spr, r);
  r.record_start_time = s.t;
  double seg_t0 = s.t, seg_dt = dt_nominal;
  std::int64_t seg_step0 = s.step;
  int refinements = 0;
  std::vector<bool> warned_fixed(4, false);
  const bool need_backup_always = !m.contacts.empty();

  auto set_dt = [&](double dt) {
    if (dt == ws.dt) return;
    start_integration(m, kind, dt, s, ws, false);
    seg_t0 = s.t;
    seg_step0 = s.step;
    seg_dt = dt;
  };
  auto revolution_of = [&](double t) { return revolving ? ws.drive.phase(t) / kTwoPi : 0.0; };
  auto diverge = [&](const std::string& element, const std::string& reason, double suggested) {
    r.status = RunStatus::diverged;
    r.divergence.time = s.t;
    r.divergence.revolution = revolution_of(s.t);
    r.divergence.element = element;
    r.divergence.reason = reason;
    r.divergence.suggested_dt = suggested;
  };

  // What happens at section k (state qs, vs at time ts): maybe start recording, record.
  auto on_section = [&](const State& at, double ts, std::int64_t k) {
    if (!recording) {
      bool start_now = false;
      if (record_k == -2) {
        start_now = true;  // restart after a refinement
      } else if (hooks.transient_done) {
        if (k >= discard_k) {
          if (static_cast<double>(k - first_k) >= max_discard) {
            start_now = true;
            if (max_discard > static_cast<double>(discard)) {
              r.warnings.push_back("transient not converged after " + fmt(max_discard) +
                                   " revolutions: recording anyway");
            }
          } else {
            start_now = hooks.transient_done(static_cast<int>(k), at);
          }
        }
      } else {
        start_now = k >= record_k;
      }
      if (start_now) {
        recording = true;
        record_k = k;
        rec.clear();
        rec.begin(at, ws);
        r.record_start_time = ts;
      }
    }
    if (recording && k < record_k + keep) rec.section(at.q, at.v, ts);
  };
  State at_section = s;
  auto process_sections = [&](bool have_previous) {
    while (revolving) {
      const double ts = section_time(next_k);
      if (ts > s.t + kLandingTolerance * ws.dt) break;
      if (std::fabs(ts - s.t) <= kLandingTolerance * ws.dt) {
        on_section(s, ts, next_k);
      } else if (have_previous) {
        at_section.t = ts;
        at_section.contacts = s.contacts;
        hermite(backup, s, (ts - backup.t) / (s.t - backup.t), at_section.q, at_section.v);
        on_section(at_section, ts, next_k);
      }
      ++next_k;
    }
  };
  if (revolving) {
    recording = false;
    if (!hooks.transient_done) record_k = discard_k;
    process_sections(false);  // a section at the very start
  } else {
    rec.begin(s, ws);
  }

  std::int64_t polls = 0;
  while (true) {
    // ---- termination ----
    if (revolving) {
      if (recording && s.t >= section_time(record_k + keep) - kLandingTolerance * ws.dt) break;
    } else if (s.t >= t_stop_fixed - kLandingTolerance * ws.dt) {
      break;
    }
    // ---- the step length: land on the next section at steady speed ----
    double dt = dt_nominal;
    const bool steady = ws.drive.constant_at(s.t);
    if (revolving && steady) {
      const double remaining = section_time(next_k) - s.t;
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
      double wanted = 0.5 * ws.dt;
      if (why == RefineReason::impact) wanted = std::min(wanted, value / kStepsPerImpact);
      if (auto_dt && refinements < kMaxRefinements) {
        ++refinements;
        if (why == RefineReason::impact) s = backup;  // reject the overshooting step
        const double old_dt = dt_nominal;
        if (revolving) {
          spr = static_cast<int>(std::min(std::max(2.0 * spr, std::ceil(period / wanted)),
                                          kMaxStepsPerRevolution));
          dt_nominal = period / spr;
        } else {
          dt_nominal = std::min(0.5 * dt_nominal, wanted);
        }
        apply_bounds(dt_nominal);
        rec.retune(spr);
        r.warnings.push_back("step refined at t = " + fmt(s.t) + " s (" + refine_name(why) + ", " +
                             where + "): dt " + fmt(old_dt) + " -> " + fmt(dt_nominal) + " s");
        if (recording) {  // every recorded sample must come from the final step
          recording = false;
          record_k = -2;  // restart at the next section
        }
        seg_t0 = s.t;
        seg_step0 = s.step;
        seg_dt = ws.dt;
        if (why == RefineReason::impact) continue;
      } else if (auto_dt) {
        diverge(m.element_names[why == RefineReason::film ? m.bearings[index].journal
                                                          : m.contacts[index].inner],
                std::string("the step cannot be refined further: ") + refine_name(why) + " at " +
                    where,
                wanted);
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
        diverge(m.element_names[c.inner],
                "penetration of contact " + c.name + " beyond " + fmt(c.max_penetration) +
                    " m: the contact cannot carry the load (stiffer law or smaller step)",
                0.25 * ws.dt);
      } else {
        diverge(ws.fault_element >= 0 ? m.element_names[ws.fault_element] : std::string(),
                "non-finite state (numerical instability)", 0.25 * ws.dt);
      }
      if (backed_up) s = backup;
      break;
    }
    s.t = seg_t0 + static_cast<double>(s.step - seg_step0) * seg_dt;  // exact grid, no drift

    if (recording) rec.step(s, ws, ws.dt);
    process_sections(backed_up);

    if (++polls % kPollSteps == 0) {
      if (hooks.cancel && hooks.cancel->load(std::memory_order_relaxed)) {
        r.status = RunStatus::cancelled;
        break;
      }
      if (hooks.progress) {
        const std::int64_t end_k = (record_k >= 0 ? record_k : discard_k) + keep;
        hooks.progress(revolving ? std::min(1.0, static_cast<double>(next_k - first_k) /
                                                     static_cast<double>(end_k - first_k))
                                 : s.t / t_stop_fixed);
      }
    }
  }

  rec.finish(static_cast<double>(keep));
  r.steps = s.step;
  r.force_evaluations = ws.force_evaluations;
  r.end_time = s.t;
  r.dt = dt_nominal;
  r.steps_per_revolution = spr;
  if (ws.film_clamped_evaluations > 0) {
    r.warnings.push_back("oil film evaluated at max_film_eccentricity in " +
                         std::to_string(ws.film_clamped_evaluations) +
                         " force evaluations (the journal came closer to the wall)");
  }
  r.final_state = s;
  r.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (hooks.progress && r.status == RunStatus::completed) hooks.progress(1.0);
  return r;
}

}  // namespace rotordem::core
