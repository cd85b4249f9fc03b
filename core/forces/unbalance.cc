// Unbalances (core/forces/unbalance.h): their compile step.
#include "core/model/compile_context.h"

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
