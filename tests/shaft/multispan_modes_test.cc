// Bending natural frequencies of multi-span shafts through compiled scenes and core/study/modes:
// uniform 2- and 3-span beams on rigid supports converge to the continuous beam (docs/physics.md
// §4.7) as the DEM nodes grow; the one-mass-per-span versions are exact; oil-film journals at
// rest are pins; spring supports match the FE model with the same springs and masses.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "core/study/modes.h"
#include "tests/shaft/fe_beam.h"
#include "tests/shaft/multispan_scenes.h"

namespace rotordem::test {
namespace {

constexpr double kPi = std::numbers::pi;

// Relative error of omega at the finest mesh (32 divisions per span), all supports pinned:
// the lumped-mass error is O(n^-4) (ShaftModes.LumpedShaftConvergesToContinuousBeam), about
// 6e-6 at n = 32, plus the references' 6-digit rounding (<= 3e-6 in lambda^2).
constexpr double kFinestError = 2e-5;
// The observed order from successive differences (n = 8, 16, 32; coarser meshes are still
// pre-asymptotic, 4.5-4.7) must be within this of 4.
constexpr double kOrderSlack = 0.5;
// Differences below this (relative) are eigensolver rounding, not discretisation error.
constexpr double kSolverNoise = 1e-8;
// The FE check (Hermite elements, consistent mass, 2 per DEM interval) is converged to the
// references' printed digits (<= 3e-6 in lambda^2) from 16 divisions per span on.
constexpr double kFeError = 1e-5;
// Two discretely identical systems (pins by fixed stations vs pinned journals; DEM vs the
// FE model condensed onto the same nodes): rounding of dense eigensolvers.
constexpr double kSameSystem = 1e-9;
// Printed constants of docs/physics.md (5-6 digits).
constexpr double kPrintedDigit = 1e-5;

// tan x = tanh x (clamped-pinned span: the second mode of two equal spans), by Newton.
double tan_tanh_root(double x) {
  for (int i = 0; i < 50; ++i) {
    const double g = std::tan(x) - std::tanh(x);
    const double dg = 1.0 / (std::cos(x) * std::cos(x)) - 1.0 / (std::cosh(x) * std::cosh(x));
    x -= g / dg;
  }
  return x;
}

struct Lambdas {
  std::vector<double> dem, fe;  // lambda = (omega sqrt(m L^4/EI))^(1/2) per mode
};

// The lowest `count` lateral modes of a uniform multispan shaft on rigid pins, as lambda
// w.r.t. the length `l_ref`.
Lambdas lambdas(MultispanSpec spec, double l_ref, int count) {
  const core::Scene scene = multispan_scene(spec);
  const auto model = compile_scene(scene);
  core::ModesOptions o;
  o.max_modes = count;
  const core::ModesReport r = core::analyse_modes(scene, *model, o);
  const double d = spec.diameters.front();
  const double unit = std::sqrt(spec.youngs_modulus * second_moment(d) /
                                (spec.density * area(d) * std::pow(l_ref, 4)));
  Lambdas out;
  for (const core::Mode& m : r.lateral.modes) {
    EXPECT_EQ(m.direction, "x=y");
    out.dem.push_back(std::sqrt(2.0 * kPi * m.frequency_hz / unit));
    out.fe.push_back(std::sqrt(2.0 * kPi * m.fe_check_hz.value_or(0.0) / unit));
  }
  return out;
}

struct Case {
  std::string name;
  std::vector<double> spans;  // in units of L
  std::vector<double> lambda; // references (docs/physics.md §4.7)
};

TEST(MultispanModes, UniformBeamsOnRigidSupportsConverge) {
  const std::vector<Case> cases{
      {"2 equal spans", {1.0, 1.0}, {kPi, tan_tanh_root(3.9266), 2 * kPi}},
      {"3 equal spans", {1.0, 1.0, 1.0}, {kPi, 3.55641, 4.29753}},
      {"2 spans L, 1.5L", {1.0, 1.5}, {2.31304, 3.50714, 4.52517}},
  };
  const double l = 0.8;
  const std::vector<int> ns{4, 8, 16, 32};  // 2 per span resolves too few modes
  for (const Case& c : cases) {
    MultispanSpec spec;
    for (double s : c.spans) {
      spec.spans.push_back(s * l);
      spec.diameters.push_back(0.03);
    }
    const std::size_t num_modes = c.lambda.size();
    std::printf("  %s: lambda of the compiled DEM shaft (and its FE check) vs divisions per span\n",
                c.name.c_str());
    std::vector<std::vector<double>> omega(num_modes);
    for (int n : ns) {
      spec.divisions = n;
      const Lambdas lam = lambdas(spec, l, static_cast<int>(num_modes));
      ASSERT_EQ(lam.dem.size(), num_modes);
      std::printf("  n = %2d", n);
      for (std::size_t k = 0; k < num_modes; ++k) {
        const double ref = c.lambda[k] * c.lambda[k];
        const double err = std::abs(lam.dem[k] * lam.dem[k] - ref) / ref;
        const double fe_err = std::abs(lam.fe[k] * lam.fe[k] - ref) / ref;
        std::printf("  %.6f (err %.1e; FE %.1e)", lam.dem[k], err, fe_err);
        omega[k].push_back(lam.dem[k] * lam.dem[k]);
        if (n >= 16) {
          EXPECT_LT(fe_err, kFeError) << c.name << " mode " << k + 1 << " n " << n;
        }
      }
      std::printf("\n");
    }
    for (std::size_t k = 0; k < num_modes; ++k) {
      const double ref = c.lambda[k] * c.lambda[k];
      EXPECT_LT(std::abs(omega[k].back() - ref) / ref, kFinestError) << c.name << " mode " << k + 1;
      int judged = 0;
      for (std::size_t i = 2; i < ns.size(); ++i) {
        if (ns[i - 2] < 8) continue;
        const double coarse = std::abs(omega[k][i - 2] - omega[k][i - 1]) / ref;
        const double fine = std::abs(omega[k][i - 1] - omega[k][i]) / ref;
        if (fine < kSolverNoise) continue;
        EXPECT_NEAR(std::log2(coarse / fine), 4.0, kOrderSlack)
            << c.name << " mode " << k + 1 << " n " << ns[i];
        ++judged;
      }
      EXPECT_GE(judged, 1) << c.name << " mode " << k + 1;
    }
  }
}

TEST(MultispanModes, OilFilmJournalsAtRestArePins) {
  MultispanSpec spec;
  spec.spans = {0.7, 0.9, 0.6};
  spec.diameters = {0.03, 0.035, 0.03};
  spec.divisions = 6;
  spec.loads = {0.35, 1.2};
  spec.load_mass = 4.0;
  const core::Scene pins = multispan_scene(spec);
  spec.supports = Supports::bearing;
  const core::Scene bearings = multispan_scene(spec);
  core::ModesOptions o;
  o.max_modes = 8;
  const core::ModesReport a = core::analyse_modes(pins, *compile_scene(pins), o);
  const core::ModesReport b = core::analyse_modes(bearings, *compile_scene(bearings), o);
  ASSERT_EQ(a.lateral.modes.size(), 8u);
  ASSERT_EQ(b.lateral.modes.size(), 8u);
  EXPECT_EQ(a.lateral.num_rigid_body, 0);
  EXPECT_EQ(b.lateral.num_rigid_body, 0);
  for (std::size_t k = 0; k < 8; ++k) {
    EXPECT_NEAR(b.lateral.modes[k].frequency_hz, a.lateral.modes[k].frequency_hz,
                kSameSystem * a.lateral.modes[k].frequency_hz)
        << k;
  }
}

// Massless shaft (density 0), one disk of mass m at each mid-span: omega sqrt(m L^3/EI).
TEST(MultispanModes, OneMassPerSpanIsExact) {
  const double l = 1.1, mass = 7.0;
  for (int spans : {1, 2, 3}) {
    MultispanSpec spec;
    spec.density = 0.0;
    spec.divisions = 1;  // the stations are the only nodes: no massless generated node
    for (int s = 0; s < spans; ++s) {
      spec.spans.push_back(l);
      spec.diameters.push_back(0.03);
      spec.loads.push_back((s + 0.5) * l);
    }
    spec.load_mass = mass;
    const core::Scene scene = multispan_scene(spec);
    core::ModesOptions o;
    const core::ModesReport r = core::analyse_modes(scene, *compile_scene(scene), o);
    ASSERT_EQ(static_cast<int>(r.lateral.modes.size()), spans);
    const double unit =
        std::sqrt(spec.youngs_modulus * second_moment(0.03) / (mass * l * l * l)) / (2.0 * kPi);
    std::vector<double> expected;
    if (spans == 1) expected = {std::sqrt(48.0)};
    if (spans == 2) expected = {std::sqrt(48.0), std::sqrt(768.0 / 7.0)};
    if (spans == 3) expected = {6.92820, 8.76356, 12.15287};
    for (int k = 0; k < spans; ++k) {
      const double tol = spans == 3 ? kPrintedDigit : kSameSystem;
      EXPECT_NEAR(r.lateral.modes[k].frequency_hz / unit, expected[k], tol * expected[k])
          << spans << " spans, mode " << k + 1;
    }
  }
}

// Spring supports and disks: the compiled model's frequencies equal those of the FE model with
// the same nodes, springs and lumped masses, its slopes condensed out (the same discrete
// system written with other unknowns).
TEST(MultispanModes, SpringSupportsMatchFeWithTheSameSprings) {
  MultispanSpec spec;
  spec.spans = {0.6, 0.8, 0.7};
  spec.diameters = {0.04, 0.05, 0.04};
  spec.divisions = 4;
  spec.supports = Supports::spring;
  spec.support_stiffness = 5.0e6;
  spec.journal_mass = 2.0;
  spec.loads = {0.3, 1.0, 1.45, 1.9};
  spec.load_mass = 6.0;
  const core::Scene scene = multispan_scene(spec);
  const auto model = compile_scene(scene);
  core::ModesOptions o;
  o.max_modes = 12;
  const core::ModesReport r = core::analyse_modes(scene, *model, o);
  const core::ShaftOperator& op = model->shafts.at(0);
  const int n = static_cast<int>(op.nodes.size());
  Eigen::MatrixXd k = fe_condensed_stiffness(op.beam.positions(), op.beam.flexural_rigidity());
  Eigen::VectorXd m(n);
  for (int i = 0; i < n; ++i) {
    const int e = op.nodes[i];
    m[i] = model->mass[e];
    if (model->element_names[e].rfind("support", 0) == 0) k(i, i) += spec.support_stiffness;
  }
  const Eigen::VectorXd inv_sqrt = m.cwiseSqrt().cwiseInverse();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> fe(inv_sqrt.asDiagonal() * k *
                                                          inv_sqrt.asDiagonal());
  ASSERT_EQ(r.lateral.modes.size(), 12u);
  for (int i = 0; i < 12; ++i) {
    const double f_fe = std::sqrt(fe.eigenvalues()[i]) / (2.0 * kPi);
    EXPECT_NEAR(r.lateral.modes[i].frequency_hz, f_fe, kSameSystem * f_fe) << i;
  }
}

}  // namespace
}  // namespace rotordem::test
