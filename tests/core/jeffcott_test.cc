// Test 1 (linear Jeffcott rotor against its closed form, docs/physics.md §4.1) and test 7
// (undamped free vibration keeps its energy within a bound that shrinks with the step).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <vector>

#include "core/forces/dynamics.h"
#include "core/run/integrators/integrator.h"
#include "core/run/simulate.h"
#include "test_scenes.h"

namespace rotordem::core {
namespace {

using testing::compile_or_throw;
using testing::jeffcott;
using testing::rad_s_to_rpm;

constexpr double kMass = 1.0;          // [kg]
constexpr double kStiffness = 1.0e6;   // [N/m] -> omega_n = 1000 rad/s
constexpr double kOmegaN = 1000.0;     // [rad/s]
constexpr double kUnbalance = 1.0e-5;  // [kg m] -> e = 1e-5 m
// Leapfrog at 512 steps/revolution: the frequency error (omega dt)^2/24 < 1e-5 keeps the
// amplitude within 0.1 % even at resonance with zeta = 0.05.
constexpr int kStepsPerRev = 512;
constexpr double kAmplitudeTolerance = 2e-3;  // relative
constexpr double kPhaseTolerance = 2e-3;      // [rad]

double closed_form_amplitude(double r, double zeta) {
  return r * r / std::sqrt((1 - r * r) * (1 - r * r) + (2 * zeta * r) * (2 * zeta * r));
}

struct Case {
  double zeta, r;
};

class JeffcottResponse : public ::testing::TestWithParam<Case> {};

TEST_P(JeffcottResponse, AmplitudeAndPhaseMatchClosedForm) {
  const Case c = GetParam();
  const double damping = 2.0 * c.zeta * std::sqrt(kStiffness * kMass);
  auto model = compile_or_throw(jeffcott(kMass, kStiffness, damping, kUnbalance));
  const double omega = c.r * kOmegaN;
  RunConfig cfg;
  cfg.speed_rpm = rad_s_to_rpm(omega);
  cfg.integrator = IntegratorKind::leapfrog;
  cfg.steps_per_revolution = kStepsPerRev;
  // Transient e^{-zeta omega_n t} below 1e-7: t = 16 / (zeta omega_n).
  const double transient_s = 16.0 / (c.zeta * kOmegaN);
  cfg.discard_revolutions = std::ceil(transient_s * omega / (2 * std::numbers::pi));
  cfg.revolutions = 20;
  cfg.outputs.poincare_elements = {"rotor"};
  const RunResult res = simulate(*model, cfg);
  ASSERT_EQ(res.status, RunStatus::completed);
  ASSERT_EQ(res.poincare.size(), 1u);
  const PoincareSeries& p = res.poincare[0];
  ASSERT_EQ(p.x.size(), 20u);
  const double e = kUnbalance / kMass;
  const double expected = closed_form_amplitude(c.r, c.zeta);
  const double expected_phase = std::atan2(2 * c.zeta * c.r, 1 - c.r * c.r);
  std::cout << "Jeffcott zeta " << c.zeta << " r " << c.r << ": A/e "
            << std::hypot(p.x.back(), p.y.back()) / e << " (closed form " << expected << "), phase "
            << -std::atan2(p.y.back(), p.x.back()) << " rad (closed form " << expected_phase << ")\n";
  for (std::size_t k = 0; k < p.x.size(); ++k) {
    const double amplitude = std::hypot(p.x[k], p.y[k]) / e;
    EXPECT_NEAR(amplitude / expected, 1.0, kAmplitudeTolerance) << "r = " << c.r;
    // The unbalance force points along +x at the section (drive phase 0): the displacement
    // lags it by phi, so z = A e^{-i phi}.
    const double lag = -std::atan2(p.y[k], p.x[k]);
    EXPECT_NEAR(lag, expected_phase, kPhaseTolerance) << "r = " << c.r;
  }
}

INSTANTIATE_TEST_SUITE_P(NearAndAboveCritical, JeffcottResponse,
                         ::testing::Values(Case{0.05, 0.5}, Case{0.05, 0.9}, Case{0.05, 1.0},
                                           Case{0.05, 1.1}, Case{0.05, 2.0}, Case{0.1, 1.0},
                                           Case{0.1, 1.1}, Case{0.3, 2.0}));

// Zero crossings of x(t) by linear interpolation.
std::vector<double> crossings(const std::vector<double>& t, const std::vector<double>& x) {
  std::vector<double> out;
  for (std::size_t i = 1; i < x.size(); ++i) {
    if ((x[i - 1] < 0) != (x[i] < 0)) {
      out.push_back(t[i - 1] + (t[i] - t[i - 1]) * x[i - 1] / (x[i - 1] - x[i]));
    }
  }
  return out;
}

TEST(JeffcottFreeVibration, DampedFrequency) {
  constexpr double kZeta = 0.05;
  // dt = 1e-6 s: omega dt = 1e-3, leapfrog frequency error (omega dt)^2/24 ~ 4e-8.
  constexpr double kFrequencyTolerance = 1e-5;  // relative
  const double damping = 2.0 * kZeta * std::sqrt(kStiffness * kMass);
  Scene s = jeffcott(kMass, kStiffness, damping, 0.0);
  s.elements[0].initial_position = {1e-4, 0.0};
  auto model = compile_or_throw(s);
  RunConfig cfg;
  cfg.speed_rpm = 0.0;
  cfg.duration = 0.05;
  cfg.dt = 1e-6;
  cfg.integrator = IntegratorKind::leapfrog;
  cfg.outputs.orbit_elements = {"rotor"};
  const RunResult res = simulate(*model, cfg);
  ASSERT_EQ(res.status, RunStatus::completed);
  const std::vector<double> z = crossings(res.orbits[0].t, res.orbits[0].x);
  ASSERT_GE(z.size(), 10u);
  const double period = 2.0 * (z.back() - z.front()) / static_cast<double>(z.size() - 1);
  const double omega_d = kOmegaN * std::sqrt(1 - kZeta * kZeta);
  std::cout << "free vibration: omega_d " << 2 * std::numbers::pi / period << " rad/s (closed form "
            << omega_d << ")\n";
  EXPECT_NEAR(2 * std::numbers::pi / period / omega_d, 1.0, kFrequencyTolerance);
}

// Max relative energy error over `periods` natural periods with `steps` steps per period.
double energy_drift(IntegratorKind kind, int steps) {
  Scene s = jeffcott(kMass, kStiffness, 0.0, 0.0);
  s.elements[0].initial_position = {1e-4, -5e-5};
  s.elements[0].initial_velocity = {0.0, 0.02};
  auto model = compile_or_throw(s);
  State st = initial_state(*model, RunConfig{});
  Workspace ws(*model);
  const double dt = 2 * std::numbers::pi / kOmegaN / steps;
  start_integration(*model, kind, dt, st, ws);
  const double e0 = mechanical_energy(*model, ws, st.t, st.q, st.v);
  double worst = 0.0;
  for (int i = 0; i < 100 * steps; ++i) {
    step(*model, st, ws);
    worst = std::max(worst, std::fabs(mechanical_energy(*model, ws, st.t, st.q, st.v) / e0 - 1));
  }
  return worst;
}

TEST(JeffcottEnergy, UndampedEnergyErrorShrinksWithTheStep) {
  // Leapfrog energy error is O(dt^2) and bounded (symplectic): halving dt divides it by ~4.
  constexpr double kMinRatio = 3.5;
  constexpr double kMaxRatio = 4.5;
  // The energy is measured with the predicted synchronous velocity v_{n+1/2} + dt/2 a_n, whose
  // error dt^2/2 |a'| bounds the energy error by (omega dt)^2 = 0.0158 at omega dt = 2 pi/50.
  constexpr double kBoundAt50 = 0.0158;
  for (IntegratorKind kind : {IntegratorKind::leapfrog, IntegratorKind::central_difference}) {
    const double coarse = energy_drift(kind, 50);
    const double fine = energy_drift(kind, 100);
    std::cout << integrator_name(kind) << ": max energy error " << coarse << " at 50 steps/period, "
              << fine << " at 100 (ratio " << coarse / fine << ")\n";
    EXPECT_LT(coarse, kBoundAt50) << integrator_name(kind);
    EXPECT_GT(coarse / fine, kMinRatio) << integrator_name(kind);
    EXPECT_LT(coarse / fine, kMaxRatio) << integrator_name(kind);
  }
}

}  // namespace
}  // namespace rotordem::core
