// Shooting, monodromy and the P1 stability sweep of the unbalanced rig (item 4 of the reference).
#include "reference/floquet.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <numbers>

namespace rotordem::reference {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Newton's stopping tolerance on |P(z) - z|_inf (ShootingOptions default).
constexpr double kNewtonTol = 1e-11;
// A stable P1 orbit (|mu| <= 0.47 at 3000 rpm) is reached to round-off within 1500 revs.
constexpr double kLongRunTol = 1e-9;
// Central differences of the RK4 map: multipliers change by O(h^2) + round-off/h ~ 1e-9 with h.
constexpr double kFdStepTol = 1e-7;
// Liouville: ln det M equals int tr(A) dtau. det M ~ 2.5e-9 is dominated by two strongly damped
// multipliers (~1e-4, 1e-5) whose finite-difference absolute error ~1e-9 is ~1e-4 relative; the
// RK4 and Simpson errors are far smaller (observed |diff| 1.5e-5 at 400, 4e-5 at 1600 steps/rev).
constexpr double kLiouvilleTol = 2e-4;
// Brief: the first period-doubling speed must agree to < 0.05 % between 400 and 800 steps/rev.
constexpr double kStepsConvergenceRelTol = 5e-4;
// The crossing is refined by a secant on |mu| - 1 inside a 1e-3 rpm bracket: |mu| - 1 ~ 1e-8.
constexpr double kCrossingMultiplierTol = 1e-6;
// "Just below/above" the crossing [rpm]; dmu/dn ~ 1e-3 per rpm there, well above kNewtonTol.
constexpr double kNeighbourRpm = 1.0;
// docs/physics.md section 2: the paper's 3980 rpm is a loose (+-10 %) plausibility target only.
constexpr double kPaperPeriodDoublingRpm = 3980.0;
constexpr double kPlausibilityRelTol = 0.10;
// [COMP] regression values of this model (REFERENCE.md); a change means the model changed.
constexpr double kRegressionRelTol = 1e-4;

SweepOptions sweep_options(int steps_per_rev, double from_rpm, double to_rpm, double step_rpm) {
  SweepOptions o;
  o.from_rpm = from_rpm;
  o.to_rpm = to_rpm;
  o.step_rpm = step_rpm;
  o.shooting.steps_per_rev = steps_per_rev;
  return o;
}

TEST(Period1Orbit, StableAt3000RpmAndEqualToTheLongRun) {
  const RigParameters rig = adiletta_reading_a();
  const ShootingOptions opt;
  const PeriodicOrbit orbit = period1_orbit(rig, 3000.0, opt);
  ASSERT_TRUE(orbit.converged);
  EXPECT_LE(orbit.residual, kNewtonTol);
  EXPECT_EQ(orbit.num_unstable(), 0);
  EXPECT_LT(orbit.spectral_radius(), 1.0);
  const double omega = rpm_to_rad_per_s(3000.0);
  const StaticEquilibrium eq = static_equilibrium(rig, omega);
  const State4 settled = integrate_revolutions(make_journal_model(rig, omega),
                                               State4(eq.position.x(), eq.position.y(), 0.0, 0.0),
                                               1500, opt.steps_per_rev);
  EXPECT_LT((settled - orbit.state).lpNorm<Eigen::Infinity>(), kLongRunTol);
}

TEST(Monodromy, MultipliersIndependentOfFiniteDifferenceStep) {
  const RigParameters rig = adiletta_reading_a();
  ShootingOptions opt;
  const PeriodicOrbit orbit = period1_orbit(rig, 3800.0, opt);
  ASSERT_TRUE(orbit.converged);
  const JournalModel model = make_journal_model(rig, rpm_to_rad_per_s(3800.0));
  for (const double h : {1e-5, 1e-7}) {
    opt.fd_step = h;
    const Matrix4 m = monodromy_matrix(model, orbit.state, opt);
    EXPECT_LT((m - orbit.monodromy).lpNorm<Eigen::Infinity>(), kFdStepTol) << "fd step " << h;
  }
}

TEST(Monodromy, DeterminantObeysLiouville) {
  const RigParameters rig = adiletta_reading_a();
  const ShootingOptions opt;
  const double omega = rpm_to_rad_per_s(3500.0);
  const JournalModel model = make_journal_model(rig, omega);
  const PeriodicOrbit orbit = period1_orbit(rig, 3500.0, opt);
  ASSERT_TRUE(orbit.converged);
  // tr(A) = k_f (df_x/dx' + df_y/dy'), integrated over the orbit with Simpson at RK4 nodes.
  const int n = opt.steps_per_rev;
  const double dtau = kTwoPi / n;
  State4 z = orbit.state;
  double integral = 0.0;
  for (int i = 0; i <= n; ++i) {
    const FilmJacobian jac = capone_jacobian(z);
    const double trace = model.film_coefficient * (jac(0, 2) + jac(1, 3));
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    integral += w * trace * dtau / 3.0;
    if (i < n) z = rk4_step(model, i * dtau, z, dtau);
  }
  EXPECT_NEAR(std::log(orbit.monodromy.determinant()), integral, kLiouvilleTol);
}

TEST(Period1Sweep, FirstPeriodDoublingIsConvergedAndACleanCrossing) {
  const RigParameters rig = adiletta_reading_a();
  const SweepResult coarse = sweep_period1(rig, sweep_options(400, 3000.0, 4500.0, 100.0));
  const SweepResult fine = sweep_period1(rig, sweep_options(800, 3000.0, 4500.0, 100.0));
  const StabilityChange* pd = first_period_doubling(coarse);
  const StabilityChange* pd_fine = first_period_doubling(fine);
  ASSERT_NE(pd, nullptr);
  ASSERT_NE(pd_fine, nullptr);
  EXPECT_LT(std::abs(pd->speed_rpm - pd_fine->speed_rpm), kStepsConvergenceRelTol * pd->speed_rpm);
  EXPECT_TRUE(pd->stable_below);
  EXPECT_FALSE(pd->stable_above);

  // Exactly one multiplier sits on -1 at the located speed.
  const std::complex<double> mu = pd->multipliers[0];
  EXPECT_EQ(mu.imag(), 0.0);
  EXPECT_NEAR(mu.real(), -1.0, kCrossingMultiplierTol);
  EXPECT_LT(std::abs(pd->multipliers[1]), 1.0);

  const ShootingOptions opt;
  const JournalModel below =
      make_journal_model(rig, rpm_to_rad_per_s(pd->speed_rpm - kNeighbourRpm));
  const JournalModel above =
      make_journal_model(rig, rpm_to_rad_per_s(pd->speed_rpm + kNeighbourRpm));
  const PeriodicOrbit orbit_below = shoot_orbit(below, pd->state, opt);
  const PeriodicOrbit orbit_above = shoot_orbit(above, pd->state, opt);
  ASSERT_TRUE(orbit_below.converged);
  ASSERT_TRUE(orbit_above.converged);
  for (const std::complex<double>& m : orbit_below.multipliers) EXPECT_LT(std::abs(m), 1.0);
  EXPECT_EQ(orbit_above.num_unstable(), 1);
  EXPECT_LT(orbit_above.multipliers[0].real(), -1.0);

  EXPECT_NEAR(pd->speed_rpm, kPaperPeriodDoublingRpm,
              kPlausibilityRelTol * kPaperPeriodDoublingRpm);
}

TEST(PeriodDoubledOrbit, BornStableAtTheFirstPeriodDoubling) {
  const RigParameters rig = adiletta_reading_a();
  const SweepOptions opt = sweep_options(400, 3000.0, 4000.0, 100.0);
  const SweepResult p1 = sweep_period1(rig, opt);
  const StabilityChange* pd = first_period_doubling(p1);
  ASSERT_NE(pd, nullptr);
  const SweepPoint p2 = period_doubled_orbit(rig, *pd, 1, 5.0, opt.shooting);
  ASSERT_TRUE(p2.orbit.converged);
  EXPECT_EQ(p2.orbit.period_revs, 2);
  EXPECT_EQ(p2.orbit.num_unstable(), 0);
  // A genuine P2: it is not a fixed point of the one-revolution map, but still close to P1.
  EXPECT_GT(p2.orbit.one_rev_defect, 1e-3);
  EXPECT_LT((p2.orbit.state - pd->state).lpNorm<Eigen::Infinity>(), 0.2);
}

TEST(Period1Sweep, ReadingAP1NeverRegainsStabilityUpTo8000Rpm) {
  const SweepResult s = sweep_period1(adiletta_reading_a(), sweep_options(400, 3000, 8000, 100));
  ASSERT_FALSE(s.branch_ended);
  ASSERT_EQ(s.changes.size(), 2u);
  // [COMP] First PD (stable -> 1 unstable), then a second multiplier through -1 at ~5118 rpm.
  for (const StabilityChange& c : s.changes) {
    EXPECT_EQ(c.type, Crossing::period_doubling);
    EXPECT_TRUE(c.stability_lost);
  }
  EXPECT_NEAR(s.changes[1].speed_rpm, 5118.44, kRegressionRelTol * 5118.44);
  EXPECT_FALSE(s.changes[1].stable_above);
}

TEST(FloquetSlow, ReadingAPeriod2BranchEndsAtAFold) {
  const RigParameters rig = adiletta_reading_a();
  const SweepOptions opt = sweep_options(400, 3000.0, 5400.0, 50.0);
  const StabilityChange* pd = nullptr;
  const SweepResult p1 = sweep_period1(rig, opt);
  pd = first_period_doubling(p1);
  ASSERT_NE(pd, nullptr);
  const SweepPoint start = period_doubled_orbit(rig, *pd, 1, 5.0, opt.shooting);
  ASSERT_TRUE(start.orbit.converged);
  SweepOptions p2_opt = opt;
  p2_opt.shooting.period_revs = 2;
  const SweepResult p2 = sweep_orbit(rig, start, p2_opt);
  EXPECT_TRUE(p2.changes.empty());  // stable along the whole branch
  ASSERT_TRUE(p2.branch_ended);
  EXPECT_TRUE(p2.ends_at_fold);
  EXPECT_NEAR(p2.fold_rpm, 5167.95, kRegressionRelTol * 5167.95);  // [COMP]
}

TEST(FloquetSlow, ReadingBRegainsP1ThenLosesItByNeimarkSacker) {
  const SweepResult s = sweep_period1(adiletta_reading_b(), sweep_options(400, 3000, 5400, 50));
  ASSERT_EQ(s.changes.size(), 3u);
  // [COMP] values of this model, see REFERENCE.md.
  EXPECT_EQ(s.changes[0].type, Crossing::period_doubling);
  EXPECT_TRUE(s.changes[0].stable_below);
  EXPECT_NEAR(s.changes[0].speed_rpm, 3506.98, kRegressionRelTol * 3506.98);
  EXPECT_EQ(s.changes[1].type, Crossing::period_doubling);
  EXPECT_FALSE(s.changes[1].stability_lost);
  EXPECT_TRUE(s.changes[1].stable_above);
  EXPECT_NEAR(s.changes[1].speed_rpm, 5168.32, kRegressionRelTol * 5168.32);
  EXPECT_EQ(s.changes[2].type, Crossing::neimark_sacker);
  EXPECT_TRUE(s.changes[2].stable_below);
  EXPECT_NEAR(s.changes[2].speed_rpm, 5205.62, kRegressionRelTol * 5205.62);
  EXPECT_NEAR(std::abs(s.changes[2].multipliers[0]), 1.0, kCrossingMultiplierTol);
}

}  // namespace
}  // namespace rotordem::reference
