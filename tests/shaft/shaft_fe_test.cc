// The runtime operator and the span reduction against an independent Euler-Bernoulli FE model
// (tests/shaft/fe_beam.h), on uniform, stepped and irregular shafts.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/model/shaft_beam.h"
#include "core/model/shaft_reduction.h"
#include "tests/shaft/fe_beam.h"
#include "tests/shaft/shaft_test_util.h"

namespace rotordem::test {
namespace {

// Both sides are exact condensations of the same beam; they differ by rounding only. The FE
// side inverts K_tt (condition up to ~1e8 for 50 irregular nodes), hence not 1e-14.
constexpr double kFeAgreement = 1e-10;

struct Shaft {
  std::string name;
  std::vector<double> z;
  std::vector<double> ei;
};

Shaft uniform(int n, double length, double ei) {
  Shaft s{"uniform" + std::to_string(n), {}, {}};
  for (int i = 0; i < n; ++i) s.z.push_back(length * i / (n - 1));
  s.ei.assign(n - 1, ei);
  return s;
}

// Irregular intervals in [h_min, h_max] and EI in [ei_min, ei_max] (log-uniform), fixed seed.
Shaft irregular(const std::string& name, int n, double h_min, double h_max, double ei_min,
                double ei_max, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Shaft s{name, {0.0}, {}};
  for (int i = 1; i < n; ++i) {
    s.z.push_back(s.z.back() + h_min + (h_max - h_min) * u(rng));
    s.ei.push_back(ei_min * std::pow(ei_max / ei_min, u(rng)));
  }
  return s;
}

std::vector<Shaft> shafts() {
  std::vector<Shaft> out;
  out.push_back(uniform(3, 0.8, 1.2e4));
  out.push_back(uniform(12, 1.5, 5.0e3));
  // Stepped: journals thin, a thick disk hub in the middle (EI ratio 200).
  Shaft stepped{"stepped9",
                {0.0, 0.05, 0.12, 0.3, 0.42, 0.5, 0.7, 0.85, 0.9},
                {800.0, 800.0, 2.0e4, 1.6e5, 1.6e5, 2.0e4, 800.0, 800.0}};
  out.push_back(stepped);
  out.push_back(irregular("unequal15", 15, 0.02, 0.5, 3.0e3, 3.0e3, 11u));
  out.push_back(irregular("irregular30", 30, 0.01, 0.2, 1.0e3, 1.0e5, 7u));
  out.push_back(irregular("irregular50", 50, 0.01, 0.1, 1.0e2, 1.0e4, 3u));
  return out;
}

TEST(ShaftFe, CondensedStiffnessMatchesFe) {
  for (const Shaft& s : shafts()) {
    const core::ShaftBeam beam(s.z, s.ei);
    const Eigen::MatrixXd k = beam.stiffness_matrix();
    const Eigen::MatrixXd k_fe = fe_condensed_stiffness(s.z, s.ei);
    const double diff = relative_difference(k, k_fe);
    std::printf("  FE agreement %-12s n = %2d: max|K - K_fe| / max|K_fe| = %.2e\n", s.name.c_str(),
                beam.num_nodes(), diff);
    EXPECT_LT(diff, kFeAgreement) << s.name;
  }
}

TEST(ShaftFe, TwoNodesCarryNoBending) {
  // One interval with moment-free ends: only rigid-body motion, K = 0 (FE agrees).
  const std::vector<double> z{0.1, 0.6}, ei{4.0e3};
  const core::ShaftBeam beam(z, ei);
  const Eigen::MatrixXd k_fe = fe_condensed_stiffness(z, ei);
  const double scale = ei[0] / std::pow(z[1] - z[0], 3);  // a typical entry of the element
  EXPECT_EQ(beam.stiffness_matrix().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT(k_fe.cwiseAbs().maxCoeff(), kFeAgreement * scale);
  const double w[2] = {0.3, -0.2};
  double f[2] = {1.0, 1.0}, scratch[2];
  beam.apply(w, f, scratch);
  EXPECT_EQ(f[0], 0.0);
  EXPECT_EQ(f[1], 0.0);
}

TEST(ShaftFe, BendingMomentsMatchFeEndMoments) {
  // EI w'' at every node from the three-moment solve vs the FE element end moments.
  for (const Shaft& s : shafts()) {
    const core::ShaftBeam beam(s.z, s.ei);
    const int n = beam.num_nodes();
    std::mt19937 rng(5u);
    std::uniform_real_distribution<double> u(-1e-3, 1e-3);
    Eigen::VectorXd w(n);
    for (int i = 0; i < n; ++i) w[i] = u(rng);
    // FE: prescribe all w, solve for the rotations with zero nodal moments.
    const Eigen::MatrixXd k = fe_full_stiffness(s.z, s.ei);
    Eigen::MatrixXd ktt(n, n), ktw(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        ktt(i, j) = k(2 * i + 1, 2 * j + 1);
        ktw(i, j) = k(2 * i + 1, 2 * j);
      }
    }
    const Eigen::VectorXd theta = -ktt.llt().solve(ktw * w);
    Eigen::VectorXd m_fe(n), m(n);
    m_fe[0] = 0.0;
    for (int e = 0; e + 1 < n; ++e) {
      const double l = s.z[e + 1] - s.z[e];
      const double c = s.ei[e] / (l * l * l);
      m_fe[e + 1] =
          c * (6 * l * w[e] + 2 * l * l * theta[e] - 6 * l * w[e + 1] + 4 * l * l * theta[e + 1]);
    }
    beam.bending_moments(w.data(), m.data());
    EXPECT_LT(relative_difference(m, m_fe), kFeAgreement) << s.name;
  }
}

// ---- Span reduction (shaft_reduction.h) ----

struct ReductionCase {
  std::string name;
  Mesh mesh;
  std::vector<int> loads;
};

std::vector<int> all_but_supports(const Mesh& m) {
  std::vector<int> loads;
  for (int i = 0; i < static_cast<int>(m.z.size()); ++i) {
    if (std::find(m.supports.begin(), m.supports.end(), i) == m.supports.end()) {
      loads.push_back(i);
    }
  }
  return loads;
}

std::vector<ReductionCase> reduction_cases() {
  std::vector<ReductionCase> out;
  {
    const Mesh m = continuous_beam({1.0, 1.0}, {2.0e3, 2.0e3}, 4);
    out.push_back({"2 equal spans, mid-span loads", m, m.midspans});
  }
  {
    const Mesh m = continuous_beam({0.4, 0.9, 0.6}, {1.0e3, 5.0e4, 3.0e3}, 6);
    out.push_back({"3 stepped spans, all nodes", m, all_but_supports(m)});
  }
  {
    Mesh m = continuous_beam({0.5, 0.7}, {4.0e3, 4.0e3}, 4, 0.2, 0.3, 3);
    m.ei[1] = 1.0e3;  // a thin neck on the left overhang
    out.push_back({"overhangs both sides", m, all_but_supports(m)});
  }
  {
    // Two bearings, not at the ends (a single span with two overhangs).
    const Mesh m = continuous_beam({1.1}, {6.0e3}, 10, 0.25, 0.15, 2);
    out.push_back({"one span, overhangs", m, {0, 3, 7, m.supports[1] + 2}});
  }
  {
    // 5 supports on an irregular 40-node shaft.
    const Shaft s = irregular("", 40, 0.01, 0.1, 1.0e2, 1.0e4, 9u);
    Mesh m{s.z, s.ei, {2, 11, 19, 30, 37}, {}};
    out.push_back({"5 supports, irregular 40 nodes", m, all_but_supports(m)});
  }
  return out;
}

TEST(ShaftReduction, MatchesFeFlexibilityReactionsAndMoments) {
  for (const ReductionCase& c : reduction_cases()) {
    const core::ShaftBeam beam = c.mesh.beam();
    const core::SpanReduction r = core::reduce_spans(beam, c.mesh.supports, c.loads);
    const FeSupported fe = fe_supported(c.mesh.z, c.mesh.ei, c.mesh.supports, c.loads);
    const double df = relative_difference(r.flexibility, fe.flexibility);
    const double dr = relative_difference(r.reactions, fe.reactions);
    const double dm = relative_difference(r.support_moments, fe.support_moments);
    std::printf("  reduction vs FE %-32s F %.1e  reactions %.1e  moments %.1e\n", c.name.c_str(),
                df, dr, dm);
    EXPECT_LT(df, kFeAgreement) << c.name;
    EXPECT_LT(dr, kFeAgreement) << c.name;
    EXPECT_LT(dm, kFeAgreement) << c.name;
  }
}

TEST(ShaftReduction, MatchesRuntimeOperatorOnRigidSupports) {
  // The reduction (force method) and the operator (displacement method, partitioned K) agree.
  for (const ReductionCase& c : reduction_cases()) {
    const core::ShaftBeam beam = c.mesh.beam();
    const core::SpanReduction r = core::reduce_spans(beam, c.mesh.supports, c.loads);
    Eigen::MatrixXd f(r.num_loads(), r.num_loads());
    for (int j = 0; j < r.num_loads(); ++j) {
      Eigen::VectorXd p = Eigen::VectorXd::Zero(beam.num_nodes());
      p[c.loads[j]] = 1.0;
      const OperatorStatics s = operator_statics(beam, c.mesh.supports, p);
      for (int i = 0; i < r.num_loads(); ++i) f(i, j) = s.w[c.loads[i]];
    }
    EXPECT_LT(relative_difference(r.flexibility, f), kFeAgreement) << c.name;
  }
}

// Equivalent stiffness printed by docs/physics.md to 5 significant digits (EI/L^3 units).
constexpr double kPrinted = 5e-4;
// Algebraic identities of the reduction; rounding only.
constexpr double kIdentity = 1e-12;

TEST(ShaftReduction, EquivalentStiffnessAndLoadsTwoSpans) {
  const double l = 1.3, ei = 2.7e3, unit = ei / (l * l * l);
  const Mesh m = continuous_beam({l, l}, {ei, ei}, 4);
  const core::SpanReduction r = core::reduce_spans(m.beam(), m.supports, m.midspans);
  // k_eq = 1/F_11 = 1536/23 EI/L^3 = 66.783; C_12 = F_12/F_11 = -9/23.
  EXPECT_NEAR(r.equivalent_stiffness[0] / unit, 1536.0 / 23.0, kIdentity * 1536.0 / 23.0);
  EXPECT_NEAR(r.equivalent_stiffness[1] / unit, 66.783, kPrinted);
  EXPECT_NEAR(r.equivalent_load_coefficients(0, 1), -9.0 / 23.0, kIdentity);
  EXPECT_EQ(r.equivalent_load_coefficients(0, 0), 0.0);
  // Symmetric loading sees 768/7 EI/L^3 (propped cantilever), antisymmetric 48 EI/L^3.
  const Eigen::Vector2d sym(1.0, 1.0), anti(1.0, -1.0);
  EXPECT_NEAR(1.0 / r.deflections(sym)[0] / unit, 768.0 / 7.0, kIdentity * 768.0 / 7.0);
  EXPECT_NEAR(1.0 / r.deflections(anti)[0] / unit, 48.0, kIdentity * 48.0);
  // delta_i = (P_i + P_eq,i) / k_eq,i reproduces the continuous beam.
  const Eigen::Vector2d p(0.7, -1.9);
  const Eigen::VectorXd single_span =
      (p + r.equivalent_loads(p)).cwiseQuotient(r.equivalent_stiffness);
  EXPECT_LT(relative_difference(single_span, r.deflections(p)), kIdentity);
  // Support moments (EI w'' convention: +3(P1+P2)L/32 over B) and reactions along +w.
  EXPECT_NEAR(r.support_bending_moments(p)[1], 3.0 * (p[0] + p[1]) * l / 32.0, kIdentity * l);
  const Eigen::VectorXd reactions = r.support_reactions(Eigen::Vector2d(1.0, 0.0));
  EXPECT_NEAR(reactions[0], -13.0 / 32.0, kIdentity);
  EXPECT_NEAR(reactions[1], -11.0 / 16.0, kIdentity);
  EXPECT_NEAR(reactions[2], 3.0 / 32.0, kIdentity);
}

TEST(ShaftReduction, EquivalentStiffnessThreeSpans) {
  const double l = 0.9, ei = 1.1e4, unit = ei / (l * l * l);
  const Mesh m = continuous_beam({l, l, l}, {ei, ei, ei}, 2);
  const core::SpanReduction r = core::reduce_spans(m.beam(), m.supports, m.midspans);
  // 1/F_ii = 7680/112 = 68.571 (outer), 7680/88 = 87.273 (middle).
  EXPECT_NEAR(r.equivalent_stiffness[0] / unit, 7680.0 / 112.0, kIdentity * 70);
  EXPECT_NEAR(r.equivalent_stiffness[1] / unit, 87.273, kPrinted);
  EXPECT_NEAR(r.equivalent_stiffness[2] / unit, 68.571, kPrinted);
  EXPECT_NEAR(r.equivalent_load_coefficients(1, 0), -36.0 / 88.0, kIdentity);
  EXPECT_NEAR(r.equivalent_load_coefficients(0, 2), 12.0 / 112.0, kIdentity);
}

TEST(ShaftReduction, RejectsBadNodeLists) {
  const Mesh m = continuous_beam({1.0, 1.0}, {1.0, 1.0}, 2);
  const core::ShaftBeam beam = m.beam();
  EXPECT_THROW(core::reduce_spans(beam, {2}, {1}), std::invalid_argument);        // 1 support
  EXPECT_THROW(core::reduce_spans(beam, {4, 0}, {1}), std::invalid_argument);     // unsorted
  EXPECT_THROW(core::reduce_spans(beam, {0, 2, 4}, {2}), std::invalid_argument);  // on support
  EXPECT_THROW(core::reduce_spans(beam, {0, 4}, {1, 1}), std::invalid_argument);  // duplicate
  EXPECT_THROW(core::reduce_spans(beam, {0, 5}, {1}), std::invalid_argument);     // range
}

}  // namespace
}  // namespace rotordem::test
