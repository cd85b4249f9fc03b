// Test 4: two inertias on a torsion spring oscillate at sqrt(K_G (I1 + I2)/(I1 I2))
// (docs/physics.md §4.5, scene T1).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <vector>

#include "core/run/simulate.h"
#include "test_scenes.h"

namespace rotordem::core {
namespace {

using testing::compile_or_throw;
using testing::disk;

constexpr double kKt = 4487.99;  // [N m/rad] steel d = 20 mm, L = 0.28 m, G = 80 GPa
// dt = 1e-6 s: omega dt < 1e-3, leapfrog frequency error < 1e-7.
constexpr double kFrequencyTolerance = 1e-5;

double torsion_frequency(double j1, double j2) {
  Scene s;
  ElementDesc a = disk("a", 1.0, 0.1, SpinMode::free, SupportKind::fixed);
  ElementDesc b = disk("b", 1.0, 0.1, SpinMode::free, SupportKind::fixed);
  a.polar_inertia = j1;
  b.polar_inertia = j2;
  a.initial_spin_rate = 100.0;
  b.initial_spin_rate = 90.0;
  s.elements = {a, b};
  s.torsion_links.push_back({"a", "b", kKt, 0.0});
  auto model = compile_or_throw(s);
  RunConfig cfg;
  cfg.speed_rpm = 0.0;
  cfg.duration = 0.1;
  cfg.dt = 1e-6;
  cfg.outputs.orbit_elements = {"a", "b"};
  const RunResult r = simulate(*model, cfg);
  EXPECT_EQ(r.status, RunStatus::completed);
  const std::vector<double>& t = r.orbits[0].t;
  std::vector<double> z;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double d0 = r.orbits[0].spin_rate[i - 1] - r.orbits[1].spin_rate[i - 1];
    const double d1 = r.orbits[0].spin_rate[i] - r.orbits[1].spin_rate[i];
    if ((d0 < 0) != (d1 < 0)) z.push_back(t[i - 1] + (t[i] - t[i - 1]) * d0 / (d0 - d1));
  }
  EXPECT_GE(z.size(), 20u);
  // Momentum is conserved: the rigid-body rate stays at the initial mean.
  const double mean = (j1 * r.orbits[0].spin_rate.back() + j2 * r.orbits[1].spin_rate.back()) / (j1 + j2);
  EXPECT_NEAR(mean, (j1 * 100.0 + j2 * 90.0) / (j1 + j2), 1e-9);
  return 2 * std::numbers::pi * (static_cast<double>(z.size()) - 1) / (2 * (z.back() - z.front()));
}

TEST(Torsion, TwoEqualInertias) {
  const double w = torsion_frequency(0.01, 0.01);
  std::cout << "torsion J1 = J2 = 0.01: " << w << " rad/s (closed form 947.416)\n";
  EXPECT_NEAR(w / 947.416, 1.0, kFrequencyTolerance);
}

TEST(Torsion, UnequalInertias) {
  const double w = torsion_frequency(0.05, 0.01);
  std::cout << "torsion J1 = 0.05, J2 = 0.01: " << w << " rad/s (closed form 733.866)\n";
  EXPECT_NEAR(w / 733.866, 1.0, kFrequencyTolerance);
}

TEST(Torsion, ClosedFormValues) {
  EXPECT_NEAR(std::sqrt(kKt * 0.02 / 1e-4), 947.416, 1e-3);
}

}  // namespace
}  // namespace rotordem::core
