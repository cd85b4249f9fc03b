// One table of integrator traits: what the run loop, the step selection, the cost estimate and
// the API need to know about each method. Indexed by IntegratorKind.
//
// A new method is a row here plus its step in its own file; a method that needs a run loop of
// its own (an implicit multistep solver, say) adds a RunLoop value and its loop function in
// core/run/ (see core/run/run_loop.h): simulate() dispatches on `loop` with a switch, so the
// compiler names the one place to add it.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>
#include <utility>

#include "core/run/run.h"

namespace rotordem::core {

// Which run loop drives a method (core/run/run_loop.h).
enum class RunLoop {
  none,        // `automatic`: resolved to a method (select.h) before a run starts
  fixed_step,  // core/run/fixed_step.cc: a step of dt on the revolution grid, step()
  adaptive,    // core/run/adaptive_step.cc: error-controlled steps with dense output
  implicit,    // core/run/implicit_step.cc: the stiff solver's own steps (integrators/implicit.h)
};

struct IntegratorTraits {
  IntegratorKind kind;
  std::string_view name;      // as in the JSON ("numerics.integrator", the run's "integrator")
  RunLoop loop;
  int order;                  // order of accuracy on this scene's forces (central differences
                              // are first order once forces depend on the velocity,
                              // docs/physics.md §4.3); 0 for `automatic`
  int evaluations_per_step;   // force evaluations per (accepted) step (dopri5: 7 stages, FSAL)
  bool half_step_velocity;    // keeps State::v_half (the leapfrog family)
  std::string_view summary;   // one line for documentation and error messages
};

inline constexpr std::array kIntegrators{
    IntegratorTraits{IntegratorKind::automatic, "automatic", RunLoop::none, 0, 0, false,
                     "the cheapest method for the scene (core/run/integrators/select.h)"},
    IntegratorTraits{IntegratorKind::central_difference, "central_difference",
                     RunLoop::fixed_step, 1, 1, true,
                     "the paper's central differences, eq. (33)-(36)"},
    IntegratorTraits{IntegratorKind::leapfrog, "leapfrog", RunLoop::fixed_step, 2, 1, true,
                     "central differences with a predicted velocity for velocity-dependent "
                     "forces"},
    IntegratorTraits{IntegratorKind::rk4, "rk4", RunLoop::fixed_step, 4, 4, false,
                     "classic fixed-step Runge-Kutta"},
    IntegratorTraits{IntegratorKind::dopri5, "dopri5", RunLoop::adaptive, 5, 6, false,
                     "adaptive Dormand-Prince 5(4) with dense output"},
    // bdf: orders 1-5 chosen by the solver (5 at most); its evaluations per step depend on the
    // Newton iterations and Jacobians (the cost estimate, core/study/sweep.cc, models them):
    // 0 here, not a figure.
    IntegratorTraits{IntegratorKind::bdf, "bdf", RunLoop::implicit, 5, 0, false,
                     "implicit variable-order BDF (SUNDIALS CVODE, core/run/integrators/"
                     "implicit.h)"},
};

constexpr const IntegratorTraits& integrator_traits(IntegratorKind kind) {
  return kIntegrators[static_cast<std::size_t>(kind)];
}

namespace detail {
template <std::size_t... I>
constexpr bool integrator_rows_in_order(std::index_sequence<I...>) {
  return ((kIntegrators[I].kind == static_cast<IntegratorKind>(I)) && ...);
}
// -Wswitch lists a new IntegratorKind here: give it a row in kIntegrators.
constexpr bool has_traits(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::automatic:
    case IntegratorKind::central_difference:
    case IntegratorKind::leapfrog:
    case IntegratorKind::rk4:
    case IntegratorKind::dopri5:
    case IntegratorKind::bdf:
      return static_cast<std::size_t>(kind) < kIntegrators.size();
  }
  return false;
}
}  // namespace detail
static_assert(detail::has_traits(IntegratorKind::dopri5));
static_assert(detail::has_traits(IntegratorKind::bdf));
static_assert(detail::integrator_rows_in_order(std::make_index_sequence<kIntegrators.size()>{}),
              "kIntegrators is indexed by IntegratorKind");

}  // namespace rotordem::core
