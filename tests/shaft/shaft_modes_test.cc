// Natural frequencies: lumped-mass shafts (ShaftBeam + modes_linear) converge to the continuous
// multi-span beam of docs/physics.md §4.7; the one-mass-per-span lumped versions are exact.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/study/modes_linear.h"
#include "core/model/shaft_beam.h"
#include "tests/shaft/shaft_test_util.h"

namespace rotordem::test {
namespace {

constexpr double kPi = std::numbers::pi;

// Relative error of omega allowed at the finest mesh (64 divisions per span), all ends pinned:
// the lumped error there is < 4e-7 (O(n^-4)), so this is set by the references' printed
// rounding (6 digits: <= 3e-6 relative in omega = lambda^2).
constexpr double kFinestErrorPinned = 1e-5;
// With a free end the error is c/n^2 with c ~ 1.3 (pinned-free) to 5.2 (free-free, mode 2),
// i.e. <= 1.3e-3 at n = 64.
constexpr double kFinestErrorFreeEnd = 2e-3;
// The observed order p from successive differences, |w_n - w_2n| / |w_2n - w_4n| ~ 2^p, must
// be within this of the expected order once the mesh resolves the mode (n >= 8).
constexpr double kOrderSlack = 0.5;
// Differences below this (relative) are eigensolver rounding (~eps (lambda_max/lambda_1), a
// few 1e-9 at 320 nodes), not discretisation error.
constexpr double kSolverNoise = 1e-8;
// Lumped versions: exact constants are checked to rounding, printed ones to their last digit.
constexpr double kRounding = 1e-10;
constexpr double kPrintedDigit = 1e-5;

// Newton on a characteristic equation g(x) = 0 from a starting guess.
template <typename G, typename DG>
double newton(G g, DG dg, double x) {
  for (int i = 0; i < 50; ++i) x -= g(x) / dg(x);
  return x;
}

// tan x = tanh x: clamped-pinned span (second mode of two equal spans) and pinned-free beam.
double tan_tanh_root(double guess) {
  return newton([](double x) { return std::tan(x) - std::tanh(x); },
                [](double x) {
                  return 1.0 / (std::cos(x) * std::cos(x)) - 1.0 / (std::cosh(x) * std::cosh(x));
                },
                guess);
}

// cos x cosh x = 1: free-free beam.
double free_free_root(double guess) {
  return newton([](double x) { return std::cos(x) * std::cosh(x) - 1.0; },
                [](double x) { return -std::sin(x) * std::cosh(x) + std::cos(x) * std::sinh(x); },
                guess);
}

struct ConvergenceCase {
  std::string name;
  std::vector<double> spans;       // in units of L
  std::vector<int> divisions_per;  // divisions of each span per unit n
  bool pin_first, pin_last;        // the outer span ends pinned (else free); inner always pinned
  std::vector<double> lambda;      // references, lambda w.r.t. L (flexible modes)
  double expected_order;           // of the lumped-mass error in omega
  double finest_tolerance;         // relative error of omega at n = 64
};

// lambda_k = (omega_k sqrt(m L^4 / EI))^(1/2) of the flexible modes of the lumped shaft with
// n divisions per unit (rigid-body modes of free ends skipped).
std::vector<double> lumped_lambdas(const ConvergenceCase& c, int n, double l, double ei,
                                   double mass_per_length, int num_modes) {
  std::vector<double> spans, span_ei;
  std::vector<int> divisions;
  for (std::size_t s = 0; s < c.spans.size(); ++s) {
    spans.push_back(c.spans[s] * l);
    span_ei.push_back(ei);
    divisions.push_back(c.divisions_per[s] * n);
  }
  const Mesh mesh = continuous_beam(spans, span_ei, divisions);
  std::vector<int> pins = mesh.supports;
  if (!c.pin_last) pins.pop_back();
  if (!c.pin_first) pins.erase(pins.begin());
  const std::vector<double> masses =
      core::lumped_nodal_masses(mesh.z, std::vector<double>(mesh.ei.size(), mass_per_length));
  const Eigen::Map<const Eigen::VectorXd> mass_vector(masses.data(),
                                                      static_cast<Eigen::Index>(masses.size()));
  const core::LinearModes modes =
      core::linear_modes(mesh.beam().stiffness_matrix(), mass_vector, pins);
  const double unit = std::sqrt(ei / (mass_per_length * l * l * l * l));
  std::vector<double> out;
  for (int k = 0; k < modes.num_modes() && static_cast<int>(out.size()) < num_modes; ++k) {
    if (!modes.rigid_body[k]) out.push_back(std::sqrt(modes.omega[k] / unit));
  }
  return out;
}

TEST(ShaftModes, LumpedShaftConvergesToContinuousBeam) {
  const double tt1 = tan_tanh_root(3.9266), tt2 = tan_tanh_root(7.0686);
  ASSERT_NEAR(tt1, 3.92660, 5e-6);  // docs/physics.md §4.7's printed values
  ASSERT_NEAR(tt2, 7.06858, 5e-6);
  ASSERT_NEAR(free_free_root(4.73), 4.73004, 5e-6);  // cos x cosh x = 1, textbook value
  // All ends pinned: the lumped (trapezoidal) mass integrates G(x, s) phi(s) with both
  // vanishing at the pins, so the O(h^2) end correction of Euler-Maclaurin drops and the
  // error is O(h^4) (from the kink of the Green's function). A free end restores O(h^2).
  const std::vector<ConvergenceCase> cases{
      {"1 span", {1.0}, {1}, true, true, {kPi, 2 * kPi, 3 * kPi}, 4.0, kFinestErrorPinned},
      {"2 equal spans",
       {1.0, 1.0},
       {1, 1},
       true,
       true,
       {kPi, tt1, 2 * kPi},
       4.0,
       kFinestErrorPinned},
      {"3 equal spans",
       {1.0, 1.0, 1.0},
       {1, 1, 1},
       true,
       true,
       {kPi, 3.55641, 4.29753},
       4.0,
       kFinestErrorPinned},
      {"2 spans L, 1.5L",
       {1.0, 1.5},
       {2, 3},
       true,
       true,
       {2.31304, 3.50714, 4.52517},
       4.0,
       kFinestErrorPinned},
      {"pinned-free (overhang)", {1.0}, {1}, true, false, {tt1, tt2}, 2.0, kFinestErrorFreeEnd},
      {"free-free",
       {1.0},
       {1},
       false,
       false,
       {free_free_root(4.73), free_free_root(7.85)},
       2.0,
       kFinestErrorFreeEnd},
  };
  const double l = 0.7, ei = 3.3e3, rho_a = 2.4;  // arbitrary: lambda is scale-free
  const std::vector<int> ns{2, 4, 8, 16, 32, 64};
  for (const ConvergenceCase& c : cases) {
    const std::size_t num_modes = c.lambda.size();
    std::printf("  %s: relative error of omega = lambda^2 vs n (divisions per span/unit)\n",
                c.name.c_str());
    std::printf("  %4s", "n");
    for (double ref : c.lambda) std::printf("  lambda (ref %.5f)   error", ref);
    std::printf("\n");
    std::vector<std::vector<double>> omega(num_modes);
    for (int n : ns) {
      const std::vector<double> lam =
          lumped_lambdas(c, n, l, ei, rho_a, static_cast<int>(num_modes));
      std::printf("  %4d", n);
      for (std::size_t k = 0; k < num_modes; ++k) {
        if (k < lam.size()) {
          omega[k].push_back(lam[k] * lam[k]);
          const double ref = c.lambda[k] * c.lambda[k];
          std::printf("  %12.6f        %8.2e", lam[k], std::abs(omega[k].back() - ref) / ref);
        } else {
          omega[k].push_back(0.0);  // mesh too coarse for this mode
          std::printf("  %12s        %8s", "-", "-");
        }
      }
      std::printf("\n");
    }
    for (std::size_t k = 0; k < num_modes; ++k) {
      const double ref = c.lambda[k] * c.lambda[k];
      EXPECT_LT(std::abs(omega[k].back() - ref) / ref, c.finest_tolerance)
          << c.name << " mode " << k + 1;
      // Observed order from successive differences (independent of the reference's digits).
      int judged = 0;
      for (std::size_t i = 2; i < ns.size(); ++i) {
        if (ns[i - 2] < 8 || omega[k][i - 2] == 0.0) continue;
        const double d_coarse = std::abs(omega[k][i - 2] - omega[k][i - 1]) / ref;
        const double d_fine = std::abs(omega[k][i - 1] - omega[k][i]) / ref;
        if (d_fine < kSolverNoise) continue;
        const double order = std::log2(d_coarse / d_fine);
        EXPECT_NEAR(order, c.expected_order, kOrderSlack)
            << c.name << " mode " << k + 1 << " n = " << ns[i];
        ++judged;
      }
      EXPECT_GE(judged, 1) << c.name << " mode " << k + 1 << ": too few points to see the order";
    }
  }
}

// Massless continuous beam, one mass m at each mid-span: omega sqrt(m L^3 / EI).
std::vector<double> one_mass_per_span(int num_spans, double l, double ei, double mass) {
  const Mesh mesh =
      continuous_beam(std::vector<double>(num_spans, l), std::vector<double>(num_spans, ei), 2);
  Eigen::VectorXd masses = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mesh.z.size()));
  for (int node : mesh.midspans) masses[node] = mass;
  const core::LinearModes modes =
      core::linear_modes(mesh.beam().stiffness_matrix(), masses, mesh.supports);
  std::vector<double> out;
  for (int k = 0; k < modes.num_modes(); ++k) {
    out.push_back(modes.omega[k] * std::sqrt(mass * l * l * l / ei));
  }
  return out;
}

