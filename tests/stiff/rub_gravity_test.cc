// The rub-impact Jeffcott rotor with gravity of issue 14 (Chu & Zhang's nondimensional form:
// xi = 0.05, k_r/k = 20, friction f = 0.1, e/delta = 0.4, G = g/(omega_n^2 delta) = 0.5,
// linear contact law without contact damping): at every probe speed Omega/omega_n = 0.70 ...
// 1.30 where RK4 at 800 and at 1600 steps per period agree on the regime, the default
// integrator (automatic) must find the same regime. (dopri5, automatic's rub choice before
// this test, called the period-3 orbit at 0.85, the period-1 at 1.20 and the period-2 orbits at
// 1.25 and 1.30 quasi-periodic; automatic now picks bdf for rub without tangential springs.)
#include <cmath>
#include <cstdio>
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
  return rub_jeffcott::sweep_with(model, "rub_gravity", kind, steps_per_rev, speeds_rpm);
}

TEST(RubJeffcottGravity, AutomaticGetsTheRegimeRk4AgreesOn) {
  const auto model = compile_or_throw(rub_jeffcott::scene(false));
  std::vector<double> ratios, speeds;
  for (int i = 0; i <= 12; ++i) {
    ratios.push_back(0.70 + 0.05 * i);
    speeds.push_back(rad_s_to_rpm(ratios.back() * kOmegaN));
  }
  const auto fine = sweep_with(model, IntegratorKind::rk4, 1600, speeds);
  const auto coarse = sweep_with(model, IntegratorKind::rk4, 800, speeds);
  stiff::register_cvode();  // as the CLI and the server do
  const auto automatic = sweep_with(model, IntegratorKind::automatic, 0, speeds);
  core::set_stiff_solver_factory(nullptr, nullptr);
  int agreed = 0;
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    const std::string& a = fine[i].classification.regime;
    const std::string& b = coarse[i].classification.regime;
    const std::string& c = automatic[i].classification.regime;
    const auto& ev = automatic[i].classification.evidence;
    const auto& ev_fine = fine[i].classification.evidence;
    std::printf("Omega/omega_n %.2f: rk4 1600 %-15s rk4 800 %-15s automatic (%s) %-15s impacts %ld"
                "  LLE automatic %s rk4 1600 %s\n",
                ratios[i], a.c_str(), b.c_str(),
                integrator_name(automatic[i].run.integrator), c.c_str(),
                automatic[i].run.rub.empty() ? 0L : static_cast<long>(automatic[i].run.rub[0].impacts),
                ev.lle ? std::to_string(*ev.lle).c_str() : "-",
                ev_fine.lle ? std::to_string(*ev_fine.lle).c_str() : "-");
    if (a.empty() || a != b) continue;
    ++agreed;
    EXPECT_EQ(c, a) << "at Omega/omega_n = " << ratios[i] << ": "
                    << automatic[i].classification.reason;
  }
  EXPECT_GE(agreed, 10);  // RK4's two step sizes agree almost everywhere

  // Lyapunov exponents with bdf (the variational equations, core/run/variational.h): where the
  // sweep computed one for both methods (regimes that are not a clean period-1/2), the same
  // sign class as RK4 1600's; on the stiff rubbing period-2 orbit at 1.00 and the period-1 orbit
  // with one rub per revolution at 1.20, computed here (the sweep skips clean low periods),
  // negative and within 0.01/rev + 50 % of RK4's (bdf's former two trajectories gave +0.038
  // at 1.20 against RK4's -0.079; tests/stiff/lyapunov_variational_test.cc checks it closer).
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    const auto& lb = automatic[i].classification.evidence.lle;
    const auto& lr = fine[i].classification.evidence.lle;
    if (!lb || !lr) continue;
    if (*lr < -0.005) {
      EXPECT_LT(*lb, 0.0) << "at " << ratios[i];
    }
    if (*lr > 0.05) {
      EXPECT_GT(*lb, 0.02) << "at " << ratios[i];
    }
  }
  stiff::register_cvode();
  for (const double ratio : {1.00, 1.20}) {
    const std::size_t i = static_cast<std::size_t>(std::lround((ratio - 0.70) / 0.05));
    ASSERT_EQ(automatic[i].run.integrator, IntegratorKind::bdf);
    const double omega = ratio * kOmegaN;
    const analysis::LyapunovResult lb =
        lyapunov_exponent(*model, automatic[i].run, omega, kDelta, 1e-6);
    const analysis::LyapunovResult lr = lyapunov_exponent(*model, fine[i].run, omega, kDelta, 1e-6);
    std::printf("Omega/omega_n %.2f (%s): LLE bdf %.5f, rk4 1600 %.5f per revolution\n", ratio,
                automatic[i].classification.regime.c_str(), lb.exponent, lr.exponent);
    EXPECT_LT(lb.exponent, 0.0) << "at " << ratio;
    EXPECT_NEAR(lb.exponent, lr.exponent, 0.01 + 0.5 * std::fabs(lr.exponent)) << "at " << ratio;
  }
  core::set_stiff_solver_factory(nullptr, nullptr);
}

}  // namespace
}  // namespace rotordem::core
