// Unbalances (core/forces/unbalance.h): their compile step and their pool.
#include "core/forces/unbalance.h"

#include "core/model/compile_context.h"
#include "core/model/workspace.h"

#include <cmath>

namespace rotordem::core::detail {

void CompileContext::compile_unbalances() {
  Model& m = *model;
  for (std::size_t i = 0; i < scene.unbalances.size(); ++i) {
    const UnbalanceDesc& u = scene.unbalances[i];
    const std::string p = ptr("/unbalances", i);
    const int e = lookup(u.element, p + "/element");
    bool ok = finite_nonnegative(u.mass, p + "/mass", "mass");
    ok &= finite_nonnegative(u.eccentricity, p + "/eccentricity", "eccentricity");
    if (!std::isfinite(u.phase)) {
      error(p + "/phase", "phase must be finite");
      ok = false;
    }
    if (e < 0 || !ok) continue;
    if (elements[e].spin == SpinMode::none) {
      error(p + "/element", "unbalance on \"" + u.element + "\", which does not spin");
      continue;
    }
    if (!moving(e)) {
      error(p + "/element", "unbalance on \"" + u.element + "\", which is fixed: it has no effect");
      continue;
    }
    Unbalance ub;
    ub.element = e;
    ub.me = u.mass * u.eccentricity;
    ub.phase = u.phase;
    ub.cos_phase = std::cos(u.phase);
    ub.sin_phase = std::sin(u.phase);
    m.unbalances.push_back(ub);
  }
}

}  // namespace rotordem::core::detail

namespace rotordem::core {

namespace {

// Re-synchronise the drive rotation recurrence with a direct sin/cos this often, so that
// round-off of the recurrence (~1e-16 per step) never accumulates beyond ~1e-12.
constexpr int kTrigResyncSteps = 4096;

// cos and sin of the drive phase at t, by rotation recurrence when t advances by the fixed
// step (or half of it) at constant speed; direct otherwise.
inline void drive_trig(Workspace& ws, double t, double* c, double* s) {
  if (t == ws.trig_t) {
    *c = ws.trig_c;
    *s = ws.trig_s;
    return;
  }
  const bool steady = ws.trig_t >= 0.0 && ws.drive.constant_at(ws.trig_t);
  if (steady && ws.trig_steps_since_sync < kTrigResyncSteps) {
    if (t == ws.trig_t + ws.dt) {
      const double nc = ws.trig_c * ws.rot_step_c - ws.trig_s * ws.rot_step_s;
      const double ns = ws.trig_s * ws.rot_step_c + ws.trig_c * ws.rot_step_s;
      ws.trig_c = nc;
      ws.trig_s = ns;
      ws.trig_t = t;
      ++ws.trig_steps_since_sync;
      *c = nc;
      *s = ns;
      return;
    }
    if (t == ws.trig_t + 0.5 * ws.dt) {
      *c = ws.trig_c * ws.rot_half_c - ws.trig_s * ws.rot_half_s;
      *s = ws.trig_s * ws.rot_half_c + ws.trig_c * ws.rot_half_s;
      return;
    }
  }
  const double phase = ws.drive.phase(t);
  ws.trig_c = std::cos(phase);
  ws.trig_s = std::sin(phase);
  ws.trig_t = t;
  ws.trig_steps_since_sync = 0;
  *c = ws.trig_c;
  *s = ws.trig_s;
}

}  // namespace

void add_unbalance_forces(const Model& m, const ForceFrame& fr, Workspace& ws, Eigen::VectorXd& f) {
  if (m.unbalances.empty()) return;
  double cd = 1.0, sd = 0.0;
  if (m.has_driven) drive_trig(ws, fr.t, &cd, &sd);
  const double a_drive = ws.drive.accel(fr.t);
  for (const Unbalance& u : m.unbalances) {
    double c = 0.0, s = 0.0, w = 0.0, a = 0.0;
    if (m.spin[u.element] == SpinMode::driven) {
      c = cd * u.cos_phase - sd * u.sin_phase;
      s = sd * u.cos_phase + cd * u.sin_phase;
      w = fr.w_drive;
      a = a_drive;
    } else {  // free spin (compile() rejects unbalance on non-spinning elements)
      const double theta = fr.q[m.spin_dof[u.element]] + u.phase;
      c = std::cos(theta);
      s = std::sin(theta);
      w = fr.v[m.spin_dof[u.element]];
      a = ws.spin_accel[u.element];
    }
    double fx = 0.0, fy = 0.0;
    unbalance_force(u, c, s, w, a, &fx, &fy);
    add_force(m, u.element, fx, fy, f);
  }
}

}  // namespace rotordem::core
