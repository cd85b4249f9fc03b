// The infinitely long bearing, full 2-pi film (`long_full_film`, core/forces/film_long.h,
// docs/physics.md §1.8) against
//   (a) Sommerfeld's closed form of the steady load and attitude (Hamrock, Schmid, Jacobson,
//       Fundamentals of Fluid Film Lubrication, 2nd ed., 2004) and the long squeeze-film
//       damper coefficient 12 pi mu R^3 L / (C^3 (1 - eps^2)^{3/2});
//   (b) an independent solution of the one-dimensional Reynolds equation in the housing frame
//       (integrated once in closed form, the rest by quadrature), with whirl, squeeze and both
//       surfaces spinning;
//   (c) the whole pipeline: compile (its L/D warning), the static equilibrium and the film
//       linearisation of `modes`, and the instability of a balanced rotor on a full film.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/forces/oil_film.h"
#include "core/study/modes.h"
#include "test_scenes.h"

namespace rotordem::core {
namespace {

using testing::compile_or_throw;
using testing::disk;
using testing::ring;

constexpr double kPi = std::numbers::pi;
// The closed forms are evaluated in another order of operations: agreement to rounding.
constexpr double kClosedFormTolerance = 1e-12;
// The quadrature of (b) is the trapezoid rule on periodic integrands: exponentially convergent,
// at 4096 points far below this.
constexpr double kQuadratureTolerance = 1e-10;
// Central differences of film_coefficients() (relative step 1e-6 of the clearance).
constexpr double kDifferenceTolerance = 1e-6;

constexpr double kR = 0.025, kL = 0.1, kC = 1e-4, kMu = 0.002;  // L/D = 2

Bearing long_bearing() {
  Bearing b;
  b.model = BearingModel::long_full_film;
  b.radius = kR;
  b.length = kL;
  b.clearance = kC;
  b.viscosity = kMu;
  b.force_factor = kMu * kR * kL * kL * kL / (4 * kC * kC);  // as compile_bearings() sets it
  b.couette_factor = 2 * kPi * kMu * kR * kR * kR * kL / kC;
  b.eps_max = 0.99;
  return b;
}

// (a) Steady spin: |F| = 12 pi mu U R^2 L eps / (C^2 (2 + eps^2) sqrt(1 - eps^2)), U = omega R,
// perpendicular to the eccentricity, ahead of it in the sense of rotation.
TEST(LongFilm, SteadyLoadIsSommerfeldsClosedForm) {
  const Bearing b = long_bearing();
  for (double omega : {50.0, 400.0, -120.0}) {
    for (double eps : {0.05, 0.3, 0.6, 0.9}) {
      for (double angle : {0.0, 2.0, -1.0}) {
        const double dx = eps * kC * std::cos(angle), dy = eps * kC * std::sin(angle);
        const FilmEval ev = evaluate_film(b, dx, dy, 0, 0, omega, 0);
        const double load = 12 * kPi * kMu * omega * kR * kR * kR * kL * eps /
                            (kC * kC * (2 + eps * eps) * std::sqrt(1 - eps * eps));
        const double f_r = ev.fx * std::cos(angle) + ev.fy * std::sin(angle);
        const double f_t = -ev.fx * std::sin(angle) + ev.fy * std::cos(angle);
        EXPECT_NEAR(f_t, load, kClosedFormTolerance * std::fabs(load)) << eps << " " << omega;
        EXPECT_NEAR(f_r, 0.0, kClosedFormTolerance * std::fabs(load)) << "attitude 90 degrees";
        EXPECT_DOUBLE_EQ(ev.eccentricity, std::hypot(dx, dy) / kC);
      }
    }
  }
  // The same result as the Sommerfeld number S = (mu N / P)(R/C)^2, P = W / (L D), N in rev/s:
  // S = (2 + eps^2) sqrt(1 - eps^2) / (12 pi^2 eps).
  const double eps = 0.5, omega = 300.0;
  const FilmEval ev = evaluate_film(b, eps * kC, 0, 0, 0, omega, 0);
  const double s = kMu * (omega / (2 * kPi)) / (std::hypot(ev.fx, ev.fy) / (kL * 2 * kR)) *
                   (kR / kC) * (kR / kC);
  EXPECT_NEAR(s, (2 + eps * eps) * std::sqrt(1 - eps * eps) / (12 * kPi * kPi * eps),
              kClosedFormTolerance * s);
}

// (a) Squeeze: a journal moving radially at eccentricity eps is resisted by
// c = 12 pi mu R^3 L / (C^3 (1 - eps^2)^{3/2}), with no cross-coupling (full film).
TEST(LongFilm, SqueezeIsTheLongDamperCoefficient) {
  const Bearing b = long_bearing();
  for (double eps : {0.0, 0.2, 0.5, 0.8}) {
    const FilmCoefficients fc = film_coefficients(b, eps * kC, 0, 0.0, 0.0, 1.0);
    const double c = 12 * kPi * kMu * kR * kR * kR * kL / (kC * kC * kC * std::pow(1 - eps * eps, 1.5));
    EXPECT_NEAR(fc.c[0][0], c, kDifferenceTolerance * c) << eps;  // radial (journal on +x)
    EXPECT_NEAR(fc.c[1][0], 0.0, kDifferenceTolerance * c) << eps;
    EXPECT_NEAR(fc.k[0][0], 0.0, kDifferenceTolerance * c) << "no spin: no stiffness";
  }
}

// (b) h(theta) = C - X cos theta - Y sin theta (theta from the housing's x axis), both surfaces
// moving at R w: d/dtheta(h^3 p') = 6 mu R^2 (w_j + w_h) h' + 12 mu R^2 dh/dt. Integrated once,
// h^3 p' = 6 mu R^2 ((w_j + w_h) h + 2 G) + A with G = int_0^theta dh/dt, A from periodicity of
// p; F = -R L int p (cos, sin) dtheta = -R L int p' (-sin, cos) dtheta by parts.
void reynolds_force(double x, double y, double vx, double vy, double w, double* fx, double* fy) {
  constexpr int kPoints = 4096;
  std::vector<double> num(kPoints), inv_h3(kPoints);
  double sum_num = 0, sum_inv = 0;
  for (int i = 0; i < kPoints; ++i) {
    const double th = 2 * kPi * i / kPoints;
    const double h = kC - x * std::cos(th) - y * std::sin(th);
    const double g = -vx * std::sin(th) + vy * (std::cos(th) - 1);
    num[i] = 6 * kMu * kR * kR * (w * h + 2 * g);
    inv_h3[i] = 1 / (h * h * h);
    sum_num += num[i] * inv_h3[i];
    sum_inv += inv_h3[i];
  }
  const double a = -sum_num / sum_inv;
  double sx = 0, sy = 0;
  for (int i = 0; i < kPoints; ++i) {
    const double th = 2 * kPi * i / kPoints;
    const double dp = (num[i] + a) * inv_h3[i];
    sx += dp * std::sin(th);
    sy += dp * std::cos(th);
  }
  const double d = 2 * kPi / kPoints;
  *fx = kR * kL * sx * d;
  *fy = -kR * kL * sy * d;
}

TEST(LongFilm, AgreesWithTheReynoldsEquationSolvedDirectly) {
  const Bearing b = long_bearing();
  struct Case {
    double x, y, vx, vy, w_journal, w_housing;  // [C], [C/s], [rad/s]
  };
  const Case cases[] = {{0.5, 0, 0, 0, 100, 0},       {0.3, 0.4, 10, -20, 300, 0},
                        {-0.7, 0.1, -30, 10, -50, 0}, {0.1, -0.85, 5, 5, 200, 40},
                        {0.0, 0.0, 3, -4, 100, 0},    {0.2, 0.2, 0, 0, 0, 0}};
  for (const Case& c : cases) {
    double fx = 0, fy = 0;
    reynolds_force(c.x * kC, c.y * kC, c.vx * kC, c.vy * kC, c.w_journal + c.w_housing, &fx, &fy);
    const FilmEval ev =
        evaluate_film(b, c.x * kC, c.y * kC, c.vx * kC, c.vy * kC, c.w_journal, c.w_housing);
    const double scale = std::max(std::hypot(fx, fy), 1e-300);
    EXPECT_NEAR(ev.fx, fx, kQuadratureTolerance * scale) << c.x << "," << c.y;
    EXPECT_NEAR(ev.fy, fy, kQuadratureTolerance * scale) << c.x << "," << c.y;
  }
}

Scene rotor_on_long_bearing(double length) {
  Scene s;
  s.elements.push_back(disk("journal", 100.0, kR, SpinMode::driven));
  s.elements.push_back(ring("housing", kR + kC));
  BearingDesc b;
  b.journal = "journal";
  b.housing = "housing";
  b.model = BearingModel::long_full_film;
  b.length = length;
  b.diameter = 2 * kR;
  b.clearance = kC;
  b.viscosity = kMu;
  s.bearings.push_back(b);
  return s;
}

// (c) compile warns outside L/D >= 2, and not inside.
TEST(LongFilm, CompileWarnsAboutShortBearings) {
  const CompileResult slender = compile(rotor_on_long_bearing(kL));
  ASSERT_TRUE(slender.ok());
  for (const CompileIssue& w : slender.warnings) EXPECT_NE(w.pointer, "/bearings/0/length");
  const CompileResult stubby = compile(rotor_on_long_bearing(0.5 * kL));
  ASSERT_TRUE(stubby.ok());
  bool warned = false;
  for (const CompileIssue& w : stubby.warnings) {
    warned |= w.pointer == "/bearings/0/length" &&
              w.message.find("side leakage") != std::string::npos;
  }
  EXPECT_TRUE(warned);
}

// (c) `modes` at speed: the static equilibrium is where the tangential film force carries the
// weight (eccentricity from W = K_L 2 pi eps omega / ((2 + eps^2) sqrt(1 - eps^2)), attitude
// 90 degrees); the linearised rotor whirls unstably (a full film has no radial stiffness to
// resist the cross-coupled one).
TEST(LongFilm, ModesFindSommerfeldsEquilibriumAndAnUnstableWhirl) {
  const Scene scene = rotor_on_long_bearing(kL);
  const auto model = compile_or_throw(scene);
  ModesOptions o;
  o.speed_rpm = 3000;
  o.fe_check = false;
  const ModesReport r = analyse_modes(scene, *model, o);
  ASSERT_EQ(r.bearings.size(), 1u);
  const double omega = o.speed_rpm * kPi / 30, weight = 100.0 * 9.81;
  const double k_l = 6 * kMu * kR * kR * kR * kL / (kC * kC);
  auto load = [&](double e) { return k_l * 2 * kPi * e * omega / ((2 + e * e) * std::sqrt(1 - e * e)); };
  double lo = 0, hi = 0.999;
  for (int i = 0; i < 200; ++i) (load(0.5 * (lo + hi)) < weight ? lo : hi) = 0.5 * (lo + hi);
  constexpr double kEquilibriumTolerance = 1e-8;  // Newton converges to 1e-11 of the load
  EXPECT_NEAR(r.bearings[0].eccentricity, 0.5 * (lo + hi), kEquilibriumTolerance);
  EXPECT_NEAR(r.bearings[0].attitude_deg, 90.0, 1e-6);
  EXPECT_GT(r.bearings[0].offset[0], 0.0) << "CCW spin, load along -y: journal on +x";
  bool unstable = false;
  for (const Mode& m : r.lateral.modes) unstable |= !m.stable;
  EXPECT_TRUE(unstable);
}

}  // namespace
}  // namespace rotordem::core
