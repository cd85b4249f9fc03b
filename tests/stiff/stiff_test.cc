// The implicit BDF integrator (stiff/, SUNDIALS CVODE) in the core's run loop: a closed form,
// agreement with dopri5 on the heavy-journal rotor, the tolerance it is asked for, and what
// `automatic` picks on the light-journal rotor with and without the solver registered.
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "api/scene_json.h"
#include "core/run/integrators/implicit.h"
#include "core/run/integrators/select.h"
#include "core/run/simulate.h"
#include "stiff/cvode_solver.h"
#include "test_scenes.h"

namespace rotordem {
namespace {

using core::IntegratorKind;
using core::RunConfig;
using core::RunResult;
using core::RunStatus;

std::shared_ptr<const core::Model> bench_scene(const std::string& name) {
  std::ifstream in(std::string(ROTORDEM_SOURCE_DIR) + "/tests/bench/scenes/" + name);
  std::stringstream text;
  text << in.rdbuf();
  auto r = api::load_scene_text(text.str());
  if (!r.ok()) throw std::runtime_error(name + ": " + r.errors.front().message);
  return r.model;
}

RunConfig poincare_run(IntegratorKind kind, double rpm, double tol, double discard, double keep,
                       const std::string& element) {
  RunConfig cfg;
  cfg.speed_rpm = rpm;
  cfg.integrator = kind;
  cfg.tolerance = tol;
  cfg.discard_revolutions = discard;
  cfg.revolutions = keep;
  cfg.outputs.poincare_elements = {element};
  return cfg;
}

// Max distance of two Poincare series in units of C (positions) and C omega (velocities).
double poincare_distance(const RunResult& a, const RunResult& b, double c, double omega) {
  const core::PoincareSeries& p = a.poincare.at(0);
  const core::PoincareSeries& q = b.poincare.at(0);
  EXPECT_EQ(p.x.size(), q.x.size());
  double d = 0.0;
  for (std::size_t i = 0; i < std::min(p.x.size(), q.x.size()); ++i) {
    d = std::max({d, std::fabs(p.x[i] - q.x[i]) / c, std::fabs(p.y[i] - q.y[i]) / c,
                  std::fabs(p.vx[i] - q.vx[i]) / (c * omega),
                  std::fabs(p.vy[i] - q.vy[i]) / (c * omega)});
  }
  return d;
}

class Stiff : public ::testing::Test {
 protected:
  void SetUp() override { stiff::register_cvode(); }
  void TearDown() override { core::set_stiff_solver_factory(nullptr, nullptr); }
};

// Jeffcott unbalance response, zeta = 0.05, r = 0.9: A/e = 1/sqrt((1-r^2)^2 + (2 zeta r)^2)
// r^2 = 3.8528 (physics.md §4.1). BDF at 1e-8 over 60 periods (the transient decays as
// exp(-zeta w_n t): 6e-9 after 60 periods at r = 0.9).
TEST_F(Stiff, JeffcottAmplitudeMatchesTheClosedForm) {
  constexpr double kM = 1.0, kK = 1e6, kZeta = 0.05, kMe = 1e-5, kR = 0.9;
  constexpr double kTolerance = 2e-4;  // relative: 60 periods of transient, BDF at 1e-8
  const double wn = std::sqrt(kK / kM);
  auto model = core::testing::compile_or_throw(
      core::testing::jeffcott(kM, kK, 2.0 * kZeta * std::sqrt(kK * kM), kMe));
  RunConfig cfg = poincare_run(IntegratorKind::bdf, kR * wn * 30.0 / std::numbers::pi, 1e-8,
                               60.0, 8.0, "rotor");
  const RunResult r = core::simulate(*model, cfg);
  ASSERT_EQ(r.status, RunStatus::completed) << r.divergence.reason;
  EXPECT_EQ(r.integrator, core::IntegratorKind::bdf);
  const double e = kMe / kM;
  const double expected =
      kR * kR / std::sqrt(std::pow(1.0 - kR * kR, 2) + std::pow(2.0 * kZeta * kR, 2));
  const core::PoincareSeries& p = r.poincare.at(0);
  const double amplitude = std::hypot(p.x.back(), p.y.back()) / e;
  std::printf("Jeffcott r = 0.9, BDF: A/e = %.6f (closed form %.6f), %d steps/rev\n", amplitude,
              expected, r.steps_per_revolution);
  EXPECT_NEAR(amplitude, expected, kTolerance * expected);
}

// The heavy-journal rotor at 12000 rpm: BDF and dopri5, both tight, give the same Poincare
// points; BDF at 1e-6 stays within what it is asked (run_implicit_steps gives the solver 1/1000
// of it as the local tolerance: the global error accumulates over the revolution).
TEST_F(Stiff, HeavyJournalRotorAgreesWithDopri5) {
  constexpr double kRpm = 12000.0, kDiscard = 30.0, kKeep = 4.0;
  constexpr double kAgreement = 1e-6;   // [C] BDF 1e-9 vs dopri5 1e-10
  constexpr double kAskedFactor = 1.0;  // BDF at 1e-6: the Poincare error within what is asked
  auto model = bench_scene("heavy_journal_rotor.json");
  const double c = model->bearings.at(0).clearance;
  const double omega = core::rpm_to_rad_s(kRpm);
  const RunResult ref = core::simulate(
      *model, poincare_run(IntegratorKind::dopri5, kRpm, 1e-10, kDiscard, kKeep, "journal_left"));
  const RunResult tight = core::simulate(
      *model, poincare_run(IntegratorKind::bdf, kRpm, 1e-9, kDiscard, kKeep, "journal_left"));
  const RunResult asked = core::simulate(
      *model, poincare_run(IntegratorKind::bdf, kRpm, 1e-6, kDiscard, kKeep, "journal_left"));
  ASSERT_EQ(ref.status, RunStatus::completed) << ref.divergence.reason;
  ASSERT_EQ(tight.status, RunStatus::completed) << tight.divergence.reason;
  ASSERT_EQ(asked.status, RunStatus::completed) << asked.divergence.reason;
  const double d_tight = poincare_distance(tight, ref, c, omega);
  const double d_asked = poincare_distance(asked, ref, c, omega);
  std::printf("heavy journal rotor 12000 rpm: bdf 1e-9 vs dopri5 1e-10 %.3g C (%lld vs %lld "
              "evaluations); bdf 1e-6 %.3g C (%d steps/rev, %lld evaluations)\n",
              d_tight, static_cast<long long>(tight.force_evaluations),
              static_cast<long long>(ref.force_evaluations), d_asked, asked.steps_per_revolution,
              static_cast<long long>(asked.force_evaluations));
  EXPECT_LT(d_tight, kAgreement);
  EXPECT_LT(d_asked, kAskedFactor * 1e-6);
  EXPECT_LT(asked.force_evaluations, ref.force_evaluations);
}

// automatic on the light-journal rotor: with the solver registered it picks bdf and names the
// film's eigenvalue; without it, an explicit method (the core alone has no implicit solver).
TEST_F(Stiff, AutomaticPicksBdfOnTheLightJournalRotor) {
  auto model = bench_scene("light_journal_rotor.json");
  RunConfig cfg = poincare_run(IntegratorKind::automatic, 12000.0, 1e-6, 5.0, 2.0, "disk");
  const RunResult r = core::simulate(*model, cfg);
  ASSERT_EQ(r.status, RunStatus::completed) << r.divergence.reason;
  EXPECT_EQ(r.integrator, core::IntegratorKind::bdf) << r.integrator_reason;
  EXPECT_NE(r.integrator_reason.find("fastest eigenvalue"), std::string::npos)
      << r.integrator_reason;
  core::set_stiff_solver_factory(nullptr, nullptr);
  EXPECT_NE(core::choose_integrator(*model, cfg, core::rpm_to_rad_s(12000.0)).kind,
            IntegratorKind::bdf);
}

// Without a solver, bdf is a clear error, not a crash.
TEST_F(Stiff, BdfWithoutASolverSaysWhy) {
  core::set_stiff_solver_factory(nullptr, nullptr);
  auto model = bench_scene("heavy_journal_rotor.json");
  const RunResult r =
      core::simulate(*model, poincare_run(IntegratorKind::bdf, 12000.0, 1e-6, 1.0, 1.0, "disk"));
  EXPECT_NE(r.status, RunStatus::completed);
  EXPECT_NE(r.divergence.reason.find("rotordem_stiff"), std::string::npos) << r.divergence.reason;
}

}  // namespace
}  // namespace rotordem

