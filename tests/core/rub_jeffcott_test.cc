// Test 6: rub-impact Jeffcott rotor with the linear contact law (scene R1 of docs/physics.md §6):
// rub onset speed and full-annular-rub radius against the closed forms of §3.2.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "core/run/simulate.h"
#include "test_scenes.h"

namespace rotordem::core {
namespace {

using testing::compile_or_throw;
using testing::jeffcott;
using testing::rad_s_to_rpm;
using testing::ring;

// R1: xi = 0.1, beta = k_r/k = 20, f = 0.1, rho = e/delta = 0.4, G = 0.
constexpr double kM = 1.0, kK = 1.0e6, kC = 200.0, kKr = 2.0e7, kDelta = 1.0e-4;
constexpr double kE = 4.0e-5, kF = 0.1, kOmegaN = 1000.0;
constexpr double kXi = 0.1, kBeta = 20.0, kRho = 0.4;
// Leapfrog at 2048 steps/revolution: contact frequency sqrt((k + k_r)/m) dt < 0.015, radius
// error ~ (omega dt)^2 / 24 < 1e-5.
constexpr int kStepsPerRev = 2048;
constexpr double kRadiusTolerance = 2e-4;  // in units of delta (docs/physics.md scene R1)

Scene rub_scene() {
  Scene s = jeffcott(kM, kK, kC, kE * kM);
  s.elements.push_back(ring("case", 0.05 + kDelta));
  s.elements[0].initial_position = {0.01 * kDelta, 0.0};
  ContactDesc c{"rotor", "case", {}};
  c.law.law = NormalLaw::linear;
  c.law.linear_stiffness = kKr;
  c.law.restitution = 1.0;  // the classic model has no contact damping
  c.law.friction = kF;
  c.law.tangential_spring = false;  // F_T = f F_N against the spin-dominated slip
  s.contacts.push_back(c);
  return s;
}

RunResult run_at(double wbar) {
  static const auto model = compile_or_throw(rub_scene());
  RunConfig cfg;
  cfg.speed_rpm = rad_s_to_rpm(wbar * kOmegaN);
  cfg.integrator = IntegratorKind::leapfrog;
  cfg.steps_per_revolution = kStepsPerRev;
  cfg.discard_revolutions = 600;
  cfg.revolutions = 50;
  cfg.outputs.poincare_elements = {"rotor"};
  return simulate(*model, cfg);
}

double linear_radius(double wbar) {
  const double s = wbar * wbar;
  return kRho * s / std::sqrt((1 - s) * (1 - s) + (2 * kXi * wbar) * (2 * kXi * wbar));
}

// Largest root A > 1 of [(1 - w^2) A + beta (A - 1)]^2 + [2 xi w A + f beta (A - 1)]^2 = (rho w^2)^2.
double full_rub_radius(double wbar) {
  const double a1 = 1 - wbar * wbar + kBeta, b1 = -kBeta;
  const double a2 = 2 * kXi * wbar + kF * kBeta, b2 = -kF * kBeta;
  const double rhs = kRho * wbar * wbar;
  const double qa = a1 * a1 + a2 * a2, qb = 2 * (a1 * b1 + a2 * b2), qc = b1 * b1 + b2 * b2 - rhs * rhs;
  return (-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
}

TEST(RubJeffcott, OnsetSpeedMatchesTheClosedForm) {
  // (rho^2 - 1) s^2 + (2 - 4 xi^2) s - 1 = 0, s = wbar^2: onset at wbar = 0.86809.
  const double qa = kRho * kRho - 1, qb = 2 - 4 * kXi * kXi;
  const double s = (-qb + std::sqrt(qb * qb + 4 * qa)) / (2 * qa);
  const double onset = std::sqrt(s);
  EXPECT_NEAR(onset, 0.86809, 1e-5);
  constexpr double kBracket = 0.004;  // the runs bracket the onset to +-0.5 %
  const RunResult below = run_at(onset * (1 - kBracket));
  const RunResult above = run_at(onset * (1 + kBracket));
  ASSERT_EQ(below.status, RunStatus::completed);
  ASSERT_EQ(above.status, RunStatus::completed);
  std::cout << "rub onset wbar " << onset << ": impacts at " << onset * (1 - kBracket) << ": "
            << below.rub.at(0).impacts << ", contact fraction at " << onset * (1 + kBracket) << ": "
            << above.rub.at(0).contact_time_fraction << "\n";
  EXPECT_EQ(below.rub.at(0).impacts, 0) << "no rub just below the onset";
  EXPECT_GT(above.rub.at(0).contact_time_fraction, 0.0) << "rub just above the onset";
}

TEST(RubJeffcott, NoRubPeriodOneRadius) {
  const RunResult r = run_at(0.85);
  ASSERT_EQ(r.status, RunStatus::completed);
  EXPECT_EQ(r.rub.at(0).impacts, 0);
  const PoincareSeries& p = r.poincare[0];
  EXPECT_NEAR(std::hypot(p.x.back(), p.y.back()) / kDelta, 0.88805, kRadiusTolerance);
  EXPECT_NEAR(linear_radius(0.85), 0.88805, 1e-5);
}

class FullAnnularRub : public ::testing::TestWithParam<double> {};

TEST_P(FullAnnularRub, RadiusMatchesTheClosedForm) {
  const double wbar = GetParam();
  const RunResult r = run_at(wbar);
  ASSERT_EQ(r.status, RunStatus::completed);
  EXPECT_NEAR(r.rub.at(0).contact_time_fraction, 1.0, 1e-12) << "permanent contact";
  const PoincareSeries& p = r.poincare[0];
  std::cout << "full annular rub wbar " << wbar << ": A " << std::hypot(p.x.back(), p.y.back()) / kDelta
            << " delta (closed form " << full_rub_radius(wbar) << ")\n";
  for (std::size_t k = 0; k < p.x.size(); ++k) {
    EXPECT_NEAR(std::hypot(p.x[k], p.y[k]) / kDelta, full_rub_radius(wbar), kRadiusTolerance);
  }
}

// docs/physics.md §3.2(b): A = 1.00366 (0.90), 1.01616 (1.00), 1.03030 (1.10).
INSTANTIATE_TEST_SUITE_P(R1, FullAnnularRub, ::testing::Values(0.90, 1.00, 1.10));

TEST(RubJeffcott, ClosedFormRadiiMatchTheReference) {
  EXPECT_NEAR(full_rub_radius(0.90), 1.00366, 1e-5);
  EXPECT_NEAR(full_rub_radius(1.00), 1.01616, 1e-5);
  EXPECT_NEAR(full_rub_radius(1.10), 1.03030, 1e-5);
}

}  // namespace
}  // namespace rotordem::core
