#include "core/analysis/fraction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>
#include <vector>

#include "tests/analysis/signals.h"

namespace rotordem::core::analysis {
namespace {

// Exact fractions are recovered to round-off.
constexpr double kExact = 1e-12;

TEST(NearestFraction, SimpleFractionsAreExact) {
  for (const auto& [x, p, q] : std::vector<std::tuple<double, long, long>>{{0.5, 1, 2},
                                                                           {0.2, 1, 5},
                                                                           {1.0, 1, 1},
                                                                           {2.0 / 3.0, 2, 3},
                                                                           {1.5, 3, 2},
                                                                           {3.0, 3, 1},
                                                                           {0.0, 0, 1},
                                                                           {7.0 / 16.0, 7, 16}}) {
    const Fraction f = nearest_fraction(x, 16);
    EXPECT_EQ(f.p, p) << x;
    EXPECT_EQ(f.q, q) << x;
    EXPECT_NEAR(f.error, 0.0, kExact) << x;
  }
}

TEST(NearestFraction, GoldenRatioIsEightThirteenths) {
  const Fraction f = nearest_fraction(testing::kGolden, 16);
  EXPECT_EQ(f.p, 8);
  EXPECT_EQ(f.q, 13);
  EXPECT_NEAR(f.error, testing::kGolden - 8.0 / 13.0, kExact);
  EXPECT_GT(std::abs(f.error), 1e-3);  // irrational: far from every p/q with q <= 16
}

TEST(NearestFraction, DenominatorLimitIsHonoured) {
  const Fraction f = nearest_fraction(1.0 / 17.0, 16);
  EXPECT_LE(f.q, 16);
  EXPECT_EQ(nearest_fraction(0.49, 1).q, 1);
}

TEST(HarmonicLabel, Formats) {
  EXPECT_EQ(harmonic_label({1, 1, 0.0}), "1X");
  EXPECT_EQ(harmonic_label({1, 2, 0.0}), "1/2X");
  EXPECT_EQ(harmonic_label({3, 2, 0.0}), "3/2X");
  EXPECT_EQ(harmonic_label({1, 5, 0.0}), "1/5X");
}

}  // namespace
}  // namespace rotordem::core::analysis
