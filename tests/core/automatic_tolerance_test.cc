// The tolerance of the fixed-step `automatic` (RK4 on an oil film) bounds the attractor's error
// (issue 14): its checks on the attractor hold the dt vs dt/2 difference over 4 revolutions to
// the tolerance, so a tighter tolerance gives a smaller Poincare error, within it; below the
// round-off floor the run says so; the default keeps the stability step where that step is
// already within 1e-6.
//
// Scene: one journal of the Adiletta rig (reading A: half the rigid rotor, 8.345 kg, half the
// unbalance) in its short bearing, gravity, 3000 rpm: Period-1, the regime of the bench scene
// oil_p1. Reference: dopri5 at tolerance 1e-11 (its distance to RK4 at 16384 steps/rev on the
// rig is 2e-12 C, tests/bench/README.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <string>

#include "core/run/simulate.h"
#include "test_scenes.h"

namespace rotordem::core {
namespace {

using testing::compile_or_throw;
using testing::half_rig_journal::kC;

constexpr double kUnbalance = 0.5 * 11.54e-3 * 61.5e-3;  // [kg m] half the rig's
constexpr double kRpm = 3000.0;
constexpr int kDiscard = 200, kKeep = 16;
constexpr double kReferenceTolerance = 1e-11;
// The reference's own error (dopri5 1e-11 against RK4 16384 steps/rev: 2e-12 C) with a margin:
// errors below it cannot be told apart.
constexpr double kReferenceFloor = 1e-11;

std::shared_ptr<const Model> journal_model() {
  Scene s = testing::half_rig_journal::scene();
  s.name = "adiletta_half_journal";
  s.unbalances.push_back({"journal", 1.0, kUnbalance, 0.0});
  return compile_or_throw(s);
}

RunResult run(const Model& m, IntegratorKind kind, double tolerance, int discard = kDiscard,
              int keep = kKeep) {
  RunConfig cfg;
  cfg.speed_rpm = kRpm;
  cfg.integrator = kind;
  cfg.tolerance = tolerance;
  cfg.discard_revolutions = discard;
  cfg.revolutions = keep;
  cfg.outputs.poincare_elements = {"journal"};
  return simulate(m, cfg);
}

// Max over the kept sections of |x|/C, |y|/C, |vx|/(C w), |vy|/(C w) against the reference.
double poincare_error(const RunResult& a, const RunResult& ref) {
  const double cw = kC * kRpm * std::numbers::pi / 30.0;
  const PoincareSeries &p = a.poincare.at(0), &q = ref.poincare.at(0);
  const std::size_t n = std::min(p.x.size(), q.x.size());
  double worst = n > 0 ? 0.0 : INFINITY;
  for (std::size_t k = 0; k < n; ++k) {
    worst = std::max({worst, std::fabs(p.x[k] - q.x[k]) / kC, std::fabs(p.y[k] - q.y[k]) / kC,
                      std::fabs(p.vx[k] - q.vx[k]) / cw, std::fabs(p.vy[k] - q.vy[k]) / cw});
  }
  return worst;
}

bool has_warning(const RunResult& r, const std::string& prefix) {
  return std::any_of(r.warnings.begin(), r.warnings.end(),
                     [&](const std::string& w) { return w.rfind(prefix, 0) == 0; });
}

const RunResult& reference(const Model& m) {
  static const RunResult ref = run(m, IntegratorKind::dopri5, kReferenceTolerance);
  return ref;
}

TEST(AutomaticTolerance, TighterToleranceGivesASmallerErrorWithinIt) {
  const auto model = journal_model();
  const RunResult& ref = reference(*model);
  ASSERT_EQ(ref.status, RunStatus::completed);
  double previous = INFINITY;
  for (double tol : {1e-6, 1e-7, 1e-8, 1e-9}) {
    const RunResult r = run(*model, IntegratorKind::automatic, tol);
    ASSERT_EQ(r.status, RunStatus::completed) << r.divergence.reason;
    ASSERT_EQ(r.integrator, IntegratorKind::rk4);
    const double err = poincare_error(r, ref);
    std::cout << "tolerance " << tol << ": " << r.steps_per_revolution
              << " steps/rev, Poincare error " << err << " C, resolution_error "
              << r.resolution_error << "\n";
    EXPECT_LE(err, tol) << "tolerance " << tol;
    EXPECT_LE(r.resolution_error, tol) << "the run's own estimate is held to the tolerance";
    EXPECT_FALSE(has_warning(r, "tolerance not met:"));
    if (std::isfinite(previous) && previous > kReferenceFloor) {
      EXPECT_LT(err, previous) << "a tighter tolerance must give a smaller error (" << tol << ")";
    }
    previous = err;
  }
}

TEST(AutomaticTolerance, BelowTheRoundOffFloorTheRunSaysSo) {
  const auto model = journal_model();
  constexpr double kBelowRoundOff = 1e-16;  // positions carry ~1e-16 relative round-off
  const RunResult r = run(*model, IntegratorKind::automatic, kBelowRoundOff, 3, 2);
  ASSERT_EQ(r.status, RunStatus::completed) << "a limit of the check is no failure of the run";
  const auto w = std::find_if(r.warnings.begin(), r.warnings.end(), [](const std::string& s) {
    return s.rfind("tolerance not met:", 0) == 0;
  });
  ASSERT_NE(w, r.warnings.end());
  std::cout << *w << "\n";
  EXPECT_NE(w->find("limit:"), std::string::npos) << *w;
  EXPECT_GT(r.resolution_error, kBelowRoundOff) << "the error reached is reported";
}

TEST(AutomaticTolerance, TheDefaultKeepsTheStabilityStepWhenItIsWithinTheTolerance) {
  const auto model = journal_model();
  const RunResult& ref = reference(*model);
  const RunResult def = run(*model, IntegratorKind::automatic, 0.0);  // 0: the default, 1e-6
  ASSERT_EQ(def.status, RunStatus::completed) << def.divergence.reason;
  EXPECT_EQ(def.step_limited_by.rfind("accuracy", 0), std::string::npos)
      << "the stability step is kept: " << def.step_limited_by;
  EXPECT_FALSE(has_warning(def, "step refined"));
  const double err = poincare_error(def, ref);
  std::cout << "default: " << def.steps_per_revolution << " steps/rev, Poincare error " << err
            << " C\n";
  EXPECT_LE(err, 1e-6);
  // A looser tolerance keeps the same (stable) step: the error is then below it.
  const RunResult loose = run(*model, IntegratorKind::automatic, 1e-4);
  EXPECT_EQ(loose.steps_per_revolution, def.steps_per_revolution);
  EXPECT_DOUBLE_EQ(loose.resolution_error, def.resolution_error);
}

}  // namespace
}  // namespace rotordem::core
