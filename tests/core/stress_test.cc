// Stress tests of numerical stability (issue 6). Every run must end either with a result that
// agrees with a tight reference or with a clear `diverged` status (time, revolution, element,
// suggested step); never with a non-finite number in the result, and never with a silently
// wrong bounded orbit: a fixed step that under-resolves the motion must say so (the run's h vs
// h/2 check, or the impact and stability checks of the run loop).
//
// Scenes: very stiff steel contact, a clearance of a few micrometres, an unbalance ten times the
// clearance, a speed far above the oil-whip threshold, a cold start straight into an impact,
// and 10^4-revolution runs. The references are dopri5 at tolerance 1e-10 (units of the
// clearance), which agrees with RK4 at 16384 steps/rev to 1e-11 on these scenes
// (tests/bench/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/run/integrators/integrator.h"
#include "core/run/simulate.h"
#include "test_scenes.h"

namespace rotordem::core {
namespace {

using testing::compile_or_throw;
using testing::disk;
using testing::jeffcott;
using testing::rad_s_to_rpm;
using testing::ring;

constexpr double kReferenceTolerance = 1e-10;  // dopri5 references (units of the clearance)

// Rigid Adiletta rig (docs/physics.md §1.6, reading A) with clearance C and unbalance m_u r_u.
Scene rig(double clearance, double unbalance_me) {
  Scene s;
  s.elements.push_back(disk("rotor", 15.43, 0.040, SpinMode::driven));
  s.elements.push_back(disk("journal_left", 0.63, 0.040, SpinMode::driven));
  s.elements.push_back(disk("journal_right", 0.63, 0.040, SpinMode::driven));
  s.elements.push_back(ring("housing_left", 0.040 + clearance));
  s.elements.push_back(ring("housing_right", 0.040 + clearance));
  s.elements.push_back(ring("case", 0.041));
  BendingLinkDesc l{"journal_left", "rotor", 0.0, 0.0, true};
  s.bending_links.push_back(l);
  l.a = "rotor";
  l.b = "journal_right";
  s.bending_links.push_back(l);
  for (const char* side : {"left", "right"}) {
    BearingDesc b;
    b.journal = std::string("journal_") + side;
    b.housing = std::string("housing_") + side;
    b.length = 0.016;
    b.diameter = 0.080;
    b.clearance = clearance;
    b.viscosity = 1.76e-2;
    s.bearings.push_back(b);
  }
  s.contacts.push_back({"rotor", "case", {}});
  if (unbalance_me > 0.0) s.unbalances.push_back({"rotor", 1.0, unbalance_me, 0.0});
  s.gravity = {0.0, -9.81};
  return s;
}
constexpr double kRigUnbalance = 11.54e-3 * 61.5e-3;  // [kg m]

// Jeffcott rotor (k = 1e6 N/m, m = 1 kg, zeta = 0.1) in a steel case of radial clearance delta.
Scene rub_rotor(double delta, double unbalance_me, double youngs) {
  Scene s = jeffcott(1.0, 1.0e6, 200.0, unbalance_me);
  for (ElementDesc& e : s.elements) e.youngs_modulus = youngs;
  ElementDesc c = ring("case", 0.05 + delta);
  c.youngs_modulus = youngs;
  s.elements.push_back(c);
  ContactDesc contact{"rotor", "case", {}};
  contact.law.restitution = 0.7;
  contact.law.friction = 0.1;
  s.contacts.push_back(contact);
  return s;
}

bool finite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

// Nothing non-finite anywhere in the result; a diverged run says where, when and what to do.
void expect_clean(const RunResult& r) {
  for (const PoincareSeries& p : r.poincare) {
    EXPECT_TRUE(finite(p.x) && finite(p.y) && finite(p.vx) && finite(p.vy)) << p.element;
  }
  for (const OrbitSeries& o : r.orbits) EXPECT_TRUE(finite(o.x) && finite(o.y)) << o.element;
  for (const RubStats& s : r.rub) {
    EXPECT_TRUE(std::isfinite(s.peak_normal_force) && std::isfinite(s.mean_impulse_per_impact));
  }
  EXPECT_TRUE(std::isfinite(r.final_state.q.sum() + r.final_state.v.sum()));
  if (r.status == RunStatus::diverged) {
    EXPECT_FALSE(r.divergence.reason.empty());
    EXPECT_FALSE(r.divergence.element.empty()) << r.divergence.reason;
    EXPECT_GT(r.divergence.time, 0.0) << r.divergence.reason;
    EXPECT_GT(r.divergence.suggested_dt, 0.0) << r.divergence.reason;
  }
}

// The run says that its fixed step does not resolve the motion.
bool flagged(const RunResult& r) {
  for (const std::string& w : r.warnings) {
    if (w.rfind("under-resolved:", 0) == 0 || w.rfind("the fixed step under-resolves", 0) == 0) {
      return true;
    }
  }
  return false;
}

// Largest distance [in units of `scale`] between the last n Poincare points of a and b.
double section_distance(const RunResult& a, const RunResult& b, int n, double scale) {
  const PoincareSeries &p = a.poincare.at(0), &q = b.poincare.at(0);
  double worst = 0.0;
  for (int k = 1; k <= n; ++k) {
    const std::size_t i = p.x.size() - k, j = q.x.size() - k;
    worst = std::max({worst, std::fabs(p.x[i] - q.x[j]) / scale, std::fabs(p.y[i] - q.y[j]) / scale});
  }
  return worst;
}

RunConfig config(double rpm, double discard, double revolutions, const std::string& element) {
  RunConfig cfg;
  cfg.speed_rpm = rpm;
  cfg.discard_revolutions = discard;
  cfg.revolutions = revolutions;
  cfg.outputs.poincare_elements = {element};
  return cfg;
}

RunResult reference(const Model& m, RunConfig cfg) {
  cfg.integrator = IntegratorKind::dopri5;
  cfg.tolerance = kReferenceTolerance;
  return simulate(m, cfg);
}

// Either agrees with the reference within `tol` (units of `scale`), or flags itself, or
// diverged cleanly. Returns which.
enum class Outcome { agrees, flagged, diverged, silently_wrong };
Outcome judge(const RunResult& r, const RunResult& ref, int n, double scale, double tol) {
  expect_clean(r);
  if (r.status == RunStatus::diverged) return Outcome::diverged;
  if (r.status != RunStatus::completed) return Outcome::silently_wrong;
  if (section_distance(r, ref, n, scale) <= tol) return Outcome::agrees;
  return flagged(r) ? Outcome::flagged : Outcome::silently_wrong;
}

// ---- very stiff contact: steel on steel, E = 2e11 Pa, full annular rub at omega_n ----
TEST(Stress, SteelContactFullAnnularRub) {
  constexpr double kDelta = 1e-4, kYoungs = 2e11;
  constexpr double kAgreement = 1e-4;  // [delta] Poincare points, automatic vs reference
  auto model = compile_or_throw(rub_rotor(kDelta, 4e-5, kYoungs));
  const RunConfig cfg = config(rad_s_to_rpm(1000.0), 150, 8, "rotor");
  const RunResult ref = reference(*model, cfg);
  ASSERT_EQ(ref.status, RunStatus::completed) << ref.divergence.reason;
  EXPECT_GT(ref.rub.at(0).contact_time_fraction, 0.99) << "permanent contact";
  const RunResult automatic = simulate(*model, cfg);
  EXPECT_EQ(judge(automatic, ref, 8, kDelta, kAgreement), Outcome::agrees) << integrator_name(automatic.integrator);
  // Fixed steps from coarse to fine: each agrees, flags itself or diverges, never silently wrong.
  for (IntegratorKind kind : {IntegratorKind::leapfrog, IntegratorKind::rk4}) {
    for (int spr : {16, 64, 256, 1024}) {
      RunConfig fixed = cfg;
      fixed.integrator = kind;
      fixed.steps_per_revolution = spr;
      const RunResult r = simulate(*model, fixed);
      EXPECT_NE(judge(r, ref, 8, kDelta, 1e-3), Outcome::silently_wrong)
          << integrator_name(kind) << " " << spr << " steps/rev";
    }
  }
}

// ---- clearance of a few micrometres: a very stiff, very damped film ----
TEST(Stress, FiveMicrometreClearance) {
  constexpr double kClearance = 5e-6;
  constexpr double kAgreement = 1e-5;  // [C]
  // Keep rho = e/C of the rig (0.17): e = 0.85 um.
  auto model = compile_or_throw(rig(kClearance, 16.69 * 0.17 * kClearance));
  const RunConfig cfg = config(3000.0, 20, 4, "journal_left");
  const RunResult ref = reference(*model, cfg);
  ASSERT_EQ(ref.status, RunStatus::completed) << ref.divergence.reason;
  const RunResult automatic = simulate(*model, cfg);
  EXPECT_EQ(judge(automatic, ref, 4, kClearance, kAgreement), Outcome::agrees);
  // The automatic leapfrog step includes the film damping: stable, and agrees at 1e-3 C.
  RunConfig lf = cfg;
  lf.integrator = IntegratorKind::leapfrog;
  const RunResult leapfrog = simulate(*model, lf);
  EXPECT_NE(judge(leapfrog, ref, 4, kClearance, 1e-3), Outcome::silently_wrong);
  EXPECT_EQ(leapfrog.status, RunStatus::completed) << leapfrog.divergence.reason;
  // A fixed step 4x beyond the damping limit must not pass unnoticed.
  RunConfig coarse = lf;
  coarse.steps_per_revolution = std::max(8, leapfrog.steps_per_revolution / 8);
  const RunResult bad = simulate(*model, coarse);
  EXPECT_NE(judge(bad, ref, 4, kClearance, 1e-3), Outcome::silently_wrong)
      << coarse.steps_per_revolution << " steps/rev";
}

// ---- unbalance ten times the clearance: violent rub ----
TEST(Stress, UnbalanceTenTimesTheClearance) {
  constexpr double kDelta = 1e-4;
  constexpr double kAgreement = 1e-3;  // [delta]
  auto model = compile_or_throw(rub_rotor(kDelta, 10.0 * kDelta, 2.1e11));
  const RunConfig cfg = config(rad_s_to_rpm(1000.0), 60, 4, "rotor");
  const RunResult ref = reference(*model, cfg);
  expect_clean(ref);
  const RunResult automatic = simulate(*model, cfg);
  expect_clean(automatic);
  if (ref.status == RunStatus::completed && automatic.status == RunStatus::completed) {
    EXPECT_EQ(judge(automatic, ref, 4, kDelta, kAgreement), Outcome::agrees);
  }
  RunConfig lf = cfg;
  lf.integrator = IntegratorKind::leapfrog;
  lf.steps_per_revolution = 64;
  const RunResult r = simulate(*model, lf);
  if (ref.status == RunStatus::completed) {
    EXPECT_NE(judge(r, ref, 4, kDelta, kAgreement), Outcome::silently_wrong);
  } else {
    expect_clean(r);
  }
}

// ---- far above the oil-whip threshold (6937 rpm for the balanced rig): oil whip ----
TEST(Stress, BalancedRigFarAboveOilWhip) {
  constexpr double kClearance = 0.25e-3;
  constexpr double kRpm = 14000.0;
  // Relative, largest journal excursion: the whip cycle runs close to the wall, where the film
  // force grows like (1 - eps^2)^-2.5, and fixed steps sample the extremum.
  constexpr double kRadiusAgreement = 5e-3;
  auto model = compile_or_throw(rig(kClearance, 0.0));
  RunConfig cfg = config(kRpm, 400, 100, "journal_left");  // the whip's limit cycle
  const RunResult ref = reference(*model, cfg);
  expect_clean(ref);
  const RunResult automatic = simulate(*model, cfg);
  expect_clean(automatic);
  ASSERT_EQ(ref.status, automatic.status) << automatic.divergence.reason;
  if (ref.status != RunStatus::completed) return;  // diverged cleanly, with its reason
  auto radius = [](const RunResult& r) { return r.extremes.at(0).max_radius; };
  EXPECT_GT(radius(ref), 0.5 * kClearance) << "the whip grows from the static position";
  EXPECT_NEAR(radius(automatic) / radius(ref), 1.0, kRadiusAgreement);
}

// ---- cold start straight into a fast first impact ----
TEST(Stress, ColdStartIntoFirstImpact) {
  constexpr double kDelta = 1e-4;
  constexpr double kAgreement = 1e-4;  // [delta]
  Scene s = rub_rotor(kDelta, 4e-5, 2.1e11);
  s.elements[0].initial_velocity = {0.5, 0.0};  // reaches the case after 200 us
  auto model = compile_or_throw(s);
  const RunConfig cfg = config(rad_s_to_rpm(500.0), 4, 4, "rotor");
  const RunResult ref = reference(*model, cfg);
  ASSERT_EQ(ref.status, RunStatus::completed) << ref.divergence.reason;
  EXPECT_GT(ref.rub.size(), 0u);
  const RunResult automatic = simulate(*model, cfg);
  EXPECT_EQ(judge(automatic, ref, 4, kDelta, kAgreement), Outcome::agrees) << integrator_name(automatic.integrator);
  // The automatic leapfrog step resolves the first impact by refinement (the step is rejected
  // and retaken), and says so. 30 steps per impact leave ~0.3 % restitution error (docs/physics.md
  // §4.3): the post-impact transient is ~4e-3 delta off, still decaying at the window.
  constexpr double kLeapfrogAgreement = 1e-2;  // [delta]
  RunConfig lf = cfg;
  lf.integrator = IntegratorKind::leapfrog;
  const RunResult leapfrog = simulate(*model, lf);
  EXPECT_NE(judge(leapfrog, ref, 4, kDelta, kLeapfrogAgreement), Outcome::silently_wrong);
  bool refined = false;
  for (const std::string& w : leapfrog.warnings) refined |= w.rfind("step refined", 0) == 0;
  EXPECT_TRUE(refined) << "the impact must refine the automatic step";
  // A fixed coarse step cannot resolve a 2 m/s Hertz impact and must say so.
  lf.steps_per_revolution = 128;
  const RunResult coarse = simulate(*model, lf);
  EXPECT_NE(judge(coarse, ref, 4, kDelta, kLeapfrogAgreement), Outcome::silently_wrong);
}

// At 2 m/s the Hertz penetration (79 um) exceeds what the contact may take (half the gap):
// every method stops with a clear divergence at the contact, none returns an orbit.
TEST(Stress, ColdStartImpactBeyondTheContactsReach) {
  Scene s = rub_rotor(1e-4, 4e-5, 2.1e11);
  s.elements[0].initial_velocity = {2.0, 0.0};
  auto model = compile_or_throw(s);
  for (IntegratorKind kind : {IntegratorKind::automatic, IntegratorKind::dopri5,
                              IntegratorKind::leapfrog, IntegratorKind::rk4}) {
    RunConfig cfg = config(rad_s_to_rpm(500.0), 4, 4, "rotor");
    cfg.integrator = kind;
    const RunResult r = simulate(*model, cfg);
    expect_clean(r);
    ASSERT_EQ(r.status, RunStatus::diverged) << integrator_name(kind);
    EXPECT_NE(r.divergence.reason.find("penetration of contact rotor:case"), std::string::npos)
        << integrator_name(kind) << ": " << r.divergence.reason;
    EXPECT_EQ(r.divergence.element, "rotor");
    EXPECT_LT(r.divergence.revolution, 1.0) << "within the first impacts";
  }
}

// ---- 10^4 revolutions: no drift of the section times, the same attractor ----
TEST(Stress, TenThousandRevolutions) {
  constexpr double kClearance = 0.25e-3;
  constexpr double kAgreement = 1e-5;  // [C]
  constexpr double kSectionTimeTolerance = 1e-12;  // relative: sections land exactly
  auto model = compile_or_throw(rig(kClearance, kRigUnbalance));
  const RunConfig cfg = config(3000.0, 9990, 10, "journal_left");
  const RunResult ref = reference(*model, config(3000.0, 400, 10, "journal_left"));
  ASSERT_EQ(ref.status, RunStatus::completed);
  for (IntegratorKind kind : {IntegratorKind::automatic, IntegratorKind::leapfrog}) {
    RunConfig c = cfg;
    c.integrator = kind;
    const RunResult r = simulate(*model, c);
    ASSERT_EQ(r.status, RunStatus::completed) << integrator_name(kind);
    expect_clean(r);
    const PoincareSeries& p = r.poincare.at(0);
    ASSERT_EQ(p.t.size(), 10u);
    const double period = 60.0 / 3000.0;
    EXPECT_NEAR(p.t.back() / (9999.0 * period), 1.0, kSectionTimeTolerance);  // sections 9990..9999
    const double tol = kind == IntegratorKind::leapfrog ? 1e-3 : kAgreement;
    EXPECT_NE(judge(r, ref, 10, kClearance, tol), Outcome::silently_wrong) << integrator_name(kind);
    if (kind == IntegratorKind::automatic) {
      EXPECT_EQ(judge(r, ref, 10, kClearance, tol), Outcome::agrees);
    }
  }
}

}  // namespace
}  // namespace rotordem::core
