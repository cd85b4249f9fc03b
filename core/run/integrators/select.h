// What `integrator: automatic` runs: the cheapest method for the scene at the requested
// accuracy, from the work-precision measurements of tests/bench/ (README.md there has the
// tables and the figures behind every rule below).
//
// The scene is put into one regime from the compiled model alone (no trial run):
//   oil_film         bearings and no contact that can close while the films hold (a contact
//                    on a rigid body whose journals sit in bearings of smaller clearance is
//                    unreachable; so is one on a body hung on stiff bending links from such
//                    journals when a bound on the links' deflection, with a margin of 10, keeps
//                    it inside the gap; so is the metal contact of a bearing, which only closes
//                    when the film breaks)
//   rub              a reachable contact pair (intermittent or persistent rub: both need the
//                    same machinery, see the rules)
//   multi_span       a continuous shaft or a chain of flexible bending links (structural modes
//                    far above the running speed)
//   structural       none of these (e.g. a Jeffcott rotor without rub)
// and the rule per regime is in select.cc (choose_integrator) with the measured reason:
//   rub                         dopri5 (contact-onset location, steps where the impacts are)
//   oil film, multi-span, ...   RK4 with an accuracy-checked fixed step (exactly periodic
//                               Poincare map); leapfrog when stiff (RK4 would need > 1000
//                               steps/rev for stability alone: a stiff shaft)
// A user who gives a step (dt or steps_per_revolution) with `automatic` gets the fixed-step
// method of the regime at that step: a step is a request for a fixed-step method.
#pragma once

#include <string>

#include "core/model/model.h"
#include "core/run/run.h"

namespace rotordem::core {

enum class SceneRegime { oil_film, rub, multi_span, structural };

struct IntegratorChoice {
  IntegratorKind kind = IntegratorKind::leapfrog;
  SceneRegime regime = SceneRegime::structural;
  std::string reason;  // one line: the regime and why this method
};

const char* regime_name(SceneRegime regime);

// The regime of a compiled scene at drive speed omega [rad/s].
SceneRegime scene_regime(const Model& m, double omega);

// The method `automatic` uses for `cfg` (cfg.integrator is ignored) at drive speed omega.
IntegratorChoice choose_integrator(const Model& m, const RunConfig& cfg, double omega);

}  // namespace rotordem::core
