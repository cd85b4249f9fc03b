// Test 2 (a disk impacting a ring: Hertz duration and peak force, restitution) and test 3
// (Coulomb: a spinning rotor pressed against its case slides with |F_t| = mu |F_n|; a disk
// launched without spin slides, then rolls: it sticks below the limit).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "core/run/simulate.h"
#include "test_scenes.h"

namespace rotordem::core {
namespace {

using testing::compile_or_throw;
using testing::disk;
using testing::ring;

// docs/physics.md §4.2: steel spheres R = 10 mm at 1 m/s, m* = 16.441 g, R* = 5 mm.
constexpr double kReducedMass = 0.016441;  // [kg]
constexpr double kEffectiveRadius = 5e-3;  // [m]
constexpr double kApproach = 1.0;          // [m/s]
constexpr double kDeltaMax = 2.0441e-5;    // [m]
constexpr double kForceMax = 1005.38;      // [N]
constexpr double kDuration = 6.0164e-5;    // [s]
// dt = t_c/400: leapfrog restitution error < 1e-4 (docs/physics.md §4.3), duration from linearly
// interpolated crossings accurate to (dt/t_c)^2.
constexpr double kDt = kDuration / 400.0;
constexpr double kHertzTolerance = 2e-3;        // relative, peak force / penetration / duration
constexpr double kRestitutionTolerance = 3e-3;  // absolute (docs/physics.md scene C1)

struct Impact {
  double duration, peak_force, peak_penetration, restitution;
};

Impact impact(double restitution, ContactDamping damping) {
  Scene s;
  s.gravity = {0.0, 0.0};
  ElementDesc ball = disk("ball", kReducedMass, 0.010, SpinMode::none);
  ball.initial_velocity = {kApproach, 0.0};
  s.elements.push_back(ball);
  s.elements.push_back(ring("ring", 0.0105));
  ContactDesc c{"ball", "ring", {}};
  c.law.restitution = restitution;
  c.law.damping = damping;
  c.law.friction = 0.0;
  c.law.effective_radius = kEffectiveRadius;
  s.contacts.push_back(c);
  auto model = compile_or_throw(s);
  RunConfig cfg;
  cfg.speed_rpm = 0.0;
  cfg.duration = 0.5e-3 + 3 * kDuration;
  cfg.dt = kDt;
  cfg.integrator = IntegratorKind::leapfrog;
  cfg.outputs.orbit_elements = {"ball"};
  cfg.outputs.contact_forces = true;
  const RunResult r = simulate(*model, cfg);
  EXPECT_EQ(r.status, RunStatus::completed);
  // Contact start and end from the signed gap along the orbit (0.5 mm radial clearance),
  // linearly interpolated between steps.
  const OrbitSeries& o = r.orbits.at(0);
  auto cross = [&](bool entering) {
    for (std::size_t i = 1; i < o.t.size(); ++i) {
      const double a = std::hypot(o.x[i - 1], o.y[i - 1]) - 0.5e-3;
      const double b = std::hypot(o.x[i], o.y[i]) - 0.5e-3;
      if (entering ? (a <= 0 && b > 0) : (a > 0 && b <= 0)) {
        return o.t[i - 1] + (o.t[i] - o.t[i - 1]) * a / (a - b);
      }
    }
    return -1.0;
  };
  Impact out;
  out.duration = cross(false) - cross(true);
  out.peak_force = r.rub.at(0).peak_normal_force;
  out.peak_penetration = r.rub.at(0).peak_penetration;
  out.restitution = -o.vx.back() / kApproach;
  EXPECT_EQ(r.rub.at(0).impacts, 1);
  return out;
}

TEST(HertzImpact, DurationPeakForceAndPenetrationMatchHertzTheory) {
  const Impact i = impact(1.0, ContactDamping::tsuji);
  std::cout << "Hertz impact: t_c " << i.duration << " s (Hertz " << kDuration << "), F_max "
            << i.peak_force << " N (" << kForceMax << "), delta_max " << i.peak_penetration
            << " m (" << kDeltaMax << "), e " << i.restitution << "\n";
  EXPECT_NEAR(i.duration / kDuration, 1.0, kHertzTolerance);
  EXPECT_NEAR(i.peak_force / kForceMax, 1.0, kHertzTolerance);
  EXPECT_NEAR(i.peak_penetration / kDeltaMax, 1.0, kHertzTolerance);
  EXPECT_NEAR(i.restitution, 1.0, kRestitutionTolerance);
}

TEST(HertzImpact, TsujiDampingGivesTheInputRestitution) {
  for (double e : {0.1, 0.5, 0.9}) {
    const double got = impact(e, ContactDamping::tsuji).restitution;
    std::cout << "Tsuji damping: input e " << e << ", achieved " << got << "\n";
    EXPECT_NEAR(got, e, kRestitutionTolerance) << e;
  }
}

TEST(HertzImpact, PaperDampingMissesTheInputRestitutionAsDerived) {
  // Eq. (6) with K_n = F_n/S_n (eq. 2): e = 0.1413, 0.5396, 0.9101 (docs/physics.md §4.3 table).
  const double inputs[] = {0.1, 0.5, 0.9};
  const double achieved[] = {0.1413, 0.5396, 0.9101};
  for (int k = 0; k < 3; ++k) {
    const double got = impact(inputs[k], ContactDamping::paper).restitution;
    std::cout << "paper eq. (6) damping: input e " << inputs[k] << ", achieved " << got
              << " (derived " << achieved[k] << ")\n";
    EXPECT_NEAR(got, achieved[k], kRestitutionTolerance);
  }
}

// A rotor spinning in its case, pressed on it by gravity, with a weak damper to ground.
// It slides at every instant with |F_t| = mu F_n and settles where the tangential gravity
// balances the friction: at atan(mu) from the bottom, on the side the friction pushes to.
TEST(Coulomb, SpinningRotorPressedOnTheCaseSlidesAtTheFrictionLimit) {
  constexpr double kMu = 0.2;
  constexpr double kAngleTolerance = 1e-3;   // [rad], the residual pendulum after 4 s
  constexpr double kCapTolerance = 1e-12;    // relative: the cap is applied exactly
  Scene s;
  ElementDesc rotor = disk("rotor", 1.0, 0.05, SpinMode::driven);
  rotor.support.kind = SupportKind::spring;  // k = 0: a pure damper to ground
  rotor.support.damping_x = rotor.support.damping_y = 20.0;
  rotor.initial_position = {0.0, -1e-3};
  s.elements.push_back(rotor);
  s.elements.push_back(ring("case", 0.051));
  ContactDesc c{"rotor", "case", {}};
  c.law.friction = kMu;
  s.contacts.push_back(c);
  auto model = compile_or_throw(s);
  RunConfig cfg;
  cfg.speed_rpm = 600.0;
  cfg.discard_revolutions = 40;
  cfg.revolutions = 5;
  cfg.outputs.orbit_elements = {"rotor"};
  cfg.outputs.contact_forces = true;
  const RunResult r = simulate(*model, cfg);
  ASSERT_EQ(r.status, RunStatus::completed) << r.divergence.reason;
  const ContactSeries& cs = r.contacts.at(0);
  ASSERT_FALSE(cs.t.empty());
  for (std::size_t i = 0; i < cs.t.size(); ++i) {
    ASSERT_EQ(cs.phase[i], static_cast<std::int8_t>(ContactPhase::slip));
    EXPECT_NEAR(std::fabs(cs.tangential_force[i]) / (kMu * cs.normal_force[i]), 1.0, kCapTolerance);
  }
  const OrbitSeries& o = r.orbits.at(0);
  // CCW spin: friction on the rotor at the bottom points to -x, so it climbs the left wall.
  const double angle = std::atan2(-o.x.back(), -o.y.back());
  std::cout << "rotor sliding in its case: |F_t|/F_n = "
            << std::fabs(cs.tangential_force.back()) / cs.normal_force.back() << " (mu " << kMu
            << "), rest angle " << angle << " rad (atan mu = " << std::atan(kMu) << ")\n";
  EXPECT_NEAR(angle, std::atan(kMu), kAngleTolerance);
}

// docs/physics.md §4.4(d): a disk launched at v0 without spin on a flat (the bottom of a 1 km
// ring) slides for v0/(3 mu g), then rolls at 2 v0/3 with the contact stuck.
TEST(Coulomb, LaunchedDiskSlidesThenRollsAtTwoThirds) {
  constexpr double kMu = 0.3, kG = 9.81, kV0 = 1.0;
  constexpr double kRing = 1000.0;  // [m] bore: curvature effects ~ v0 t / R < 1e-3
  constexpr double kVelocityTolerance = 5e-3;  // relative (docs/physics.md scene F1: 0.5 %)
  constexpr double kSlipTimeTolerance = 2e-2;  // relative; stick onset within a few ms
  Scene s;
  s.gravity = {0.0, -kG};
  ElementDesc d = disk("disk", 1.0, 0.05, SpinMode::free);
  d.initial_spin_rate = 0.0;
  d.initial_velocity = {kV0, 0.0};
  // Resting on the bottom with its static Hertz penetration (so the start is quiet).
  d.initial_position = {0.0, -(kRing - 0.05) - 4.3e-7};
  s.elements.push_back(d);
  s.elements.push_back(ring("floor", kRing));
  ContactDesc c{"disk", "floor", {}};
  c.law.friction = kMu;
  c.law.restitution = 0.3;
  s.contacts.push_back(c);
  auto model = compile_or_throw(s);
  RunConfig cfg;
  cfg.speed_rpm = 0.0;
  cfg.duration = 0.3;
  cfg.outputs.orbit_elements = {"disk"};
  cfg.outputs.contact_forces = true;
  cfg.outputs.orbit_decimation = 10;
  const RunResult r = simulate(*model, cfg);
  ASSERT_EQ(r.status, RunStatus::completed) << r.divergence.reason;
  const ContactSeries& cs = r.contacts.at(0);
  double last_slip = 0.0;
  for (std::size_t i = 0; i < cs.t.size(); ++i) {
    ASSERT_GT(cs.penetration[i], 0.0) << "the disk must stay on the floor, t = " << cs.t[i];
    if (cs.phase[i] == static_cast<std::int8_t>(ContactPhase::slip)) {
      last_slip = cs.t[i];
      EXPECT_NEAR(std::fabs(cs.tangential_force[i]), kMu * cs.normal_force[i],
                  1e-9 * cs.normal_force[i]);
    } else {
      EXPECT_LE(std::fabs(cs.tangential_force[i]), kMu * std::fabs(cs.normal_force[i]));
    }
  }
  const double t_slip = kV0 / (3 * kMu * kG);
  std::cout << "slide to roll: slip ends at " << last_slip << " s (v0/(3 mu g) = " << t_slip
            << "), v_final/v0 " << r.orbits.at(0).vx.back() / kV0 << " (2/3)\n";
  EXPECT_NEAR(last_slip / t_slip, 1.0, kSlipTimeTolerance);
  const OrbitSeries& o = r.orbits.at(0);
  EXPECT_NEAR(o.vx.back() / (2.0 / 3.0 * kV0), 1.0, kVelocityTolerance);
  EXPECT_NEAR(-o.spin_rate.back() * 0.05 / o.vx.back(), 1.0, kVelocityTolerance)
      << "rolling: the contact point is at rest";
}

}  // namespace
}  // namespace rotordem::core
