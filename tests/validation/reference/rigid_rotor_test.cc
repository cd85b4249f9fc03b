// Rig constants, static equilibrium and balanced-rotor linear stability against docs/physics.md
// sections 1.4 and 1.6 (closed forms and tables) and scene S1.
#include "reference/rigid_rotor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace rotordem::reference {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadToDeg = 180.0 / kPi;
// Scene S1 "derived" values are printed with 5 significant digits: half a unit of the last.
constexpr double kRhoTol = 0.5e-5;
constexpr double kSigmaTol = 0.5e-6;
// Section 1.6 prints omegabar = 5.286e-4 x n[rpm] (4 digits). Scene S1 prints 5.2866e-4, which is
// 3e-5 relative off the exact sqrt(C/g) 2 pi / 60 = 5.28645e-4: a rounding slip in S1, not used.
constexpr double kOmegaBarPerRpmTol = 0.5e-7;
// The equilibrium solver bisects in eccentricity to ~4e-16; Phi and psi are then exact to
// round-off amplified by dPhi/deps (up to ~1e4 at eps = 0.95).
constexpr double kEquilibriumTol = 1e-10;
// Scene S1 / section 1.6 static eccentricities, tolerance as stated there.
constexpr double kStaticEccentricityTol = 1e-3;
// Section 1.6 attitude angles are printed with one decimal of a degree.
constexpr double kAttitudeDegTol = 0.05;
// Section 1.4 threshold table, printed with 5 significant digits (omegabar) and 4 decimals (whirl
// ratio, sigma_F/W): one unit of the last digit (observed agreement <= 2e-5 relative, 5e-5 abs;
// the sigma_F/W entry 0.0761 at eps0 = 0.74 is 5.2e-5 above the exact 1/Phi(0.74) = 0.076048).
constexpr double kThresholdRelTol = 1e-4;
constexpr double kWhirlRatioTol = 1e-4;
constexpr double kLoadRatioTol = 1e-4;
// Scene S1: balanced-rotor Hopf speeds within 0.5 %.
constexpr double kHopfRelTol = 5e-3;
// Section 1.6: eps0 and whirl ratio at the Hopf speed, printed with 3 decimals.
constexpr double kHopfDetailTol = 1e-3;
// The dimensional and dimensionless right-hand sides are the same arithmetic up to round-off.
constexpr double kScalingRelTol = 1e-12;

double closed_form_load_ratio(double eps) {
  const double q = 1.0 - eps * eps;
  return eps * std::sqrt(16.0 * eps * eps + kPi * kPi * q) / (q * q);
}

TEST(RigParameters, DerivedGroupsMatchSection16) {
  const RigParameters a = adiletta_reading_a();
  const RigParameters b = adiletta_reading_b();
  EXPECT_NEAR(dimensionless_unbalance(a), 0.17009, kRhoTol);
  EXPECT_NEAR(unbalance_eccentricity(a), 42.5e-6, 0.05e-6);
  EXPECT_NEAR(rig_constant(a), 0.027910, kSigmaTol);
  EXPECT_NEAR(rig_constant(b), 0.013955, kSigmaTol);
  EXPECT_NEAR(stability_parameter(a, rpm_to_rad_per_s(1.0)), 5.286e-4, kOmegaBarPerRpmTol);
  EXPECT_DOUBLE_EQ(stability_parameter(a, rpm_to_rad_per_s(1.0)),
                   std::sqrt(0.25e-3 / 9.81) * 2.0 * kPi / 60.0);
  EXPECT_DOUBLE_EQ(bearing_mass(a), 8.345);
  EXPECT_DOUBLE_EQ(a.bearing_length / (2.0 * a.journal_radius), 0.2);
  EXPECT_DOUBLE_EQ(b.bearing_length / (2.0 * b.journal_radius), 0.4);
}

TEST(JournalModel, DimensionlessCoefficientsAreSigmaOverOmegaBarAndInverseOmegaBarSquared) {
  const RigParameters rig = adiletta_reading_a();
  const double omega = rpm_to_rad_per_s(4000.0);
  const JournalModel m = make_journal_model(rig, omega);
  const double wb = stability_parameter(rig, omega);
  EXPECT_NEAR(m.film_coefficient, rig_constant(rig) / wb, kScalingRelTol * m.film_coefficient);
  EXPECT_NEAR(m.gravity, 1.0 / (wb * wb), kScalingRelTol * m.gravity);
  EXPECT_DOUBLE_EQ(m.unbalance, dimensionless_unbalance(rig));
  EXPECT_EQ(make_journal_model(rig, omega, true).unbalance, 0.0);
}

