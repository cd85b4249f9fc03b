// core::estimate_cost against what a run costs (issue 10: 1001 unbalances were estimated at
// 0.41 s and ran 194 s). The step budget and the cancel of a runaway run are tested against a
// real server (tests/server/test_faults.py, RunawayJobTest).
//
// Timing is compared as ratios measured side by side in this process: the Adiletta rig, and the
// same rig with its unbalance split into 1001 equal ones (the same physics, 1001 force terms).
// The estimate's ratio of the two must match the measured ratio within kCostRatioFactor, and
// the estimated steps must bound the steps taken.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/job_json.h"
#include "core/study/sweep.h"
#include "tests/api/test_util.h"

namespace rotordem::api {
namespace {

using nlohmann::json;
using testing::format_issues;
using testing::read_json;
using testing::source_path;

// The estimate follows the measured cost ratio within this factor (the per-term constant is
// one number for every kind of term; an unbalance is cheaper than a film).
constexpr double kCostRatioFactor = 3.0;
constexpr int kSplitUnbalances = 1001;
constexpr int kRepeats = 3;  // median of this many runs per scene

json small_rig_job() {
  json job = read_json(source_path("api/examples/adiletta_sweep.json"));
  job["sweep"] = {{"speeds_rpm", {3000.0}}, {"start", "cold"}, {"direction", "up"}};
  job["run"] = {{"revolutions", 100}, {"transient", "fixed"}, {"discard_revolutions", 5}};
  job["analysis"] = {{"element", "journal_left"}, {"lyapunov", false}};
  job["numerics"]["outputs"] = {{"poincare_elements", {"journal_left"}}};
  return job;
}

json split_unbalance(json job, int parts) {
  json& unbalances = job["scene"]["unbalances"];
  const json first = unbalances.at(0);
  json split = json::array();
  for (int i = 0; i < parts; ++i) {
    json u = first;
    u["mass"] = first["mass"].get<double>() / parts;
    split.push_back(u);
  }
  unbalances = split;
  return job;
}

struct Measured {
  core::JobCost cost;
  double seconds = 0.0;  // median wall time of the sweep
  double steps = 0.0;
  double force_evaluations = 0.0;
};

Measured measure(const json& doc) {
  const auto loaded = load_job(doc);
  EXPECT_TRUE(loaded.ok()) << format_issues(loaded.errors);
  Measured m;
  if (!loaded.ok()) return m;
  m.cost = core::estimate_cost(*loaded.value, *loaded.model);
  std::vector<double> times;
  for (int i = 0; i < kRepeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const core::SweepResult r = core::run_sweep(*loaded.value, loaded.model, 1);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    m.steps = static_cast<double>(r.speeds.at(0).run.steps);
    m.force_evaluations = static_cast<double>(r.speeds.at(0).run.force_evaluations);
    EXPECT_EQ(r.speeds.at(0).run.status, core::RunStatus::completed);
  }
  std::sort(times.begin(), times.end());
  m.seconds = times[times.size() / 2];
  return m;
}

TEST(CostEstimate, ScalesWithEveryTermOfTheEvaluation) {
  const Measured one = measure(small_rig_job());
  const Measured many = measure(split_unbalance(small_rig_job(), kSplitUnbalances));
  const double estimated = many.cost.estimated_seconds / one.cost.estimated_seconds;
  const double measured = many.seconds / one.seconds;
  std::printf("1 unbalance: estimated %.4f s, ran %.4f s; %d unbalances: estimated %.4f s, ran "
              "%.4f s; ratio estimated %.1f, measured %.1f\n",
              one.cost.estimated_seconds, one.seconds, kSplitUnbalances,
              many.cost.estimated_seconds, many.seconds, estimated, measured);
  EXPECT_LT(estimated, kCostRatioFactor * measured);
  EXPECT_GT(estimated, measured / kCostRatioFactor);
  // The same physics: the same steps, each bounded by the estimate.
  EXPECT_EQ(one.steps, many.steps);
  EXPECT_LE(one.steps, one.cost.steps);
}

}  // namespace
}  // namespace rotordem::api
