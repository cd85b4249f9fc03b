// A short regression sweep of the bundled Adiletta job with its own (default) numerics: the
// regimes at a handful of speeds must stay those of tests/validation/README.md, and a sweep
// must give the same result with 1 and with 2 threads (bit for bit).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "api/job_json.h"
#include "core/study/floquet.h"
#include "core/run/simulate.h"
#include "core/study/sweep.h"

namespace {

namespace core = rotordem::core;
namespace api = rotordem::api;

std::string read(const std::string& path) {
  std::ifstream in(std::string(ROTORDEM_SOURCE_DIR) + "/" + path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

api::LoadResult<core::JobDesc> bundled_job(const std::vector<double>& speeds) {
  nlohmann::json job = nlohmann::json::parse(read("api/examples/adiletta_sweep.json"));
  job["sweep"]["speeds_rpm"] = speeds;
  job["sweep"].erase("range_rpm");
  return api::load_job(job);
}

struct Expected {
  double rpm;
  const char* regime;
};

// tests/validation/README.md, "Regimes of the bundled sweep".
TEST(AdilettaRegression, RegimesOfTheBundledSweep) {
  const std::vector<Expected> expected = {{3000, "period-1"}, {3800, "period-1"},
                                          {3850, "period-2"}, {4600, "period-2"},
                                          {5000, "period-2"}, {5400, "quasi-periodic"},
                                          {6100, "period-7"}, {6700, "period-4"},
                                          {8000, "period-2"}};
  std::vector<double> speeds;
  for (const Expected& e : expected) speeds.push_back(e.rpm);
  const auto job = bundled_job(speeds);
  ASSERT_TRUE(job.ok());
  const core::SweepResult r = core::run_sweep(*job.value, job.model, 0);
  ASSERT_EQ(r.speeds.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(r.speeds[k].classification.regime, expected[k].regime) << expected[k].rpm << " rpm";
  }
}

TEST(AdilettaRegression, SameResultWithOneAndTwoThreads) {
  const auto job = bundled_job({3000, 4600, 5400, 6100});
  ASSERT_TRUE(job.ok());
  const core::SweepResult one = core::run_sweep(*job.value, job.model, 1);
  const core::SweepResult two = core::run_sweep(*job.value, job.model, 2);
  ASSERT_EQ(one.speeds.size(), two.speeds.size());
  EXPECT_EQ(two.threads, 2);
  for (std::size_t k = 0; k < one.speeds.size(); ++k) {
    const core::RunResult& a = one.speeds[k].run;
    const core::RunResult& b = two.speeds[k].run;
    EXPECT_EQ(a.steps, b.steps);
    ASSERT_EQ(a.poincare.size(), b.poincare.size());
    for (std::size_t e = 0; e < a.poincare.size(); ++e) {
      EXPECT_EQ(a.poincare[e].x, b.poincare[e].x) << "bitwise identical Poincare points";
      EXPECT_EQ(a.poincare[e].vy, b.poincare[e].vy);
    }
    EXPECT_EQ(one.speeds[k].classification.regime, two.speeds[k].classification.regime);
  }
}

// The sweep's Lyapunov exponent takes the recorded window as its reference trajectory: the
// window's section states must be states of the run's own one-revolution map (advancing one by
// a revolution gives the next, to round-off), and the exponent from them must agree with the
// one from two integrated trajectories and with ln max|mu| of the Floquet multipliers of the
// Period-1 orbit (3000 rpm: a stable fixed point of the map).
TEST(AdilettaLyapunov, WindowReferenceIsTheRunsOneRevolutionMap) {
  constexpr double kRpm = 3000.0;
  constexpr int kWindow = 256;
  // Round-off over one revolution of ~90 RK4 steps, in units of the clearance.
  constexpr double kMapTolerance = 1e-11;
  // Benettin over 80-120 intervals of the contraction (measured 0.1 % apart): 1 per cent.
  constexpr double kExponentTolerance = 0.01;
  const auto job = bundled_job({kRpm});
  ASSERT_TRUE(job.ok());
  const core::Model& m = *job.model;
  core::RunConfig cfg = core::speed_run_config(*job.value, kRpm);
  cfg.revolutions = kWindow;
  cfg.discard_revolutions = 300;
  cfg.outputs.poincare_elements = {"journal_left"};
  cfg.outputs.section_states = true;
  const core::RunResult run = core::simulate(m, cfg);
  ASSERT_EQ(run.status, core::RunStatus::completed);
  ASSERT_EQ(run.integrator, core::IntegratorKind::rk4);
  ASSERT_EQ(run.section_states.size(), static_cast<std::size_t>(kWindow));
  const double omega = core::rpm_to_rad_s(kRpm);
  const double c = m.bearings.front().clearance;  // the length scale of the sweep [m]
  const int d = m.dof[m.element_index("journal_left")];
  ASSERT_EQ(run.poincare.front().x.size(), run.section_states.size());
  core::RevolutionAdvancer advancer(m, core::IntegratorKind::rk4, run.steps_per_revolution, omega,
                                    cfg.tolerance);
  for (std::size_t k : {std::size_t{0}, std::size_t{1}, std::size_t{kWindow / 2},
                        std::size_t{kWindow - 2}}) {
    const core::State& here = run.section_states[k];
    EXPECT_EQ(here.q[d], run.poincare.front().x[k]) << "section " << k;
    core::State s = here;
    advancer.prepare(s);
    ASSERT_TRUE(advancer.advance(s));
    const core::State& next = run.section_states[k + 1];
    EXPECT_NEAR(s.t, next.t, 1e-12 * next.t);
    EXPECT_LT((s.q - next.q).cwiseAbs().maxCoeff() / c, kMapTolerance) << "section " << k;
    EXPECT_LT((s.v - next.v).cwiseAbs().maxCoeff() / (c * omega), kMapTolerance) << "section " << k;
  }

  const auto window = core::lyapunov_exponent(m, run, omega, c, cfg.tolerance);
  core::RunResult without = run;
  without.section_states.clear();
  const auto two = core::lyapunov_exponent(m, without, omega, c, cfg.tolerance);
  core::FloquetOptions fo;
  fo.steps_per_revolution = run.steps_per_revolution;
  const core::FloquetResult floquet = core::period_one_orbit(m, kRpm, fo);
  ASSERT_TRUE(floquet.converged) << floquet.reason;
  const double expected = std::log(floquet.max_modulus);
  ASSERT_EQ(window.status, rotordem::core::analysis::Status::ok) << window.reason;
  ASSERT_EQ(two.status, rotordem::core::analysis::Status::ok) << two.reason;
  std::cout << "LLE at " << kRpm << " rpm: window " << window.exponent << " /rev ("
            << window.num_intervals << " intervals), two trajectories " << two.exponent << " ("
            << two.num_intervals << "), Floquet ln max|mu| " << expected << "\n";
  ASSERT_LT(expected, 0.0);
  EXPECT_NEAR(window.exponent / expected, 1.0, kExponentTolerance);
  EXPECT_NEAR(two.exponent / expected, 1.0, kExponentTolerance);
}

}  // namespace
