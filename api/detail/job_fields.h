// Field tables of the job document (core/study/job.h) and of a single run's configuration
// (core/run/run.h). The job's JSON form differs from core::JobDesc in two places, so it is read
// into the input structs below first: the sweep (a list or a from/to/step range, expanded by
// job_json.cc) and `numerics` (the RunConfig fields that a job does not take from `sweep`/`run`).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "api/detail/json_fields.h"
#include "api/detail/scene_fields.h"
#include "core/study/job.h"
#include "core/run/run.h"

namespace rotordem::api::detail {

struct SpeedRangeInput {
  double from = 0.0;  // [rpm]
  double to = 0.0;    // [rpm]
  double step = 0.0;  // [rpm]
};

struct SweepInput {
  std::optional<std::vector<double>> speeds_rpm;
  std::optional<SpeedRangeInput> range_rpm;
  core::SweepStart start = core::SweepStart::cold;
  core::SweepDirection direction = core::SweepDirection::up;
};

// The numerical settings of a job: a RunConfig without speed_rpm, revolutions,
// discard_revolutions and duration (the sweep and `run` set those).
struct JobNumericsInput {
  core::RunConfig config;
  // > 0: load_job replaces the compiled model by its Craig-Bampton reduction at this cutoff
  // (core/model/shaft_modal_reduction.h), as `rotordem simulate --shaft-reduction` does.
  double shaft_reduction_hz = 0.0;
};

struct JobInput {
  std::string name;
  core::Scene scene;
  SweepInput sweep;
  core::RunLengthDesc run;
  JobNumericsInput numerics;
  core::AnalysisDesc analysis;
};

template <>
struct FieldsOf<core::OutputRequest> {
  static constexpr std::string_view kName = "Outputs";
  static constexpr std::string_view kDescription =
      "Which series a run stores (nothing is stored that was not asked for)";
  template <class V, class O>
  static void visit(V& v, O& o) {
    v.field("orbit_elements", o.orbit_elements,
            {.description = "Elements whose orbit time series (t, x, y, vx, vy) is stored",
             .name = true,
             .unique_items = true});
    v.field("orbit_decimation", o.orbit_decimation,
            {.description = "Keep every n-th step of the orbit and force series",
             .unit = "-",
             .min = 1.0});
    v.field("orbit_samples_per_revolution", o.orbit_samples_per_revolution,
            {.description = "> 0: keep about this many orbit samples per revolution "
                            "(overrides orbit_decimation); 0: use orbit_decimation",
             .unit = "-",
             .min = 0.0});
    v.field(
        "poincare_elements", o.poincare_elements,
        {.description = "Elements sampled once per revolution (Poincare section)",
         .name = true,
         .unique_items = true});
    v.field("contact_forces", o.contact_forces,
            {.description = "Store the force series of every contact"});
    v.field("bearing_forces", o.bearing_forces,
            {.description = "Store the oil-film force series of every bearing"});
  }
};

// The numerics shared by a job's `numerics` and a single run's configuration.
template <class V, class C>
void visit_numerics(V& v, C& c) {
  v.field("integrator", c.integrator,
          {.description = "automatic: the cheapest method for the scene; central_difference: "
                          "the paper's scheme (eq. 33-36); leapfrog: central differences with "
                          "predicted velocities; rk4: fixed-step Runge-Kutta; dopri5: adaptive "
                          "Dormand-Prince 5(4); bdf: implicit variable-order BDF (SUNDIALS "
                          "CVODE) for stiff scenes"});
  v.field("dt", c.dt,
          {.description = "Fixed time step; 0: from the stability limit", .unit = "s", .min = 0.0});
  v.field("steps_per_revolution", c.steps_per_revolution,
          {.description = "Fixed steps per drive revolution; 0: from dt or the stability limit",
           .unit = "-",
           .min = 0.0});
  v.field("tolerance", c.tolerance,
          {.description = "Accuracy asked of automatic, dopri5 and bdf, in units of the "
                          "clearance: dopri5's local error tolerance; bdf and automatic's fixed "
                          "step hold their estimate of the Poincare (attractor) error to it",
           .unit = "-",
           .min = 0.0,
           .exclusive_min = true});
  v.field("safety_factor", c.safety_factor,
          {.description = "Fraction of the estimated stability limit used as the step",
           .unit = "-",
           .min = 0.0,
           .exclusive_min = true,
           .max = 1.0});
  v.field("min_steps_per_revolution", c.min_steps_per_revolution,
          {.description = "Accuracy floor of fixed-step methods", .unit = "-", .min = 1.0});
  v.field(
      "section_phase", c.section_phase,
      {.description = "Drive phase of the once-per-revolution (Poincare) samples", .unit = "rad"});
  v.field("outputs", c.outputs,
          {.description = "Stored series; absent fields take their defaults"});
}

template <>
struct FieldsOf<JobNumericsInput> {
  static constexpr std::string_view kName = "Numerics";
  static constexpr std::string_view kDescription =
      "Integrator, step and outputs of every run of a job";
  template <class V, class N>
  static void visit(V& v, N& n) {
    visit_numerics(v, n.config);
    v.field("shaft_reduction_hz", n.shaft_reduction_hz,
            {.description = "0: the full model. > 0: every continuous shaft is reduced "
                            "(Craig-Bampton): stations and every node a force acts on stay "
                            "physical, the meshed interior nodes become fixed-interface modes "
                            "up to this cutoff (results carry SHAFT/modeK instead of them). "
                            "Faster on stiff shafts at a model error against the full model "
                            "that the job does not measure (tests/bench/README.md); not with "
                            "integrator bdf",
             .unit = "Hz",
             .min = 0.0});
  }
};

template <>
struct FieldsOf<core::RunConfig> {
  static constexpr std::string_view kName = "RunConfig";
  static constexpr std::string_view kDescription =
      "Configuration of a single-speed run (rotordem simulate)";
  template <class V, class C>
  static void visit(V& v, C& c) {
    v.field(
        "speed_rpm", c.speed_rpm,
        {.description = "Drive speed; absent: the scene's drive speed", .unit = "rpm", .min = 0.0});
    v.field("revolutions", c.revolutions,
            {.description = "Recorded revolutions (after the discarded ones)",
             .unit = "-",
             .min = 0.0,
             .exclusive_min = true});
    v.field("discard_revolutions", c.discard_revolutions,
            {.description = "Transient revolutions not recorded", .unit = "-", .min = 0.0});
    v.field("duration", c.duration,
            {.description = "Run length when the drive speed is zero", .unit = "s", .min = 0.0});
    visit_numerics(v, c);
  }
};

template <>
struct FieldsOf<SpeedRangeInput> {
  static constexpr std::string_view kName = "SpeedRange";
  static constexpr std::string_view kDescription =
      "Speeds from, from + step, ... up to the grid point nearest to `to` (so `to` is included "
      "when a grid point lies within half a step of it)";
  template <class V, class R>
  static void visit(V& v, R& r) {
    v.field("from", r.from,
            {.description = "First speed",
             .unit = "rpm",
             .required = true,
             .min = 0.0,
             .exclusive_min = true});
    v.field("to", r.to,
            {.description = "Last speed (>= from)",
             .unit = "rpm",
             .required = true,
             .min = 0.0,
             .exclusive_min = true});
    v.field("step", r.step,
            {.description = "Speed increment",
             .unit = "rpm",
             .required = true,
             .min = 0.0,
             .exclusive_min = true});
  }
};

template <>
struct FieldsOf<SweepInput> {
  static constexpr std::string_view kName = "Sweep";
  static constexpr std::string_view kDescription =
      "The speeds of a job: an explicit list or a range (exactly one of them); they are run "
      "in ascending order for direction up, descending for down";
  template <class V, class S>
  static void visit(V& v, S& s) {
    v.field("speeds_rpm", s.speeds_rpm,
            {.description = "Explicit speeds, no duplicates",
             .unit = "rpm",
             .min = 0.0,
             .exclusive_min = true,
             .min_items = 1});
    v.field("range_rpm", s.range_rpm, {.description = "A from/to/step range of speeds"});
    v.exactly_one_of({"speeds_rpm", "range_rpm"});
    v.field("start", s.start,
            {.description = "cold: every speed starts from the scene's initial state; "
                            "continuation: from the final state of the previous speed"});
    v.field("direction", s.direction,
            {.description = "up: ascending speeds; down: descending speeds"});
  }
};

template <>
struct FieldsOf<core::RunLengthDesc> {
  static constexpr std::string_view kName = "RunLength";
  static constexpr std::string_view kDescription = "How long each speed of a job runs";
  template <class V, class R>
  static void visit(V& v, R& r) {
    v.field("revolutions", r.revolutions,
            {.description = "Revolutions recorded per speed",
             .unit = "-",
             .min = 0.0,
             .exclusive_min = true});
    v.field("transient", r.transient,
            {.description = "fixed: discard exactly discard_revolutions; converged: discard at "
                            "least discard_revolutions, then until the Poincare map converges"});
    v.field("discard_revolutions", r.discard_revolutions,
            {.description = "Discarded revolutions (fixed) or their minimum (converged)",
             .unit = "-",
             .min = 0.0});
    v.field(
        "max_transient_revolutions", r.max_transient_revolutions,
        {.description = "converged: cap on the discarded revolutions", .unit = "-", .min = 0.0});
    v.field("convergence_tolerance", r.convergence_tolerance,
            {.description = "converged: Poincare-map change that counts as converged, in units "
                            "of the clearance",
             .unit = "-",
             .min = 0.0,
             .exclusive_min = true});
  }
};

template <>
struct FieldsOf<core::AnalysisDesc> {
  static constexpr std::string_view kName = "Analysis";
  static constexpr std::string_view kDescription = "Motion analysis at each speed of a job";
  template <class V, class A>
  static void visit(V& v, A& a) {
    v.field("classify", a.classify,
            {.description = "Classify the regime: period-N, quasi-periodic, chaotic, diverged"});
    v.field("max_period", a.max_period,
            {.description = "Largest N tested for period-N", .unit = "-", .min = 1.0});
    v.field("lyapunov", a.lyapunov,
            {.description = "Largest Lyapunov exponent (two-trajectory Benettin)"});
    v.field("zero_one_test", a.zero_one_test,
            {.description = "Gottwald-Melbourne 0-1 test for chaos"});
    v.field("spectrum", a.spectrum, {.description = "FFT of the observed element's orbit"});
    v.field("element", a.element,
            {.description = "Observed element; empty: the first journal, else the first "
                            "unbalanced element"});
    v.field("plane", a.plane,
            {.description = "Coordinates of the Poincare plane: x_y, x_vx or y_vy"});
  }
};

template <>
struct FieldsOf<JobInput> {
  static constexpr std::string_view kName = "Job";
  static constexpr std::string_view kDescription =
      "A job: one scene run over a list of speeds, with the analysis of each speed "
      "(rotordem sweep, POST /v1/jobs)";
  template <class V, class J>
  static void visit(V& v, J& j) {
    v.field("name", j.name, {.description = "Job name", .required = true, .non_empty = true});
    v.ignored("description", {.description = kDocumentDescription});
    v.field("scene", j.scene,
            {.description = "The scene (its drive speed_rpm is replaced by each sweep speed)",
             .required = true});
    v.field("sweep", j.sweep, {.description = "The speeds", .required = true});
    v.field("run", j.run, {.description = "Run length; absent fields take their defaults"});
    v.field("numerics", j.numerics,
            {.description = "Integrator, step and outputs; absent fields take their defaults"});
    v.field("analysis", j.analysis, {.description = "Analysis; absent fields take their defaults"});
  }
};

}  // namespace rotordem::api::detail