TEST(ShaftModes, OneMassPerSpanLumpedVersions) {
  const double l = 1.7, ei = 9.0e3, mass = 3.1;
  const std::vector<double> one = one_mass_per_span(1, l, ei, mass);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one[0], std::sqrt(48.0), kRounding);
  const std::vector<double> two = one_mass_per_span(2, l, ei, mass);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_NEAR(two[0], std::sqrt(48.0), kRounding);         // antisymmetric
  EXPECT_NEAR(two[1], std::sqrt(768.0 / 7.0), kRounding);  // symmetric, 10.47446
  EXPECT_NEAR(two[1], 10.47446, kPrintedDigit);
  const std::vector<double> three = one_mass_per_span(3, l, ei, mass);
  ASSERT_EQ(three.size(), 3u);
  EXPECT_NEAR(three[0], 6.92820, kPrintedDigit);
  EXPECT_NEAR(three[1], 8.76356, kPrintedDigit);
  EXPECT_NEAR(three[2], 12.15287, kPrintedDigit);
}

// ---- modes_linear itself ----

// Mass-orthonormality and the eigen-equation hold to rounding of a dense solve.
constexpr double kEigenResidual = 1e-9;

TEST(LinearModes, FreeFreeShaftHasTwoRigidBodyModes) {
  const Mesh mesh = continuous_beam({0.5, 0.5}, {2.0e3, 2.0e3}, 6);
  const core::ShaftBeam beam = mesh.beam();
  const Eigen::MatrixXd k = beam.stiffness_matrix();
  const std::vector<double> mv =
      core::lumped_nodal_masses(mesh.z, std::vector<double>(mesh.ei.size(), 5.0));
  const Eigen::VectorXd m = Eigen::Map<const Eigen::VectorXd>(mv.data(), 13);
  const core::LinearModes modes = core::linear_modes(k, m, {});
  ASSERT_EQ(modes.num_modes(), 13);
  EXPECT_EQ(modes.num_rigid_body, 2);
  EXPECT_TRUE(modes.rigid_body[0] && modes.rigid_body[1] && !modes.rigid_body[2]);
  EXPECT_EQ(modes.omega[0], 0.0);
  EXPECT_GT(modes.omega[2], 0.0);
  const Eigen::MatrixXd& phi = modes.shapes;
  const Eigen::MatrixXd ortho = phi.transpose() * m.asDiagonal() * phi;
  EXPECT_LT((ortho - Eigen::MatrixXd::Identity(13, 13)).cwiseAbs().maxCoeff(), kEigenResidual);
  const Eigen::MatrixXd residual =
      k * phi - m.asDiagonal() * phi * modes.omega_squared.asDiagonal();
  EXPECT_LT(residual.cwiseAbs().maxCoeff() / k.cwiseAbs().maxCoeff(), kEigenResidual);
}

