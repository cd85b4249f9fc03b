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
//     standard errors plus 0.01 per revolution;
//   - the same rotor with contact damping (restitution 0.8: the linear dashpot's C dS/dt jumps
//     at every onset and separation), period-1 at 1.20: the exponent with the saltation jump
//     at the roots equals ln max|mu| of the one-revolution map's Jacobian by central differences
//     of bdf at 1e-12 (each trajectory locating its own roots: the flow's true derivative),
//     and without the saltation it does not (measured: -0.4705 with, -0.4036 without, the map
//     -0.4708; RK4 1600's two trajectories, which do not locate onsets, -0.397).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "api/scene_json.h"
#include "core/run/integrators/dopri5.h"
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

// The saltation case: the variational exponent against the map's Jacobian (both converge on a
// period-1 orbit whose leading multiplier is real: block spread ~1e-6), and the shift that
// omitting the saltation causes (measured 0.067 per revolution) against the agreement bound.
constexpr double kFloquetAgreement = 2e-3;
constexpr double kSaltationShift = 0.03;

class VariationalLyapunov : public ::testing::Test {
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

TEST_F(VariationalLyapunov, LinearJeffcottMatchesTheClosedForm) {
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
    const Eigen::Matrix2d to_unit =
        Eigen::Vector2d(1.0 / kDelta, 1.0 / (kDelta * omega)).asDiagonal();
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

TEST_F(VariationalLyapunov, RubJeffcottSignAndValueOfRk4) {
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

// ln max|mu| of the one-revolution map at `s` (a state on a period-1 orbit): central
// differences of bdf at 1e-12 along each coordinate, 1e-5 of the norm's scales (kDelta for
// positions, kDelta omega for velocities).
double log_max_multiplier(const Model& m, const State& s, double omega,
                          double kDelta = rub_jeffcott::kDelta) {
  RevolutionAdvancer map(m, IntegratorKind::bdf, 0, omega, 1e-12);
  const int n = m.num_dof;
  constexpr double kStep = 1e-5;
  Eigen::MatrixXd jac(2 * n, 2 * n);
  for (int c = 0; c < 2 * n; ++c) {
    const double scale = c < n ? kDelta : kDelta * omega;
    State plus = s, minus = s;
    (c < n ? plus.q[c] : plus.v[c - n]) += kStep * scale;
    (c < n ? minus.q[c] : minus.v[c - n]) -= kStep * scale;
    EXPECT_TRUE(map.advance(plus) && map.advance(minus));
    for (int r = 0; r < 2 * n; ++r) {
      const double dr = r < n ? plus.q[r] - minus.q[r] : plus.v[r - n] - minus.v[r - n];
      jac(r, c) = dr / (2.0 * kStep * (r < n ? kDelta : kDelta * omega));
    }
  }
  return std::log(jac.eigenvalues().cwiseAbs().maxCoeff());
}

TEST_F(VariationalLyapunov, ContactDampingNeedsTheSaltation) {
  using namespace rub_jeffcott;
  Scene sc = scene(false);
  sc.contacts[0].law.restitution = 0.8;
  const auto model = compile_or_throw(sc);
  const double omega = 1.20 * kOmegaN;
  const auto bdf = sweep_with(model, "rub_damped", IntegratorKind::bdf, 0, {rad_s_to_rpm(omega)});
  ASSERT_EQ(bdf[0].run.status, RunStatus::completed) << bdf[0].run.divergence.reason;
  ASSERT_EQ(bdf[0].classification.regime, "period-1") << bdf[0].classification.reason;
  const analysis::LyapunovResult with = lyapunov_exponent(*model, bdf[0].run, omega, kDelta, 1e-6);
  ASSERT_EQ(with.status, analysis::Status::ok) << with.reason;
  // The same exponent without the jump (the advancer sweep.cc uses, saltation off).
  VariationalAdvancer tangent(*model, omega, kDelta, 1e-9, 1e-8);
  ASSERT_TRUE(tangent.available()) << tangent.error();
  tangent.set_saltation(false);
  State s = bdf[0].run.final_state;
  Eigen::VectorXd w = tangent.initial_tangent();
  analysis::LyapunovOptions opt;
  opt.num_transient = 50;
  opt.num_intervals = with.num_intervals;
  const analysis::LyapunovResult without =
      analysis::largest_lyapunov_tangent([&] { return tangent.advance(s, w); }, opt);
  ASSERT_EQ(without.status, analysis::Status::ok) << without.reason;
  const double floquet = log_max_multiplier(*model, bdf[0].run.final_state, omega);
  std::printf("damped rub Jeffcott (restitution 0.8) Omega/omega_n 1.20: variational %.5f +- %.2g "
              "with the saltation, %.5f without (%ld roots); the map's ln max|mu| %.5f per rev\n",
              with.exponent, with.standard_error, without.exponent,
              static_cast<long>(tangent.roots()), floquet);
  EXPECT_NEAR(with.exponent, floquet, kFloquetAgreement);
  EXPECT_GT(std::fabs(without.exponent - floquet), kSaltationShift);
}

TEST_F(VariationalLyapunov, Dopri5OnAStiffRotorGetsTheFlowsExponent) {
  // The heavy-journal rotor of tests/bench (film eigenvalue ~ -1.2e6 1/s) at 100 Hz, period-1:
  // dopri5's replayed steps gave +0.037 per revolution (its discrete map's multiplier along the
  // stability-limited film modes is ~1); the exponent of a dopri5 run is now the variational
  // one, which must match ln max|mu| of bdf's map.
  const std::string path =
      std::string(ROTORDEM_SOURCE_DIR) + "/tests/bench/scenes/heavy_journal_rotor.json";
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const auto loaded = api::load_scene_text(text.str());
  ASSERT_TRUE(loaded.ok()) << path;
  const Model& m = *loaded.model;
  const double hz = 100.0, omega = 2.0 * std::numbers::pi * hz;
  JobDesc job;
  job.sweep.speeds_rpm = {60.0 * hz};
  job.run.revolutions = 128;
  job.run.discard_revolutions = 300;
  job.numerics.integrator = IntegratorKind::dopri5;
  job.analysis.element = "disk";
  const auto dopri = run_sweep(job, loaded.model, 1).speeds;
  ASSERT_EQ(dopri[0].run.status, RunStatus::completed) << dopri[0].run.divergence.reason;
  ASSERT_EQ(dopri[0].classification.regime, "period-1") << dopri[0].classification.reason;
  const double length = error_length_scale(m);
  const analysis::LyapunovResult lle = lyapunov_exponent(m, dopri[0].run, omega, length, 1e-6);
  ASSERT_EQ(lle.status, analysis::Status::ok) << lle.reason;
  const double floquet = log_max_multiplier(m, dopri[0].run.final_state, omega, length);
  std::printf("heavy-journal rotor 100 Hz (dopri5 run, %d steps/rev): exponent %.5f +- %.2g, "
              "the map's ln max|mu| %.5f per rev\n",
              dopri[0].run.steps_per_revolution, lle.exponent, lle.standard_error, floquet);
  EXPECT_LT(lle.exponent, 0.0);
  EXPECT_NEAR(lle.exponent, floquet, kStandardErrors * lle.standard_error + kFloquetAgreement);
}

TEST_F(VariationalLyapunov, ContinuousContactAgreesWithTheMap) {
  // No contact damping: the field is continuous at the onsets, the saltation vanishes.
  using namespace rub_jeffcott;
  const auto model = compile_or_throw(scene(false));
  const double omega = 1.20 * kOmegaN;
  const auto bdf = sweep_with(model, "rub_map", IntegratorKind::bdf, 0, {rad_s_to_rpm(omega)});
  ASSERT_EQ(bdf[0].run.status, RunStatus::completed) << bdf[0].run.divergence.reason;
  VariationalAdvancer tangent(*model, omega, kDelta, 1e-9, 1e-8);
  State s = bdf[0].run.final_state;
  Eigen::VectorXd w = tangent.initial_tangent();
  analysis::LyapunovOptions opt;
  opt.num_transient = 50;
  opt.num_intervals = 300;
  const analysis::LyapunovResult lle =
      analysis::largest_lyapunov_tangent([&] { return tangent.advance(s, w); }, opt);
  ASSERT_EQ(lle.status, analysis::Status::ok) << lle.reason;
  const double floquet = log_max_multiplier(*model, bdf[0].run.final_state, omega);
  std::printf("rub Jeffcott Omega/omega_n 1.20: variational %.5f +- %.2g (largest saltation "
              "%.2g of |w| over %ld roots), the map's ln max|mu| %.5f per rev\n",
              lle.exponent, lle.standard_error, tangent.max_saltation(),
              static_cast<long>(tangent.roots()), floquet);
  EXPECT_LT(tangent.max_saltation(), 1e-6);
  // A complex leading pair: the per-revolution growth oscillates; 3 standard errors.
  EXPECT_NEAR(lle.exponent, floquet, kStandardErrors * lle.standard_error + kFloquetAgreement);
}

}  // namespace
}  // namespace rotordem::core
