// The continuation engine (core/study/continuation.h) on two ODE clients with closed forms:
//   * the linear-rub Jeffcott rotor of physics.md §3.1 (dimensionless): its synchronous full
//     annular rub branch against the quadratic of §3.2(b), through the fold where the two
//     full-rub roots meet, down to grazing (A -> 1) where the map stops being smooth;
//   * a Duffing oscillator x'' + 2 zeta x' + x + gamma x^3 = F cos(Omega t): the two folds of
//     its frequency response against one-term harmonic balance.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <numbers>

#include <Eigen/Core>

#include "core/study/continuation.h"

namespace {

namespace core = rotordem::core;
using Eigen::Vector4d;
using Eigen::VectorXd;

constexpr double kPi = std::numbers::pi;

// Fixed-step RK4 over one forcing period 2 pi / w; `rhs(t, y, dy)`; false when `ok` says so
// (checked after each step) or the state is non-finite.
template <class Rhs, class Ok>
bool rk4_period(VectorXd& y, double w, int steps, Rhs rhs, Ok ok) {
  const double h = 2.0 * kPi / w / steps;
  VectorXd k1(y.size()), k2(y.size()), k3(y.size()), k4(y.size());
  for (int i = 0; i < steps; ++i) {
    const double t = i * h;
    rhs(t, y, k1);
    rhs(t + 0.5 * h, VectorXd(y + 0.5 * h * k1), k2);
    rhs(t + 0.5 * h, VectorXd(y + 0.5 * h * k2), k3);
    rhs(t + h, VectorXd(y + h * k3), k4);
    y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    if (!y.allFinite() || !ok(y)) return false;
  }
  return true;
}

// ---- the rub Jeffcott rotor, scene R1 of physics.md §3.2 ----
constexpr double kXi = 0.1, kBeta = 20.0, kFriction = 0.1, kRho = 0.4;
// RK4 steps per forcing period: with the rub stiffness the fastest time scale is 1/sqrt(1+beta)
// (4.6x the shaft's); at 400 steps A was off by 1.1e-5, at 800 by 16x less.
constexpr int kRubSteps = 800;
// A on the branch vs the closed form: the RK4 error at 800 steps (~7e-7, fourth order from the
// 400-step 1.1e-5) with a 3x margin; the corrector tolerance 1e-9 is far below.
constexpr double kRubAmplitudeTolerance = 2e-6;
// Within kGrazingBand of A = 1 the RK4 stages straddle the contact switch H(R - 1) (the map is
// only piecewise smooth there): 2.6e-6 measured at 800 steps, 1.1e-5 at 400 (second order).
constexpr double kGrazingBand = 1e-3;
constexpr double kRubGrazingAmplitudeTolerance = 1e-5;
// The fold speed: located to 1e-5 in w (locate_tolerance) plus the discretisation, ~1e-7.
constexpr double kRubFoldTolerance = 2e-5;

struct Roots {
  bool real = false;
  double upper = 0.0, lower = 0.0;
};
// (a A - b)^2 + (c A - d)^2 = (rho w^2)^2, from §3.2(b).
Roots full_rub_roots(double w) {
  const double a = 1.0 - w * w + kBeta, b = kBeta, c = 2.0 * kXi * w + kFriction * kBeta,
               d = kFriction * kBeta, F = kRho * w * w;
  const double qa = a * a + c * c, qb = a * b + c * d, qc = b * b + d * d - F * F;
  const double disc = qb * qb - qa * qc;
  Roots r;
  if (disc < 0.0) return r;
  r.real = true;
  r.upper = (qb + std::sqrt(disc)) / qa;
  r.lower = (qb - std::sqrt(disc)) / qa;
  return r;
}
double full_rub_discriminant(double w) {
  const double a = 1.0 - w * w + kBeta, b = kBeta, c = 2.0 * kXi * w + kFriction * kBeta,
               d = kFriction * kBeta, F = kRho * w * w;
  const double qa = a * a + c * c, qb = a * b + c * d, qc = b * b + d * d - F * F;
  return qb * qb - qa * qc;
}

core::PeriodicMap rub_map() {
  core::PeriodicMap map;
  map.dimension = 4;
  map.apply = [](const VectorXd& z, double w, VectorXd& image, std::string& reason) {
    image = z;
    bool grazed = false;
    auto rhs = [w](double t, const VectorXd& y, VectorXd& dy) {
      const double x = y[0], yy = y[1], r = std::hypot(x, yy);
      double fx = 0.0, fy = 0.0;
      if (r > 1.0) {
        const double k = kBeta * (1.0 - 1.0 / r);
        fx = -k * (x - kFriction * yy);
        fy = -k * (kFriction * x + yy);
      }
      const double force = kRho * w * w;
      dy[0] = y[2];
      dy[1] = y[3];
      dy[2] = -2.0 * kXi * y[2] - x + fx + force * std::cos(w * t);
      dy[3] = -2.0 * kXi * y[3] - yy + fy + force * std::sin(w * t);
    };
    // The full-rub branch is smooth while the orbit stays in contact; a step with R <= 1 is
    // the grazing the engine does not cross (no saltation matrix).
    auto ok = [&grazed](const VectorXd& y) {
      grazed = grazed || std::hypot(y[0], y[1]) <= 1.0;
      return !grazed;
    };
    if (!rk4_period(image, w, kRubSteps, rhs, ok)) {
      reason = grazed ? "grazing: the orbit left contact" : "non-finite state";
      return false;
    }
    return true;
  };
  return map;
}

TEST(ContinuationRubJeffcott, FullAnnularRubBranchMatchesTheClosedFormThroughItsFold) {
  const double w0 = 0.9;
  const Roots r0 = full_rub_roots(w0);
  ASSERT_TRUE(r0.real);
  // Z = A e^{i(w tau - phi)} at tau = 0.
  const double a = 1.0 - w0 * w0, A = r0.upper;
  const double phi = std::atan2(2.0 * kXi * w0 * A + kFriction * kBeta * (A - 1.0),
                                a * A + kBeta * (A - 1.0));
  VectorXd z0(4);
  z0 << A * std::cos(phi), -A * std::sin(phi), w0 * A * std::sin(phi), w0 * A * std::cos(phi);
  core::ContinuationOptions o;
  o.p_min = 0.85;
  o.p_max = 5.0;
  o.initial_step = 0.02;
  o.max_step = 0.1;
  o.min_step = 1e-6;
  o.locate_tolerance = 1e-5;
  const core::Branch br = core::continue_branch(rub_map(), z0, w0, o);
  ASSERT_GE(br.points.size(), 10u) << br.stop_reason;
  double worst = 0.0, worst_w = 0.0;
  for (const core::BranchPoint& p : br.points) {
    const Roots r = full_rub_roots(p.p);
    ASSERT_TRUE(r.real) << "branch point at w " << p.p << " beyond the closed-form fold";
    const double amp = std::hypot(p.z[0], p.z[1]);
    const double err = std::min(std::fabs(amp - r.upper), std::fabs(amp - r.lower));
    if (amp - 1.0 < kGrazingBand) {
      EXPECT_LT(err, kRubGrazingAmplitudeTolerance) << "w " << p.p << " A " << amp;
      continue;
    }
    if (err > worst) {
      worst = err;
      worst_w = p.p;
    }
  }
  std::cout << "largest |A - A_closed_form| " << worst << " at w " << worst_w << "\n";
  EXPECT_LT(worst, kRubAmplitudeTolerance);

  // The fold of the closed form: the discriminant's zero past w = 3.
  double lo = 3.0, hi = 4.0;
  ASSERT_GT(full_rub_discriminant(lo), 0.0);
  ASSERT_LT(full_rub_discriminant(hi), 0.0);
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (full_rub_discriminant(mid) > 0.0 ? lo : hi) = mid;
  }
  int folds = 0;
  for (const core::BifurcationPoint& b : br.bifurcations) {
    std::cout << core::to_string(b.kind) << " at w " << b.p << " +- " << b.p_uncertainty << "\n";
    if (b.kind != core::BifurcationKind::fold) continue;
    ++folds;
    EXPECT_TRUE(b.located) << b.note;
    EXPECT_NEAR(b.p, lo, kRubFoldTolerance);
  }
  EXPECT_EQ(folds, 1);
  // After the fold the branch runs back on the lower root and stops at grazing (A -> 1), at
  // the speed where the no-rub response radius is 1 (physics.md §3.2(a): 1.25688).
  const core::BranchPoint& last = br.points.back();
  std::cout << "branch ends at w " << last.p << ", A " << std::hypot(last.z[0], last.z[1]) << ": "
            << br.stop_reason << "\n";
  EXPECT_FALSE(br.reached_end);
  EXPECT_NEAR(std::hypot(last.z[0], last.z[1]), 1.0, 1e-2);
  EXPECT_NEAR(last.p, 1.25688, 1e-2);
  // The two coexisting roots at w 1.5 and 2.0 (physics.md): both lie on the traced branch.
  for (const double w : {1.5, 2.0}) {
    int crossings = 0;
    for (std::size_t i = 1; i < br.points.size(); ++i) {
      crossings += (br.points[i - 1].p - w) * (br.points[i].p - w) <= 0.0 ? 1 : 0;
    }
    EXPECT_EQ(crossings, 2) << "w " << w << ": the upper and lower full-rub roots";
  }
}

