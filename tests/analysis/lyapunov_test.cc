#include "core/analysis/lyapunov.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "tests/analysis/signals.h"

namespace rotordem::core::analysis {
namespace {

// Logistic map r = 4: lambda = ln 2 exactly (conjugate to the tent map); 1e5 iterates average
// it to ~0.3%; 2% leaves room without letting a wrong exponent pass.
constexpr double kLogisticTolerance = 0.02;
// Lorenz (10, 28, 8/3): lambda_1 = 0.9056 per unit time (Sprott, "Chaos and Time-Series
// Analysis", 2003); 1e4 time units average to ~1%, 3% is "within a few percent".
constexpr double kLorenzExponent = 0.9056;
constexpr double kLorenzTolerance = 0.03;
// A linear contraction is exact but for round-off: d0 = 1e-9 on a state of size 1 carries a
// relative error eps / d0 ~ 1e-7 per interval; its mean over 50 intervals is ~1e-9.
constexpr double kLinearTolerance = 1e-7;

TEST(Lyapunov, LogisticMapR4IsLn2) {
  LyapunovOptions opt;
  opt.num_intervals = 100000;
  const auto map = [](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return (4.0 * x.array() * (1.0 - x.array())).matrix();
  };
  const LyapunovResult r = largest_lyapunov_map(map, Eigen::VectorXd::Constant(1, 0.3), opt);
  ASSERT_EQ(r.status, Status::ok) << r.reason;
  EXPECT_NEAR(r.exponent / std::numbers::ln2, 1.0, kLogisticTolerance);
  EXPECT_EQ(r.num_intervals, opt.num_intervals);
  EXPECT_EQ(r.running.size(), static_cast<std::size_t>(opt.num_intervals));
  EXPECT_DOUBLE_EQ(r.running.back(), r.exponent);
  EXPECT_EQ(r.block_means.size(), static_cast<std::size_t>(opt.num_blocks));
  EXPECT_GT(r.spread, 0.0);
  EXPECT_LT(r.standard_error, kLogisticTolerance * std::numbers::ln2);  // it knows it converged
}

TEST(Lyapunov, LorenzLargestExponent) {
  const testing::Lorenz lorenz;
  constexpr double kStep = 0.01;          // RK4 step
  constexpr int kStepsPerInterval = 100;  // renormalise every T = 1 time unit
  LyapunovOptions opt;
  opt.num_intervals = 10000;
  opt.interval_length = kStep * kStepsPerInterval;
  using State = std::array<double, 3>;
  State ref{1.0, 1.0, 20.0};
  lorenz.advance(ref, kStep, 2000);  // onto the attractor
  const LyapunovResult r = largest_lyapunov(
      ref, State{ref[0] + 1e-9, ref[1], ref[2]},
      [&](State& s) { lorenz.advance(s, kStep, kStepsPerInterval); },
      [](const State& a, const State& b) {
        return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                         (a[2] - b[2]) * (a[2] - b[2]));
      },
      [](State& p, const State& q, double f) {
        for (int i = 0; i < 3; ++i) p[i] = q[i] + f * (p[i] - q[i]);
      },
      opt);
  ASSERT_EQ(r.status, Status::ok) << r.reason;
  EXPECT_NEAR(r.exponent_per_unit / kLorenzExponent, 1.0, kLorenzTolerance);
  EXPECT_DOUBLE_EQ(r.exponent_per_unit, r.exponent / opt.interval_length);
  EXPECT_LT(r.standard_error / opt.interval_length, kLorenzTolerance * kLorenzExponent);
}

TEST(Lyapunov, LinearContractionIsExactAndNegative) {
  LyapunovOptions opt;
  opt.num_transient = 0;
  opt.num_intervals = 50;
  opt.num_blocks = 5;
  const auto map = [](const Eigen::VectorXd& x) -> Eigen::VectorXd { return 0.5 * x; };
  const LyapunovResult r = largest_lyapunov_map(map, Eigen::VectorXd::Constant(2, 1.0), opt);
  ASSERT_EQ(r.status, Status::ok);
  EXPECT_NEAR(r.exponent, std::log(0.5), kLinearTolerance);
  EXPECT_NEAR(r.spread, 0.0, kLinearTolerance);
}

// The sequential stop: a clearly chaotic map (ln 2 > stop_above) and a clearly contracting one
// (ln 0.5 < stop_below) stop at the first allowed block with the same answer; an isometry
// (lambda = 0, between the thresholds: a torus) runs the full length.
TEST(Lyapunov, SequentialStopSettlesClearSignsEarlyAndToriRunInFull) {
  LyapunovOptions opt;
  opt.num_transient = 10;
  opt.num_intervals = 3000;
  opt.num_blocks = 10;
  opt.stop_above = 1e-2;
  opt.stop_below = -1e-2;
  opt.min_blocks_to_stop = 4;
  const auto logistic = [](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return (4.0 * x.array() * (1.0 - x.array())).matrix();
  };
  const LyapunovResult chaotic = largest_lyapunov_map(logistic, Eigen::VectorXd::Constant(1, 0.3), opt);
  ASSERT_EQ(chaotic.status, Status::ok) << chaotic.reason;
  EXPECT_LT(chaotic.num_intervals, opt.num_intervals);
  EXPECT_GE(chaotic.num_intervals, opt.min_blocks_to_stop * opt.num_intervals / opt.num_blocks);
  EXPECT_EQ(chaotic.num_intervals % (opt.num_intervals / opt.num_blocks), 0);
  EXPECT_EQ(chaotic.block_means.size() * (opt.num_intervals / opt.num_blocks),
            static_cast<std::size_t>(chaotic.num_intervals));
  EXPECT_NEAR(chaotic.exponent / std::numbers::ln2, 1.0, 5.0 * chaotic.standard_error / std::numbers::ln2);
  EXPECT_GT(chaotic.exponent - opt.stop_standard_errors * chaotic.standard_error, opt.stop_above);

  const auto contraction = [](const Eigen::VectorXd& x) -> Eigen::VectorXd { return 0.5 * x; };
  const LyapunovResult periodic =
      largest_lyapunov_map(contraction, Eigen::VectorXd::Constant(2, 1.0), opt);
  ASSERT_EQ(periodic.status, Status::ok) << periodic.reason;
  EXPECT_EQ(periodic.num_intervals, opt.min_blocks_to_stop * opt.num_intervals / opt.num_blocks);
  EXPECT_NEAR(periodic.exponent, std::log(0.5), kLinearTolerance);

  const auto quarter_turn = [](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return Eigen::Vector2d(-x(1), x(0));
  };
  const LyapunovResult torus = largest_lyapunov_map(quarter_turn, Eigen::Vector2d(1.0, 0.0), opt);
  ASSERT_EQ(torus.status, Status::ok) << torus.reason;
  EXPECT_EQ(torus.num_intervals, opt.num_intervals);
  EXPECT_EQ(torus.block_means.size(), static_cast<std::size_t>(opt.num_blocks));

  // Off by default: the logistic map runs its full length.
  LyapunovOptions full = opt;
  full.stop_above = std::numeric_limits<double>::infinity();
  full.stop_below = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(largest_lyapunov_map(logistic, Eigen::VectorXd::Constant(1, 0.3), full).num_intervals,
            opt.num_intervals);
}

TEST(Lyapunov, BadInputReturnsAReason) {
  const auto identity = [](const Eigen::VectorXd& x) -> Eigen::VectorXd { return x; };
  LyapunovOptions bad;
  bad.initial_separation = 0.0;
  const LyapunovResult a = largest_lyapunov_map(identity, Eigen::VectorXd::Zero(1), bad);
  EXPECT_EQ(a.status, Status::invalid_argument);
  EXPECT_FALSE(a.reason.empty());

  // A trajectory that turns non-finite: the run stops with non_finite and keeps what it had.
  LyapunovOptions opt;
  opt.num_transient = 0;
  opt.num_intervals = 2000;
  int calls = 0;
  const auto breaks = [&calls](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    if (++calls > 300) return Eigen::VectorXd::Constant(x.size(), std::nan(""));
    return Eigen::Vector2d(-x(1), x(0));  // a quarter turn: an isometry, lambda = 0
  };
  const LyapunovResult b = largest_lyapunov_map(breaks, Eigen::Vector2d(1.0, 0.0), opt);
  EXPECT_EQ(b.status, Status::non_finite);
  EXPECT_EQ(b.num_intervals, 150);  // two map calls per interval
  EXPECT_NEAR(b.exponent, 0.0, 1e-6);
  EXPECT_FALSE(b.reason.empty());

  // Superstable collapse: separation becomes exactly zero.
  const auto collapse = [](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return Eigen::VectorXd::Zero(x.size());
  };
  const LyapunovResult c = largest_lyapunov_map(collapse, Eigen::VectorXd::Constant(1, 1.0), opt);
  EXPECT_EQ(c.status, Status::invalid_argument);
  EXPECT_FALSE(c.reason.empty());
}

}  // namespace
}  // namespace rotordem::core::analysis