// A heavy disk on a light, finely meshed chain (issue 13): the disk mode's eigenvalue is 1e-13
// of the light nodes' largest, which a threshold relative to the largest eigenvalue called a
// rigid-body mode (0 Hz). Rigid-body modes are the null space of K, whatever the masses.
// Fixed-fixed chain of 50 springs k, nodes 1e-8 kg, a 1e3 kg disk at the middle node: the disk
// sees the two 25-spring halves in parallel, k / 12.5, the light nodes' inertia adds O(1e-11).
// The eigensolver's rounding eps * lambda_max / lambda_disk = 2.2e-16 * 4e14 / 80 ~ 1e-3 sets
// the tolerance (1.8e-4 measured): such a mesh is ill-conditioned, not wrong.
constexpr double kHeavyDiskRelative = 2e-3;

TEST(LinearModes, HeavyDiskOnALightChainIsNotARigidBodyMode) {
  const int n = 51;  // nodes 0 and 50 fixed
  const double k = 1.0e6;
  Eigen::MatrixXd stiff = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) {
    stiff(i, i) += k;
    stiff(i + 1, i + 1) += k;
    stiff(i, i + 1) -= k;
    stiff(i + 1, i) -= k;
  }
  Eigen::VectorXd m = Eigen::VectorXd::Constant(n, 1e-8);
  m[25] = 1e3;
  const core::LinearModes modes = core::linear_modes(stiff, m, {0, n - 1});
  EXPECT_EQ(modes.num_rigid_body, 0);
  EXPECT_NEAR(modes.omega_squared[0] / (k / 12.5 / 1e3), 1.0, kHeavyDiskRelative);
}

