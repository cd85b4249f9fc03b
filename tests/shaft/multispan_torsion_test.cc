// Torsional natural frequencies of shaft trains through compiled scenes and core/study/modes.
//
// Three disks J1, J2, J3 on two massless shaft segments k_i = G (pi d_i^4 / 32) / L_i, free
// ends: J theta'' + K theta = 0 with K = [[k1, -k1, 0], [-k1, k1 + k2, -k2], [0, -k2, k2]].
// K has the rigid mode theta = (1, 1, 1); in the twists phi_1 = theta_1 - theta_2,
// phi_2 = theta_2 - theta_3 it drops out and phi'' + A phi = 0 with the 2x2
//   A = [[k1 (1/J1 + 1/J2), -k2/J2], [-k1/J2, k2 (1/J2 + 1/J3)]],
// so omega^2 = (B -+ sqrt(B^2 - 4 C))/2,  B = tr A = k1 (1/J1 + 1/J2) + k2 (1/J2 + 1/J3),
//                                          C = det A = k1 k2 (J1 + J2 + J3) / (J1 J2 J3).
// Two disks J1, J2 at the ends of a uniform shaft with distributed inertia (G J_p, rho J_p, L,
// shaft inertia J_s = rho J_p L): theta = A cos kx + B sin kx, k = omega sqrt(rho/G), with the
// disks' inertia as end conditions gives, for beta = k L and r_i = J_i/J_s,
//   (r1 r2 beta^2 - 1) sin beta = (r1 + r2) beta cos beta.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/study/modes.h"
#include "tests/shaft/multispan_scenes.h"

