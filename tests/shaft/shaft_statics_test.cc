// Statics of continuous beams through the runtime operator (ShaftBeam on rigid supports,
// partitioned K) against the closed-form three-moment solutions of docs/physics.md §4.6.
#include <algorithm>
#include <cmath>
#include <ostream>
#include <vector>

#include <gtest/gtest.h>

#include "core/model/shaft_beam.h"
#include "tests/shaft/shaft_test_util.h"

namespace rotordem::test {
namespace {

// The operator is the exact condensation; only rounding of a dense solve on <= 40 nodes
// (condition ~ 1e6) separates it from the closed forms.
constexpr double kExact = 1e-10;
// docs/physics.md prints the 3-span and unequal-span coefficients to 3-5 significant digits.
constexpr double kPrinted = 5e-4;

constexpr double kL = 1.3;     // [m] span length (arbitrary, not 1, to catch L-scaling slips)
constexpr double kEI = 2.7e3;  // [N m^2]

// Loads at the mid-spans of `mesh`, in docs/physics.md's direction (along +w).
Eigen::VectorXd midspan_loads(const Mesh& mesh, const std::vector<double>& p) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<int>(mesh.z.size()));
  for (std::size_t i = 0; i < p.size(); ++i) f[mesh.midspans[i]] = p[i];
  return f;
}

// Sagging-positive moment and load-opposing reaction, as docs/physics.md prints them, from the
// operator's EI w'' and support forces along +w.
double sagging(const OperatorStatics& s, int node) { return -s.moments[node]; }
double reaction(const OperatorStatics& s, int node) { return -s.forces[node]; }

class TwoEqualSpans : public ::testing::TestWithParam<int> {};

TEST_P(TwoEqualSpans, MidSpanLoadsMatchClosedForm) {
  const Mesh mesh = continuous_beam({kL, kL}, {kEI, kEI}, GetParam());
  const core::ShaftBeam beam = mesh.beam();
  const double unit = kL * kL * kL / (1536.0 * kEI);
  for (const auto& p : std::vector<std::vector<double>>{{1, 0}, {0, 1}, {1, 1}, {2, -0.5}}) {
    const OperatorStatics s = operator_statics(beam, mesh.supports, midspan_loads(mesh, p));
    const double scale = (std::abs(p[0]) + std::abs(p[1]));
    EXPECT_NEAR(sagging(s, mesh.supports[1]), -3.0 * (p[0] + p[1]) * kL / 32.0,
                kExact * scale * kL);
    EXPECT_NEAR(s.w[mesh.midspans[0]], unit * (23 * p[0] - 9 * p[1]), kExact * scale * unit * 23);
    EXPECT_NEAR(s.w[mesh.midspans[1]], unit * (-9 * p[0] + 23 * p[1]), kExact * scale * unit * 23);
    // The end supports carry no moment.
    EXPECT_NEAR(s.moments[mesh.supports[0]], 0.0, kExact * scale * kL);
  }
  // P in span 1 only: R_A = 13P/32, R_B = 11P/16, R_C = -3P/32.
  const OperatorStatics one = operator_statics(beam, mesh.supports, midspan_loads(mesh, {1, 0}));
  EXPECT_NEAR(reaction(one, mesh.supports[0]), 13.0 / 32.0, kExact);
  EXPECT_NEAR(reaction(one, mesh.supports[1]), 11.0 / 16.0, kExact);
  EXPECT_NEAR(reaction(one, mesh.supports[2]), -3.0 / 32.0, kExact);
  // P in both spans: R_A = R_C = 5P/16, R_B = 11P/8.
  const OperatorStatics both = operator_statics(beam, mesh.supports, midspan_loads(mesh, {1, 1}));
  EXPECT_NEAR(reaction(both, mesh.supports[0]), 5.0 / 16.0, kExact);
  EXPECT_NEAR(reaction(both, mesh.supports[1]), 11.0 / 8.0, kExact);
  EXPECT_NEAR(reaction(both, mesh.supports[2]), 5.0 / 16.0, kExact);
}

// 2 divisions: only supports and mid-spans are nodes; more: unloaded nodes change nothing.
INSTANTIATE_TEST_SUITE_P(Divisions, TwoEqualSpans, ::testing::Values(2, 4, 10, 20));

TEST(ShaftStatics, TwoEqualSpansStiffnessOnMidSpans) {
  // K = F^-1 = (EI/L^3)(1536/448)[[23, 9], [9, 23]] on the mid-span nodes.
  const Mesh mesh = continuous_beam({kL, kL}, {kEI, kEI}, 6);
  const core::ShaftBeam beam = mesh.beam();
  Eigen::Matrix2d f;
  for (int j = 0; j < 2; ++j) {
    const OperatorStatics s = operator_statics(
        beam, mesh.supports, midspan_loads(mesh, {j == 0 ? 1.0 : 0.0, j == 1 ? 1.0 : 0.0}));
    f(0, j) = s.w[mesh.midspans[0]];
    f(1, j) = s.w[mesh.midspans[1]];
  }
  Eigen::Matrix2d expected;
  expected << 23, 9, 9, 23;
  expected *= kEI / (kL * kL * kL) * 1536.0 / 448.0;
  EXPECT_LT(relative_difference(f.inverse(), expected), kExact);
  EXPECT_NEAR(f.inverse()(0, 0) * kL * kL * kL / kEI, 78.857, kPrinted);
  EXPECT_NEAR(f.inverse()(0, 1) * kL * kL * kL / kEI, 30.857, kPrinted);
}