namespace rotordem {
namespace {

// The Jacobian blocks (constant linear part + differences of the nonlinear columns only) agree
// with plain forward differences of every column of the full force evaluation, on the
// turbine-generator train (shaft operator, torsion links, four films, a rubbing seal, free-spin
// unbalance) at its initial state and at a state pushed into the seal.
TEST(StiffJacobian, BlocksMatchFullDifferencesOnTheTurbineTrain) {
  std::ifstream in(std::string(ROTORDEM_SOURCE_DIR) + "/api/examples/turbine_generator.json");
  std::stringstream text;
  text << in.rdbuf();
  auto loaded = api::load_scene_text(text.str());
  ASSERT_TRUE(loaded.ok());
  const core::Model& m = *loaded.model;
  core::Workspace ws(m);
  ws.drive.omega_run = ws.drive.omega_start = core::rpm_to_rad_s(3000.0);
  core::FirstOrderSystem sys(m, ws);
  const int n = m.num_dof, size = sys.size();
  EXPECT_LT(sys.num_column_groups(), 8);  // 5 nonlinear elements x (x, y, spin): 3 colours
  std::vector<double> y(size), f0(size), f1(size);
  core::State s0;
  s0.q = m.q0;
  s0.v = m.v0;
  sys.pack(s0, y.data());
  for (int d = 0; d < n; ++d) y[n + d] += 1e-3 * std::sin(1.0 + d);  // a moving state
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {  // the HP disk 5 um into its seal
      const int e = m.element_index("hp_disk");
      ASSERT_GE(e, 0);
      y[m.dof[e]] += 3.5e-5;
    }
    ASSERT_TRUE(sys.rhs(0.001, y.data(), f0.data()));
    ASSERT_TRUE(sys.rhs(0.001, y.data(), f0.data()));  // spin_accel of y itself
    Eigen::MatrixXd a(n, n), b(n, n);
    ASSERT_TRUE(sys.jacobian_blocks(0.001, y.data(), f0.data(), a.data(), b.data()));
    double worst = 0.0;
    std::string where;
    for (int k = 0; k < 2; ++k) {
      const Eigen::MatrixXd& blk = k == 0 ? a : b;
      for (int c = 0; c < n; ++c) {
        std::vector<double> yp = y;
        const double h = 1e-5 * std::max(std::fabs(y[k * n + c]), k == 0 ? 1e-6 : 1e-3);
        yp[k * n + c] += h;
        // The spin acceleration a free-spin unbalance reads is the evaluation's before: the
        // same (that of y) for both.
        const std::vector<double> accel = ws.spin_accel;
        ASSERT_TRUE(sys.rhs(0.001, yp.data(), f1.data()));
        ws.spin_accel = accel;
        for (int r = 0; r < n; ++r) {
          const double fd = (f1[n + r] - f0[n + r]) / h;
          const double scale = std::max(1.0, blk.row(r).cwiseAbs().maxCoeff());
          const double e = std::fabs(fd - blk(r, c)) / scale;
          if (e > worst) {
            worst = e;
            where = "block " + std::to_string(k) + " row " + std::to_string(r) + " (" +
                    m.element_names[m.dof_element[r]] + ") col " + std::to_string(c) + " (" +
                    m.element_names[m.dof_element[c]] + "): differences " + std::to_string(fd) +
                    ", blocks " + std::to_string(blk(r, c));
          }
        }
      }
    }
    EXPECT_LT(worst, 1e-4) << "pass " << pass << ": " << where;
  }
}

}  // namespace
}  // namespace rotordem

