// Long-run regime check at the test speeds (item 5 of the reference).
#include "reference/regime.h"

#include <gtest/gtest.h>

#include "reference/floquet.h"

namespace rotordem::reference {
namespace {

// A stable P1 orbit attracts like |mu|^k with |mu| = 0.47: after 1500 revs the section point
// equals the shooting solution to round-off.
constexpr double kSectionTol = 1e-9;

TEST(Regime, ReadingAAt3000RpmIsPeriod1) {
  const RegimeOptions opt;
  const RegimeResult r = classify_regime(adiletta_reading_a(), 3000.0, opt);
  EXPECT_EQ(r.regime, Regime::periodic);
  EXPECT_EQ(r.period, 1);
  EXPECT_EQ(r.num_distinct_points, 1);
  EXPECT_LT(r.lyapunov_per_rev, -kChaosLyapunovPerRev);
  const PeriodicOrbit orbit = period1_orbit(adiletta_reading_a(), 3000.0, ShootingOptions{});
  ASSERT_TRUE(orbit.converged);
  EXPECT_LT((r.section.front() - orbit.state).lpNorm<Eigen::Infinity>(), kSectionTol);
  EXPECT_LT(r.max_eccentricity, 1.0);
}

TEST(Regime, ReadingAAt4600RpmIsPeriod2) {
  const RegimeResult r = classify_regime(adiletta_reading_a(), 4600.0, RegimeOptions{});
  EXPECT_EQ(r.regime, Regime::periodic);
  EXPECT_EQ(r.period, 2);
  EXPECT_EQ(r.num_distinct_points, 2);
}

TEST(Regime, ReadingBAt3000RpmIsPeriod1) {
  const RegimeResult r = classify_regime(adiletta_reading_b(), 3000.0, RegimeOptions{});
  EXPECT_EQ(r.regime, Regime::periodic);
  EXPECT_EQ(r.period, 1);
}

TEST(RegimeSlow, ReadingAAt5400RpmIsQuasiPeriodic) {
  // [COMP] The P2 orbit has died in a fold at ~5168 rpm; the attractor is a torus.
  const RegimeResult r = classify_regime(adiletta_reading_a(), 5400.0, RegimeOptions{});
  EXPECT_EQ(r.regime, Regime::quasi_periodic);
  EXPECT_EQ(r.num_distinct_points, RegimeOptions{}.record_revs);
}

}  // namespace
}  // namespace rotordem::reference
