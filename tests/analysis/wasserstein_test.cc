#include "core/analysis/wasserstein.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/analysis/random.h"

namespace rotordem::core::analysis {
namespace {

// With M = 128 equally spaced directions, the 2-D translation identity holds to O(1/M^2).
constexpr double kTranslationTolerance = 1e-3;
// Two samples of one distribution differ by a few N^{-1/2}; the pooled-split floor estimates
// that level, and the distance must stay within 3x of it.
constexpr double kFloorFactor = 3.0;
constexpr int kSamples = 2000;
// In d >= 3 the 128 directions are random: the mean |cos| over them matches c_d to ~5%.
constexpr double kRandomDirectionTolerance = 0.15;

Eigen::MatrixXd gaussian_cloud(int num, std::uint64_t seed, double sx, double sy) {
  std::mt19937_64 rng(seed);
  Eigen::MatrixXd out(num, 2);
  for (int i = 0; i < num; ++i) {
    out(i, 0) = sx * standard_normal(rng);
    out(i, 1) = sy * standard_normal(rng) + 0.5 * out(i, 0);
  }
  return out;
}

TEST(Wasserstein, OneDimensionalExactValues) {
  EXPECT_DOUBLE_EQ(wasserstein_1d({0.0, 1.0}, {0.0, 1.0}), 0.0);
  EXPECT_DOUBLE_EQ(wasserstein_1d({0.0, 1.0}, {2.0, 3.0}), 2.0);
  EXPECT_DOUBLE_EQ(wasserstein_1d({0.0}, {0.0, 1.0}), 0.5);  // unequal sizes
}

TEST(Wasserstein, TranslationCostsItsLength) {
  const Eigen::MatrixXd a = gaussian_cloud(kSamples, 1, 1.0, 0.3);
  const Eigen::RowVector2d shift(0.3, -0.4);  // |shift| = 0.5
  const Eigen::MatrixXd b = a.rowwise() + shift;
  const WassersteinResult r = sliced_wasserstein(a, b);
  ASSERT_EQ(r.status, Status::ok) << r.reason;
  EXPECT_NEAR(r.distance, shift.norm(), kTranslationTolerance * shift.norm());
}

TEST(Wasserstein, SameDistributionSitsAtItsNoiseFloorAndShiftedOnesAtTheShift) {
  const Eigen::MatrixXd a = gaussian_cloud(kSamples, 11, 1.0, 0.3);
  const Eigen::MatrixXd b = gaussian_cloud(kSamples, 12, 1.0, 0.3);
  const WassersteinResult same = sliced_wasserstein(a, b);
  const WassersteinResult floor = sliced_wasserstein_noise_floor(a, b);
  ASSERT_EQ(same.status, Status::ok);
  ASSERT_EQ(floor.status, Status::ok);
  EXPECT_GT(floor.distance, 0.0);
  EXPECT_LT(same.distance, kFloorFactor * floor.distance);
  EXPECT_LT(same.distance, 0.1);  // and both are small against the cloud's unit size

  const Eigen::RowVector2d shift(1.0, 0.5);
  const Eigen::MatrixXd c = b.rowwise() + shift;
  const WassersteinResult shifted = sliced_wasserstein(a, c);
  EXPECT_NEAR(shifted.distance, shift.norm(), kFloorFactor * floor.distance);
}

TEST(Wasserstein, IsDeterministicAlsoInHigherDimensions) {
  std::mt19937_64 rng(5);
  Eigen::MatrixXd a(300, 4);
  for (Eigen::Index i = 0; i < a.size(); ++i) a(i) = standard_normal(rng);
  const Eigen::RowVector4d shift(0.2, 0.2, 0.2, 0.2);  // |shift| = 0.4
  const Eigen::MatrixXd b = a.rowwise() + shift;
  const double d = sliced_wasserstein(a, b).distance;
  EXPECT_EQ(d, sliced_wasserstein(a, b).distance);
  EXPECT_NEAR(d, shift.norm(), kRandomDirectionTolerance * shift.norm());
}

TEST(Wasserstein, BadInputReturnsAReason) {
  const WassersteinResult empty =
      sliced_wasserstein(Eigen::MatrixXd(0, 2), Eigen::MatrixXd::Zero(3, 2));
  EXPECT_EQ(empty.status, Status::insufficient_data);
  EXPECT_FALSE(empty.reason.empty());
  EXPECT_EQ(sliced_wasserstein(Eigen::MatrixXd::Zero(3, 2), Eigen::MatrixXd::Zero(3, 3)).status,
            Status::invalid_argument);
  Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(3, 2);
  nan(1, 1) = std::nan("");
  EXPECT_EQ(sliced_wasserstein(nan, nan).status, Status::non_finite);
}

}  // namespace
}  // namespace rotordem::core::analysis
