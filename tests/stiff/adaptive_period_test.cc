// The period test of an adaptive run follows its measured map error (core/study/sweep.cc,
// map_error): the rub-impact Jeffcott rotor with gravity of tests/stiff/rub_gravity_test.cc, with
// the tangential contact spring on (automatic picks dopri5 there, not bdf). dopri5's sections
// scatter by its per-revolution error (a new step sequence every revolution), far above the
// 1e-6 tolerance fixed for RK4's exactly repeating map: before this test the stable rubbing
// period-1 orbit at 1.20 omega_n was called quasi-periodic. Here, where RK4 at 800 and 1600
// steps per period agree: the regime dopri5 gets is RK4's, the period-1 orbit within the
// widened tolerance and the aperiodic speed still aperiodic; bdf gets an honest resolution_error.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/run/integrators/implicit.h"
#include "core/run/integrators/integrator.h"
#include "core/study/sweep.h"
#include "stiff/cvode_solver.h"
#include "rub_jeffcott_gravity.h"
#include "test_scenes.h"

namespace rotordem::core {
namespace {

using testing::compile_or_throw;
using testing::rad_s_to_rpm;

using rub_jeffcott::kDelta;
using rub_jeffcott::kOmegaN;

std::vector<SpeedResult> sweep_with(const std::shared_ptr<const Model>& model,
                                    IntegratorKind kind, int steps_per_rev,
                                    const std::vector<double>& speeds_rpm) {
  return rub_jeffcott::sweep_with(model, "rub_tangential", kind, steps_per_rev, speeds_rpm);
}

std::vector<double> probe_ratios() {
  if (const char* all = std::getenv("ROTORDEM_ADAPTIVE_PERIOD_ALL"); all && *all) {
    std::vector<double> r;
    for (int i = 0; i <= 12; ++i) r.push_back(0.70 + 0.05 * i);
    return r;
  }
  return {1.20, 0.90};
}

TEST(AdaptivePeriod, TheToleranceFollowsTheMapError) {
  const auto model = compile_or_throw(rub_jeffcott::scene(true));
  const std::vector<double> ratios = probe_ratios();
  std::vector<double> speeds;
  for (double r : ratios) speeds.push_back(rad_s_to_rpm(r * kOmegaN));
  const auto fine = sweep_with(model, IntegratorKind::rk4, 1600, speeds);
  const auto coarse = sweep_with(model, IntegratorKind::rk4, 800, speeds);
  const auto dopri = sweep_with(model, IntegratorKind::dopri5, 0, speeds);
  stiff::register_cvode();
  const auto bdf = sweep_with(model, IntegratorKind::bdf, 0, speeds);
  core::set_stiff_solver_factory(nullptr, nullptr);
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    const std::string& a = fine[i].classification.regime;
    const std::string& b = coarse[i].classification.regime;
    const auto& ev = dopri[i].classification.evidence;
    std::printf("Omega/omega_n %.2f: rk4 1600 %-15s rk4 800 %-15s dopri5 %-15s (mismatch %.3g, "
                "tolerance %.3g, resolution_error %.3g) bdf %-15s (tolerance %.3g, "
                "resolution_error %.3g)\n",
                ratios[i], a.c_str(), b.c_str(), dopri[i].classification.regime.c_str(),
                ev.period_mismatch, ev.period_tolerance, dopri[i].run.resolution_error,
                bdf[i].classification.regime.c_str(),
                bdf[i].classification.evidence.period_tolerance, bdf[i].run.resolution_error);
    EXPECT_GT(bdf[i].run.resolution_error, 0.0) << "bdf has a measured error at " << ratios[i];
    EXPECT_GT(dopri[i].run.resolution_error, 0.0) << "dopri5 has a measured error at " << ratios[i];
  }
  if (std::getenv("ROTORDEM_ADAPTIVE_PERIOD_ALL")) return;
  // 1.20: the stable rubbing period-1 orbit.
  ASSERT_EQ(fine[0].classification.regime, "period-1");
  ASSERT_EQ(coarse[0].classification.regime, "period-1");
  EXPECT_EQ(dopri[0].classification.regime, "period-1") << dopri[0].classification.reason;
  EXPECT_EQ(dopri[0].classification.period, 1);
  // The tolerance was widened (the fixed 1e-6 is what failed) but stays far below the
  // aperiodic speed's mismatch.
  EXPECT_GT(dopri[0].classification.evidence.period_tolerance, 1e-6);
  EXPECT_GT(dopri[0].classification.evidence.period_mismatch, 1e-6)
      << "the fixed RK4 tolerance would have passed it: the test proves nothing";
  EXPECT_LT(dopri[0].classification.evidence.period_mismatch,
            dopri[0].classification.evidence.period_tolerance);
  // 0.90: chaotic for RK4 at both steps; dopri5 must not be loosened into a period.
  ASSERT_EQ(fine[1].classification.regime, coarse[1].classification.regime);
  EXPECT_EQ(dopri[1].classification.regime, fine[1].classification.regime)
      << dopri[1].classification.reason;
  EXPECT_EQ(dopri[1].classification.period, 0);
  EXPECT_GT(dopri[1].classification.evidence.period_mismatch,
            10.0 * dopri[1].classification.evidence.period_tolerance);
}

}  // namespace
}  // namespace rotordem::core