TEST(ShaftStatics, ThreeEqualSpansMatchPrintedCoefficients) {
  const Mesh mesh = continuous_beam({kL, kL, kL}, {kEI, kEI, kEI}, 4);
  const core::ShaftBeam beam = mesh.beam();
  Eigen::Matrix3d f;
  std::vector<OperatorStatics> unit_load;
  for (int j = 0; j < 3; ++j) {
    std::vector<double> p(3, 0.0);
    p[j] = 1.0;
    unit_load.push_back(operator_statics(beam, mesh.supports, midspan_loads(mesh, p)));
    for (int i = 0; i < 3; ++i) f(i, j) = unit_load.back().w[mesh.midspans[i]];
  }
  Eigen::Matrix3d expected;
  expected << 112, -36, 12, -36, 88, -36, 12, -36, 112;
  expected *= kL * kL * kL / (7680.0 * kEI);
  EXPECT_LT(relative_difference(f, expected), kExact);

  const std::vector<int>& s = mesh.supports;
  // Unit load in span 1: M_1 = -0.1 PL, M_2 = +0.025 PL, reactions (0.400, 0.725, -0.150, 0.025).
  EXPECT_NEAR(sagging(unit_load[0], s[1]), -0.1 * kL, kExact);
  EXPECT_NEAR(sagging(unit_load[0], s[2]), 0.025 * kL, kExact);
  const double r1[] = {0.400, 0.725, -0.150, 0.025};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(reaction(unit_load[0], s[i]), r1[i], kExact);
  // Unit load in the middle span: M_1 = M_2 = -0.075 PL, reactions (-0.075, 0.575, 0.575, -0.075).
  EXPECT_NEAR(sagging(unit_load[1], s[1]), -0.075 * kL, kExact);
  EXPECT_NEAR(sagging(unit_load[1], s[2]), -0.075 * kL, kExact);
  const double r2[] = {-0.075, 0.575, 0.575, -0.075};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(reaction(unit_load[1], s[i]), r2[i], kExact);
}

TEST(ShaftStatics, UnequalSpansOneAndAHalf) {
  // L1 = L, L2 = 1.5 L: F = L^3/(1536 EI)[[24.8, -16.2], [-16.2, 71.55]],
  // M_1 = -0.075 P1 L - 0.16875 P2 L.
  const Mesh mesh = continuous_beam({kL, 1.5 * kL}, {kEI, kEI}, 8);
  const core::ShaftBeam beam = mesh.beam();
  Eigen::Matrix2d f;
  double m1[2];
  for (int j = 0; j < 2; ++j) {
    const OperatorStatics s = operator_statics(
        beam, mesh.supports, midspan_loads(mesh, {j == 0 ? 1.0 : 0.0, j == 1 ? 1.0 : 0.0}));
    f(0, j) = s.w[mesh.midspans[0]];
    f(1, j) = s.w[mesh.midspans[1]];
    m1[j] = sagging(s, mesh.supports[1]);
  }
  Eigen::Matrix2d expected;
  expected << 24.8, -16.2, -16.2, 71.55;
  expected *= kL * kL * kL / (1536.0 * kEI);
  EXPECT_LT(relative_difference(f, expected), kExact);
  EXPECT_NEAR(m1[0], -0.075 * kL, kExact);
  EXPECT_NEAR(m1[1], -0.16875 * kL, kExact);
}

// Off-mid-span loads, unequal spans and EI: the classical three-moment equation with the
// point-load terms P a b (L + a)/L and P a b (L + b)/L, solved in the test.
struct OffMidCase {
  const char* name;
  std::vector<double> spans;
  std::vector<double> ei;
  int divisions;
  std::vector<PointLoad> loads;  // a must fall on a node: a multiple of span/divisions
};

void PrintTo(const OffMidCase& c, std::ostream* os) { *os << c.name; }

class OffMidSpan : public ::testing::TestWithParam<OffMidCase> {};

