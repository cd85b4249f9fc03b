// The paper's span reduction as `rotordem modes` reports it for a compiled shaft (support
// moments, reactions, flexibility, equivalent stiffness 1/F_ii, equivalent-load coefficients
// F_ij/F_ii) against the FE model condensed onto the same nodes (fe_beam.h), against the
// runtime operator's statics and against the printed values of docs/physics.md §4.6.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/study/modes.h"
#include "tests/shaft/fe_beam.h"
#include "tests/shaft/multispan_scenes.h"
#include "tests/shaft/shaft_test_util.h"

namespace rotordem::test {
namespace {

// Three independent exact computations (Mohr integrals, Hermite FE, the three-moment
// operator) on <= 60 nodes: they agree to the rounding of dense solves (condition ~ 1e7).
constexpr double kExact = 1e-9;
// docs/physics.md prints k_eq to 5 significant digits.
constexpr double kPrinted = 1e-4;

// A stepped 3-span shaft with an overhang on each side and disks in two of the spans.
MultispanSpec stepped_spec() {
  MultispanSpec spec;
  spec.spans = {0.5, 0.9, 0.7};
  spec.diameters = {0.04, 0.055, 0.045};
  spec.divisions = 4;
  spec.loads = {0.21, 0.5 + 0.33, 0.5 + 0.61};
  spec.load_mass = 3.0;
  return spec;
}

// The stepped spec with overhangs: segments before the first and after the last support.
core::Scene with_overhangs(const MultispanSpec& spec, double left, double right) {
  core::Scene s = multispan_scene(spec);
  core::ShaftDesc& sh = s.shafts[0];
  core::ShaftSegmentDesc g = sh.segments.front();
  g.length = left;
  g.divisions = 2;
  sh.segments.insert(sh.segments.begin(), g);
  for (core::ShaftStationDesc& st : sh.stations) st.position += left;
  g = sh.segments.back();
  g.length = right;
  g.divisions = 2;
  sh.segments.push_back(g);
  double total = 0.0;
  for (const core::ShaftSegmentDesc& seg : sh.segments) total += seg.length;
  core::ElementDesc tip;
  tip.name = "overhang_disk";
  tip.radius = 0.03;
  tip.mass = 2.0;
  s.elements.push_back(tip);
  sh.stations.push_back({tip.name, total});
  return s;
}

std::vector<int> node_indices(const core::ShaftOperator& op, const std::vector<int>& elements) {
  std::vector<int> out;
  for (int e : elements) {
    for (std::size_t k = 0; k < op.nodes.size(); ++k) {
      if (op.nodes[k] == e) out.push_back(static_cast<int>(k));
    }
  }
  return out;
}

TEST(MultispanReduction, CompiledOperatorIsTheCondensedFeStiffness) {
  const core::Scene scene = with_overhangs(stepped_spec(), 0.15, 0.2);
  const auto model = compile_scene(scene);
  const core::ShaftOperator& op = model->shafts.at(0);
  const Eigen::MatrixXd fe = fe_condensed_stiffness(op.beam.positions(), op.beam.flexural_rigidity());
  EXPECT_LT(relative_difference(op.beam.stiffness_matrix(), fe), kExact);
  // EI per interval is the segment's E pi d^4 / 64 (stations split segments, never merge them).
  for (double ei : op.beam.flexural_rigidity()) {
    bool found = false;
    for (double d : {0.04, 0.055, 0.045}) {
      found |= std::abs(ei - 2.1e11 * second_moment(d)) <= kExact * ei;
    }
    EXPECT_TRUE(found) << ei;
  }
}

TEST(MultispanReduction, ReportedReductionMatchesCondensedFe) {
  const core::Scene scene = with_overhangs(stepped_spec(), 0.15, 0.2);
  const auto model = compile_scene(scene);
  const core::ModesReport r = core::analyse_modes(scene, *model, {});
  ASSERT_EQ(r.spans.size(), 1u);
  const core::ShaftSpans& s = r.spans[0];
  ASSERT_TRUE(s.reduction.has_value()) << s.note;
  const core::SpanReduction& red = *s.reduction;
  // Loads: the three disks, the overhang disk, and the mid-span node of the third span
  // (which carries no disk); spans numbered 1..3 between supports, 4 the right overhang.
  ASSERT_EQ(s.load_elements.size(), 5u);
  EXPECT_EQ(s.load_span, (std::vector<int>{1, 2, 2, 3, 4}));
  EXPECT_EQ(model->element_names[s.load_elements[4]], "overhang_disk");
  EXPECT_NEAR(s.load_positions[3], 0.15 + 0.5 + 0.9 + 0.35, 1e-12);  // mid-span node of span 3
  ASSERT_EQ(s.support_elements.size(), 4u);

  const core::ShaftOperator& op = model->shafts.at(0);
  const std::vector<int> sup = node_indices(op, s.support_elements);
  const std::vector<int> loads = node_indices(op, s.load_elements);
  const FeSupported fe = fe_supported(op.beam.positions(), op.beam.flexural_rigidity(), sup, loads);
  EXPECT_LT(relative_difference(red.flexibility, fe.flexibility), kExact);
  EXPECT_LT(relative_difference(red.reactions, fe.reactions), kExact);
  EXPECT_LT(relative_difference(red.support_moments, fe.support_moments), kExact);
  for (int i = 0; i < red.num_loads(); ++i) {
    EXPECT_NEAR(red.equivalent_stiffness[i], 1.0 / fe.flexibility(i, i),
                kExact * red.equivalent_stiffness[i]);
    for (int j = 0; j < red.num_loads(); ++j) {
      const double c = i == j ? 0.0 : fe.flexibility(i, j) / fe.flexibility(i, i);
      EXPECT_NEAR(red.equivalent_load_coefficients(i, j), c, kExact) << i << "," << j;
    }
  }
  // The paper's single-span form reproduces the continuous beam: (P_i + P_eq,i)/k_eq,i.
  Eigen::VectorXd p(5);
  p << 1.0, -0.4, 2.0, 0.7, 0.3;
  const Eigen::VectorXd exact = fe.flexibility * p;
  const Eigen::VectorXd single_span =
      (p + red.equivalent_loads(p)).cwiseQuotient(red.equivalent_stiffness);
  EXPECT_LT((single_span - exact).cwiseAbs().maxCoeff() / exact.cwiseAbs().maxCoeff(), kExact);
}

// The reduction and the runtime operator (lateral_statics of the compiled model, journals
// pinned) are the same beam: F_ij = deflection at i under a unit load at j.
TEST(MultispanReduction, ReductionAgreesWithRuntimeStatics) {
  MultispanSpec spec = stepped_spec();
  spec.supports = Supports::bearing;
  const core::Scene scene = multispan_scene(spec);
  const auto model = compile_scene(scene);
  const core::ModesReport r = core::analyse_modes(scene, *model, {});
  const core::SpanReduction& red = r.spans.at(0).reduction.value();
  for (int j = 0; j < red.num_loads(); ++j) {
    Eigen::VectorXd loads = Eigen::VectorXd::Zero(model->num_elements);
    loads[r.spans[0].load_elements[j]] = 1.0;
    const core::LateralStatics st = core::lateral_statics(*model, 1, loads, false);
    for (int i = 0; i < red.num_loads(); ++i) {
      EXPECT_NEAR(st.deflection[r.spans[0].load_elements[i]], red.flexibility(i, j),
                  kExact * red.flexibility(j, j));
    }
    for (int s = 0; s < red.num_supports(); ++s) {
      EXPECT_NEAR(st.reaction[r.spans[0].support_elements[s]], red.reactions(s, j), kExact);
    }
  }
}

TEST(MultispanReduction, PrintedEquivalentStiffness) {
  const double l = 0.9;
  const double ei = 2.1e11 * second_moment(0.04);
  MultispanSpec spec;
  spec.spans = {l, l};
  spec.diameters = {0.04, 0.04};
  spec.loads = {0.5 * l, 1.5 * l};
  core::Scene scene = multispan_scene(spec);
  core::ModesReport r = core::analyse_modes(scene, *compile_scene(scene), {});
  // Two equal spans, mid-span loads: 1/F_11 = 1536/23 EI/L^3 = 66.783; C_12 = -9/23.
  const core::SpanReduction& two = r.spans.at(0).reduction.value();
  const double unit = ei / (l * l * l);
  EXPECT_NEAR(two.equivalent_stiffness[0] / unit, 66.783, kPrinted * 66.783);
  EXPECT_NEAR(two.equivalent_stiffness[0] / unit, 1536.0 / 23.0, kExact * 66.783);
  EXPECT_NEAR(two.equivalent_load_coefficients(0, 1), -9.0 / 23.0, kExact);
  // Three equal spans: 68.571 (outer), 87.273 (middle) EI/L^3.
  spec.spans = {l, l, l};
  spec.diameters = {0.04, 0.04, 0.04};
  spec.loads = {0.5 * l, 1.5 * l, 2.5 * l};
  scene = multispan_scene(spec);
  r = core::analyse_modes(scene, *compile_scene(scene), {});
  const core::SpanReduction& three = r.spans.at(0).reduction.value();
  EXPECT_NEAR(three.equivalent_stiffness[0] / unit, 68.571, kPrinted * 68.571);
  EXPECT_NEAR(three.equivalent_stiffness[1] / unit, 87.273, kPrinted * 87.273);
  EXPECT_NEAR(three.equivalent_stiffness[2] / unit, 68.571, kPrinted * 68.571);
  // Support moments per unit load in span 1 (sagging-positive -0.1 L, +0.025 L; the report
  // uses M = EI w'', the opposite sign).
  EXPECT_NEAR(three.support_moments(1, 0), 0.1 * l, kExact * l);
  EXPECT_NEAR(three.support_moments(2, 0), -0.025 * l, kExact * l);
}

}  // namespace
}  // namespace rotordem::test
