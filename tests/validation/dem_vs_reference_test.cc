// The DEM scene of the Adiletta rig (api/examples/adiletta_rig.json, no rub) against the
// independent reference model of tests/validation/reference (a rigid rotor as one journal per
// bearing with half the mass, Capone forces, RK4, shooting), which shares no code with core/.
//
// Issue requirement: the same period-doubling speed within 0.5 % and the same regime at each
// test speed (tests/validation/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "api/job_json.h"
#include "api/scene_json.h"
#include "core/study/floquet.h"
#include "core/study/sweep.h"
#include "reference/floquet.h"
#include "reference/regime.h"
#include "reference/rigid_rotor.h"

namespace {

namespace core = rotordem::core;
namespace api = rotordem::api;
namespace ref = rotordem::reference;

// The requirement for the period-doubling speed.
constexpr double kFlipTolerance = 0.005;
// Both models at 400 RK4 steps per revolution (the reference's converged setting).
constexpr int kStepsPerRevolution = 400;

std::string read(const std::string& path) {
  std::ifstream in(std::string(ROTORDEM_SOURCE_DIR) + "/" + path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

TEST(DemVsReference, PeriodDoublingSpeedAgreesWithinHalfAPercent) {
  const auto scene = api::load_scene_text(read("api/examples/adiletta_rig.json"));
  ASSERT_TRUE(scene.ok());
  core::FloquetOptions opt;
  opt.integrator = core::IntegratorKind::rk4;
  opt.steps_per_revolution = kStepsPerRevolution;
  const auto dem = core::period_doubling_speed(*scene.model, 3600.0, 4200.0, 50.0, 0.05, opt);
  ASSERT_TRUE(dem.has_value()) << "the DEM Period-1 orbit must flip between 3600 and 4200 rpm";

  ref::SweepOptions so;
  so.from_rpm = 3600.0;
  so.to_rpm = 4200.0;
  so.step_rpm = 50.0;
  so.shooting.steps_per_rev = kStepsPerRevolution;
  const ref::SweepResult sweep = ref::sweep_period1(ref::adiletta_reading_a(), so);
  const ref::StabilityChange* pd = ref::first_period_doubling(sweep);
  ASSERT_NE(pd, nullptr);
  std::cout << "period doubling: DEM " << dem->speed_rpm << " rpm, reference " << pd->speed_rpm
            << " rpm, relative difference " << dem->speed_rpm / pd->speed_rpm - 1 << "\n";
  EXPECT_NEAR(dem->speed_rpm / pd->speed_rpm, 1.0, kFlipTolerance);
  // Below the flip the DEM orbit is stable; above it one multiplier is beyond -1.
  EXPECT_LT(dem->below.max_modulus, 1.0);
  EXPECT_LT(dem->above.most_negative_real, -1.0);
}

std::string reference_regime(const ref::RegimeResult& r) {
  switch (r.regime) {
    case ref::Regime::periodic:
      return "period-" + std::to_string(r.period);
    case ref::Regime::quasi_periodic:
      return "quasi-periodic";
    case ref::Regime::chaotic:
      return "chaotic";
    default:
      return "undecided";
  }
}

TEST(DemVsReference, SameRegimeAtTheTestSpeeds) {
  nlohmann::json job = nlohmann::json::parse(read("api/examples/adiletta_sweep.json"));
  const std::vector<double> speeds = {3000, 4600, 5000, 5400, 6000, 6083, 8000};
  job["sweep"] = {{"speeds_rpm", speeds}, {"start", "cold"}, {"direction", "up"}};
  job["numerics"]["integrator"] = "rk4";
  job["numerics"]["steps_per_revolution"] = kStepsPerRevolution;
  job["run"]["transient"] = "fixed";
  job["run"]["discard_revolutions"] = 1500;  // as the reference
  const auto loaded = api::load_job(job);
  ASSERT_TRUE(loaded.ok());
  const core::SweepResult dem = core::run_sweep(*loaded.value, loaded.model, 0);
  ASSERT_EQ(dem.speeds.size(), speeds.size());
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    ref::RegimeOptions ro;
    ro.steps_per_rev = kStepsPerRevolution;
    const ref::RegimeResult r = ref::classify_regime(ref::adiletta_reading_a(), speeds[k], ro);
    const std::string expected = reference_regime(r);
    const std::string& got = dem.speeds[k].classification.regime;
    std::cout << speeds[k] << " rpm: DEM " << got << " (confidence "
              << dem.speeds[k].classification.confidence << "), reference " << expected << "\n";
    if (expected.rfind("period-", 0) == 0) {
      EXPECT_EQ(got, expected) << speeds[k] << " rpm";
    } else {
      // Reference quasi-periodic / chaotic / undecided (6000 rpm sits on the chaos threshold,
      // see REFERENCE.md): the DEM must not find a period.
      EXPECT_TRUE(got == "quasi-periodic" || got == "chaotic") << speeds[k] << " rpm: " << got;
      if (expected == "quasi-periodic") {
        EXPECT_EQ(got, expected) << speeds[k] << " rpm";
      }
    }
  }
}

}  // namespace
