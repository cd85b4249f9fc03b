// Test 8: the step allocates no memory (Drake's LimitMalloc): the global operator new is
// replaced in this binary and counted around steps of a scene with every interaction.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "core/model/shaft_modal_reduction.h"
#include "core/run/integrators/dopri5.h"
#include "core/run/integrators/integrator.h"
#include "core/run/simulate.h"
#include "core/model/workspace.h"
#include "test_scenes.h"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load()) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace rotordem::core {
namespace {

using testing::compile_or_throw;
using testing::disk;
using testing::ring;

// Rotor on a shaft with two oil-film bearings, a rubbing case, a torsion link to a free disk,
// an unbalance and gravity: every force law of the step.
Scene everything() {
  Scene s;
  s.elements.push_back(disk("journal_a", 0.6, 0.02, SpinMode::driven));
  s.elements.push_back(disk("rotor", 10.0, 0.05, SpinMode::driven));
  s.elements.push_back(disk("journal_b", 0.6, 0.02, SpinMode::driven));
  s.elements.push_back(disk("load", 2.0, 0.05, SpinMode::free, SupportKind::fixed));
  s.elements.push_back(ring("housing_a", 0.02 + 1e-4));
  s.elements.push_back(ring("housing_b", 0.02 + 1e-4));
  ElementDesc cs = ring("case", 0.05 + 2e-5, SupportKind::spring);
  cs.mass = 5.0;
  cs.support.stiffness_x = cs.support.stiffness_y = 1e7;
  cs.support.damping_x = cs.support.damping_y = 100.0;
  s.elements.push_back(cs);
  ShaftDesc sh;
  sh.name = "shaft";
  sh.segments.push_back({0.3, 0.03, 0.0, 2.1e11, 8e10, 7850.0, 4});
  sh.stations = {{"journal_a", 0.0}, {"rotor", 0.15}, {"journal_b", 0.3}};
  sh.stiffness_proportional_damping = 1e-5;
  s.shafts.push_back(sh);
  s.torsion_links.push_back({"rotor", "load", 1e3, 0.1});
  for (const char* side : {"a", "b"}) {
    BearingDesc b;
    b.journal = std::string("journal_") + side;
    b.housing = std::string("housing_") + side;
    b.length = 0.01;
    b.diameter = 0.04;
    b.clearance = 1e-4;
    b.viscosity = 0.02;
    s.bearings.push_back(b);
  }
  s.contacts.push_back({"rotor", "case", {}});
  s.unbalances.push_back({"rotor", 0.01, 0.05, 0.0});
  return s;
}

TEST(Allocation, StepAllocatesNothing) {
  auto model = compile_or_throw(everything());
  for (IntegratorKind kind :
       {IntegratorKind::central_difference, IntegratorKind::leapfrog, IntegratorKind::rk4}) {
    RunConfig cfg;
    cfg.speed_rpm = 6000.0;
    State s = initial_state(*model, cfg);
    Workspace ws(*model);
    ws.drive.omega_run = rpm_to_rad_s(6000.0);
    start_integration(*model, kind, 1e-6, s, ws);
    for (int i = 0; i < 2000; ++i) step(*model, s, ws);  // warm up, reach the contact
    g_allocations = 0;
    g_counting = true;
    for (int i = 0; i < 20000; ++i) step(*model, s, ws);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << integrator_name(kind);
    EXPECT_EQ(ws.fault, StepFault::none) << integrator_name(kind);
  }
}

// A Craig-Bampton reduced model (dense shaft block, accelerations() with M_r^-1) too.
TEST(Allocation, ReducedShaftStepAllocatesNothing) {
  auto full = compile_or_throw(everything());
  const Model model = reduce_shafts(*full, {1e5});
  ASSERT_FALSE(model.reduced_blocks.empty());
  ASSERT_GT(model.reduced_blocks[0].num_modes, 0);
  for (IntegratorKind kind : {IntegratorKind::leapfrog, IntegratorKind::rk4}) {
    RunConfig cfg;
    cfg.speed_rpm = 6000.0;
    State s = initial_state(model, cfg);
    Workspace ws(model);
    ws.drive.omega_run = rpm_to_rad_s(6000.0);
    start_integration(model, kind, 1e-6, s, ws);
    for (int i = 0; i < 2000; ++i) step(model, s, ws);
    g_allocations = 0;
    g_counting = true;
    for (int i = 0; i < 20000; ++i) step(model, s, ws);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << integrator_name(kind);
    EXPECT_EQ(ws.fault, StepFault::none) << integrator_name(kind);
  }
}

// The adaptive Dormand-Prince step (trial, contact-event check, accept, dense output) too.
TEST(Allocation, Dopri5StepAllocatesNothing) {
  auto model = compile_or_throw(everything());
  RunConfig cfg;
  cfg.speed_rpm = 6000.0;
  State s = initial_state(*model, cfg);
  Workspace ws(*model);
  ws.drive.omega_run = rpm_to_rad_s(6000.0);
  set_error_weights(*model, 1e-6, error_length_scale(*model), ws.drive.omega_run, ws);
  Eigen::VectorXd q = s.q, v = s.v;
  StepController control;
  double h = 1e-6;
  auto run = [&](int steps) {
    for (int i = 0; i < steps; ++i) {
      const double err = dopri5_trial(*model, s, ws, h);
      double theta = 1.0;
      if (err <= 1.0 && dopri5_contact_event(*model, ws, h, 1e-6, &theta) < 0) {
        const double next = control.next(h, err, true);
        dopri5_accept(*model, s, ws, h);
        dopri5_dense(ws, h, 0.5, q, v);
        h = std::min(next, 1e-5);
      } else {
        h = err <= 1.0 ? theta * h : control.next(h, err, false);
      }
    }
  };
  run(2000);  // warm up, reach the contact
  g_allocations = 0;
  g_counting = true;
  run(20000);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(ws.fault, StepFault::none);
}

// The counter itself works (so the test above can fail).
TEST(Allocation, CounterSeesAnAllocation) {
  g_allocations = 0;
  g_counting = true;
  auto* p = new std::vector<double>(100);
  g_counting = false;
  delete p;
  EXPECT_GE(g_allocations.load(), 1);
}

}  // namespace
}  // namespace rotordem::core
