// Test 5: the oil-film force against the Capone table of docs/physics.md §1.2 (to 1e-8), the
// polar short-bearing models against §1.3, and the static equilibrium of a loaded journal
// (eccentricity and attitude angle) against the closed form of §1.4.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "core/forces/oil_film.h"
#include "core/run/simulate.h"
#include "test_scenes.h"

namespace rotordem::core {
namespace {

using testing::compile_or_throw;
using testing::disk;
using testing::ring;

constexpr double kPi = std::numbers::pi;
constexpr double kTableTolerance = 1e-8;  // relative (the table has 9 significant digits)

struct Row {
  double x, y, xp, yp, fx, fy;
};

// Capone's f(x, y, x', y') in units of sigma_F (docs/physics.md §1.2), omega = 1.
TEST(OilFilm, CaponeForceTable) {
  const Row rows[] = {
      {0.5, 0, 0, 0, -1.77777778, 2.41839915},     {0, -0.5, 0, 0, 2.41839915, 1.77777778},
      {0.3, -0.4, 0, 0, 0.86805266, 2.87326171},   {0.3, -0.4, 0.1, 0, 0.02517659, 3.36187802},
      {0.3, -0.4, 0, 0.1, 0.89905195, 1.01870439}, {0.3, -0.4, -0.1, 0.05, 1.38470380, 1.89042055},
      {-0.6, 0.2, 0.05, -0.2, -0.26495690, -0.82249242},
      {0.7, 0.1, 0.2, 0.2, -32.39816618, 1.07656218},
      {0.1, -0.85, 0, 0, 14.51687094, 42.93706987},
  };
  for (const Row& r : rows) {
    double fx = 0, fy = 0;
    capone_force(r.x, r.y, r.x - 2 * r.yp, r.y + 2 * r.xp, &fx, &fy);
    // The table has 8 decimals: compare to its last digit where the value is small.
    EXPECT_NEAR(fx, r.fx, std::max(kTableTolerance * std::fabs(r.fx), 6e-9)) << r.x << "," << r.y;
    EXPECT_NEAR(fy, r.fy, std::max(kTableTolerance * std::fabs(r.fy), 6e-9)) << r.x << "," << r.y;
  }
  double fx = 1, fy = 1;  // exact half-frequency whirl about the centre: no film pressure
  capone_force(0.25, 0, 0.25 - 2 * 0.125, 0, &fx, &fy);
  EXPECT_EQ(fx, 0.0);
  EXPECT_EQ(fy, 0.0);
}

TEST(OilFilm, CaponePureRotationClosedForm) {
  for (double eps : {0.1, 0.4, 0.7, 0.9}) {
    for (double angle : {0.0, 1.0, -2.5}) {
      const double x = eps * std::cos(angle), y = eps * std::sin(angle);
      double fx = 0, fy = 0;
      capone_force(x, y, x, y, &fx, &fy);
      const double fr = fx * std::cos(angle) + fy * std::sin(angle);
      const double ft = -fx * std::sin(angle) + fy * std::cos(angle);
      const double one = 1 - eps * eps;
      EXPECT_NEAR(fr, -4 * eps * eps / (one * one), 1e-12 * std::fabs(fr));
      EXPECT_NEAR(ft, kPi * eps / std::pow(one, 1.5), 1e-12 * std::fabs(ft));
    }
  }
}

// A bearing with R = C = L = mu = 1 so that force_factor = 1/4 and K = mu R L^3/C^2 = 1.
Bearing unit_bearing(BearingModel model) {
  Bearing b;
  b.model = model;
  b.radius = 1.0;
  b.length = 1.0;
  b.clearance = 1.0;
  b.viscosity = 1.0;
  b.force_factor = 0.25;
  b.couette_factor = 2 * kPi;
  b.eps_max = 0.999;
  return b;
}

TEST(OilFilm, PolarModelsAgainstThePublishedComparison) {
  // docs/physics.md §1.3 table: journal on +x, omega = 1, values in units mu omega R L^3 / C^2.
  struct P {
    double eps, epsdot, phidot, cap_r, cap_t, arc_r, arc_t;
  };
  const P rows[] = {{0.5, 0, 0, -0.4444, 0.6046, -0.4444, 0.6046},
                    {0.5, 0.2, 0, -1.8807, 0.8607, -1.4118, 0.9602},
                    {0.5, -0.2, 0, 0.0540, 0.3485, 0.5229, 0.2490},
                    {0.8, 0.1, 0.1, -10.296, 3.3966, -8.5563, 3.5617}};
  constexpr double kFourDigits = 1.5e-4;  // the table is rounded to 4-5 significant digits
  for (const P& p : rows) {
    const FilmEval cap = evaluate_film(unit_bearing(BearingModel::capone), p.eps, 0, p.epsdot,
                                       p.eps * p.phidot, 1.0, 0.0);
    const FilmEval arc = evaluate_film(unit_bearing(BearingModel::ocvirk_pi), p.eps, 0, p.epsdot,
                                       p.eps * p.phidot, 1.0, 0.0);
    EXPECT_NEAR(cap.fx, p.cap_r, kFourDigits * std::max(1.0, std::fabs(p.cap_r)));
    EXPECT_NEAR(cap.fy, p.cap_t, kFourDigits * std::max(1.0, std::fabs(p.cap_t)));
    EXPECT_NEAR(arc.fx, p.arc_r, kFourDigits * std::max(1.0, std::fabs(p.arc_r)));
    EXPECT_NEAR(arc.fy, p.arc_t, kFourDigits * std::max(1.0, std::fabs(p.arc_t)));
  }
  // Full film: F_r = -pi epsdot (1 + 2 eps^2)/(1 - eps^2)^2.5, F_t = pi eps (1 - 2 phidot)/(2 (1 - eps^2)^1.5).
  const FilmEval full = evaluate_film(unit_bearing(BearingModel::full_film), 0.5, 0, 0.2, 0.05, 1, 0);
  EXPECT_NEAR(full.fx, -kPi * 0.2 * 1.5 / std::pow(0.75, 2.5), 1e-12);
  EXPECT_NEAR(full.fy, kPi * 0.5 * (1 - 2 * 0.1) / (2 * std::pow(0.75, 1.5)), 1e-12);
}

TEST(OilFilm, ClockwiseRotationIsTheMirrorImage) {
  const Bearing b = unit_bearing(BearingModel::capone);
  const FilmEval ccw = evaluate_film(b, 0.3, -0.4, 0.1, 0.05, 2.0, 0.0);
  const FilmEval cw = evaluate_film(b, 0.3, 0.4, 0.1, -0.05, -2.0, 0.0);
  EXPECT_NEAR(cw.fx, ccw.fx, 1e-12 * std::fabs(ccw.fx));
  EXPECT_NEAR(cw.fy, -ccw.fy, 1e-12 * std::fabs(ccw.fy));
}

// Phi(eps) = W / sigma_F of the static journal (docs/physics.md §1.4).
double load_number(double eps) {
  const double one = 1 - eps * eps;
  return eps * std::sqrt(16 * eps * eps + kPi * kPi * one) / (one * one);
}

TEST(OilFilm, LoadedJournalSettlesAtTheClosedFormEquilibrium) {
  // Reading A of the Adiletta rig, one journal carrying half the rotor: W = 8.345 g.
  using namespace testing::half_rig_journal;
  constexpr double kRpm = 3000.0;
  constexpr double kEccentricityTolerance = 1e-4;  // the table value 0.7986 is given to 1e-3
  constexpr double kAttitudeTolerance = 1e-4;      // [rad]
  auto model = compile_or_throw(scene());
  RunConfig cfg;
  cfg.speed_rpm = kRpm;
  cfg.discard_revolutions = 400;
  cfg.revolutions = 4;
  cfg.outputs.poincare_elements = {"journal"};
  const RunResult r = simulate(*model, cfg);
  ASSERT_EQ(r.status, RunStatus::completed) << r.divergence.reason;
  const double x = r.poincare[0].x.back() / kC, y = r.poincare[0].y.back() / kC;
  const double eps = std::hypot(x, y);
  const double psi = std::atan2(x, -y);  // from the load line (-y) towards the rotation
  // Closed form: solve Phi(eps) = W / sigma_F by bisection.
  const double omega = kRpm * kPi / 30.0;
  const double sigma = kMu * omega * kR * std::pow(kL, 3) / (4 * kC * kC);
  const double target = kMass * 9.81 / sigma;
  double lo = 0.0, hi = 0.999999;
  for (int i = 0; i < 200; ++i) (load_number(0.5 * (lo + hi)) < target ? lo : hi) = 0.5 * (lo + hi);
  const double eps0 = 0.5 * (lo + hi);
  std::cout << "loaded journal at 3000 rpm: eps " << eps << " (closed form " << eps0 << "), attitude "
            << psi << " rad (closed form "
            << std::atan(kPi * std::sqrt(1 - eps0 * eps0) / (4 * eps0)) << ")\n";
  EXPECT_NEAR(eps0, 0.7986, 1e-3) << "reference table (scene S1, reading A)";
  EXPECT_NEAR(eps, eps0, kEccentricityTolerance);
  EXPECT_NEAR(psi, std::atan(kPi * std::sqrt(1 - eps0 * eps0) / (4 * eps0)), kAttitudeTolerance);
  EXPECT_GT(x, 0.0) << "CCW rotation with load along -y: equilibrium in x > 0, y < 0";
}

}  // namespace
}  // namespace rotordem::core
