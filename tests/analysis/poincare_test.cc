#include "core/analysis/poincare.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "core/analysis/random.h"
#include "tests/analysis/signals.h"

namespace rotordem::core::analysis {
namespace {

using testing::kGolden;
using testing::kTwoPi;

// Rates are estimated from 8 block maxima of an exact geometric sequence: 1e-3 is loose.
constexpr double kRateTolerance = 1e-3;
// Extrapolated iterates to tolerance: one iterate of slack for the discrete block grid.
constexpr double kIterationTolerance = 1.0;
// Rotation numbers of exact P-n sets are w/n to round-off.
constexpr double kRotationTolerance = 1e-9;
// The golden torus: the mean of 2047 increments of a bounded-error angle is accurate to ~1e-3.
constexpr double kTorusRotationTolerance = 2e-3;

// Once-per-revolution samples at t = phase + 2 pi k of a planar orbit theta -> (x, y, x', y'),
// with x' = dx/dtheta etc. (the nondimensional velocity at unit speed).
using Orbit = std::function<Eigen::Vector4d(double)>;
Eigen::MatrixXd sample(const Orbit& orbit, int num, double phase) {
  Eigen::MatrixXd out(num, 4);
  for (int k = 0; k < num; ++k) out.row(k) = orbit(phase + kTwoPi * k).transpose();
  return out;
}

Eigen::Vector4d circle(double t) { return {std::cos(t), std::sin(t), -std::sin(t), std::cos(t)}; }

// A period-doubled orbit: a half-order component on top of 1X.
Eigen::Vector4d doubled(double t) {
  return {std::cos(t) + 0.3 * std::cos(t / 2), std::sin(t) + 0.3 * std::sin(t / 2),
          -std::sin(t) - 0.15 * std::sin(t / 2), std::cos(t) + 0.15 * std::cos(t / 2)};
}

// A period-5 orbit: a 2/5-order component, so the section winds 2/5 of a turn per revolution.
Eigen::Vector4d period5(double t) {
  const double s = 0.4 * t + 0.3;
  return {std::cos(t) + 0.4 * std::cos(s), std::sin(t) + 0.4 * std::sin(s),
          -std::sin(t) - 0.16 * std::sin(s), std::cos(t) + 0.16 * std::cos(s)};
}

// The flip trap: P_k = P* + A mu^k e, a Period-1 converging with multiplier mu = -0.98.
constexpr double kFlipMultiplier = -0.98;
constexpr double kFlipAmplitude = 2e-5;
Eigen::MatrixXd flip_sequence(int first, int num) {
  Eigen::MatrixXd out(num, 2);
  for (int i = 0; i < num; ++i) {
    const double a = kFlipAmplitude * std::pow(kFlipMultiplier, first + i);
    out(i, 0) = 0.3 + a;
    out(i, 1) = -0.2 + 0.5 * a;
  }
  return out;
}
// r_1(k) = ||P_{k+1} - P_k||_inf of the flip sequence, from its closed form.
double flip_r1(int k) {
  return kFlipAmplitude * std::pow(std::abs(kFlipMultiplier), k) * (1.0 - kFlipMultiplier);
}

TEST(DetectPeriod, PureRotationSampledOncePerRevolutionIsPeriod1) {
  const PeriodResult r = detect_period(sample(circle, 128, 0.7));
  ASSERT_EQ(r.status, Status::ok) << r.reason;
  EXPECT_EQ(r.verdict, PeriodVerdict::periodic);
  EXPECT_EQ(r.period, 1);
  EXPECT_LT(r.mismatch, 1e-12);
  EXPECT_TRUE(r.clusters.periodic);
  EXPECT_EQ(r.clusters.num_clusters, 1);
  EXPECT_FALSE(r.contraction.detected);
}

TEST(DetectPeriod, PeriodDoubledOrbitIsPeriod2) {
  const PeriodResult r = detect_period(sample(doubled, 128, 0.0));
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_EQ(r.verdict, PeriodVerdict::periodic);
  EXPECT_EQ(r.period, 2);
  EXPECT_GT(r.mismatches[0], 0.1);  // P-1 clearly fails
  EXPECT_EQ(r.clusters.num_clusters, 2);
  EXPECT_EQ(r.clusters.visit_period, 2);
  EXPECT_NEAR(r.winding.rotation_number, 0.5, kRotationTolerance);
}

TEST(DetectPeriod, Period5IsFoundAtEverySamplingPhase) {
  for (double phase : {0.0, 0.4, 1.3, 2.9, 5.5}) {
    const PeriodResult r = detect_period(sample(period5, 160, phase));
    ASSERT_EQ(r.status, Status::ok);
    EXPECT_EQ(r.verdict, PeriodVerdict::periodic) << phase;
    EXPECT_EQ(r.period, 5) << phase;
    EXPECT_TRUE(r.clusters.periodic) << phase;
    EXPECT_EQ(r.clusters.num_clusters, 5) << phase;
    EXPECT_NEAR(r.winding.rotation_number, 0.4, kRotationTolerance) << phase;
    EXPECT_EQ(r.winding.fraction.p, 2);
    EXPECT_EQ(r.winding.fraction.q, 5);
  }
}

TEST(DetectPeriod, FlipTrapIsNotPeriod2) {
  // 128 points: P-2 passes the tolerance all along (r_2 <= 7.9e-7), P-1 does not (r_1 >= 3e-6).
  const Eigen::MatrixXd p = flip_sequence(0, 128);
  const PeriodResult r = detect_period(p);
  ASSERT_EQ(r.status, Status::ok);
  ASSERT_LT(r.mismatches[1], r.tolerance);  // the trap is armed: a naive test says Period-2
  ASSERT_GT(r.mismatches[0], r.tolerance);
  EXPECT_EQ(r.verdict, PeriodVerdict::not_converged);
  EXPECT_EQ(r.period, 1);
  EXPECT_TRUE(r.contraction.detected);
  EXPECT_EQ(r.contraction.period, 1);
  EXPECT_NEAR(r.contraction.rate, std::abs(kFlipMultiplier), kRateTolerance);
  EXPECT_LT(std::abs(r.contraction.limit), r.tolerance);
  // Iterates beyond the window until r_1 < tol: solve flip_r1(k) = tol for k, from k = 126.
  const double k_tol = std::log(r.tolerance / flip_r1(0)) / std::log(std::abs(kFlipMultiplier));
  EXPECT_NEAR(r.contraction.iterations_to_tolerance, k_tol - 126.0, kIterationTolerance);
}

TEST(DetectPeriod, ConvergingPeriod2IsNotMistakenForPeriod1) {
  // P_k = c + (-1)^k D + B 0.9^k, all along x: r_1 decays towards 2D, not to zero.
  Eigen::MatrixXd p(128, 2);
  for (int k = 0; k < 128; ++k) {
    p(k, 0) = 0.2 + 0.1 * (k % 2 == 0 ? 1.0 : -1.0) + std::pow(0.9, k);
    p(k, 1) = -0.1;
  }
  const PeriodResult r = detect_period(p);
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_EQ(r.verdict, PeriodVerdict::not_converged);
  EXPECT_EQ(r.period, 2);
  EXPECT_NEAR(r.contraction.rate, 0.9, kRateTolerance);
}

TEST(DetectPeriod, GoldenTorusIsNotPeriodicAndLiesOnAClosedCurve) {
  const PeriodResult r = detect_period(testing::torus_section(kGolden, 1024));
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_EQ(r.verdict, PeriodVerdict::not_periodic);
  EXPECT_FALSE(r.clusters.periodic);
  EXPECT_FALSE(r.contraction.detected);
  ASSERT_EQ(r.winding.status, Status::ok);
  EXPECT_TRUE(r.winding.on_closed_curve);
  EXPECT_NEAR(r.winding.rotation_number, kGolden, kTorusRotationTolerance);
  EXPECT_EQ(r.winding.fraction.q, 13);  // nearest p/q, reported for locking checks
}

TEST(DetectPeriod, ChaoticCloudIsNotPeriodicAndNotACurve) {
  const PeriodResult r = detect_period(testing::duffing_section({}, 100, 512));
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_EQ(r.verdict, PeriodVerdict::not_periodic);
  EXPECT_FALSE(r.clusters.periodic);
  EXPECT_FALSE(r.winding.on_closed_curve);
}

TEST(DetectPeriod, NoisyPeriod3IsFoundByClusteringOnly) {
  Eigen::MatrixXd p = sample(
      [](double t) -> Eigen::Vector4d {
        const double s = t / 3.0;
        return {std::cos(t) + 0.5 * std::cos(s), std::sin(t) + 0.5 * std::sin(s), 0.0, 0.0};
      },
      192, 0.2);
  std::mt19937_64 rng(3);
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    for (int j = 0; j < 2; ++j) p(i, j) += 1e-5 * standard_normal(rng);
  }
  PeriodOptions opt;
  opt.cluster_radius = 1e-2;
  const PeriodResult r = detect_period(p, opt);
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_EQ(r.verdict, PeriodVerdict::not_periodic);  // noise 1e-5 >> tol 1e-6
  EXPECT_TRUE(r.clusters.periodic);
  EXPECT_EQ(r.clusters.num_clusters, 3);
  EXPECT_EQ(r.clusters.visit_period, 3);
  EXPECT_LE(r.clusters.max_spread, 0.5 * r.clusters.radius);
}

TEST(DetectPeriod, BadInputReturnsAReason) {
  const PeriodResult few = detect_period(Eigen::MatrixXd::Zero(5, 2));
  EXPECT_EQ(few.status, Status::insufficient_data);
  EXPECT_FALSE(few.reason.empty());
  Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(64, 2);
  nan(7, 1) = std::nan("");
  EXPECT_EQ(detect_period(nan).status, Status::non_finite);
  PeriodOptions bad;
  bad.tolerance = 0.0;
  EXPECT_EQ(detect_period(Eigen::MatrixXd::Zero(64, 2), bad).status, Status::invalid_argument);
}

TEST(Converged, SlidingWindowOverTheFlipTrapNeverStopsOnPeriod2) {
  constexpr int kWindow = 256;
  int first_converged = -1;
  for (int start = 0; start <= 1200; start += 16) {
    const ConvergenceCheck c = converged(flip_sequence(start, kWindow));
    ASSERT_EQ(c.status, Status::ok) << c.reason;
    EXPECT_NE(c.period, 2) << start;
    if (!c.converged) {
      EXPECT_EQ(c.verdict, ConvergenceVerdict::transient);
      if (c.contraction_rate > 0.0) {
        EXPECT_NEAR(c.contraction_rate, std::abs(kFlipMultiplier), kRateTolerance) << start;
      }
      continue;
    }
    EXPECT_EQ(c.verdict, ConvergenceVerdict::periodic);
    EXPECT_EQ(c.period, 1);
    if (first_converged < 0) first_converged = start;
  }
  // It stops, and only once the whole window passes P-1: r_1(start) < tol.
  ASSERT_GE(first_converged, 0);
  EXPECT_LT(flip_r1(first_converged), PeriodOptions{}.tolerance);
  EXPECT_GE(flip_r1(first_converged - 16), PeriodOptions{}.tolerance);
}

TEST(Converged, ExactPeriodicAndStationaryWindows) {
  const ConvergenceCheck p2 = converged(sample(doubled, 256, 0.0));
  EXPECT_TRUE(p2.converged);
  EXPECT_EQ(p2.verdict, ConvergenceVerdict::periodic);
  EXPECT_EQ(p2.period, 2);

  const ConvergenceCheck qp = converged(testing::torus_section(kGolden, 256));
  EXPECT_TRUE(qp.converged);
  EXPECT_EQ(qp.verdict, ConvergenceVerdict::stationary);

  const ConvergenceCheck chaos = converged(testing::duffing_section({}, 100, 256));
  EXPECT_EQ(chaos.verdict, ConvergenceVerdict::stationary);
  EXPECT_LT(chaos.half_distance, kStationaryDistance);
}

TEST(Converged, DriftingCloudIsATransient) {
  // A torus whose centre still drifts by a third of its size over the window.
  Eigen::MatrixXd p = testing::torus_section(kGolden, 256);
  for (Eigen::Index k = 0; k < p.rows(); ++k) p(k, 0) += 0.7 * static_cast<double>(k) / 256.0;
  const ConvergenceCheck c = converged(p);
  EXPECT_FALSE(c.converged);
  EXPECT_GT(c.half_distance, kStationaryDistance);
}

}  // namespace
}  // namespace rotordem::core::analysis
