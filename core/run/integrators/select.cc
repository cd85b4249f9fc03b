#include "core/run/integrators/select.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/run/integrators/implicit.h"
#include "core/run/stability.h"

namespace rotordem::core {

namespace {

// Flexible bending links in a chain from which the scene counts as multi-span.
constexpr int kMultiSpanLinks = 3;
// Steps per revolution that RK4's stability alone needs beyond which a smooth scene is stiff.
constexpr double kStiffSteps = 1000.0;

// Implicit BDF cost model (evaluations per revolution, in units of one force evaluation): steps
// per revolution that the accuracy needs on the film rotors measured in tests/bench (light and
// heavy journal rotor: 150-400 at tolerance 1e-6), Newton iterations per step, and a Jacobian
// (2 evaluations per column colour) every kBdfStepsPerJacobian steps (CVODE's default reuse);
// the dense LU is counted as n^3/3 flops against kFlopsPerEvaluationPerDof flops per evaluation
// and DOF. BDF is chosen when the explicit method's stability-bound cost is kBdfAdvantage times
// this estimate (the margin covers the model's uncertainty: BDF's Poincare map is not exactly
// periodic either, so it is taken only where it clearly wins). Since the Schur-complement solve
// and the constant linear Jacobian (stiff/second_order_solver.h, implicit.h) the linear algebra
// and the Jacobian cost less than counted here; the model is kept: its weak part is the step
// count, 2500-9800 steps/rev on turbine_generator.json (impact-excited shaft modes), where bdf
// measured 3.6-5.8x slower than the leapfrog this model keeps there (tests/bench/README.md).
constexpr double kBdfStepsPerRevolution = 400.0;
constexpr double kBdfEvaluationsPerStep = 1.5;
constexpr double kBdfStepsPerJacobian = 20.0;
constexpr double kFlopsPerEvaluationPerDof = 200.0;
constexpr double kBdfAdvantage = 3.0;

// The flexible-link bound below: the pair counts as unreachable only when the journals' reach
// plus this many times the bounded relative deflection is still inside the gap.
constexpr double kFlexibleReachMargin = 10.0;
// Highest harmonic of the running speed the journals' motion is taken to carry (half-frequency
// whirl, 1X, 2X, 3X), and the largest fraction of the links' natural frequency it may reach for
// the quasi-static bound to hold.
constexpr double kJournalHarmonic = 3.0;
constexpr double kQuasiStaticFraction = 0.5;

// Offset of the pair's rest geometry against the bearing's: (inner - journal) - (outer - housing).
double rest_offset(const Model& m, const ContactPair& c, const Bearing& b) {
  const Vec2& ro = m.rest_position[c.outer];
  const Vec2& rh = m.rest_position[b.housing];
  const Vec2& ri = m.rest_position[c.inner];
  const Vec2& rj = m.rest_position[b.journal];
  return std::hypot((ri[0] - rj[0]) - (ro[0] - rh[0]), (ri[1] - rj[1]) - (ro[1] - rh[1]));
}

// The fixed-housing bearing of journal element j, or null.
const Bearing* bearing_of_journal(const Model& m, int j) {
  for (const Bearing& b : m.bearings) {
    if (b.journal == j && m.dof[b.housing] < 0) return &b;
  }
  return nullptr;
}

// True when pair c cannot close while every oil film holds: its inner element moves with a
// journal (same rigid body) whose bearing clearance is smaller than the pair's gap, and both
// outer rings are fixed at the same centre.
bool unreachable(const Model& m, const ContactPair& c) {
  if (c.bearing >= 0) return true;  // the metal contact of a bearing: closes only if the film breaks
  const int d = m.dof[c.inner];
  if (d < 0 || m.dof[c.outer] >= 0) return false;
  for (const Bearing& b : m.bearings) {
    if (m.dof[b.journal] != d || m.dof[b.housing] >= 0) continue;
    if (b.clearance + rest_offset(m, c, b) < c.gap) return true;
  }
  return false;
}

// True when pair c cannot close at drive speed omega while the films hold although its inner
// element is a separate body: it hangs only on flexible bending links from journals in
// fixed-housing bearings (the paper's rotor on K_E springs), well below the links' natural
// frequency. Relative to its journals the element obeys m x'' + c x' + K x = F - m x_j'', with F
// its unbalance and weight and |x_j''| <= reach (3 omega)^2 (the journals stay within their
// clearance, their motion taken as harmonics up to 3X); below half the natural frequency
// sqrt(K/m) the deflection is at most |F + m reach (3 omega)^2| / K / (1 - (3 omega)^2 m / K).
bool unreachable_through_links(const Model& m, const ContactPair& c, double omega) {
  const int i = c.inner;
  if (m.dof[i] < 0 || m.dof[c.outer] >= 0 || !m.shafts.empty() || !(omega > 0.0)) return false;
  for (const SupportSpring& sp : m.supports) {
    if (sp.element == i) return false;
  }
  double k = 0.0, reach = 0.0;
  for (const BendingLink& l : m.bending) {
    if (l.a != i && l.b != i) continue;
    const int j = l.a == i ? l.b : l.a;
    const Bearing* b = bearing_of_journal(m, j);
    if (b == nullptr || m.dof[j] < 0 || m.dof[j] == m.dof[i]) return false;
    k += l.k;
    reach = std::max(reach, b->clearance + rest_offset(m, c, *b));
  }
  if (!(k > 0.0)) return false;
  const double mass = m.mass[i];
  const double w_top = kJournalHarmonic * omega;
  const double ratio2 = w_top * w_top * mass / k;  // (w_top / natural frequency)^2
  if (!(ratio2 < kQuasiStaticFraction * kQuasiStaticFraction)) return false;
  double force = mass * std::hypot(m.gravity[0], m.gravity[1]) + mass * reach * w_top * w_top;
  for (const Unbalance& u : m.unbalances) {
    if (u.element == i) force += std::fabs(u.me) * omega * omega;
  }
  const double deflection = force / k / (1.0 - ratio2);
  return reach + kFlexibleReachMargin * deflection < c.gap;
}

// The BDF cost model: force evaluations per revolution, the dense linear algebra included.
double bdf_evaluations_per_revolution(const Model& m) {
  const double n = 2.0 * m.num_dof;
  // Column colours of the finite-difference Jacobian: at most num_dof (no colouring assumed).
  const double jacobian = 2.0 * m.num_dof;
  const double lu = n * n * n / 3.0 / (kFlopsPerEvaluationPerDof * std::max(1, m.num_dof));
  return kBdfStepsPerRevolution *
         (kBdfEvaluationsPerStep + (jacobian + lu) / kBdfStepsPerJacobian + n * n /
                                   (kFlopsPerEvaluationPerDof * std::max(1, m.num_dof)));
}

}  // namespace

const char* regime_name(SceneRegime regime) {
  switch (regime) {
    case SceneRegime::oil_film:
      return "oil film";
    case SceneRegime::rub:
      return "rub";
    case SceneRegime::multi_span:
      return "multi-span";
    case SceneRegime::structural:
      return "structural";
  }
  return "";
}

SceneRegime scene_regime(const Model& m, double omega) {
  int flexible = 0;
  for (const BendingLink& l : m.bending) {
    if (m.dof[l.a] >= 0 && m.dof[l.b] >= 0) ++flexible;
  }
  if (!m.shafts.empty() || flexible >= kMultiSpanLinks) return SceneRegime::multi_span;
  for (const ContactPair& c : m.contacts) {
    if (!unreachable(m, c) && !unreachable_through_links(m, c, omega)) return SceneRegime::rub;
  }
  return m.bearings.empty() ? SceneRegime::structural : SceneRegime::oil_film;
}

IntegratorChoice choose_integrator(const Model& m, const RunConfig& cfg, double omega) {
  IntegratorChoice out;
  out.regime = scene_regime(m, omega);
  if (!(omega > 0.0)) {
    out.kind = IntegratorKind::leapfrog;
    out.reason = "no drive speed (contact and friction micro-tests): leapfrog at its stability step "
                 "resolves the contact; dopri5 lets an undamped stuck tangential spring ring at the "
                 "friction limit (tests/core/contact_test.cc, LaunchedDisk)";
    return out;
  }
  if (cfg.dt > 0.0 || cfg.steps_per_revolution > 0) {
    out.kind = IntegratorKind::leapfrog;
    out.reason = "a fixed step was given: leapfrog (second order, one evaluation per step)";
    return out;
  }
  switch (out.regime) {
    case SceneRegime::rub: {
      // Without tangential springs there is no contact history for BDF to freeze over a step
      // (implicit.h): its sections are step ends and every contact onset and separation is
      // located by root finding with a restart, so a periodic rubbing orbit gives a periodic
      // map. dopri5's step sequence differs from revolution to revolution and scatters the
      // points of a stable rubbing orbit (1e-4 delta on the rub Jeffcott with gravity at
      // 1.20 omega_n), which the period test reads as quasi-periodic
      // (tests/stiff/rub_gravity_test.cc).
      bool history = false;
      for (const ContactPair& c : m.contacts) {
        if (!unreachable(m, c) && !unreachable_through_links(m, c, omega) && c.tangential_spring) {
          history = true;
        }
      }
      if (!history && stiff_solver_factory() != nullptr && m.reduced_blocks.empty()) {
        out.kind = IntegratorKind::bdf;
        out.reason = std::string("rub without tangential springs: implicit BDF (") +
                     stiff_solver_name() +
                     "), sections at step ends and every contact onset and separation located "
                     "by root finding, so a periodic rubbing orbit has a periodic Poincare map";
        break;
      }
      out.kind = IntegratorKind::dopri5;
      out.reason = "rub: dopri5 locates each contact onset and spends its steps in the impacts "
                   "(4x fewer evaluations than leapfrog at equal Poincare error, intermittent rub)";
      break;
    }
    case SceneRegime::oil_film:
    case SceneRegime::multi_span:
    case SceneRegime::structural: {
      // Stiff (stability, not accuracy, sets the step): leapfrog has the largest stable step
      // per evaluation (2/omega against RK4's 2.83/omega for 4 evaluations); an implicit BDF
      // step is not bounded by stability at all: it wins when the explicit stability cost is
      // well above its accuracy cost (cost model above).
      const double period = 2.0 * std::numbers::pi / omega;
      const StepLimits rk4 = estimate_step(m, omega, 0.5, IntegratorKind::rk4);
      const StepLimits lf = estimate_step(m, omega, 0.5, IntegratorKind::leapfrog);
      const double explicit_cost = std::min(std::isfinite(rk4.dt) ? 4.0 * period / rk4.dt : 0.0,
                                            std::isfinite(lf.dt) ? period / lf.dt : 0.0);
      const double bdf_cost = bdf_evaluations_per_revolution(m);
      // A shaft-reduced model has a dense mass the BDF Jacobian does not take (implicit.h).
      if (stiff_solver_factory() != nullptr && m.reduced_blocks.empty() && std::isfinite(rk4.dt) &&
          period / rk4.dt > kStiffSteps && explicit_cost > kBdfAdvantage * bdf_cost) {
        // The fastest eigenvalue of the linearised system (film damping over journal mass,
        // shaft modes) from RK4's stability limit: |lambda| ~ 2.8 / dt_stable.
        const double lambda = 2.8 / rk4.dt_stable;
        out.kind = IntegratorKind::bdf;
        out.reason = std::string(regime_name(out.regime)) + ": stiff (fastest eigenvalue ~" +
                     std::to_string(static_cast<long long>(lambda)) + " 1/s, " + rk4.limited_by +
                     "; RK4 would need " + std::to_string(static_cast<long long>(period / rk4.dt)) +
                     " steps/rev for stability alone, ~" +
                     std::to_string(static_cast<long long>(explicit_cost)) +
                     " evaluations/rev explicit against ~" +
                     std::to_string(static_cast<long long>(bdf_cost)) +
                     " for BDF): implicit BDF (" + stiff_solver_name() +
                     "), steps set by accuracy alone";
        break;
      }
      if (std::isfinite(rk4.dt) && period / rk4.dt > kStiffSteps && lf.dt > 0.25 * rk4.dt) {
        out.kind = IntegratorKind::leapfrog;
        out.reason = std::string(regime_name(out.regime)) + ": stiff (RK4 would need " +
                     std::to_string(static_cast<int>(period / rk4.dt)) +
                     " steps/rev for stability alone): leapfrog, the largest stable step per "
                     "evaluation, with the same h vs h/2 accuracy check";
        break;
      }
      out.kind = IntegratorKind::rk4;
      out.reason = std::string(regime_name(out.regime)) +
                   ": smooth forces; RK4 with the fixed step that meets the tolerance (h vs h/2 "
                   "pilot) is 4th order, and its Poincare map is exactly periodic (an adaptive "
                   "step sequence adds noise that near a flip reads as Period-2)";
      break;
    }
  }
  return out;
}

}  // namespace rotordem::core