// ---- Duffing ----
constexpr double kZeta = 0.02, kGamma = 0.1, kForce = 0.05;
constexpr int kDuffingSteps = 200;
// One-term harmonic balance misses the Lindstedt correction -(3/128) gamma^2 A^4 in Omega^2
// (~2.6e-4 at the fold amplitude A ~ 1.3) and the third harmonic: 1e-3 relative covers it.
constexpr double kDuffingFoldTolerance = 1e-3;

core::PeriodicMap duffing_map() {
  core::PeriodicMap map;
  map.dimension = 2;
  map.apply = [](const VectorXd& z, double w, VectorXd& image, std::string& reason) {
    image = z;
    auto rhs = [w](double t, const VectorXd& y, VectorXd& dy) {
      dy[0] = y[1];
      dy[1] = -2.0 * kZeta * y[1] - y[0] - kGamma * y[0] * y[0] * y[0] + kForce * std::cos(w * t);
    };
    if (!rk4_period(image, w, kDuffingSteps, rhs, [](const VectorXd&) { return true; })) {
      reason = "non-finite state";
      return false;
    }
    return true;
  };
  return map;
}

// H(w, A) = A^2 [(1 - w^2 + 3/4 gamma A^2)^2 + (2 zeta w)^2] - F^2: the HB response curve.
double hb(double w, double a) {
  const double k = 1.0 - w * w + 0.75 * kGamma * a * a;
  return a * a * (k * k + 4.0 * kZeta * kZeta * w * w) - kForce * kForce;
}