TEST(JournalModel, DimensionalAndDimensionlessEquationsAgree) {
  const RigParameters rig = adiletta_reading_b();
  const double omega = rpm_to_rad_per_s(5000.0);
  const double c = rig.radial_clearance;
  const JournalModel m = make_journal_model(rig, omega);
  const State4 z(0.3, -0.6, 0.1, -0.05);
  const double t = 0.0123;  // [s]
  const State4 dz = journal_rhs(m, omega * t, z);
  const Eigen::Vector2d acc =
      journal_acceleration(rig, omega, t, c * z.head<2>(), c * omega * z.tail<2>());
  const Eigen::Vector2d expected = c * omega * omega * dz.tail<2>();
  EXPECT_LT((acc - expected).norm(), kScalingRelTol * expected.norm());
}

TEST(Rk4, IsFourthOrderOnTheRotorEquations) {
  const RigParameters rig = adiletta_reading_a();
  const JournalModel m = make_journal_model(rig, rpm_to_rad_per_s(5000.0));
  const State4 z0(0.2, -0.6, 0.05, 0.02);
  const State4 fine = integrate_revolutions(m, z0, 1, 3200);
  const double e100 = (integrate_revolutions(m, z0, 1, 100) - fine).norm();
  const double e200 = (integrate_revolutions(m, z0, 1, 200) - fine).norm();
  const double e400 = (integrate_revolutions(m, z0, 1, 400) - fine).norm();
  // Halving the step divides the error by ~2^4 = 16 for a 4th-order method.
  EXPECT_GT(e100 / e200, 12.0);
  EXPECT_LT(e100 / e200, 20.0);
  EXPECT_GT(e200 / e400, 12.0);
  EXPECT_LT(e200 / e400, 20.0);
}

TEST(StaticEquilibrium, MatchesClosedFormOfSection14) {
  for (const double eps : {0.05, 0.2, 0.4, 0.6, 0.7, 0.8, 0.9, 0.95}) {
    const StaticEquilibrium eq = solve_static_equilibrium(closed_form_load_ratio(eps));
    SCOPED_TRACE(testing::Message() << "eps " << eps);
    EXPECT_NEAR(eq.eccentricity, eps, kEquilibriumTol);
    const double tan_psi = kPi * std::sqrt(1.0 - eps * eps) / (4.0 * eps);
    EXPECT_NEAR(std::tan(eq.attitude_angle), tan_psi, kEquilibriumTol * tan_psi);
    EXPECT_NEAR(eq.position.x(), eps * std::sin(eq.attitude_angle), kEquilibriumTol);
    EXPECT_NEAR(eq.position.y(), -eps * std::cos(eq.attitude_angle), kEquilibriumTol);
    // The full 2-D force balance holds, not only its modulus.
    const Eigen::Vector2d f = capone_force(eq.position.x(), eq.position.y(), 0.0, 0.0);
    EXPECT_LT((f - Eigen::Vector2d(0.0, eq.load_ratio)).norm(), kEquilibriumTol * eq.load_ratio);
    // CCW rotation with the load along -y: journal centre in the quadrant x > 0, y < 0.
    EXPECT_GT(eq.position.x(), 0.0);
    EXPECT_LT(eq.position.y(), 0.0);
  }
}

TEST(StaticEquilibrium, RigEccentricitiesOfSceneS1) {
  struct Row {
    double rpm, eps_a, eps_b;
  };
  constexpr Row kRows[] = {
      {3000.0, 0.7986, 0.8556}, {4000.0, 0.7692, 0.8341}, {6000.0, 0.7210, 0.7986}};
  for (const Row& r : kRows) {
    const double omega = rpm_to_rad_per_s(r.rpm);
    EXPECT_NEAR(static_equilibrium(adiletta_reading_a(), omega).eccentricity, r.eps_a,
                kStaticEccentricityTol)
        << r.rpm << " rpm, reading A";
    EXPECT_NEAR(static_equilibrium(adiletta_reading_b(), omega).eccentricity, r.eps_b,
                kStaticEccentricityTol)
        << r.rpm << " rpm, reading B";
  }
}

TEST(StaticEquilibrium, ReadingBListOfSection16) {
  struct Row {
    double rpm, eps, psi_deg;
  };
  constexpr Row kRows[] = {{1000.0, 0.916, 19.0}, {2000.0, 0.882, 22.8}, {3000.0, 0.856, 25.4},
                           {4000.0, 0.834, 27.4}, {5000.0, 0.815, 29.1}, {6000.0, 0.799, 30.6},
                           {8000.0, 0.769, 33.1}};
  for (const Row& r : kRows) {
    const StaticEquilibrium eq = static_equilibrium(adiletta_reading_b(), rpm_to_rad_per_s(r.rpm));
    EXPECT_NEAR(eq.eccentricity, r.eps, kStaticEccentricityTol) << r.rpm << " rpm";
    EXPECT_NEAR(eq.attitude_angle * kRadToDeg, r.psi_deg, kAttitudeDegTol) << r.rpm << " rpm";
  }
}

