// RunResult -> JSON: the summary and the columnar series with units.
#include "api/result_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/api/synthetic_result.h"

namespace rotordem::api {
namespace {

using nlohmann::json;
using testing::kPoincareSamples;
using testing::kSeriesSamples;
using testing::synthetic_result;

TEST(ResultJson, SummaryOfACompletedRun) {
  const json s = run_summary_to_json(synthetic_result());
  EXPECT_EQ(s.at("status"), "completed");
  EXPECT_FALSE(s.contains("divergence"));
  EXPECT_EQ(s.at("integrator"), "leapfrog");
  EXPECT_EQ(s.at("speed_rpm"), testing::kSpeedRpm);
  EXPECT_EQ(s.at("dt"), testing::kDt);
  EXPECT_EQ(s.at("steps"), static_cast<std::int64_t>(kSeriesSamples));
  EXPECT_EQ(s.at("force_evaluations"), 2 * static_cast<std::int64_t>(kSeriesSamples));
  EXPECT_EQ(s.at("steps_per_revolution"), 1000);
  EXPECT_EQ(s.at("step_limited_by"), "contact rotor:case");
  EXPECT_EQ(s.at("wall_time_s"), 0.25);
  EXPECT_EQ(s.at("warnings").size(), 2u);
  ASSERT_EQ(s.at("extremes").size(), 2u);
  EXPECT_EQ(s["extremes"][0].at("element"), "rotor");
  EXPECT_EQ(s["extremes"][0].at("max_radius"), 1.0e-4);
  ASSERT_EQ(s.at("rub").size(), 2u);
  EXPECT_EQ(s["rub"][0].at("name"), "rotor:case");
  EXPECT_EQ(s["rub"][0].at("impacts"), 12);
  EXPECT_EQ(s["rub"][0].at("peak_normal_force"), 600.0);
  const json& units = s.at("units");
  EXPECT_EQ(units.at("dt"), "s");
  EXPECT_EQ(units.at("speed_rpm"), "rpm");
  EXPECT_EQ(units.at("rub").at("peak_normal_force"), "N");
  EXPECT_EQ(units.at("rub").at("mean_impulse_per_impact"), "N s");
  EXPECT_EQ(units.at("extremes").at("max_radius"), "m");
}

TEST(ResultJson, SummaryOfADivergedRunSaysWhereAndWhy) {
  const json s = run_summary_to_json(synthetic_result(core::RunStatus::diverged));
  EXPECT_EQ(s.at("status"), "diverged");
  const json& d = s.at("divergence");
  EXPECT_EQ(d.at("element"), "rotor");
  EXPECT_EQ(d.at("reason"), "penetration beyond bound");
  EXPECT_EQ(d.at("time"), 0.0999);
  EXPECT_EQ(d.at("suggested_dt"), 1.0e-6);
  EXPECT_EQ(s.at("units").at("divergence").at("time"), "s");
}

TEST(ResultJson, SeriesAreColumnsWithUnits) {
  const json s = run_series_to_json(synthetic_result());
  const json& orbit = s.at("orbits").at("rotor");
  for (const auto& [name, unit] : std::map<std::string, std::string>{
           {"t", "s"}, {"x", "m"}, {"y", "m"}, {"vx", "m/s"}, {"vy", "m/s"}}) {
    EXPECT_EQ(orbit.at(name).at("unit"), unit) << name;
    EXPECT_EQ(orbit.at(name).at("values").size(), kSeriesSamples) << name;
  }
  EXPECT_EQ(orbit["x"]["values"][0], testing::kOrbitAmplitude);
  EXPECT_EQ(s.at("poincare").at("rotor").at("t").at("values").size(), kPoincareSamples);
  const json& contact = s.at("contacts").at("rotor:case");
  EXPECT_EQ(contact.at("normal_force").at("unit"), "N");
  EXPECT_EQ(contact.at("penetration").at("unit"), "m");
  EXPECT_EQ(contact.at("phase").at("values")[2], 2);
  EXPECT_EQ(contact.at("phase").at("codes"), json::array({"separated", "stick", "slip"}));
  const json& bearing = s.at("bearings").at("journal_left:housing_left");
  EXPECT_EQ(bearing.at("force_y").at("unit"), "N");
  EXPECT_EQ(bearing.at("eccentricity").at("unit"), "-");
}

TEST(ResultJson, NonFiniteValuesBecomeNull) {
  core::RunResult r = synthetic_result(core::RunStatus::diverged);
  r.orbits[0].x.back() = std::numeric_limits<double>::quiet_NaN();
  r.orbits[0].y.back() = std::numeric_limits<double>::infinity();
  const json reparsed = json::parse(run_series_to_json(r).dump());
  EXPECT_TRUE(reparsed["orbits"]["rotor"]["x"]["values"].back().is_null());
  EXPECT_TRUE(reparsed["orbits"]["rotor"]["y"]["values"].back().is_null());
  EXPECT_TRUE(reparsed["orbits"]["rotor"]["x"]["values"][0].is_number());
}

}  // namespace
}  // namespace rotordem::api