// The HB fold near (w, a): H = 0 and dH/dA = 0 by Newton (differences).
std::pair<double, double> hb_fold(double w, double a) {
  const double e = 1e-7;
  for (int it = 0; it < 50; ++it) {
    auto ha = [](double ww, double aa, double ee) { return (hb(ww, aa + ee) - hb(ww, aa - ee)) / (2 * ee); };
    const double f1 = hb(w, a), f2 = ha(w, a, 1e-5);
    const double j11 = (hb(w + e, a) - f1) / e, j12 = (hb(w, a + e) - f1) / e;
    const double j21 = (ha(w + e, a, 1e-5) - f2) / e, j22 = (ha(w, a + e, 1e-5) - f2) / e;
    const double det = j11 * j22 - j12 * j21;
    const double dw = (-f1 * j22 + f2 * j12) / det, da = (-j11 * f2 + j21 * f1) / det;
    w += dw;
    a += da;
    if (std::fabs(dw) + std::fabs(da) < 1e-12) break;
  }
  return {w, a};
}

TEST(ContinuationDuffing, FrequencyResponseFoldsMatchHarmonicBalance) {
  // Start at w 0.8 from the linear response (the corrector does the rest).
  const double w0 = 0.8;
  const double a0 = kForce / std::hypot(1.0 - w0 * w0, 2.0 * kZeta * w0);
  VectorXd z0(2);
  z0 << a0, 0.0;
  core::ContinuationOptions o;
  o.p_min = 0.8;
  o.p_max = 1.4;
  o.initial_step = 0.02;
  o.max_step = 0.05;
  o.locate_tolerance = 1e-6;
  const core::Branch br = core::continue_branch(duffing_map(), z0, w0, o);
  ASSERT_TRUE(br.reached_end) << br.stop_reason;
  std::vector<core::BifurcationPoint> folds;
  for (const core::BifurcationPoint& b : br.bifurcations) {
    if (b.kind == core::BifurcationKind::fold) folds.push_back(b);
  }
  ASSERT_EQ(folds.size(), 2u);
  // First the jump-down fold (largest w), then the jump-up fold.
  EXPECT_GT(folds[0].p, folds[1].p);
  for (const core::BifurcationPoint& b : folds) {
    EXPECT_TRUE(b.located) << b.note;
    const double amp = std::hypot(b.point.z[0], b.point.z[1] / b.p);
    const auto [w_hb, a_hb] = hb_fold(b.p, amp);
    std::cout << "fold at w " << b.p << " (A ~ " << amp << "); harmonic balance " << w_hb
              << " (A " << a_hb << ")\n";
    EXPECT_NEAR(b.p / w_hb, 1.0, kDuffingFoldTolerance);
    // The multiplier through +1 at the fold.
    double nearest = 1e9;
    for (const auto& mu : b.point.multipliers) nearest = std::min(nearest, std::abs(mu - 1.0));
    EXPECT_LT(nearest, 1e-3);
  }
  // The middle branch between the folds is a saddle (one multiplier > 1), the outer ones stable.
  for (std::size_t i = 0; i < br.points.size(); ++i) {
    const int idx = static_cast<int>(i);
    const bool middle = idx > folds[0].after_index && idx <= folds[1].after_index;
    EXPECT_EQ(br.points[i].num_unstable, middle ? 1 : 0) << "point " << i << " w " << br.points[i].p;
  }
}

}  // namespace