TEST(StaticEquilibrium, ReadingAAtNEqualsReadingBAt2N) {
  // sigma_F / W is proportional to R omega, so halving R and doubling omega leaves it unchanged.
  for (const double rpm : {1500.0, 3000.0, 4000.0}) {
    const StaticEquilibrium a = static_equilibrium(adiletta_reading_a(), rpm_to_rad_per_s(rpm));
    const StaticEquilibrium b =
        static_equilibrium(adiletta_reading_b(), rpm_to_rad_per_s(2.0 * rpm));
    EXPECT_NEAR(a.eccentricity, b.eccentricity, kEquilibriumTol);
  }
}

TEST(LinearStability, ThresholdTableOfSection14) {
  struct Row {
    double eps0, omega_bar, whirl_ratio, load_inverse;
  };
  constexpr Row kRows[] = {
      {0.05, 2.7582, 0.5008, 6.3295}, {0.10, 2.7413, 0.5029, 3.1101},
      {0.20, 2.6814, 0.5106, 1.4489}, {0.30, 2.6058, 0.5194, 0.8551},
      {0.40, 2.5446, 0.5238, 0.5355}, {0.50, 2.5417, 0.5146, 0.3332},
      {0.60, 2.7010, 0.4740, 0.1964}, {0.70, 3.6278, 0.3446, 0.1036},
      {0.72, 4.3088, 0.2887, 0.0892}, {0.74, 6.1376, 0.2016, 0.0761},
      {0.75, 9.7441, 0.1267, 0.0699},
  };
  for (const Row& r : kRows) {
    double whirl = 0.0;
    const double wb = threshold_omega_bar(r.eps0, &whirl);
    SCOPED_TRACE(testing::Message() << "eps0 " << r.eps0);
    EXPECT_NEAR(wb, r.omega_bar, kThresholdRelTol * r.omega_bar);
    EXPECT_NEAR(whirl, r.whirl_ratio, kWhirlRatioTol);
    EXPECT_NEAR(1.0 / solve_static_equilibrium(closed_form_load_ratio(r.eps0)).load_ratio,
                r.load_inverse, kLoadRatioTol);
  }
}

TEST(LinearStability, AlwaysStableAboveEps0Of0756) {
  // Section 1.4: stable at all speeds for eps0 >= 0.7562 (checked up to omegabar = 1e3, i.e.
  // ~1.9e6 rpm on the rig).
  for (const double eps0 : {0.7562, 0.7565, 0.78, 0.80, 0.85, 0.90, 0.95}) {
    EXPECT_TRUE(std::isinf(threshold_omega_bar(eps0))) << "eps0 " << eps0;
  }
  // Just below the limit the threshold exists and climbs steeply (9.74 at 0.75).
  const double wb = threshold_omega_bar(0.7560);
  EXPECT_TRUE(std::isfinite(wb));
  EXPECT_GT(wb, 100.0);
}

TEST(LinearStability, BalancedRigHopfThresholds) {
  const HopfThreshold a = balanced_hopf_threshold(adiletta_reading_a());
  ASSERT_TRUE(a.found);
  EXPECT_NEAR(a.speed_rpm, 6935.0, kHopfRelTol * 6935.0);
  EXPECT_NEAR(a.eccentricity, 0.702, kHopfDetailTol);
  EXPECT_NEAR(a.whirl_ratio, 0.341, kHopfDetailTol);
  const HopfThreshold b = balanced_hopf_threshold(adiletta_reading_b());
  ASSERT_TRUE(b.found);
  EXPECT_NEAR(b.speed_rpm, 10605.0, kHopfRelTol * 10605.0);
  EXPECT_NEAR(b.eccentricity, 0.737, kHopfDetailTol);
  EXPECT_NEAR(b.whirl_ratio, 0.221, kHopfDetailTol);
  // Stable just below, unstable just above.
  EXPECT_TRUE(balanced_linear_stability(adiletta_reading_a(), rpm_to_rad_per_s(0.999 * a.speed_rpm))
                  .stable);
  EXPECT_FALSE(
      balanced_linear_stability(adiletta_reading_a(), rpm_to_rad_per_s(1.001 * a.speed_rpm))
          .stable);
}

}  // namespace
}  // namespace rotordem::reference
