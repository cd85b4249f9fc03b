#include "core/analysis/zero_one.h"

#include <gtest/gtest.h>

#include <cmath>
#include <span>
#include <vector>

#include "tests/analysis/signals.h"

namespace rotordem::core::analysis {
namespace {

using testing::kGolden;
using testing::kTwoPi;

// docs/physics.md §5.2(b) quotes K ~ -0.01 for regular signals; |K| < 0.1 is half the regular
// threshold 0.2, so a regular signal drifting towards "undecided" fails.
constexpr double kRegularBound = 0.1;
// ... and K = 0.998 for logistic r = 3.97 and 4.0; 0.9 is clearly beyond the chaos threshold 0.8.
constexpr double kChaoticBound = 0.9;
// N = 2000 >= the recommended 1000 (docs/physics.md §5.2(b)).
constexpr int kSamples = 2000;

std::vector<double> column(const Eigen::MatrixXd& m, int j) {
  return std::vector<double>(m.col(j).data(), m.col(j).data() + m.rows());
}

double k_of(const std::vector<double>& phi) {
  const ZeroOneResult r = zero_one_test(phi);
  EXPECT_EQ(r.status, Status::ok) << r.reason;
  return r.k;
}

TEST(ZeroOne, LogisticSanityValuesFromPhysicsMd) {
  EXPECT_LT(std::abs(k_of(column(testing::logistic_orbit(3.55, 0.3, 1000, kSamples), 0))),
            kRegularBound);
  EXPECT_LT(std::abs(k_of(column(testing::logistic_orbit(3.83, 0.3, 1000, kSamples), 0))),
            kRegularBound);  // the period-3 window
  EXPECT_GT(k_of(column(testing::logistic_orbit(3.97, 0.3, 1000, kSamples), 0)), kChaoticBound);
  EXPECT_GT(k_of(column(testing::logistic_orbit(4.0, 0.3, 1000, kSamples), 0)), kChaoticBound);
}

TEST(ZeroOne, TwoFrequencyQuasiPeriodicIsRegular) {
  std::vector<double> phi(kSamples);
  for (int j = 0; j < kSamples; ++j) phi[j] = std::cos(kTwoPi * kGolden * j) + 0.3;
  EXPECT_LT(std::abs(k_of(phi)), kRegularBound);
  EXPECT_LT(std::abs(k_of(column(testing::torus_section(kGolden, kSamples), 0))), kRegularBound);
}

TEST(ZeroOne, UedaDuffingStroboscopicIsChaotic) {
  EXPECT_GT(k_of(column(testing::duffing_section({}, 200, kSamples), 0)), kChaoticBound);
}

TEST(ZeroOne, IsDeterministic) {
  const std::vector<double> phi = column(testing::logistic_orbit(3.9, 0.2, 100, 500), 0);
  const ZeroOneResult a = zero_one_test(phi);
  const ZeroOneResult b = zero_one_test(phi);
  EXPECT_EQ(a.k, b.k);
  EXPECT_EQ(a.c, b.c);
  ASSERT_EQ(a.c.size(), 100u);
  for (double c : a.c) {
    EXPECT_GT(c, std::numbers::pi / 5.0);
    EXPECT_LT(c, 4.0 * std::numbers::pi / 5.0);
  }
  EXPECT_FALSE(a.reason.empty());  // N = 500 < 1000 is noted
  EXPECT_LE(a.k_low, a.k);
  EXPECT_LE(a.k, a.k_high);
}

TEST(ZeroOne, BadInputReturnsAReason) {
  const ZeroOneResult few = zero_one_test(std::vector<double>(50, 1.0));
  EXPECT_EQ(few.status, Status::insufficient_data);
  EXPECT_FALSE(few.reason.empty());
  std::vector<double> nan(500, 0.0);
  nan[3] = std::nan("");
  EXPECT_EQ(zero_one_test(nan).status, Status::non_finite);
  ZeroOneOptions bad;
  bad.c_max = 4.0;
  EXPECT_EQ(zero_one_test(std::vector<double>(500, 1.0), bad).status, Status::invalid_argument);
}

}  // namespace
}  // namespace rotordem::core::analysis
