// A short regression sweep of the bundled Adiletta job with its own (default) numerics: the
// regimes at a handful of speeds must stay those of tests/validation/README.md, and a sweep
// must give the same result with 1 and with 2 threads (bit for bit).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "api/job_json.h"
#include "core/sweep.h"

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

}  // namespace
