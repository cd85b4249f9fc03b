// The Lyapunov exponent of a bdf run from the variational equations (core/run/variational.h:
// the tangent integrated by CVODES forward sensitivity with the state, renormalised every
// revolution and at every contact root), against closed forms and RK4's exact discrete map.
//   - a damped linear Jeffcott rotor: the one-revolution map is Phi(T) = exp(A T) with
//     eigenvalues exp((-zeta omega_n +- i omega_d) T), so the exponent per revolution is
//     ln |mu| = -zeta omega_n T = -2 pi zeta omega_n / Omega; the estimator over K intervals
//     after the transient is (1/K) ln(|Phi^(N+K) w0| / |Phi^N w0|) in the same norm, which is
//     computed here in closed form and must match to 1e-3 relative;
//   - the rub Jeffcott with gravity (tests/stiff/rub_jeffcott_gravity.h, Coulomb sliding, no
//     contact damping): at Omega/omega_n = 1.20, the period-1 orbit with one rub per
//     revolution where bdf's two trajectories gave +0.038 against RK4's -0.079, and at the
//     chaotic 1.05: bdf's exponent has RK4 1600's sign and agrees with it within 3 combined
//     standard errors plus 0.01 per revolution.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/run/integrators/implicit.h"
#include "core/run/simulate.h"
#include "core/run/variational.h"
#include "core/study/sweep.h"
#include "rub_jeffcott_gravity.h"
#include "stiff/cvode_solver.h"
#include "test_scenes.h"

namespace rotordem::core {
namespace {

using testing::compile_or_throw;
using testing::rad_s_to_rpm;

// The estimator's closed form against the variational one: the tangent at 1e-8 and the
// state's error contribute ~1e-6 per revolution; 1e-3 relative is the brief's bound.
constexpr double kLinearRelative = 1e-3;
// bdf against RK4 1600 on the rub Jeffcott: 3 combined standard errors (both are means of
// correlated per-revolution growths) plus the two discretisations' own difference (RK4 at 1600
// steps per period and BDF at 1e-9 local error are not the same map: a few 1e-3 per
// revolution on the period-1 orbit).
constexpr double kStandardErrors = 3.0;
constexpr double kMapDifference = 0.01;

class Registered : public ::testing::Test {
 protected:
  void SetUp() override { stiff::register_cvode(); }
  void TearDown() override { set_stiff_solver_factory(nullptr, nullptr); }
};

// Phi(T) of x'' + 2 zeta w x' + w^2 x = 0 on (x, v).
Eigen::Matrix2d damped_map(double zeta, double w, double period) {
  const double a = zeta * w, wd = w * std::sqrt(1.0 - zeta * zeta);
  const double e = std::exp(-a * period), c = std::cos(wd * period), s = std::sin(wd * period);
  Eigen::Matrix2d phi;
  phi << e * (c + a / wd * s), e * s / wd, -e * w * w / wd * s, e * (c - a / wd * s);
  return phi;
}

TEST_F(Registered, LinearJeffcottMatchesTheClosedForm) {
  using namespace rub_jeffcott;
  const auto model = compile_or_throw(testing::jeffcott(kM, kK, 2.0 * kXi * kM * kOmegaN,
                                                        kRho * kDelta * kM));
  for (const double ratio : {0.6, 1.2}) {
    const double omega = ratio * kOmegaN;
    RunConfig cfg;
    cfg.speed_rpm = rad_s_to_rpm(omega);
    cfg.integrator = IntegratorKind::bdf;
    cfg.revolutions = 4;
    const RunResult run = simulate(*model, cfg);
    ASSERT_EQ(run.status, RunStatus::completed) << run.divergence.reason;
    const analysis::LyapunovResult lle = lyapunov_exponent(*model, run, omega, kDelta, 1e-6);
    ASSERT_EQ(lle.status, analysis::Status::ok) << lle.reason;
    // The same estimator in closed form: transient 50 (sweep.cc), then lle.num_intervals.
    const double period = 2.0 * std::numbers::pi / omega;
    const Eigen::Matrix2d phi = damped_map(kXi, kOmegaN, period);
    const Eigen::Matrix2d to_unit = Eigen::Vector2d(1.0 / kDelta, 1.0 / (kDelta * omega)).asDiagonal();
    Eigen::Vector2d w(kDelta, 0.0);  // x and y alike: the norm is sqrt(2) times this one
    for (int i = 0; i < 50; ++i) w = phi * w;
    const double start = (to_unit * w).norm();
    for (int i = 0; i < lle.num_intervals; ++i) w = phi * w;
    const double expected = std::log((to_unit * w).norm() / start) / lle.num_intervals;
    const double closed_form = -2.0 * std::numbers::pi * kXi * kOmegaN / omega;
    std::printf("linear Jeffcott Omega/omega_n %.2f: bdf variational %.7f +- %.2g per rev over %d "
                "intervals, its closed form %.7f, -2 pi zeta omega_n / Omega = %.7f\n",
                ratio, lle.exponent, lle.standard_error, lle.num_intervals, expected, closed_form);
    EXPECT_NEAR(lle.exponent, expected, kLinearRelative * std::fabs(expected));
    // The estimator tends to ln|mu| as 1/K (the norm's oscillation over the orbit of w).
    EXPECT_NEAR(expected, closed_form, 2.0 / lle.num_intervals);
  }
}

TEST_F(Registered, RubJeffcottSignAndValueOfRk4) {
  using namespace rub_jeffcott;
  const auto model = compile_or_throw(scene(false));
  const std::vector<double> ratios = {1.20, 1.05};
  std::vector<double> speeds;
  for (double r : ratios) speeds.push_back(rad_s_to_rpm(r * kOmegaN));
  const auto bdf = sweep_with(model, "rub_lyapunov", IntegratorKind::bdf, 0, speeds);
  const auto rk4 = sweep_with(model, "rub_lyapunov", IntegratorKind::rk4, 1600, speeds);
  for (std::size_t i = 0; i < ratios.size(); ++i) {
    const double omega = ratios[i] * kOmegaN;
    ASSERT_EQ(bdf[i].run.status, RunStatus::completed) << bdf[i].run.divergence.reason;
    ASSERT_EQ(rk4[i].run.status, RunStatus::completed) << rk4[i].run.divergence.reason;
    const analysis::LyapunovResult lb = lyapunov_exponent(*model, bdf[i].run, omega, kDelta, 1e-6);
    const analysis::LyapunovResult lr = lyapunov_exponent(*model, rk4[i].run, omega, kDelta, 1e-6);
    std::printf("rub Jeffcott Omega/omega_n %.2f: bdf (%s) %.5f +- %.4f (%d intervals), rk4 1600 "
                "(%s) %.5f +- %.4f (%d intervals) per revolution\n",
                ratios[i], bdf[i].classification.regime.c_str(), lb.exponent, lb.standard_error,
                lb.num_intervals, rk4[i].classification.regime.c_str(), lr.exponent,
                lr.standard_error, lr.num_intervals);
    ASSERT_EQ(lb.status, analysis::Status::ok) << lb.reason;
    ASSERT_EQ(lr.status, analysis::Status::ok) << lr.reason;
    EXPECT_EQ(lb.exponent > 0.0, lr.exponent > 0.0) << "at " << ratios[i];
    EXPECT_NEAR(lb.exponent, lr.exponent,
                kMapDifference + kStandardErrors * std::hypot(lb.standard_error, lr.standard_error))
        << "at " << ratios[i];
  }
  EXPECT_LT(rk4[0].classification.period, 2);  // the period-1 orbit (RK4's regime)
}

}  // namespace
}  // namespace rotordem::core