namespace rotordem::test {
namespace {

constexpr double kPi = std::numbers::pi;
// Massless shafts: the compiled system is the 3-inertia system itself; only the rounding of
// a 3x3 eigensolve remains.
constexpr double kExact = 1e-10;
// The DEM lumped inertia converges as n^-2 (a free-free chain with end masses): the observed
// order from successive differences must be within this of 2.
constexpr double kOrderSlack = 0.3;
// At 64 intervals the lumped error of the first two modes is ~ (beta/n)^2/12 < 2e-4.
constexpr double kFinestLumped = 5e-4;
// The FE check (consistent-mass rods, 2 per interval) is converged below this at n >= 8.
constexpr double kFeConverged = 1e-4;

constexpr double kG = 8.0e10;  // [Pa]

double polar_moment(double d) { return kPi * std::pow(d, 4) / 32.0; }

core::ElementDesc disk(const std::string& name, double polar_inertia) {
  core::ElementDesc e;
  e.name = name;
  e.radius = 0.1;
  e.mass = 1.0;
  e.polar_inertia = polar_inertia;
  e.spin = core::SpinMode::free;
  e.support.kind = core::SupportKind::fixed;
  return e;
}

core::ShaftSegmentDesc segment(double length, double d, double density, int divisions) {
  core::ShaftSegmentDesc g;
  g.length = length;
  g.outer_diameter = d;
  g.shear_modulus = kG;
  g.density = density;
  g.divisions = divisions;
  return g;
}

const double kJ1 = 0.05, kJ2 = 0.012, kJ3 = 0.03;      // [kg m^2]
const double kL1 = 0.28, kL2 = 0.4, kD1 = 0.02, kD2 = 0.025;
const double kK1 = kG * polar_moment(kD1) / kL1, kK2 = kG * polar_moment(kD2) / kL2;

std::vector<double> closed_form_three_disks() {
  const double b = kK1 * (1 / kJ1 + 1 / kJ2) + kK2 * (1 / kJ2 + 1 / kJ3);
  const double c = kK1 * kK2 * (kJ1 + kJ2 + kJ3) / (kJ1 * kJ2 * kJ3);
  const double root = std::sqrt(b * b - 4 * c);
  return {std::sqrt(0.5 * (b - root)) / (2 * kPi), std::sqrt(0.5 * (b + root)) / (2 * kPi)};
}

// The torsional modes of `scene` (rigid mode first).
core::ModeProblem torsion(const core::Scene& scene) {
  core::ModesOptions o;
  return core::analyse_modes(scene, *compile_scene(scene), o).torsional;
}

void expect_three_disk_modes(const core::ModeProblem& p) {
  const std::vector<double> f = closed_form_three_disks();
  ASSERT_EQ(p.modes.size(), 3u);
  EXPECT_EQ(p.num_rigid_body, 1);
  EXPECT_TRUE(p.modes[0].rigid_body);
  EXPECT_EQ(p.modes[0].frequency_hz, 0.0);
  EXPECT_NEAR(p.modes[1].frequency_hz, f[0], kExact * f[0]);
  EXPECT_NEAR(p.modes[2].frequency_hz, f[1], kExact * f[1]);
}

TEST(MultispanTorsion, ThreeDiskTrainMatchesClosedForm) {
  core::Scene s;
  s.name = "three_disks";
  s.elements = {disk("d1", kJ1), disk("d2", kJ2), disk("d3", kJ3)};
  core::ShaftDesc sh;
  sh.name = "train";
  sh.torsion = true;
  sh.segments = {segment(kL1, kD1, 0.0, 1), segment(kL2, kD2, 0.0, 1)};
  sh.stations = {{"d1", 0.0}, {"d2", kL1}, {"d3", kL1 + kL2}};
  s.shafts = {sh};
  const core::ModeProblem p = torsion(s);
  expect_three_disk_modes(p);
  std::printf("  three-disk train: %.6f Hz, %.6f Hz (closed form %.6f, %.6f)\n",
              p.modes[1].frequency_hz, p.modes[2].frequency_hz, closed_form_three_disks()[0],
              closed_form_three_disks()[1]);
  // The first flexible mode of a chain has one node: the end disks turn against each other.
  EXPECT_LT(p.modes[1].shape[0] * p.modes[1].shape[2], 0.0);
}

// Couplings: the same train as two shafts sharing d2 (a hinged coupling), or as one shaft
// d1-d2 and a torsion link d2-d3 of the second segment's stiffness (a flexible coupling).
TEST(MultispanTorsion, CoupledShaftsGiveTheSameTrain) {
  core::Scene hinged;
  hinged.name = "hinged";
  hinged.elements = {disk("d1", kJ1), disk("d2", kJ2), disk("d3", kJ3)};
  core::ShaftDesc a, b;
  a.name = "a";
  b.name = "b";
  a.torsion = b.torsion = true;
  a.segments = {segment(kL1, kD1, 0.0, 1)};
  b.segments = {segment(kL2, kD2, 0.0, 1)};
  a.stations = {{"d1", 0.0}, {"d2", kL1}};
  b.stations = {{"d2", 0.0}, {"d3", kL2}};
  hinged.shafts = {a, b};
  expect_three_disk_modes(torsion(hinged));

  core::Scene linked = hinged;
  linked.shafts = {a};
  linked.torsion_links.push_back({"d2", "d3", kK2, 0.0});
  expect_three_disk_modes(torsion(linked));
}

// The first flexible root of (r1 r2 beta^2 - 1) sin beta = (r1 + r2) beta cos beta.
double distributed_root(double r1, double r2) {
  auto g = [&](double beta) {
    return (r1 * r2 * beta * beta - 1.0) * std::sin(beta) - (r1 + r2) * beta * std::cos(beta);
  };
  double lo = 1e-6, hi = lo;
  while (g(hi) * g(lo) > 0.0) hi += 1e-3;  // the first sign change
  lo = hi - 1e-3;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) * g(lo) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(MultispanTorsion, ShaftInertiaConvergesToDistributedClosedForm) {
  const double l = 0.5, d = 0.04, rho = 7850.0;
  const double js = rho * polar_moment(d) * l;  // 0.00986 kg m^2: comparable to the disks
  const double j1 = 0.02, j2 = 0.01;
  const double beta = distributed_root(j1 / js, j2 / js);
  const double f_exact = beta / l * std::sqrt(kG / rho) / (2 * kPi);
  std::printf("  two disks on a shaft with inertia: exact %.4f Hz (beta %.6f)\n", f_exact, beta);
  std::vector<double> errors;
  for (int n : {4, 8, 16, 32, 64}) {
    core::Scene s;
    s.name = "two_disks";
    s.elements = {disk("d1", j1), disk("d2", j2)};
    core::ShaftDesc sh;
    sh.name = "shaft";
    sh.torsion = true;
    sh.segments = {segment(l, d, rho, n)};
    sh.stations = {{"d1", 0.0}, {"d2", l}};
    s.shafts = {sh};
    const core::ModeProblem p = torsion(s);
    ASSERT_GE(p.modes.size(), 2u);
    ASSERT_TRUE(p.modes[0].rigid_body);
    const double f = p.modes[1].frequency_hz, fe = p.modes[1].fe_check_hz.value();
    errors.push_back(std::abs(f - f_exact) / f_exact);
    std::printf("  n = %2d: DEM %.6f Hz (err %.2e), FE check %.6f Hz (err %.2e)\n", n, f,
                errors.back(), fe, std::abs(fe - f_exact) / f_exact);
    if (n >= 8) {
      EXPECT_LT(std::abs(fe - f_exact) / f_exact, kFeConverged) << n;
    }
  }
  EXPECT_LT(errors.back(), kFinestLumped);
  for (std::size_t i = 1; i < errors.size(); ++i) {
    EXPECT_NEAR(std::log2(errors[i - 1] / errors[i]), 2.0, kOrderSlack) << i;
  }
}

}  // namespace
}  // namespace rotordem::test
