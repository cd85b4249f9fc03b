#include "core/analysis/classify.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "tests/analysis/signals.h"

namespace rotordem::core::analysis {
namespace {

using testing::kGolden;
using testing::kTwoPi;

// A clean decision (docs/physics.md rule met with all evidence) has confidence >= 0.9.
constexpr double kCleanConfidence = 0.9;
// The logistic map at r = 4 has lambda = ln 2 per iterate.
constexpr double kLogisticLle = 0.6931471805599453;
constexpr int kSamplesPerRev = 16;

bool has_note_containing(const Evidence& ev, const std::string& text) {
  for (const std::string& n : ev.notes) {
    if (n.find(text) != std::string::npos) return true;
  }
  return false;
}

// x(theta) sampled kSamplesPerRev times per revolution over num_revs, running frequency 1.
std::vector<double> orbit_signal(double (*x)(double), int num_revs) {
  std::vector<double> out;
  for (int i = 0; i < num_revs * kSamplesPerRev; ++i) out.push_back(x(kTwoPi * i / kSamplesPerRev));
  return out;
}

OrbitSignal unit_speed(const std::vector<double>& v) { return {v, 1.0 / kSamplesPerRev, 1.0}; }

// A Poincare map's LLE from a closed-form map, as the engine would get it from two runs.
template <class Map>
LyapunovResult lle_of(Map map, Eigen::VectorXd x0) {
  return largest_lyapunov_map(map, x0);
}

TEST(Classify, PureRotationIsPeriod1) {
  Eigen::MatrixXd p(256, 4);
  for (int k = 0; k < 256; ++k)
    p.row(k) << std::cos(0.4), std::sin(0.4), -std::sin(0.4), std::cos(0.4);
  ClassifyInputs in;
  in.lyapunov = lle_of([](const Eigen::VectorXd& x) -> Eigen::VectorXd { return 0.5 * x; },
                       Eigen::VectorXd::Ones(4));
  const std::vector<double> x = orbit_signal([](double t) { return std::cos(t + 0.4); }, 512);
  in.orbit = unit_speed(x);
  const Classification c = classify(p, in);
  ASSERT_EQ(c.status, Status::ok) << c.reason;
  EXPECT_EQ(c.regime, "period-1");
  EXPECT_EQ(c.period, 1);
  EXPECT_GE(c.confidence, kCleanConfidence);
  ASSERT_FALSE(c.evidence.components.empty());
  EXPECT_EQ(c.evidence.components[0].label, "1X");
}

TEST(Classify, PeriodDoubledOrbitIsPeriod2WithAHalfOrderLine) {
  const int num = 256;
  Eigen::MatrixXd p(num, 2);
  for (int k = 0; k < num; ++k) {
    const double t = kTwoPi * k;
    p.row(k) << std::cos(t) + 0.3 * std::cos(t / 2), std::sin(t) + 0.3 * std::sin(t / 2);
  }
  ClassifyInputs in;
  const std::vector<double> x =
      orbit_signal([](double t) { return std::cos(t) + 0.3 * std::cos(t / 2); }, 512);
  in.orbit = unit_speed(x);
  const Classification c = classify(p, in);
  ASSERT_EQ(c.status, Status::ok);
  EXPECT_EQ(c.regime, "period-2");
  EXPECT_EQ(c.evidence.num_clusters, 2);
  EXPECT_LT(c.evidence.period_mismatch, c.evidence.period_tolerance);
  ASSERT_GE(c.evidence.components.size(), 2u);
  EXPECT_EQ(c.evidence.components[0].label, "1X");
  EXPECT_EQ(c.evidence.components[1].label, "1/2X");
  ASSERT_TRUE(c.evidence.rotation_number.has_value());
  EXPECT_DOUBLE_EQ(*c.evidence.rotation_number, 0.5);
}

TEST(Classify, Period5IsPeriod5AtAnySamplingPhase) {
  for (double phase : {0.0, 1.1, 4.0}) {
    Eigen::MatrixXd p(5 * 64, 2);
    for (int k = 0; k < p.rows(); ++k) {
      const double t = phase + kTwoPi * k;
      p.row(k) << std::cos(t) + 0.4 * std::cos(0.2 * t), std::sin(t) + 0.4 * std::sin(0.2 * t);
    }
    ClassifyInputs in;  // a stable P5: the Poincare map's LLE is negative
    in.lyapunov = lle_of([](const Eigen::VectorXd& x) -> Eigen::VectorXd { return 0.9 * x; },
                         Eigen::VectorXd::Ones(2));
    const Classification c = classify(p, in);
    ASSERT_EQ(c.status, Status::ok);
    EXPECT_EQ(c.regime, "period-5") << phase;
    EXPECT_EQ(c.period, 5);
    EXPECT_GE(c.confidence, kCleanConfidence) << phase;
    EXPECT_EQ(c.evidence.rotation_fraction.q, 5);
  }
}

TEST(Classify, Period5WithoutLleIsNotedAsUnconfirmed) {
  Eigen::MatrixXd p(5 * 64, 2);
  for (int k = 0; k < p.rows(); ++k) {
    const double t = kTwoPi * k;
    p.row(k) << std::cos(t) + 0.4 * std::cos(0.2 * t), std::sin(t) + 0.4 * std::sin(0.2 * t);
  }
  const Classification c = classify(p);
  EXPECT_EQ(c.regime, "period-5");
  EXPECT_LT(c.confidence, 1.0);
  EXPECT_TRUE(has_note_containing(c.evidence, "pitfall i"));
}

TEST(Classify, GoldenTwoFrequencyMotionIsQuasiPeriodic) {
  ClassifyInputs in;
  // The section map is a rotation by the golden angle: an isometry, LLE 0.
  const double ca = std::cos(kTwoPi * kGolden), sa = std::sin(kTwoPi * kGolden);
  in.lyapunov = lle_of(
      [ca, sa](const Eigen::VectorXd& x) -> Eigen::VectorXd {
        return Eigen::Vector2d(ca * x(0) - sa * x(1), sa * x(0) + ca * x(1));
      },
      Eigen::Vector2d(1.0, 0.0));
  const std::vector<double> x =
      orbit_signal([](double t) { return std::cos(t) + 0.5 * std::cos(kGolden * t + 0.3); }, 1024);
  in.orbit = unit_speed(x);
  const Classification c = classify(testing::torus_section(kGolden, 2048), in);
  ASSERT_EQ(c.status, Status::ok);
  EXPECT_EQ(c.regime, "quasi-periodic");
  EXPECT_GE(c.confidence, kCleanConfidence);
  ASSERT_TRUE(c.evidence.k.has_value());
  EXPECT_LT(*c.evidence.k, kRegularK);
  EXPECT_TRUE(c.evidence.on_closed_curve.value_or(false));
  // Both lines, as fractions of the running speed: 1X and the irrational 0.618X.
  ASSERT_GE(c.evidence.components.size(), 2u);
  EXPECT_EQ(c.evidence.components[0].label, "1X");
  EXPECT_NEAR(c.evidence.components[1].fraction, kGolden, c.evidence.components[1].fraction * 1e-3);
  EXPECT_FALSE(c.evidence.components[1].on_fraction);
  ASSERT_TRUE(c.evidence.rotation_number.has_value());
  EXPECT_NEAR(*c.evidence.rotation_number, kGolden, 2e-3);
}

TEST(Classify, LogisticMapR4IsChaotic) {
  const Eigen::MatrixXd p = testing::logistic_orbit(4.0, 0.3, 100, 2048);
  ClassifyInputs in;
  in.lyapunov = lle_of(
      [](const Eigen::VectorXd& x) -> Eigen::VectorXd {
        return (4.0 * x.array() * (1.0 - x.array())).matrix();
      },
      Eigen::VectorXd::Constant(1, 0.3));
  const Classification c = classify(p, in);
  ASSERT_EQ(c.status, Status::ok);
  EXPECT_EQ(c.regime, "chaotic");
  EXPECT_GE(c.confidence, kCleanConfidence);
  ASSERT_TRUE(c.evidence.lle.has_value());
  EXPECT_NEAR(*c.evidence.lle / kLogisticLle, 1.0, 0.05);  // 1000 iterates: ~2% statistics
  EXPECT_GT(*c.evidence.k, kChaosK);
}

TEST(Classify, LogisticWithoutLleIsChaoticButLessConfident) {
  const Classification c = classify(testing::logistic_orbit(4.0, 0.3, 100, 2048));
  EXPECT_EQ(c.regime, "chaotic");
  EXPECT_LE(c.confidence, kUndecidedMaxConfidence);
  EXPECT_TRUE(has_note_containing(c.evidence, "missing"));
}

TEST(Classify, UedaDuffingIsChaotic) {
  const testing::Duffing duffing;
  std::vector<double> orbit;
  const Eigen::MatrixXd p = testing::duffing_section(duffing, 200, 2048, &orbit);
  using State = std::array<double, 2>;
  ClassifyInputs in;
  in.lyapunov = largest_lyapunov(
      State{p(2047, 0), p(2047, 1)}, State{p(2047, 0) + 1e-9, p(2047, 1)},
      [&](State& s) { duffing.advance(s); },
      [](const State& a, const State& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); },
      [](State& q, const State& r, double f) {
        q[0] = r[0] + f * (q[0] - r[0]);
        q[1] = r[1] + f * (q[1] - r[1]);
      });
  in.orbit = {orbit, kTwoPi / duffing.steps_per_period, 1.0 / kTwoPi};
  const Classification c = classify(p, in);
  ASSERT_EQ(c.status, Status::ok);
  EXPECT_EQ(c.regime, "chaotic");
  EXPECT_GE(c.confidence, kCleanConfidence);
  EXPECT_GT(*c.evidence.k, kChaosK);
  EXPECT_GT(*c.evidence.lle, kStrongChaosLle);
  EXPECT_LT(*c.evidence.lle_standard_error, 0.1 * *c.evidence.lle);
  ASSERT_TRUE(c.evidence.broadband_floor_db.has_value());
  EXPECT_GT(*c.evidence.broadband_floor_db, kBroadbandFloorDb);
  EXPECT_FALSE(c.evidence.on_closed_curve.value_or(true));
  EXPECT_EQ(c.evidence.components.at(0).label, "1X");  // the forcing line dominates
}

TEST(Classify, FlipTrapIsPeriod1NotConvergedNeverPeriod2) {
  Eigen::MatrixXd p(128, 2);
  for (int k = 0; k < 128; ++k) {
    const double a = 2e-5 * std::pow(-0.98, k);
    p.row(k) << 0.3 + a, -0.2 + 0.5 * a;
  }
  const Classification c = classify(p);
  ASSERT_EQ(c.status, Status::ok);
  EXPECT_EQ(c.regime, "period-1");
  EXPECT_TRUE(c.evidence.transient);
  EXPECT_NEAR(c.evidence.contraction_rate, 0.98, 1e-3);
  EXPECT_GT(c.evidence.revolutions_to_converge, 0.0);
  EXPECT_LT(c.confidence, kCleanConfidence);
  EXPECT_TRUE(has_note_containing(c.evidence, "not converged"));
  EXPECT_TRUE(has_note_containing(c.evidence, "P-2 passes the tolerance only"));
}

TEST(Classify, DivergedRunAndNonFinitePoints) {
  ClassifyInputs in;
  in.diverged = true;
  in.divergence_reason = "journal left the clearance at rev 12";
  const Classification a = classify(Eigen::MatrixXd::Zero(3, 2), in);
  EXPECT_EQ(a.status, Status::ok);
  EXPECT_EQ(a.regime, "diverged");
  EXPECT_TRUE(has_note_containing(a.evidence, "rev 12"));

  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(64, 2);
  p(40, 0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(classify(p).regime, "diverged");
}

TEST(Classify, TooFewPointsIsAReasonNotARegime) {
  const Classification c = classify(Eigen::MatrixXd::Zero(4, 2));
  EXPECT_EQ(c.status, Status::insufficient_data);
  EXPECT_TRUE(c.regime.empty());
  EXPECT_FALSE(c.reason.empty());
}

}  // namespace
}  // namespace rotordem::core::analysis