TEST_P(OffMidSpan, MatchesClassicalThreeMoment) {
  const OffMidCase& c = GetParam();
  const Mesh mesh = continuous_beam(c.spans, c.ei, c.divisions);
  const int n = static_cast<int>(mesh.z.size());
  Eigen::VectorXd p = Eigen::VectorXd::Zero(n);
  std::vector<int> load_node;
  for (const PointLoad& q : c.loads) {
    const int node =
        mesh.supports[q.span] + static_cast<int>(std::lround(q.a / c.spans[q.span] * c.divisions));
    ASSERT_NEAR(mesh.z[node] - mesh.z[mesh.supports[q.span]], q.a, 1e-12);
    p[node] += q.p;
    load_node.push_back(node);
  }
  const OperatorStatics s = operator_statics(mesh.beam(), mesh.supports, p);
  const ClassicalSolution ref = classical_three_moment(c.spans, c.ei, c.loads);
  const double p_scale = p.cwiseAbs().sum();
  const double m_scale = p_scale * c.spans[0];
  for (std::size_t i = 0; i < mesh.supports.size(); ++i) {
    EXPECT_NEAR(sagging(s, mesh.supports[i]), ref.support_moments[i], kExact * m_scale);
    EXPECT_NEAR(reaction(s, mesh.supports[i]), ref.reactions[i], kExact * p_scale);
  }
  double d_scale = 0.0;
  for (double d : ref.load_deflections) d_scale = std::max(d_scale, std::abs(d));
  for (std::size_t j = 0; j < c.loads.size(); ++j) {
    EXPECT_NEAR(s.w[load_node[j]], ref.load_deflections[j], kExact * d_scale);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, OffMidSpan,
    ::testing::Values(
        // 2 equal spans, P at 0.3 L in span 1: M_1 = -P a b (L + a)/(4 L^2).
        OffMidCase{"2 equal spans, P at 0.3 L", {kL, kL}, {kEI, kEI}, 10, {{0, 0.3 * kL, 1.0}}},
        // 2 equal spans, loads at 0.2 L and 0.9 L of span 2 and at 0.6 L of span 1.
        OffMidCase{"2 equal spans, 3 loads",
                   {kL, kL},
                   {kEI, kEI},
                   10,
                   {{1, 0.2 * kL, 2.0}, {1, 0.9 * kL, -0.7}, {0, 0.6 * kL, 1.3}}},
        // 3 unequal spans with different EI per span, off-mid loads in each.
        OffMidCase{"3 unequal spans and EI",
                   {kL, 1.5 * kL, 0.75 * kL},
                   {kEI, 3.0 * kEI, 0.5 * kEI},
                   20,
                   {{0, 0.35 * kL, 1.0}, {1, 0.15 * 1.5 * kL, 0.4}, {2, 0.8 * 0.75 * kL, -2.0}}},
        // 4 spans, a single load near a support.
        OffMidCase{"4 spans, load near a support",
                   {kL, kL, 2.0 * kL, kL},
                   {kEI, kEI, kEI, kEI},
                   20,
                   {{2, 0.05 * 2.0 * kL, 1.0}}}));

TEST(ShaftStatics, TwoEqualSpansOffMidClosedForm) {
  // The closed form written out: a = 0.3 L in span 1 of two equal spans.
  const double a = 0.3 * kL, b = kL - a, p = 1.0;
  const double m1 = -p * a * b * (kL + a) / (4.0 * kL * kL);  // sagging
  const double delta =
      p * a * a * b * b / (3.0 * kL * kEI) + m1 * a * (kL * kL - a * a) / (6.0 * kL * kEI);
  const double r_a = (p * b + m1) / kL, r_c = m1 / kL, r_b = p - r_a - r_c;
  const Mesh mesh = continuous_beam({kL, kL}, {kEI, kEI}, 10);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<int>(mesh.z.size()));
  f[3] = p;  // node 3 is at 0.3 L
  const OperatorStatics s = operator_statics(mesh.beam(), mesh.supports, f);
  EXPECT_NEAR(sagging(s, mesh.supports[1]), m1, kExact * kL);
  EXPECT_NEAR(s.w[3], delta, kExact * std::abs(delta));
  EXPECT_NEAR(reaction(s, mesh.supports[0]), r_a, kExact);
  EXPECT_NEAR(reaction(s, mesh.supports[1]), r_b, kExact);
  EXPECT_NEAR(reaction(s, mesh.supports[2]), r_c, kExact);
}

TEST(ShaftStatics, OverhangTipLoad) {
  // Supports at 0 and L, overhang a, tip load P: tip deflection P a^2 (L + a)/(3 EI),
  // support forces along +w: +P a/L at A (hold-down), -P (L + a)/L at B; EI w'' at B = +P a.
  const double a = 0.4 * kL, p = 1.0;
  const Mesh mesh = continuous_beam({kL}, {kEI}, 6, 0.0, a, 5);
  const int tip = static_cast<int>(mesh.z.size()) - 1;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(tip + 1);
  f[tip] = p;
  const OperatorStatics s = operator_statics(mesh.beam(), mesh.supports, f);
  const double tip_deflection = p * a * a * (kL + a) / (3.0 * kEI);
  EXPECT_NEAR(s.w[tip], tip_deflection, kExact * tip_deflection);
  EXPECT_NEAR(s.forces[mesh.supports[0]], p * a / kL, kExact);
  EXPECT_NEAR(s.forces[mesh.supports[1]], -p * (kL + a) / kL, kExact);
  EXPECT_NEAR(s.moments[mesh.supports[1]], p * a, kExact * p * a);
  EXPECT_NEAR(s.moments[tip], 0.0, kExact * p * a);
}

}  // namespace
}  // namespace rotordem::test