#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>

#include "stiff/second_order_solver.h"

namespace rotordem {
namespace {

// The block matrix's operations and its Schur-complement solver give the dense solution of
// M x = b for M = c J + I, J = [[0, I], [A, B]], as CVODE forms it (zero, Jacobian, copy,
// scale-add-identity, setup, solve).
TEST(StiffJacobian, SecondOrderSolverMatchesADenseSolve) {
  const int n = 7;
  SUNContext ctx = nullptr;
  ASSERT_EQ(SUNContext_Create(nullptr, &ctx), 0);
  SUNMatrix j = stiff::make_second_order_matrix(n, ctx);
  SUNMatrix saved = SUNMatClone(j);
  SUNLinearSolver ls = stiff::make_second_order_linear_solver(n, ctx);
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n) * 1e3, b = Eigen::MatrixXd::Random(n, n);
  ASSERT_EQ(SUNMatZero(j), 0);
  stiff::second_order_set_upper(j, 0.0, 1.0);
  Eigen::Map<Eigen::MatrixXd>(stiff::second_order_block_a(j), n, n) = a;
  Eigen::Map<Eigen::MatrixXd>(stiff::second_order_block_b(j), n, n) = b;
  ASSERT_EQ(SUNMatCopy(j, saved), 0);
  ASSERT_EQ(SUNMatZero(j), 0);
  ASSERT_EQ(SUNMatCopy(saved, j), 0);
  const double gamma = 0.01;
  ASSERT_EQ(SUNMatScaleAddI(-gamma, j), 0);
  ASSERT_EQ(SUNLinSolSetup(ls, j), 0);
  N_Vector x = N_VNew_Serial(2 * n, ctx), rhs = N_VNew_Serial(2 * n, ctx);
  Eigen::VectorXd bv = Eigen::VectorXd::Random(2 * n);
  for (int i = 0; i < 2 * n; ++i) NV_Ith_S(rhs, i) = bv[i];
  ASSERT_EQ(SUNLinSolSolve(ls, j, x, rhs, 0.0), 0);
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(2 * n, 2 * n);
  m.topRightCorner(n, n) -= gamma * Eigen::MatrixXd::Identity(n, n);
  m.bottomLeftCorner(n, n) -= gamma * a;
  m.bottomRightCorner(n, n) -= gamma * b;
  const Eigen::VectorXd dense = m.partialPivLu().solve(bv);
  for (int i = 0; i < 2 * n; ++i) EXPECT_NEAR(NV_Ith_S(x, i), dense[i], 1e-12 * (1.0 + std::fabs(dense[i])));
  N_VDestroy(x);
  N_VDestroy(rhs);
  SUNLinSolFree(ls);
  SUNMatDestroy(saved);
  SUNMatDestroy(j);
  SUNContext_Free(&ctx);
}

}  // namespace
}  // namespace rotordem
