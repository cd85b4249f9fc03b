#include "api/study_job.h"

#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "api/detail/compile_scene.h"
#include "api/detail/hdf5_util.h"
#include "api/detail/json_fields.h"
#include "api/detail/scene_fields.h"
#include "api/result_hdf5.h"
#include "api/scene_json.h"
#include "api/study_json.h"
#include "core/run/simulate.h"
#include "core/study/continuation.h"
#include "core/study/floquet.h"

namespace rotordem::api {

template <>
struct EnumNames<StudyKind> {
  static constexpr std::array kNames{
      std::pair{StudyKind::continuation, std::string_view{"continuation"}},
      std::pair{StudyKind::campbell, std::string_view{"campbell"}},
      std::pair{StudyKind::runup, std::string_view{"runup"}}};
};

namespace detail {

struct StudyJobInput {
  StudyKind kind = StudyKind::runup;
  std::string name;
  core::Scene scene;
  std::optional<ContinuationDesc> continuation;
  std::optional<core::CampbellOptions> campbell;
  std::optional<core::RunupOptions> runup;
};

template <>
struct FieldsOf<ContinuationDesc> {
  static constexpr std::string_view kName = "Continuation";
  static constexpr std::string_view kDescription =
      "Pseudo-arclength continuation in speed of a period-N orbit with its Floquet multipliers "
      "and bifurcations (rotordem continue)";
  template <class V, class C>
  static void visit(V& v, C& c) {
    v.field("from_rpm", c.from_rpm,
            {.description = "Start speed", .unit = "rpm", .required = true, .min = 0.0,
             .exclusive_min = true});
    v.field("to_rpm", c.to_rpm,
            {.description = "End speed (the branch ends when the speed leaves [from, to])",
             .unit = "rpm", .required = true, .min = 0.0, .exclusive_min = true});
    v.field("period", c.period,
            {.description = "Revolutions per period of the orbit (1: synchronous)", .unit = "rev", .min = 1.0,
             .max = 64.0});
    v.field("step_rpm", c.step_rpm,
            {.description = "Initial continuation step as a speed change", .unit = "rpm",
             .min = 0.0, .exclusive_min = true});
    v.field("max_step_rpm", c.max_step_rpm,
            {.description = "Largest step", .unit = "rpm", .min = 0.0, .exclusive_min = true});
    v.field("tolerance_rpm", c.tolerance_rpm,
            {.description = "Bifurcation speeds are located to within this", .unit = "rpm",
             .min = 0.0, .exclusive_min = true});
    v.field("steps_per_revolution", c.steps_per_revolution,
            {.description = "Fixed RK4 steps per revolution of the shooting map", .unit = "1/rev",
             .min = 8.0,
             .max = 100000.0});
    v.field("warmup_revolutions", c.warmup_revolutions,
            {.description = "Revolutions from the scene's initial state before the first Newton",
             .unit = "rev", .min = 0.0, .max = 100000.0});
    v.field("max_points", c.max_points,
            {.description = "Most branch points", .unit = "-", .min = 2.0, .max = 20000.0});
    v.field("switch_at_period_doubling", c.switch_at_period_doubling,
            {.description = "At each period doubling, trace the period-2N branch born there "
                            "as well (switched_branches of the result)"});
  }
};

template <>
struct FieldsOf<core::CampbellOptions> {
  static constexpr std::string_view kName = "Campbell";
  static constexpr std::string_view kDescription =
      "Campbell diagram: damped lateral modes with the films linearised at each speed's static "
      "equilibrium, critical speeds and the stability threshold (rotordem modes --rpm)";
  template <class V, class C>
  static void visit(V& v, C& c) {
    v.field("from_rpm", c.from_rpm,
            {.description = "First speed of the grid", .unit = "rpm", .required = true,
             .min = 0.0, .exclusive_min = true});
    v.field("to_rpm", c.to_rpm,
            {.description = "Last speed of the grid (> from_rpm)", .unit = "rpm",
             .required = true, .min = 0.0, .exclusive_min = true});
    v.field("step_rpm", c.step_rpm,
            {.description = "Grid step", .unit = "rpm", .required = true, .min = 0.0,
             .exclusive_min = true});
    v.field("max_modes", c.max_modes,
            {.description = "Lowest damped modes kept per speed", .unit = "-", .min = 1.0, .max = 64.0});
    v.field("orders", c.orders,
            {.description = "Orders of the running speed for the critical speeds", .unit = "-",
             .min = 0.0, .exclusive_min = true, .min_items = 1});
    v.field("threshold_tolerance_rpm", c.threshold_tolerance_rpm,
            {.description = "The stability threshold is bisected to this", .unit = "rpm",
             .min = 0.0, .exclusive_min = true});
  }
};

template <>
struct FieldsOf<core::RunupOptions> {
  static constexpr std::string_view kName = "Runup";
  static constexpr std::string_view kDescription =
      "Run-up or coast-down at a constant drive acceleration with order tracking (Bode, polar) "
      "and the waterfall of order spectra (rotordem runup)";
  template <class V, class R>
  static void visit(V& v, R& r) {
    v.field("from_rpm", r.from_rpm,
            {.description = "Start speed", .unit = "rpm", .required = true, .min = 0.0,
             .exclusive_min = true});
    v.field("to_rpm", r.to_rpm,
            {.description = "End speed (below from_rpm: a coast-down)", .unit = "rpm",
             .required = true, .min = 0.0, .exclusive_min = true});
    v.field("rate_rpm_per_s", r.rate_rpm_per_s,
            {.description = "Drive acceleration: > 0 for a run-up, < 0 for a coast-down",
             .unit = "rpm/s", .required = true});
    v.field("orders", r.orders,
            {.description = "Orders of the running speed to track (each a multiple of 1 / "
                            "window_revolutions)",
             .unit = "-", .min = 0.0, .min_items = 1});
    v.field("elements", r.elements,
            {.description = "Elements whose x and y are tracked (default: every moving one)",
             .name = true, .unique_items = true});
    v.field("steps_per_revolution", r.steps_per_revolution,
            {.description = "RK4 steps per revolution at the highest speed", .unit = "1/rev",
             .min = 8.0,
             .max = 100000.0});
    v.field("settle_revolutions", r.settle_revolutions,
            {.description = "Revolutions at the start speed before the ramp", .unit = "rev",
             .min = 0.0,
             .max = 100000.0});
    v.field("samples_per_revolution", r.samples_per_revolution,
            {.description = "Angle-domain samples per revolution", .unit = "1/rev", .min = 8.0, .max = 4096.0});
    v.field("window_revolutions", r.window_revolutions,
            {.description = "Revolutions per order-tracking window (order resolution 1 / this)",
             .unit = "rev", .min = 1.0, .max = 1024.0});
    v.field("hop_revolutions", r.hop_revolutions,
            {.description = "Revolutions between window starts", .unit = "rev", .min = 1.0, .max = 1024.0});
    v.field("waterfall_max_order", r.waterfall_max_order,
            {.description = "Highest order kept in the waterfall", .unit = "-", .min = 0.0});
  }
};

template <>
struct FieldsOf<StudyJobInput> {
  static constexpr std::string_view kName = "StudyJob";
  static constexpr std::string_view kDescription =
      "A study job: continuation, Campbell diagram or run-up of one scene over a speed range "
      "(POST /v1/jobs with \"kind\"; a document without kind is a sweep job)";
  template <class V, class J>
  static void visit(V& v, J& j) {
    v.field("kind", j.kind, {.description = "Which analysis", .required = true});
    v.field("name", j.name, {.description = "Job name", .required = true, .non_empty = true});
    v.ignored("description", {.description = "Free text, not stored in the results"});
    v.field("scene", j.scene, {.description = "The scene", .required = true});
    v.field("continuation", j.continuation,
            {.description = "Parameters of kind continuation (required for it, else absent)"});
    v.field("campbell", j.campbell,
            {.description = "Parameters of kind campbell (required for it, else absent)"});
    v.field("runup", j.runup,
            {.description = "Parameters of kind runup (required for it, else absent)"});
  }
};

}  // namespace detail

namespace {

using nlohmann::json;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kParameterScaleRpm = 1000.0;  // 1000 rpm weighs like one clearance
constexpr double kMaxCampbellSpeeds = 10000.0;
// Cost model: seconds per force-evaluation term (core/study/sweep.cc's constant).
constexpr double kSecondsPerTermEvaluation = 2.0e-8;

// "field: message" of core::check_runup_options -> {/runup/field, message}.
Issue runup_issue(const std::string& what) {
  const std::size_t colon = what.find(": ");
  if (colon == std::string::npos) return {"/runup", what};
  const std::string field = what.substr(0, colon);
  if (field == "scene") return {"/scene", what.substr(colon + 2)};
  return {"/runup/" + field, what.substr(colon + 2)};
}

double evaluation_terms(const core::Model& m) {
  return static_cast<double>(m.num_elements + m.supports.size() + m.bending.size() +
                             m.torsion.size() + m.contacts.size() + m.bearings.size() +
                             m.unbalances.size()) +
         1.0;
}

json multipliers_json(const std::vector<std::complex<double>>& mu) {
  json out = json::array();
  for (const auto& m : mu) out.push_back({m.real(), m.imag()});
  return out;
}

}  // namespace

std::string_view to_string(StudyKind kind) { return api::to_string<StudyKind>(kind); }

std::optional<StudyKind> study_kind(const json& doc, std::optional<Issue>& error) {
  error.reset();
  if (!doc.is_object()) return std::nullopt;
  const auto it = doc.find("kind");
  if (it == doc.end()) return std::nullopt;
  if (!it->is_string()) {
    error = Issue{"/kind", "expected a string: \"sweep\", \"continuation\", \"campbell\" or \"runup\""};
    return std::nullopt;
  }
  const std::string kind = it->get<std::string>();
  if (kind == "sweep") return std::nullopt;
  const std::optional<StudyKind> k = enum_from_string<StudyKind>(kind);
  if (!k) {
    error = Issue{"/kind", "unknown kind \"" + kind +
                               "\": expected \"sweep\", \"continuation\", \"campbell\" or \"runup\""};
  }
  return k;
}

json sweep_document(json doc) {
  if (doc.is_object()) {
    const auto it = doc.find("kind");
    if (it != doc.end() && it->is_string() && it->get<std::string>() == "sweep") doc.erase(it);
  }
  return doc;
}

std::string sweep_document(const std::string& text) {
  if (text.find("\"kind\"") == std::string::npos) return text;
  try {
    const json doc = json::parse(text);
    const json stripped = sweep_document(doc);
    return stripped == doc ? text : stripped.dump();
  } catch (const json::exception&) {
    return text;
  }
}

LoadResult<StudyJob> load_study_job(const json& doc) {
  LoadResult<StudyJob> result;
  detail::StudyJobInput input;
  detail::read_document(doc, "", input, result.errors);
  StudyJob job;
  job.kind = input.kind;
  job.name = input.name;
  const bool kind_ok = !detail::has_errors_under(result.errors, "/kind");
  if (kind_ok) {
    const bool present[3] = {input.continuation.has_value(), input.campbell.has_value(),
                             input.runup.has_value()};
    const char* names[3] = {"continuation", "campbell", "runup"};
    const int want = static_cast<int>(job.kind);
    for (int i = 0; i < 3; ++i) {
      if (i == want && !present[i] && !detail::has_errors_under(result.errors, std::string("/") + names[i])) {
        result.errors.push_back({std::string("/") + names[i],
                                 std::string("is required for kind \"") + names[i] + "\""});
      }
      if (i != want && present[i]) {
        result.errors.push_back({std::string("/") + names[i],
                                 std::string("not allowed for kind \"") + names[want] +
                                     "\" (only for kind \"" + names[i] + "\")"});
      }
    }
  }
  if (input.continuation) {
    job.continuation = *input.continuation;
    if (!detail::has_errors_under(result.errors, "/continuation") &&
        job.continuation.from_rpm == job.continuation.to_rpm) {
      result.errors.push_back({"/continuation/to_rpm", "must differ from from_rpm"});
    }
  }
  if (input.campbell) {
    job.campbell = *input.campbell;
    const core::CampbellOptions& c = job.campbell;
    if (!detail::has_errors_under(result.errors, "/campbell")) {
      if (!(c.to_rpm > c.from_rpm)) {
        result.errors.push_back({"/campbell/to_rpm", "must be greater than from_rpm"});
      } else if ((c.to_rpm - c.from_rpm) / c.step_rpm + 1.0 > kMaxCampbellSpeeds) {
        result.errors.push_back({"/campbell/step_rpm", "more than 10000 speeds in the grid"});
      }
    }
  }
  if (input.runup) job.runup = *input.runup;
  if (!detail::has_errors_under(result.errors, "/scene")) {
    detail::compile_scene(input.scene, "/scene", result.model, result.errors, result.warnings);
  }
  if (result.model && kind_ok) {
    const core::Model& m = *result.model;
    switch (job.kind) {
      case StudyKind::continuation:
        if (m.num_dof > m.num_translational_dof) {
          result.errors.push_back({"/scene/elements",
                                   "free-spin elements are not supported by continuation (their "
                                   "angle is not periodic as a coordinate; use spin \"driven\")"});
        } else if (m.num_dof == 0) {
          result.errors.push_back({"/scene/elements", "no element moves (no DOF)"});
        }
        break;
      case StudyKind::campbell:
        if (m.bearings.empty()) {
          result.errors.push_back({"/scene/bearings",
                                   "a Campbell diagram needs oil-film bearings (without them the "
                                   "lateral modes do not depend on the speed)"});
        }
        break;
      case StudyKind::runup:
        if (input.runup && !detail::has_errors_under(result.errors, "/runup")) {
          try {
            core::check_runup_options(m, job.runup);
          } catch (const std::invalid_argument& e) {
            result.errors.push_back(runup_issue(e.what()));
          }
        }
        break;
    }
  }
  job.scene = std::move(input.scene);
  if (result.ok()) {
    result.value = std::move(job);
  } else {
    result.model.reset();
  }
  return result;
}

json study_job_schema() {
  return detail::document_schema<detail::StudyJobInput>("rotordem study job");
}

StudyCost estimate_study_cost(const StudyJob& job, const core::Model& m) {
  StudyCost c;
  const double terms = evaluation_terms(m);
  switch (job.kind) {
    case StudyKind::runup: {
      const core::RunupOptions& o = job.runup;
      const double w0 = core::rpm_to_rad_s(o.from_rpm), w1 = core::rpm_to_rad_s(o.to_rpm);
      const double ramp = (w1 - w0) / core::rpm_to_rad_s(o.rate_rpm_per_s);
      const double ramp_revolutions = 0.5 * (w0 + w1) * ramp / kTwoPi;
      c.revolutions = ramp_revolutions + o.settle_revolutions;
      // Steps at the top speed's resolution over the whole ramp (an upper bound unless the
      // stability estimate asks for a smaller step).
      c.steps = ramp * std::max(w0, w1) / kTwoPi * o.steps_per_revolution +
                o.settle_revolutions * static_cast<double>(o.steps_per_revolution) *
                    std::max(1.0, std::max(w0, w1) / w0);
      c.estimated_seconds = 4.0 * c.steps * terms * kSecondsPerTermEvaluation;
      break;
    }
    case StudyKind::continuation: {
      const ContinuationDesc& d = job.continuation;
      // Points: the range at the initial step (an estimate; adaptive steps grow), each point
      // about dimension + 2 map evaluations of `period` revolutions.
      const double points =
          std::min<double>(d.max_points, std::fabs(d.to_rpm - d.from_rpm) / d.step_rpm + 1.0);
      c.speeds = points;
      c.revolutions = d.warmup_revolutions + points * (2.0 * m.num_dof + 2.0) * d.period;
      c.steps = c.revolutions * d.steps_per_revolution;
      c.estimated_seconds = 4.0 * c.steps * terms * kSecondsPerTermEvaluation;
      break;
    }
    case StudyKind::campbell: {
      const core::CampbellOptions& o = job.campbell;
      c.speeds = std::floor((o.to_rpm - o.from_rpm) / o.step_rpm + 1e-9) + 1.0;
      // No time integration: an eigenproblem of 2 num_dof per speed (dense, O(n^3)).
      const double n = 2.0 * m.num_dof;
      c.estimated_seconds = c.speeds * (1e-3 + 1e-8 * n * n * n);
      break;
    }
  }
  return c;
}

namespace {
json branch_json(const core::Model& model, const core::DemSpeedMap& dem, const core::Branch& branch,
                 int period, const core::FloquetOptions& fo);
}  // namespace

json continuation_json(const core::Model& model, const ContinuationDesc& d,
                       const std::atomic<bool>* cancel, bool& found_start,
                       std::string& start_failure) {
  const auto t0 = std::chrono::steady_clock::now();
  found_start = false;
  core::FloquetOptions fo;
  fo.steps_per_revolution = d.steps_per_revolution;
  fo.warmup_revolutions = d.warmup_revolutions;
  core::DemSpeedMap dem = core::dem_speed_map(model, d.period, d.from_rpm, fo);
  if (cancel) {
    // Every map evaluation sees the cancel flag: the branch then ends with that reason.
    auto inner = dem.map.apply;
    dem.map.apply = [inner, cancel](const Eigen::VectorXd& z, double p, Eigen::VectorXd& image,
                                    std::string& reason) {
      if (cancel->load()) {
        reason = "cancelled";
        return false;
      }
      return inner(z, p, image, reason);
    };
  }
  // The start: the synchronous orbit by core::period_one_orbit (its warm-up and Newton); for
  // N > 1 the warm-up alone, the continuation's Newton then corrects on the N-revolution map.
  core::State start;
  if (d.period == 1) {
    const core::FloquetResult f = core::period_one_orbit(model, d.from_rpm, fo);
    if (!f.converged) {
      start_failure = "no synchronous orbit found at " + std::to_string(d.from_rpm) +
                      " rpm: " + f.reason;
      return json::object();
    }
    start = f.orbit;
  } else {
    core::RunConfig cfg;
    cfg.speed_rpm = d.from_rpm;
    start = core::initial_state(model, cfg);
    start.contacts.assign(model.contacts.size(), core::ContactHistory{});
    if (!core::advance_revolutions(model, d.from_rpm, fo.warmup_revolutions, fo, start)) {
      start_failure = "the warm-up at " + std::to_string(d.from_rpm) + " rpm diverged";
      return json::object();
    }
  }
  found_start = true;

  core::ContinuationOptions co;
  co.p_min = std::min(d.from_rpm, d.to_rpm);
  co.p_max = std::max(d.from_rpm, d.to_rpm);
  co.direction = d.to_rpm > d.from_rpm ? +1 : -1;
  co.parameter_scale = kParameterScaleRpm;
  co.initial_step = d.step_rpm / kParameterScaleRpm;
  co.max_step = d.max_step_rpm / kParameterScaleRpm;
  co.min_step = std::min(co.initial_step, 1e-3 / kParameterScaleRpm);
  co.locate_tolerance = d.tolerance_rpm;
  co.max_points = d.max_points;
  const core::Branch branch = core::continue_branch(dem.map, dem.pack(start), d.from_rpm, co);
  json out = branch_json(model, dem, branch, d.period, fo);
  json switched = json::array();
  if (d.switch_at_period_doubling) {
    core::DemSpeedMap dem2 = core::dem_speed_map(model, 2 * d.period, d.from_rpm, fo);
    if (cancel) {
      auto inner = dem2.map.apply;
      dem2.map.apply = [inner, cancel](const Eigen::VectorXd& z, double p, Eigen::VectorXd& image,
                                       std::string& reason) {
        if (cancel->load()) {
          reason = "cancelled";
          return false;
        }
        return inner(z, p, image, reason);
      };
    }
    for (std::size_t i = 0; i < branch.bifurcations.size(); ++i) {
      const core::BifurcationPoint& b = branch.bifurcations[i];
      if (b.kind != core::BifurcationKind::period_doubling || !b.located) continue;
      const core::Branch b2 = core::switch_at_period_doubling(dem.map, dem2.map, b, co);
      json j = branch_json(model, dem2, b2, 2 * d.period, fo);
      j["from_bifurcation"] = i;
      j["from_speed_rpm"] = b.p;
      j["period_revolutions"] = 2 * d.period;
      switched.push_back(std::move(j));
    }
  }
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json bearings = json::array();
  for (const core::Bearing& b : model.bearings) bearings.push_back(b.name);
  return {{"period_revolutions", d.period},
          {"method",
           {{"map", "N-revolution map at constant speed, RK4, fixed steps"},
            {"steps_per_revolution", fo.steps_per_revolution},
            {"jacobian", "forward differences (one map evaluation per state component)"},
            {"continuation", "pseudo-arclength in (state / clearance, speed / 1000 rpm)"},
            {"locate_tolerance_rpm", co.locate_tolerance}}},
          {"bearings", bearings},
          {"from_rpm", d.from_rpm},
          {"to_rpm", d.to_rpm},
          {"branch", out["branch"]},
          {"bifurcations", out["bifurcations"]},
          {"stop_reason", out["stop_reason"]},
          {"reached_end", out["reached_end"]},
          {"map_evaluations", out["map_evaluations"]},
          {"switched_branches", switched},
          {"elapsed_s", elapsed}};
}

namespace {

json branch_json(const core::Model& model, const core::DemSpeedMap& dem, const core::Branch& branch,
                 int period, const core::FloquetOptions& fo) {
  json points = json::array();
  for (const core::BranchPoint& p : branch.points) {
    const double max_mod = p.multipliers.empty() ? 0.0 : std::abs(p.multipliers.front());
    const std::vector<double> ecc =
        core::dem_orbit_peak_eccentricity(model, dem.unpack(p.z), p.p, period, fo);
    points.push_back({{"speed_rpm", p.p},
                      {"period_s", period * kTwoPi / core::rpm_to_rad_s(p.p)},
                      {"stable", p.stable},
                      {"num_unstable_multipliers", p.num_unstable},
                      {"max_modulus", max_mod},
                      {"multipliers_re_im", multipliers_json(p.multipliers)},
                      {"peak_eccentricity_ratio", ecc},
                      {"newton_iterations", p.corrector_iterations},
                      {"residual", p.residual}});
  }
  json bifurcations = json::array();
  for (const core::BifurcationPoint& b : branch.bifurcations) {
    json j = {{"type", core::to_string(b.kind)},
              {"speed_rpm", b.p},
              {"uncertainty_rpm", b.p_uncertainty},
              {"located", b.located},
              {"after_point", b.after_index},
              {"multipliers_re_im", multipliers_json(b.point.multipliers)}};
    if (!b.note.empty()) j["note"] = b.note;
    bifurcations.push_back(j);
  }
  return {{"branch", points},
          {"bifurcations", bifurcations},
          {"stop_reason", branch.stop_reason},
          {"reached_end", branch.reached_end},
          {"map_evaluations", branch.map_evaluations}};
}

}  // namespace

json campbell_json(const core::CampbellOptions& o, const core::CampbellResult& r) {
  json speeds = json::array();
  for (const core::CampbellSpeed& s : r.speeds) {
    json modes = json::array();
    for (const core::CampbellMode& m : s.modes) {
      modes.push_back({{"frequency_hz", m.frequency_hz},
                       {"damping_ratio", m.damping_ratio},
                       {"log_decrement", m.log_decrement},
                       {"stable", m.stable},
                       {"whirl", m.whirl}});
    }
    speeds.push_back({{"speed_rpm", s.speed_rpm},
                      {"stable", s.stable},
                      {"eccentricity", s.eccentricity},
                      {"modes", modes}});
  }
  json criticals = json::array();
  for (const core::CriticalSpeed& c : r.critical_speeds) {
    criticals.push_back({{"mode_rank", c.mode_rank + 1},
                         {"order", c.order},
                         {"speed_rpm", c.speed_rpm},
                         {"frequency_hz", c.frequency_hz},
                         {"whirl", c.whirl}});
  }
  json threshold = nullptr;
  if (r.threshold_found) {
    threshold = {{"speed_rpm", r.threshold_rpm},
                 {"uncertainty_rpm", r.threshold_uncertainty_rpm},
                 {"whirl_ratio", r.threshold_whirl_ratio}};
  }
  return {{"method", "damped lateral modes with the oil films linearised at the static "
                     "equilibrium of each speed (rotordem modes --rpm N at each speed); modes "
                     "followed by frequency rank"},
          {"orders", o.orders},
          {"speeds", speeds},
          {"critical_speeds", criticals},
          {"stability_threshold", threshold},
          {"warnings", r.warnings}};
}

StudyOutcome run_study(const StudyJob& job, const core::Model& model, const StudyHooks& hooks) {
  StudyOutcome out;
  out.result = {{"kind", std::string(to_string(job.kind))}, {"name", job.name},
                {"scene", job.scene.name}};
  const auto cancelled = [&] { return hooks.cancel && hooks.cancel->load(); };
  switch (job.kind) {
    case StudyKind::continuation: {
      bool found = false;
      std::string failure;
      json r = continuation_json(model, job.continuation, hooks.cancel, found, failure);
      if (cancelled()) {
        out.cancelled = true;
        return out;
      }
      if (!found) {
        out.failed = true;
        out.reason = failure;
        return out;
      }
      out.steps = r.value("map_evaluations", std::int64_t{0}) * job.continuation.period *
                  job.continuation.steps_per_revolution;
      out.result["continuation"] = std::move(r);
      break;
    }
    case StudyKind::campbell: {
      // One eigenproblem per speed, fast (0.2 s for 21 speeds of the rig): the cancel flag is
      // seen before and after it.
      if (cancelled()) {
        out.cancelled = true;
        return out;
      }
      core::CampbellResult r;
      try {
        r = core::campbell(job.scene, model, job.campbell);
      } catch (const std::exception& e) {
        out.failed = true;
        out.reason = e.what();
        return out;
      }
      if (cancelled()) {
        out.cancelled = true;
        return out;
      }
      out.result["campbell"] = campbell_json(job.campbell, r);
      break;
    }
    case StudyKind::runup: {
      core::RunupHooks h;
      h.cancel = hooks.cancel;
      if (hooks.progress) {
        const core::RunupOptions& o = job.runup;
        h.progress = [&](double f) {
          hooks.progress(f, o.from_rpm + f * (o.to_rpm - o.from_rpm));
        };
      }
      const core::RunupResult r = core::runup(model, job.runup, h);
      if (r.status == core::RunupResult::Status::cancelled) {
        out.cancelled = true;
        return out;
      }
      out.steps = r.steps;
      out.result["runup"] = runup_to_json(job.runup, r);
      break;
    }
  }
  return out;
}

namespace {

void write_string(H5::Group& g, const std::string& name, const std::string& text,
                  const std::string& long_name) {
  const H5::StrType type = detail::string_type();
  H5::DataSet d = g.createDataSet(name, type, H5::DataSpace(H5S_SCALAR));
  d.write(text, type);
  detail::set_attribute(d, "content_type", std::string("application/json"));
  detail::set_long_name(d, long_name);
}

H5::DataSet array(H5::Group& g, const std::string& name, const std::vector<double>& v,
                  std::string_view units, const std::string& long_name) {
  H5::DataSet d = detail::write_array(g, name, v, units);
  detail::set_long_name(d, long_name);
  return d;
}

H5::DataSet int_array(H5::Group& g, const std::string& name, const std::vector<int>& v,
                      const std::string& long_name) {
  H5::DataSet d = detail::write_array(g, name, v, "1");
  detail::set_long_name(d, long_name);
  return d;
}

// A row-major n-D float64 dataset.
H5::DataSet matrix(H5::Group& g, const std::string& name, const std::vector<double>& data,
                   const std::vector<hsize_t>& dims, std::string_view units,
                   const std::string& long_name) {
  const H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DataSet d = g.createDataSet(name, H5::PredType::IEEE_F64LE, space);
  if (!data.empty()) d.write(data.data(), H5::PredType::NATIVE_DOUBLE);
  detail::set_attribute(d, "units", detail::udunits(units));
  detail::set_long_name(d, long_name);
  return d;
}

void strings(H5::Group& g, const std::string& name, const std::vector<std::string>& v,
             const std::string& long_name) {
  detail::write_string_dataset(g, name, v);
  H5::DataSet d = g.openDataSet(name);
  detail::set_long_name(d, long_name);
}

std::vector<double> numbers(const json& array, const char* key) {
  std::vector<double> out;
  for (const json& e : array) out.push_back(e.at(key).get<double>());
  return out;
}

void write_branch(H5::Group& g, const json& r, const json& bearing_names);

void write_continuation(H5::Group& root, const json& r) {
  H5::Group g = root.createGroup("continuation");
  write_branch(g, r, r.at("bearings"));
  const json& switched = r.at("switched_branches");
  for (std::size_t i = 0; i < switched.size(); ++i) {
    H5::Group s = g.createGroup("switched_" + std::to_string(i));
    write_branch(s, switched[i], r.at("bearings"));
    detail::set_attribute(s, "from_speed_rpm", switched[i].at("from_speed_rpm").get<double>());
  }
}

void write_branch(H5::Group& g, const json& r, const json& bearing_names) {
  detail::set_attribute(g, "period_revolutions", r.at("period_revolutions").get<int>());
  detail::set_attribute(g, "stop_reason", r.at("stop_reason").get<std::string>());
  detail::set_attribute(g, "reached_end", static_cast<int>(r.at("reached_end").get<bool>()));
  const json& pts = r.at("branch");
  array(g, "speed_rpm", numbers(pts, "speed_rpm"), "rpm", "speed of the branch point");
  array(g, "period_s", numbers(pts, "period_s"), "s", "period of the orbit");
  std::vector<int> stable, unstable;
  std::size_t num_mu = 0, num_b = bearing_names.size();
  for (const json& p : pts) {
    stable.push_back(p.at("stable").get<bool>() ? 1 : 0);
    unstable.push_back(p.at("num_unstable_multipliers").get<int>());
    num_mu = std::max(num_mu, p.at("multipliers_re_im").size());
  }
  int_array(g, "stable", stable, "1 when every Floquet multiplier has modulus < 1");
  int_array(g, "num_unstable_multipliers", unstable, "multipliers with modulus > 1");
  array(g, "max_modulus", numbers(pts, "max_modulus"), "1", "largest multiplier modulus");
  std::vector<double> mu(pts.size() * num_mu * 2, std::nan("")), ecc(pts.size() * num_b, std::nan(""));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const json& m = pts[i].at("multipliers_re_im");
    for (std::size_t k = 0; k < m.size(); ++k) {
      mu[(i * num_mu + k) * 2] = m[k][0].get<double>();
      mu[(i * num_mu + k) * 2 + 1] = m[k][1].get<double>();
    }
    const json& e = pts[i].at("peak_eccentricity_ratio");
    for (std::size_t b = 0; b < e.size() && b < num_b; ++b) ecc[i * num_b + b] = e[b].get<double>();
  }
  matrix(g, "multipliers", mu, {pts.size(), num_mu, 2}, "1",
         "Floquet multipliers (point, multiplier by decreasing modulus, real/imaginary)");
  matrix(g, "peak_eccentricity_ratio", ecc, {pts.size(), num_b}, "1",
         "largest eccentricity ratio of each bearing over the orbit (point, bearing)");
  std::vector<std::string> bearings;
  for (const json& b : bearing_names) bearings.push_back(b.get<std::string>());
  strings(g, "bearings", bearings, "bearing names (the columns of peak_eccentricity_ratio)");
  H5::Group bif = g.createGroup("bifurcations");
  const json& bs = r.at("bifurcations");
  std::vector<std::string> types;
  std::vector<int> located;
  for (const json& b : bs) {
    types.push_back(b.at("type").get<std::string>());
    located.push_back(b.at("located").get<bool>() ? 1 : 0);
  }
  strings(bif, "type", types, "fold, period_doubling or neimark_sacker");
  array(bif, "speed_rpm", numbers(bs, "speed_rpm"), "rpm", "located bifurcation speed");
  array(bif, "uncertainty_rpm", numbers(bs, "uncertainty_rpm"), "rpm",
        "bound on the error of speed_rpm");
  int_array(bif, "located", located, "1 when refined to the tolerance");
}

void write_campbell(H5::Group& root, const json& r) {
  H5::Group g = root.createGroup("campbell");
  const json& speeds = r.at("speeds");
  std::size_t num_modes = 0;
  for (const json& s : speeds) num_modes = std::max(num_modes, s.at("modes").size());
  const std::size_t n = speeds.size();
  std::vector<double> f(n * num_modes, std::nan("")), zeta(f), logdec(f), whirl(f);
  std::vector<int> stable;
  for (std::size_t i = 0; i < n; ++i) {
    stable.push_back(speeds[i].at("stable").get<bool>() ? 1 : 0);
    const json& modes = speeds[i].at("modes");
    for (std::size_t k = 0; k < modes.size(); ++k) {
      f[i * num_modes + k] = modes[k].at("frequency_hz").get<double>();
      zeta[i * num_modes + k] = modes[k].at("damping_ratio").get<double>();
      logdec[i * num_modes + k] = modes[k].at("log_decrement").get<double>();
      whirl[i * num_modes + k] = modes[k].at("whirl").get<std::string>() == "forward" ? 1.0 : -1.0;
    }
  }
  array(g, "speed_rpm", numbers(speeds, "speed_rpm"), "rpm", "grid speed");
  int_array(g, "stable", stable, "1 when every mode is stable at this speed");
  matrix(g, "frequency_hz", f, {n, num_modes}, "Hz", "damped natural frequency (speed, mode rank)");
  matrix(g, "damping_ratio", zeta, {n, num_modes}, "1", "damping ratio (speed, mode rank)");
  matrix(g, "log_decrement", logdec, {n, num_modes}, "1",
         "logarithmic decrement, negative when growing (speed, mode rank)");
  matrix(g, "whirl", whirl, {n, num_modes}, "1", "+1 forward, -1 backward whirl (speed, mode rank)");
  array(g, "orders", r.at("orders").get<std::vector<double>>(), "1", "orders of the critical speeds");
  H5::Group c = g.createGroup("critical_speeds");
  const json& cs = r.at("critical_speeds");
  std::vector<int> rank;
  std::vector<std::string> cw;
  for (const json& x : cs) {
    rank.push_back(x.at("mode_rank").get<int>());
    cw.push_back(x.at("whirl").get<std::string>());
  }
  int_array(c, "mode_rank", rank, "1-based mode rank");
  array(c, "order", numbers(cs, "order"), "1", "order of the running speed");
  array(c, "speed_rpm", numbers(cs, "speed_rpm"), "rpm", "critical speed");
  array(c, "frequency_hz", numbers(cs, "frequency_hz"), "Hz", "frequency at the crossing");
  strings(c, "whirl", cw, "forward or backward");
  const json& t = r.at("stability_threshold");
  detail::set_attribute(g, "threshold_found", t.is_null() ? 0 : 1);
  if (!t.is_null()) {
    detail::set_attribute(g, "threshold_rpm", t.at("speed_rpm").get<double>());
    detail::set_attribute(g, "threshold_uncertainty_rpm", t.at("uncertainty_rpm").get<double>());
    detail::set_attribute(g, "threshold_whirl_ratio", t.at("whirl_ratio").get<double>());
  }
}

void write_runup(H5::Group& root, const json& r) {
  H5::Group g = root.createGroup("runup");
  detail::set_attribute(g, "status", r.at("status").get<std::string>());
  detail::set_attribute(g, "from_rpm", r.at("from_rpm").get<double>());
  detail::set_attribute(g, "to_rpm", r.at("to_rpm").get<double>());
  detail::set_attribute(g, "rate_rpm_per_s", r.at("rate_rpm_per_s").get<double>());
  detail::set_attribute(g, "dt", r.at("method").at("dt_s").get<double>());
  if (r.contains("reason")) detail::set_attribute(g, "reason", r.at("reason").get<std::string>());
  const std::vector<double> speed = r.at("windows").at("speed_rpm").get<std::vector<double>>();
  array(g, "speed_rpm", speed, "rpm", "mean drive speed of each window");
  array(g, "time", r.at("windows").at("time_s").get<std::vector<double>>(), "s",
        "mean time of each window from the ramp start");
  std::vector<std::string> channels = r.at("channels").get<std::vector<std::string>>();
  strings(g, "channels", channels, "tracked channels (element.x, element.y)");
  const json& tracks = r.at("order_tracks");
  std::vector<double> orders;
  for (const json& t : tracks) {
    const double k = t.at("order").get<double>();
    if (std::find(orders.begin(), orders.end(), k) == orders.end()) orders.push_back(k);
  }
  array(g, "orders", orders, "1", "tracked orders of the running speed");
  const std::size_t nc = channels.size(), no = orders.size(), nw = speed.size();
  std::vector<double> amp(nc * no * nw), phase(nc * no * nw);
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const std::vector<double> a = tracks[i].at("amplitude_m").get<std::vector<double>>();
    const std::vector<double> p = tracks[i].at("phase_deg").get<std::vector<double>>();
    std::copy(a.begin(), a.end(), amp.begin() + static_cast<std::ptrdiff_t>(i * nw));
    std::copy(p.begin(), p.end(), phase.begin() + static_cast<std::ptrdiff_t>(i * nw));
  }
  matrix(g, "amplitude", amp, {nc, no, nw}, "m", "order amplitude (channel, order, window)");
  matrix(g, "phase", phase, {nc, no, nw}, "degree",
         "order phase, x ~ A cos(k phi + phase) (channel, order, window)");
  const std::vector<double> bins = r.at("waterfall").at("orders").get<std::vector<double>>();
  array(g, "waterfall_orders", bins, "1", "order of each waterfall bin");
  std::vector<double> fall;
  fall.reserve(nw * nc * bins.size());
  for (const json& w : r.at("waterfall").at("amplitude_m")) {
    for (const json& c : w) {
      for (const json& x : c) fall.push_back(x.get<double>());
    }
  }
  matrix(g, "waterfall", fall, {nw, nc, bins.size()}, "m",
         "order spectrum amplitude (window, channel, bin); bin frequency = order * speed / 60");
  std::vector<std::string> warnings = r.at("warnings").get<std::vector<std::string>>();
  strings(g, "warnings", warnings, "warnings of the run");
}

}  // namespace

void write_study_hdf5(const std::filesystem::path& path, const json& document, const StudyJob& job,
                      const json& result) {
  write_file_atomically(path, [&](H5::H5File& file) {
    H5::Group root = file.openGroup("/");
    write_string(root, "job", document.dump(), "the job document as submitted");
    write_scene(root, job.scene);
    detail::set_attribute(root, "kind", std::string(to_string(job.kind)));
    switch (job.kind) {
      case StudyKind::continuation:
        write_continuation(root, result.at("continuation"));
        break;
      case StudyKind::campbell:
        write_campbell(root, result.at("campbell"));
        break;
      case StudyKind::runup:
        write_runup(root, result.at("runup"));
        break;
    }
  });
}

}  // namespace rotordem::api
