// Job JSON and RunConfig JSON: sweep expansion, run order, limits, pointers into the job.
#include "api/job_json.h"

#include <gtest/gtest.h>

#include <string>

#include "tests/api/test_util.h"

namespace rotordem::api {
namespace {

using nlohmann::json;
using testing::format_issues;
using testing::has_issue;
using testing::read_json;
using testing::source_path;

json sweep_job() { return read_json(source_path("api/examples/adiletta_sweep.json")); }

// The sweep job with its sweep replaced.
json with_sweep(const json& sweep) {
  json job = sweep_job();
  job["sweep"] = sweep;
  return job;
}

TEST(SpeedRange, IncludesToWithinHalfAStep) {
  EXPECT_EQ(expand_speed_range(100.0, 110.0, 5.0), (std::vector<double>{100.0, 105.0, 110.0}));
  // to just short of a grid point (floating-point noise or sloppy input): still included.
  EXPECT_EQ(expand_speed_range(100.0, 109.9, 5.0), (std::vector<double>{100.0, 105.0, 110.0}));
  // to between two grid points: the nearer one ends the range, ties towards `from`.
  EXPECT_EQ(expand_speed_range(100.0, 107.4, 5.0), (std::vector<double>{100.0, 105.0}));
  EXPECT_EQ(expand_speed_range(100.0, 107.5, 5.0), (std::vector<double>{100.0, 105.0}));
  EXPECT_EQ(expand_speed_range(100.0, 107.6, 5.0), (std::vector<double>{100.0, 105.0, 110.0}));
  EXPECT_EQ(expand_speed_range(100.0, 100.0, 5.0), (std::vector<double>{100.0}));
}

TEST(SpeedRange, LastSpeedIsToExactlyDespiteRounding) {
  const auto speeds = expand_speed_range(0.1, 0.3, 0.1);
  ASSERT_EQ(speeds.size(), 3u);
  EXPECT_EQ(speeds.back(), 0.3);  // 0.1 + 2 * 0.1 is 0.30000000000000004
}

TEST(JobJson, AdilettaSweepLoadsAsWritten) {
  const auto result = load_job(sweep_job());
  ASSERT_TRUE(result.ok()) << format_issues(result.errors);
  const core::JobDesc& job = *result.value;
  EXPECT_EQ(job.name, "adiletta_sweep");
  EXPECT_EQ(job.scene.name, "adiletta_rig");
  ASSERT_EQ(job.sweep.speeds_rpm.size(), 501u);
  EXPECT_EQ(job.sweep.speeds_rpm.front(), 3000.0);
  EXPECT_EQ(job.sweep.speeds_rpm[1], 3010.0);
  EXPECT_EQ(job.sweep.speeds_rpm.back(), 8000.0);
  EXPECT_EQ(job.sweep.start, core::SweepStart::cold);
  EXPECT_EQ(job.sweep.direction, core::SweepDirection::up);
  EXPECT_EQ(job.run.revolutions, 256.0);
  EXPECT_EQ(job.run.transient, core::TransientMode::converged);
  EXPECT_EQ(job.run.discard_revolutions, 100.0);
  EXPECT_EQ(job.run.max_transient_revolutions, 2000.0);
  EXPECT_EQ(job.run.convergence_tolerance, 1e-6);
  EXPECT_EQ(job.numerics.integrator, core::IntegratorKind::automatic);
  EXPECT_EQ(job.numerics.outputs.poincare_elements,
            (std::vector<std::string>{"journal_left", "rotor"}));
  const core::AnalysisDesc defaults;
  EXPECT_EQ(job.analysis.element, "journal_left");
  EXPECT_EQ(job.analysis.max_period, defaults.max_period);
  EXPECT_EQ(job.analysis.plane, defaults.plane);
  EXPECT_EQ(job.analysis.lyapunov, defaults.lyapunov);
}

TEST(JobJson, DirectionDownRunsDescending) {
  const auto result = load_job(with_sweep(
      {{"range_rpm", {{"from", 1000}, {"to", 1200}, {"step", 100}}}, {"direction", "down"}}));
  ASSERT_TRUE(result.ok()) << format_issues(result.errors);
  EXPECT_EQ(result.value->sweep.speeds_rpm, (std::vector<double>{1200.0, 1100.0, 1000.0}));
}

TEST(JobJson, ExplicitSpeedsAreSortedIntoRunOrder) {
  auto result = load_job(with_sweep({{"speeds_rpm", {5000, 3000, 4000}}}));
  ASSERT_TRUE(result.ok()) << format_issues(result.errors);
  EXPECT_EQ(result.value->sweep.speeds_rpm, (std::vector<double>{3000.0, 4000.0, 5000.0}));
  result = load_job(with_sweep({{"speeds_rpm", {5000, 3000, 4000}}, {"direction", "down"}}));
  ASSERT_TRUE(result.ok()) << format_issues(result.errors);
  EXPECT_EQ(result.value->sweep.speeds_rpm, (std::vector<double>{5000.0, 4000.0, 3000.0}));
}

TEST(JobJson, DuplicateAndNonPositiveSpeedsAreErrors) {
  const auto result = load_job(with_sweep({{"speeds_rpm", {3000, 4000, 3000}}}));
  EXPECT_TRUE(has_issue(result.errors, "/sweep/speeds_rpm/2",
                        "duplicate speed 3000 rpm (also at /sweep/speeds_rpm/0)"))
      << format_issues(result.errors);
  const auto zero = load_job(with_sweep({{"speeds_rpm", {0, 4000}}}));
  EXPECT_TRUE(has_issue(zero.errors, "/sweep/speeds_rpm/0", "must be > 0, got 0"));
  const auto empty = load_job(with_sweep({{"speeds_rpm", json::array()}}));
  EXPECT_TRUE(has_issue(empty.errors, "/sweep/speeds_rpm", "at least 1 item"));
}

TEST(JobJson, MaximumNumberOfSpeedsIsConfigurable) {
  const json job = with_sweep({{"range_rpm", {{"from", 1000}, {"to", 2000}, {"step", 100}}}});
  EXPECT_TRUE(load_job(job, {.max_speeds = 11}).ok());
  const auto over = load_job(job, {.max_speeds = 10});
  EXPECT_TRUE(has_issue(over.errors, "/sweep/range_rpm",
                        "expands to 11 speeds, more than the maximum of 10"))
      << format_issues(over.errors);
  const auto list = load_job(with_sweep({{"speeds_rpm", {1, 2, 3}}}), {.max_speeds = 2});
  EXPECT_TRUE(has_issue(list.errors, "/sweep/speeds_rpm", "has 3 speeds, more than the maximum"));
}

TEST(JobJson, NumericsTakeNoRunLengthFields) {
  json job = sweep_job();
  job["numerics"]["revolutions"] = 10;
  EXPECT_TRUE(has_issue(load_job(job).errors, "/numerics/revolutions", "unknown field"));
}

TEST(JobJson, SceneErrorsPointIntoTheJob) {
  json job = sweep_job();
  job["scene"]["bearings"][1]["clearance"] = -1;
  job["scene"]["elements"][0].erase("radius");
  const auto result = load_job(job);
  EXPECT_EQ(result.errors.size(), 2u) << format_issues(result.errors);
  EXPECT_TRUE(has_issue(result.errors, "/scene/bearings/1/clearance", "must be > 0, got -1"));
  EXPECT_TRUE(has_issue(result.errors, "/scene/elements/0/radius", "is required"));
}

TEST(JobJson, ReportsSceneAndSweepErrorsTogether) {
  json job = with_sweep({{"range_rpm", {{"from", 1000}, {"to", 500}, {"step", 100}}}});
  job["scene"]["elements"][0]["mass"] = -1;
  const auto result = load_job(job);
  EXPECT_EQ(result.errors.size(), 2u) << format_issues(result.errors);
  EXPECT_TRUE(has_issue(result.errors, "/scene/elements/0/mass", "must be >= 0"));
  EXPECT_TRUE(has_issue(result.errors, "/sweep/range_rpm/to", "must be >= from (1000), got 500"));
}

TEST(CompileLevelJobJson, CompileErrorsPointIntoTheJob) {
  json job = sweep_job();
  job["scene"]["contacts"][0]["outer"] = "casing";
  const auto result = load_job(job);
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(result.model, nullptr);
  EXPECT_TRUE(has_issue(result.errors, "/scene/contacts/0/outer", "unknown element \"casing\""))
      << format_issues(result.errors);
}

TEST(RunConfigJson, ParsesEveryField) {
  const auto result = parse_run_config(json::parse(R"({
      "speed_rpm": 4600, "revolutions": 50, "discard_revolutions": 20, "duration": 1.5,
      "integrator": "rk4", "dt": 1e-5, "steps_per_revolution": 400, "tolerance": 1e-7,
      "safety_factor": 0.8, "min_steps_per_revolution": 128, "section_phase": 0.5,
      "outputs": {"orbit_elements": ["rotor"], "orbit_decimation": 4,
                  "orbit_samples_per_revolution": 64,
                  "poincare_elements": ["rotor"], "contact_forces": true,
                  "bearing_forces": true}})"));
  ASSERT_TRUE(result.ok()) << format_issues(result.errors);
  const core::RunConfig& c = *result.value;
  EXPECT_EQ(c.speed_rpm, 4600.0);
  EXPECT_EQ(c.revolutions, 50.0);
  EXPECT_EQ(c.discard_revolutions, 20.0);
  EXPECT_EQ(c.duration, 1.5);
  EXPECT_EQ(c.integrator, core::IntegratorKind::rk4);
  EXPECT_EQ(c.dt, 1e-5);
  EXPECT_EQ(c.steps_per_revolution, 400);
  EXPECT_EQ(c.tolerance, 1e-7);
  EXPECT_EQ(c.safety_factor, 0.8);
  EXPECT_EQ(c.min_steps_per_revolution, 128);
  EXPECT_EQ(c.section_phase, 0.5);
  EXPECT_EQ(c.outputs.orbit_elements, std::vector<std::string>{"rotor"});
  EXPECT_EQ(c.outputs.orbit_decimation, 4);
  EXPECT_EQ(c.outputs.orbit_samples_per_revolution, 64);
  EXPECT_TRUE(c.outputs.contact_forces);
  EXPECT_TRUE(c.outputs.bearing_forces);
}

TEST(RunConfigJson, EmptyDocumentIsTheDefaults) {
  const auto result = parse_run_config(json::object());
  ASSERT_TRUE(result.ok());
  EXPECT_FALSE(result.value->speed_rpm.has_value());
  EXPECT_EQ(result.value->revolutions, core::RunConfig{}.revolutions);
  EXPECT_EQ(result.value->safety_factor, core::RunConfig{}.safety_factor);
}

TEST(RunConfigJson, OutputElementsMustExistInTheScene) {
  core::Scene scene;
  scene.elements.resize(1);
  scene.elements[0].name = "rotor";
  const json doc = {{"outputs", {{"orbit_elements", {"rotor", "rotr"}}}}};
  EXPECT_TRUE(parse_run_config(doc).ok());  // no scene: names not checked
  const auto result = parse_run_config(doc, &scene);
  EXPECT_EQ(result.errors.size(), 1u) << format_issues(result.errors);
  EXPECT_TRUE(has_issue(result.errors, "/outputs/orbit_elements/1", "unknown element \"rotr\""));
}

TEST(RunConfigJson, RangesAreChecked) {
  const auto result = parse_run_config(json::parse(
      R"({"safety_factor": 1.5, "orbit_decimation": 2, "integrator": "euler", "revolutions": 0})"));
  EXPECT_EQ(result.errors.size(), 4u) << format_issues(result.errors);
  EXPECT_TRUE(has_issue(result.errors, "/safety_factor", "must be in (0, 1], got 1.5"));
  EXPECT_TRUE(has_issue(result.errors, "/orbit_decimation", "unknown field"));
  EXPECT_TRUE(has_issue(result.errors, "/integrator", "\"automatic\", \"central_difference\""));
  EXPECT_TRUE(has_issue(result.errors, "/revolutions", "must be > 0, got 0"));
}


// numerics.shaft_reduction_hz: the job's model is the Craig-Bampton reduction of the compiled
// scene (every path that runs a job loads it through load_job); bad values and bdf are refused
// at the field's pointer.
json turbine_job(const json& numerics) {
  json job;
  job["name"] = "turbine_reduced";
  job["scene"] = read_json(source_path("api/examples/turbine_generator.json"));
  job["sweep"] = {{"speeds_rpm", {3000.0}}};
  job["run"] = {{"revolutions", 4}, {"discard_revolutions", 0}};
  job["numerics"] = numerics;
  return job;
}

TEST(JobJson, ShaftReductionReplacesTheModelByItsReduction) {
  const auto full = load_job(turbine_job(json::object()));
  ASSERT_TRUE(full.ok()) << format_issues(full.errors);
  EXPECT_FALSE(full.model->reduction.active);
  const auto reduced = load_job(turbine_job({{"shaft_reduction_hz", 2000.0}}));
  ASSERT_TRUE(reduced.ok()) << format_issues(reduced.errors);
  EXPECT_TRUE(reduced.model->reduction.active);
  EXPECT_LT(reduced.model->num_dof, full.model->num_dof);
  EXPECT_LT(reduced.model->num_elements, full.model->num_elements);
  EXPECT_GE(reduced.model->element_index("journal_1"), 0);
  EXPECT_LT(reduced.model->element_index("train/node5"), 0);  // interior nodes are modes now
}

TEST(JobJson, ShaftReductionRefusalsNameTheField) {
  const std::string pointer = "/numerics/shaft_reduction_hz";
  const auto negative = load_job(turbine_job({{"shaft_reduction_hz", -5.0}}));
  EXPECT_FALSE(negative.ok());
  EXPECT_TRUE(has_issue(negative.errors, pointer, "")) << format_issues(negative.errors);
  const auto bdf = load_job(turbine_job({{"shaft_reduction_hz", 2000.0}, {"integrator", "bdf"}}));
  EXPECT_FALSE(bdf.ok());
  EXPECT_TRUE(has_issue(bdf.errors, pointer, "bdf")) << format_issues(bdf.errors);
  json no_shaft = sweep_job();  // the Adiletta rig: rigid links, no continuous shaft
  no_shaft["numerics"]["shaft_reduction_hz"] = 2000.0;
  const auto rig = load_job(no_shaft);
  EXPECT_FALSE(rig.ok());
  EXPECT_TRUE(has_issue(rig.errors, pointer, "no continuous shaft")) << format_issues(rig.errors);
  EXPECT_FALSE(rig.model) << "a refused job carries no model";
}

}  // namespace
}  // namespace rotordem::api