TEST(LinearModes, FixedDofsAreRemovedAndZeroInShapes) {
  const Mesh mesh = continuous_beam({0.5, 0.5}, {2.0e3, 2.0e3}, 4);
  const Eigen::VectorXd m = Eigen::VectorXd::Constant(9, 0.4);
  const core::LinearModes modes =
      core::linear_modes(mesh.beam().stiffness_matrix(), m, {8, 0, 4, 0});
  EXPECT_EQ(modes.num_modes(), 6);
  EXPECT_EQ(modes.num_rigid_body, 0);
  EXPECT_EQ(modes.free_dofs, (std::vector<int>{1, 2, 3, 5, 6, 7}));
  for (int k = 0; k < modes.num_modes(); ++k) {
    EXPECT_EQ(modes.shapes(0, k), 0.0);
    EXPECT_EQ(modes.shapes(4, k), 0.0);
    EXPECT_EQ(modes.shapes(8, k), 0.0);
    EXPECT_GT(modes.omega[k], 0.0);
  }
  EXPECT_THROW(core::linear_modes(Eigen::MatrixXd::Zero(3, 3), Eigen::VectorXd::Ones(3), {3}),
               std::invalid_argument);
  EXPECT_THROW(core::linear_modes(Eigen::MatrixXd::Zero(3, 3), Eigen::Vector3d(1, 0, 1), {}),
               std::invalid_argument);
}

TEST(LinearModes, LumpedMassesSplitEachIntervalInHalves) {
  const std::vector<double> z{0.0, 0.2, 0.5, 1.0};
  const std::vector<double> rho{10.0, 20.0, 4.0};
  const std::vector<double> m = core::lumped_nodal_masses(z, rho);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_NEAR(m[0], 1.0, kRounding);
  EXPECT_NEAR(m[1], 1.0 + 3.0, kRounding);
  EXPECT_NEAR(m[2], 3.0 + 1.0, kRounding);
  EXPECT_NEAR(m[3], 1.0, kRounding);
}

}  // namespace
}  // namespace rotordem::test
