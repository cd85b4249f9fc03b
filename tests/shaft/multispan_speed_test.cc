// `rotordem modes --rpm`: the static equilibrium of journals floating on their films and the
// linearised film coefficients, against the short-bearing closed forms of docs/physics.md §1.4
// (load capacity, attitude angle, oil-whirl threshold of the balanced rigid rotor).
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "core/study/modes.h"
#include "core/run/simulate.h"
#include "tests/shaft/multispan_scenes.h"

namespace rotordem::test {
namespace {

constexpr double kPi = std::numbers::pi;
// The equilibrium is solved to 1e-11 of the load: eccentricity and attitude follow to ~1e-9.
constexpr double kEquilibrium = 1e-8;
// docs/physics.md §1.4 prints the threshold speed to 5 digits (2.6058: +-2e-5 relative) and the
// whirl ratio to 4 (0.5194); at the printed speed the critical mode's damping ratio is within
// (2e-5 relative speed) x (d zeta / d log omega ~ 5) ~ 1e-4 of zero.
constexpr double kThresholdDamping = 2e-4;
// The whirl ratio is printed to 4 digits (+-5e-5); the speed's rounding moves it less.
constexpr double kWhirlRatio = 1e-4;
// sigma_F/W = 0.8551 is printed to 4 digits: eps0 follows to ~1e-4 (d eps/d log Phi ~ 0.4).
constexpr double kPrintedEccentricity = 2e-4;

constexpr double kMass = 10.0;         // [kg] rotor load on the bearing
constexpr double kClearance = 1.0e-4;  // [m]
constexpr double kRadius = 0.025;      // [m]
constexpr double kLength = 0.02;       // [m]
constexpr double kGravity = 9.81;      // [m/s^2]

core::Scene journal_scene(double viscosity) {
  core::Scene s;
  s.name = "journal";
  s.gravity = {0.0, -kGravity};
  core::ElementDesc j;
  j.name = "journal";
  j.radius = kRadius;
  j.mass = kMass;
  j.spin = core::SpinMode::driven;
  core::ElementDesc h;
  h.name = "housing";
  h.shape = core::ElementShape::ring;
  h.radius = kRadius + kClearance;
  h.support.kind = core::SupportKind::fixed;
  s.elements = {j, h};
  core::BearingDesc b;
  b.journal = "journal";
  b.housing = "housing";
  b.length = kLength;
  b.diameter = 2 * kRadius;
  b.clearance = kClearance;
  b.viscosity = viscosity;
  s.bearings = {b};
  return s;
}

core::ModesReport at_speed(const core::Scene& s, double rpm) {
  core::ModesOptions o;
  o.speed_rpm = rpm;
  return core::analyse_modes(s, *compile_scene(s), o);
}

// sigma_F = mu omega R L^3 / (4 C^2) [N]
double force_scale(double viscosity, double omega) {
  return viscosity * omega * kRadius * std::pow(kLength, 3) / (4 * kClearance * kClearance);
}

TEST(ModesAtSpeed, EquilibriumMatchesShortBearingClosedForm) {
  const double mu = 0.02, rpm = 4000.0;
  const core::ModesReport r = at_speed(journal_scene(mu), rpm);
  ASSERT_EQ(r.bearings.size(), 1u);
  const core::BearingLinearisation& b = r.bearings[0];
  const double eps = b.eccentricity;
  const double phi = eps * std::sqrt(16 * eps * eps + kPi * kPi * (1 - eps * eps)) /
                     std::pow(1 - eps * eps, 2);
  const double w = kMass * kGravity;
  EXPECT_NEAR(w / force_scale(mu, core::rpm_to_rad_s(rpm)), phi, kEquilibrium * phi);
  const double psi = std::atan(kPi * std::sqrt(1 - eps * eps) / (4 * eps));
  EXPECT_NEAR(b.attitude_deg, psi * 180 / kPi, kEquilibrium * 90);
  // CCW rotation, load along -y: x0 = eps sin psi, y0 = -eps cos psi.
  EXPECT_NEAR(b.offset[0], kClearance * eps * std::sin(psi), kEquilibrium * kClearance);
  EXPECT_NEAR(b.offset[1], -kClearance * eps * std::cos(psi), kEquilibrium * kClearance);
  EXPECT_NEAR(b.force[1], w, kEquilibrium * w);
  // The 8 coefficients are the film's: K x0 predicts the force change of a small move.
  EXPECT_GT(b.stiffness(1, 1), 0.0);
  EXPECT_GT(b.damping(0, 0), 0.0);
  EXPECT_GT(b.damping(1, 1), 0.0);
}

// docs/physics.md §1.4: at eps0 = 0.3 the balanced rigid rotor is at its whirl threshold for
// omega sqrt(C/g) = 2.6058, whirling at 0.5194 of the speed, with sigma_F/W = 0.8551 there.
TEST(ModesAtSpeed, OilWhirlThresholdOfTheRigidRotor) {
  const double omega = 2.6058 * std::sqrt(kGravity / kClearance);
  const double rpm = omega * 60 / (2 * kPi);
  const double mu = 0.8551 * kMass * kGravity / force_scale(1.0, omega);
  auto critical = [&](double speed_rpm) {
    const core::ModesReport r = at_speed(journal_scene(mu), speed_rpm);
    const core::Mode* least = nullptr;
    for (const core::Mode& m : r.lateral.modes) {
      if (!least || m.damping_ratio < least->damping_ratio) least = &m;
    }
    EXPECT_NE(least, nullptr);
    return std::make_pair(r, *least);
  };
  const auto [report, mode] = critical(rpm);
  std::printf("  threshold: eps0 = %.5f, zeta = %.2e, whirl ratio = %.5f (%s)\n",
              report.bearings[0].eccentricity, mode.damping_ratio,
              mode.frequency_hz * 60 / rpm, mode.direction.c_str());
  EXPECT_NEAR(report.bearings[0].eccentricity, 0.3, kPrintedEccentricity);
  EXPECT_NEAR(mode.damping_ratio, 0.0, kThresholdDamping);
  EXPECT_NEAR(mode.frequency_hz * 60 / rpm, 0.5194, kWhirlRatio);
  EXPECT_EQ(mode.direction, "forward");
  EXPECT_TRUE(critical(0.97 * rpm).second.stable);
  const core::Mode above = critical(1.03 * rpm).second;
  EXPECT_FALSE(above.stable);
  EXPECT_LT(above.damping_ratio, 0.0);
}

}  // namespace
}  // namespace rotordem::test
