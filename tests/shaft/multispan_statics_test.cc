// Statics of 2- and 3-span continuous shafts through compiled scenes (ShaftDesc -> compile()
// -> Model -> core::lateral_statics): deflections at the loads, support reactions and
// support moments against the closed-form three-moment solution (docs/physics.md §4.6, written
// out independently in shaft_test_util.h) and, for elastic supports, against the FE model.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/study/modes.h"
#include "tests/shaft/fe_beam.h"
#include "tests/shaft/multispan_scenes.h"
#include "tests/shaft/shaft_test_util.h"

namespace rotordem::test {
namespace {

// The compiled operator is the exact condensation; only rounding of a dense solve on <= 60
// nodes (stiffness condition ~ 1e7) separates it from the closed forms.
constexpr double kExact = 1e-9;
// docs/physics.md prints the 3-span reactions and unequal-span flexibilities to 3-4 digits.
constexpr double kPrinted = 5e-4;

constexpr double kD = 0.04;   // [m] shaft diameter
constexpr double kE = 2.1e11; // [Pa]
const double kEI = kE * second_moment(kD);

struct Statics {
  std::vector<double> load_deflection;  // along the load, at each load
  std::vector<double> reaction;         // opposing the load positive, at each support
  std::vector<double> sagging_moment;   // at each support (docs/physics.md's sign)
};

// Loads p_j (along +y) at the load stations of a compiled multispan scene.
Statics solve(const MultispanSpec& spec, const std::vector<double>& p) {
  const auto model = compile_scene(multispan_scene(spec));
  Eigen::VectorXd loads = Eigen::VectorXd::Zero(model->num_elements);
  for (std::size_t j = 0; j < p.size(); ++j) loads[model->element_index(load_name(j))] = p[j];
  const core::LateralStatics st = core::lateral_statics(*model, 1, loads, false);
  Statics out;
  for (std::size_t j = 0; j < p.size(); ++j) {
    out.load_deflection.push_back(st.deflection[model->element_index(load_name(j))]);
  }
  // Support moments from the deflected shaft: M = EI w'' = -(sagging moment).
  const core::ShaftOperator& op = model->shafts.at(0);
  std::vector<double> w, moments(op.nodes.size());
  for (int e : op.nodes) w.push_back(st.deflection[e]);
  op.beam.bending_moments(w.data(), moments.data());
  for (std::size_t i = 0; i <= spec.spans.size(); ++i) {
    const int e = model->element_index(support_name(i));
    out.reaction.push_back(-st.reaction[e]);
    for (std::size_t k = 0; k < op.nodes.size(); ++k) {
      if (op.nodes[k] == e) out.sagging_moment.push_back(-moments[k]);
    }
  }
  return out;
}

// Positions and loads -> the classical solution's point loads.
std::vector<PointLoad> point_loads(const MultispanSpec& spec, const std::vector<double>& p) {
  std::vector<PointLoad> out;
  for (std::size_t j = 0; j < spec.loads.size(); ++j) {
    double start = 0.0;
    int span = 0;
    while (spec.loads[j] > start + spec.spans[span]) start += spec.spans[span++];
    out.push_back({span, spec.loads[j] - start, p[j]});
  }
  return out;
}

std::vector<double> span_ei(const MultispanSpec& spec) {
  std::vector<double> ei;
  for (double d : spec.diameters) ei.push_back(spec.youngs_modulus * second_moment(d));
  return ei;
}

void expect_classical(const MultispanSpec& spec, const std::vector<double>& p) {
  const Statics s = solve(spec, p);
  const ClassicalSolution c = classical_three_moment(spec.spans, span_ei(spec), point_loads(spec, p));
  double p_scale = 0.0, l_max = 0.0, ei_min = 1e300;
  for (double x : p) p_scale += std::abs(x);
  for (double l : spec.spans) l_max = std::max(l_max, l);
  for (double ei : span_ei(spec)) ei_min = std::min(ei_min, ei);
  const double w_scale = p_scale * l_max * l_max * l_max / ei_min;
  for (std::size_t j = 0; j < p.size(); ++j) {
    EXPECT_NEAR(s.load_deflection[j], c.load_deflections[j], kExact * w_scale) << "load " << j;
  }
  ASSERT_EQ(s.reaction.size(), static_cast<std::size_t>(c.reactions.size()));
  for (std::size_t i = 0; i < s.reaction.size(); ++i) {
    EXPECT_NEAR(s.reaction[i], c.reactions[static_cast<Eigen::Index>(i)], kExact * p_scale)
        << "support " << i;
    EXPECT_NEAR(s.sagging_moment[i], c.support_moments[static_cast<Eigen::Index>(i)],
                kExact * p_scale * l_max)
        << "support " << i;
  }
}

class AllSupportKinds : public ::testing::TestWithParam<Supports> {};

TEST_P(AllSupportKinds, TwoEqualSpansMidSpanLoads) {
  const double l = 0.9;
  MultispanSpec spec;
  spec.spans = {l, l};
  spec.diameters = {kD, kD};
  spec.supports = GetParam();
  spec.loads = {0.5 * l, 1.5 * l};
  if (GetParam() == Supports::spring) GTEST_SKIP() << "elastic supports: see ElasticSupports";
  // docs/physics.md §4.6: deflections L^3/(1536 EI) [[23, -9], [-9, 23]] P, M_1 = -3 (P1 + P2) L/32.
  const double unit = l * l * l / (1536.0 * kEI);
  for (const std::vector<double>& p :
       std::vector<std::vector<double>>{{1, 0}, {0, 1}, {1, 1}, {2, -0.5}}) {
    const Statics s = solve(spec, p);
    const double scale = std::abs(p[0]) + std::abs(p[1]);
    EXPECT_NEAR(s.load_deflection[0], unit * (23 * p[0] - 9 * p[1]), kExact * 23 * unit * scale);
    EXPECT_NEAR(s.load_deflection[1], unit * (-9 * p[0] + 23 * p[1]), kExact * 23 * unit * scale);
    EXPECT_NEAR(s.sagging_moment[1], -3.0 * (p[0] + p[1]) * l / 32.0, kExact * scale * l);
    expect_classical(spec, p);
  }
  // Reactions: P in span 1 only 13/32, 11/16, -3/32; in both 5/16, 11/8, 5/16.
  const Statics one = solve(spec, {1, 0});
  EXPECT_NEAR(one.reaction[0], 13.0 / 32.0, kExact);
  EXPECT_NEAR(one.reaction[1], 11.0 / 16.0, kExact);
  EXPECT_NEAR(one.reaction[2], -3.0 / 32.0, kExact);
  const Statics both = solve(spec, {1, 1});
  EXPECT_NEAR(both.reaction[0], 5.0 / 16.0, kExact);
  EXPECT_NEAR(both.reaction[1], 11.0 / 8.0, kExact);
  EXPECT_NEAR(both.reaction[2], 5.0 / 16.0, kExact);
}

INSTANTIATE_TEST_SUITE_P(Multispan, AllSupportKinds,
                         ::testing::Values(Supports::fixed, Supports::bearing));

TEST(MultispanStatics, ThreeEqualSpans) {
  const double l = 0.7;
  MultispanSpec spec;
  spec.spans = {l, l, l};
  spec.diameters = {kD, kD, kD};
  spec.loads = {0.5 * l, 1.5 * l, 2.5 * l};
  // docs/physics.md §4.6: unit load in span 1: reactions (0.400, 0.725, -0.150, 0.025),
  // M_1 = -0.1 PL, M_2 = 0.025 PL; in the middle span (-0.075, 0.575, 0.575, -0.075).
  const Statics outer = solve(spec, {1, 0, 0});
  const std::vector<double> r_outer{0.400, 0.725, -0.150, 0.025};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(outer.reaction[i], r_outer[i], kPrinted) << i;
  EXPECT_NEAR(outer.sagging_moment[1], -0.1 * l, kPrinted * l);
  EXPECT_NEAR(outer.sagging_moment[2], 0.025 * l, kPrinted * l);
  const Statics middle = solve(spec, {0, 1, 0});
  const std::vector<double> r_middle{-0.075, 0.575, 0.575, -0.075};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(middle.reaction[i], r_middle[i], kPrinted) << i;
  // F = L^3/(7680 EI) [[112, -36, 12], [-36, 88, -36], [12, -36, 112]].
  const double unit = l * l * l / (7680.0 * kEI);
  EXPECT_NEAR(outer.load_deflection[0], 112 * unit, kExact * 112 * unit);
  EXPECT_NEAR(outer.load_deflection[1], -36 * unit, kExact * 112 * unit);
  EXPECT_NEAR(outer.load_deflection[2], 12 * unit, kExact * 112 * unit);
  EXPECT_NEAR(middle.load_deflection[1], 88 * unit, kExact * 112 * unit);
  expect_classical(spec, {1.0, -0.4, 2.5});
}

TEST(MultispanStatics, TwoUnequalSpans) {
  const double l = 0.8;
  MultispanSpec spec;
  spec.spans = {l, 1.5 * l};
  spec.diameters = {kD, kD};
  spec.divisions = 6;
  spec.loads = {0.5 * l, l + 0.75 * l};
  // docs/physics.md §4.6: F = L^3/(1536 EI) [[24.8, -16.2], [-16.2, 71.55]],
  // M_1 = -0.075 P1 L - 0.16875 P2 L.
  const double unit = l * l * l / (1536.0 * kEI);
  const Statics one = solve(spec, {1, 0}), two = solve(spec, {0, 1});
  EXPECT_NEAR(one.load_deflection[0], 24.8 * unit, kPrinted * 24.8 * unit);
  EXPECT_NEAR(one.load_deflection[1], -16.2 * unit, kPrinted * 16.2 * unit);
  EXPECT_NEAR(two.load_deflection[1], 71.55 * unit, kPrinted * 71.55 * unit);
  EXPECT_NEAR(one.sagging_moment[1], -0.075 * l, kExact * l);
  EXPECT_NEAR(two.sagging_moment[1], -0.16875 * l, kExact * l);
  expect_classical(spec, {1.0, 1.0});
}

// Stepped spans (EI per span), loads off mid-span and off the division points (the mesh
// then adds nodes at the stations), several loads in one span.
TEST(MultispanStatics, SteppedUnequalSpansOffMidSpanLoads) {
  MultispanSpec spec;
  spec.spans = {0.6, 1.1, 0.75};
  spec.diameters = {0.05, 0.06, 0.045};
  spec.divisions = 5;
  spec.loads = {0.17, 0.6 + 0.31, 0.6 + 0.83, 1.7 + 0.52};
  expect_classical(spec, {1.0, 0.6, -0.3, 1.8});
  spec.divisions = 1;  // the stations alone (and the span ends) are the nodes
  expect_classical(spec, {1.0, 0.6, -0.3, 1.8});
  spec.supports = Supports::bearing;  // journals pinned to their housings at rest
  expect_classical(spec, {1.0, 0.6, -0.3, 1.8});
}

// Spring supports: the compiled model against the FE model with the same springs.
TEST(MultispanStatics, ElasticSupports) {
  const double l = 0.9;
  MultispanSpec spec;
  spec.spans = {l, l};
  spec.diameters = {kD, kD};
  spec.divisions = 4;
  spec.supports = Supports::spring;
  spec.support_stiffness = 3.0e6;  // [N/m] of the same order as 48 EI / L^3 = 1.7e6
  spec.loads = {0.3 * l, 1.6 * l};
  const std::vector<double> p{1.0, 0.7};
  const auto model = compile_scene(multispan_scene(spec));
  Eigen::VectorXd loads = Eigen::VectorXd::Zero(model->num_elements);
  for (std::size_t j = 0; j < p.size(); ++j) loads[model->element_index(load_name(j))] = p[j];
  const core::LateralStatics st = core::lateral_statics(*model, 0, loads, false);
  // FE: the compiled shaft's nodes and EI, springs on the support translations.
  const core::ShaftOperator& op = model->shafts.at(0);
  Eigen::MatrixXd k = fe_full_stiffness(op.beam.positions(), op.beam.flexural_rigidity());
  Eigen::VectorXd f = Eigen::VectorXd::Zero(k.rows());
  double reaction_sum = 0.0;
  for (std::size_t n = 0; n < op.nodes.size(); ++n) {
    const std::string& name = model->element_names[op.nodes[n]];
    if (name.rfind("support", 0) == 0) k(2 * n, 2 * n) += spec.support_stiffness;
    f[2 * static_cast<Eigen::Index>(n)] = loads[op.nodes[n]];
  }
  const Eigen::VectorXd u = k.partialPivLu().solve(f);
  const double w_scale = u.cwiseAbs().maxCoeff();
  for (std::size_t n = 0; n < op.nodes.size(); ++n) {
    EXPECT_NEAR(st.deflection[op.nodes[n]], u[2 * static_cast<Eigen::Index>(n)], kExact * w_scale)
        << model->element_names[op.nodes[n]];
    const std::string& name = model->element_names[op.nodes[n]];
    if (name.rfind("support", 0) == 0) {
      EXPECT_NEAR(st.reaction[op.nodes[n]], -spec.support_stiffness * u[2 * static_cast<Eigen::Index>(n)],
                  kExact * (p[0] + p[1]));
      reaction_sum += st.reaction[op.nodes[n]];
    }
  }
  EXPECT_NEAR(reaction_sum, -(p[0] + p[1]), kExact * (p[0] + p[1]));  // global equilibrium
}

}  // namespace
}  // namespace rotordem::test
