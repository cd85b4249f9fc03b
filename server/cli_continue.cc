// rotordem continue SCENE.json --from RPM --to RPM [options]: pseudo-arclength continuation in
// speed of a period-N orbit (core/study/continuation.h), its Floquet multipliers along the
// branch and the located bifurcations, as JSON.
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/scene_json.h"
#include "core/run/simulate.h"
#include "core/study/continuation.h"
#include "core/study/floquet.h"
#include "server/cli_args.h"
#include "server/cli_commands.h"

namespace rotordem::cli {

int continue_main(int argc, char** argv);

namespace {

using nlohmann::json;

// u = rpm / kParameterScaleRpm in the arclength norm: 1000 rpm weighs like one clearance.
constexpr double kParameterScaleRpm = 1000.0;

const std::vector<OptionSpec>& continue_options() {
  static const std::vector<OptionSpec> specs = {
      {"from", "RPM", "start speed [rpm] > 0 (required)"},
      {"to", "RPM", "end speed [rpm] > 0, != --from (required); the branch may turn at folds "
                    "and ends when the speed leaves [from, to]"},
      {"period", "N", "revolutions per period of the orbit (default 1: synchronous)"},
      {"step-rpm", "R", "initial continuation step, as a speed change [rpm] (default 25)"},
      {"max-step-rpm", "R", "largest step [rpm] (default 200)"},
      {"tolerance-rpm", "R", "bifurcation speeds are located to within R rpm (default 0.01)"},
      {"steps-per-rev", "N", "fixed RK4 steps per revolution of the shooting map (default 400)"},
      {"warmup", "N", "revolutions simulated from the scene's initial state before the first "
                      "Newton (default 400)"},
      {"max-points", "N", "most branch points (default 2000)"},
      {"out", "FILE", "write the JSON there instead of stdout"},
      {"compact", "", "one-line JSON instead of indented"},
  };
  return specs;
}

json multipliers_json(const std::vector<std::complex<double>>& mu) {
  json out = json::array();
  for (const auto& m : mu) out.push_back({m.real(), m.imag()});
  return out;
}

}  // namespace

int continue_main(int argc, char** argv) {
  const std::string synopsis = "rotordem continue SCENE.json --from RPM --to RPM [options]";
  ParsedArgs args = parse_args(argc, argv, 2, continue_options());
  if (args.help) {
    std::cout << usage(
        synopsis,
        "Traces the period-N orbit of the scene (a fixed point of the N-revolution map at "
        "constant speed, RK4 with fixed steps) by pseudo-arclength continuation in speed, "
        "stable and unstable alike, with Newton on the map and its Jacobian (the monodromy "
        "matrix) from forward differences. Reports along the branch the Floquet multipliers, "
        "stability, period and the largest eccentricity ratio of each bearing over the orbit, "
        "and locates each fold (mu = +1, a turning point in speed), period doubling (mu = -1) "
        "and Neimark-Sacker bifurcation (a complex pair crossing |mu| = 1) to --tolerance-rpm. "
        "For smooth scenes (oil films, springs); a rub contact that opens or closes along the "
        "orbit makes the map non-smooth and the branch stops there with that reason.",
        continue_options());
    return kExitOk;
  }
  if (args.positional.size() != 1) args.errors.push_back("expected exactly one SCENE.json");
  const std::optional<double> from = args.number("from");
  const std::optional<double> to = args.number("to");
  if (!args.has("from")) args.errors.push_back("--from: required (start speed in rpm)");
  if (!args.has("to")) args.errors.push_back("--to: required (end speed in rpm)");
  if (from && !(*from > 0.0)) args.errors.push_back("--from: expected a speed > 0 rpm");
  if (to && !(*to > 0.0)) args.errors.push_back("--to: expected a speed > 0 rpm");
  if (from && to && *from == *to) args.errors.push_back("--to: must differ from --from");
  const std::optional<int> period = args.integer("period", 1);
  const std::optional<double> step_rpm = args.number("step-rpm");
  const std::optional<double> max_step_rpm = args.number("max-step-rpm");
  const std::optional<double> tol_rpm = args.number("tolerance-rpm");
  if (step_rpm && !(*step_rpm > 0.0)) args.errors.push_back("--step-rpm: expected a value > 0");
  if (max_step_rpm && !(*max_step_rpm > 0.0)) args.errors.push_back("--max-step-rpm: expected a value > 0");
  if (tol_rpm && !(*tol_rpm > 0.0)) args.errors.push_back("--tolerance-rpm: expected a value > 0");
  const std::optional<int> steps = args.integer("steps-per-rev", 8);
  const std::optional<int> warmup = args.integer("warmup", 0);
  const std::optional<int> max_points = args.integer("max-points", 2);
  if (report_usage_errors(args.errors, "continue")) return kExitUsage;
  const std::string& path = args.positional[0];
  const std::optional<api::LoadResult<core::Scene>> loaded = load_scene_file(path);
  if (!loaded) return kExitInvalidInput;
  const api::LoadResult<core::Scene>& scene = *loaded;
  const core::Model& model = *scene.model;
  if (model.num_dof > model.num_translational_dof) {
    std::cerr << "rotordem continue: " << path
              << ": /elements: free-spin elements are not supported (their angle is not "
                 "periodic as a coordinate; use spin \"driven\")\n";
    return kExitInvalidInput;
  }
  if (model.num_dof == 0) {
    std::cerr << "rotordem continue: " << path << ": /elements: no element moves (no DOF)\n";
    return kExitInvalidInput;
  }

  const auto t0 = std::chrono::steady_clock::now();
  const int n_rev = period.value_or(1);
  core::FloquetOptions fo;
  fo.steps_per_revolution = steps.value_or(fo.steps_per_revolution);
  fo.warmup_revolutions = warmup.value_or(fo.warmup_revolutions);
  const core::DemSpeedMap dem = core::dem_speed_map(model, n_rev, *from, fo);

  // The start: the synchronous orbit by core::period_one_orbit (its warm-up and Newton); for
  // N > 1 the warm-up alone, the continuation's Newton then corrects on the N-revolution map.
  core::State start;
  if (n_rev == 1) {
    const core::FloquetResult f = core::period_one_orbit(model, *from, fo);
    if (!f.converged) {
      std::cerr << "rotordem continue: no synchronous orbit found at " << *from
                << " rpm: " << f.reason << "\n";
      return kExitDiverged;
    }
    start = f.orbit;
  } else {
    core::RunConfig cfg;
    cfg.speed_rpm = *from;
    start = core::initial_state(model, cfg);
    start.contacts.assign(model.contacts.size(), core::ContactHistory{});
    if (!core::advance_revolutions(model, *from, fo.warmup_revolutions, fo, start)) {
      std::cerr << "rotordem continue: the warm-up at " << *from << " rpm diverged\n";
      return kExitDiverged;
    }
  }

  core::ContinuationOptions co;
  co.p_min = std::min(*from, *to);
  co.p_max = std::max(*from, *to);
  co.direction = *to > *from ? +1 : -1;
  co.parameter_scale = kParameterScaleRpm;
  co.initial_step = step_rpm.value_or(25.0) / kParameterScaleRpm;
  co.max_step = max_step_rpm.value_or(200.0) / kParameterScaleRpm;
  co.min_step = std::min(co.initial_step, 1e-3 / kParameterScaleRpm);
  co.locate_tolerance = tol_rpm.value_or(0.01);
  co.max_points = max_points.value_or(co.max_points);
  const core::Branch branch = core::continue_branch(dem.map, dem.pack(start), *from, co);

  json points = json::array();
  for (const core::BranchPoint& p : branch.points) {
    const double max_mod = p.multipliers.empty() ? 0.0 : std::abs(p.multipliers.front());
    const std::vector<double> ecc =
        core::dem_orbit_peak_eccentricity(model, dem.unpack(p.z), p.p, n_rev, fo);
    points.push_back({{"speed_rpm", p.p},
                      {"period_s", n_rev * 2.0 * std::numbers::pi / core::rpm_to_rad_s(p.p)},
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
  json bearings = json::array();
  for (const core::Bearing& b : model.bearings) bearings.push_back(b.name);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const json out = {
      {"scene", scene.value->name},
      {"period_revolutions", n_rev},
      {"method",
       {{"map", "N-revolution map at constant speed, RK4, fixed steps"},
        {"steps_per_revolution", fo.steps_per_revolution},
        {"jacobian", "forward differences (one map evaluation per state component)"},
        {"continuation", "pseudo-arclength in (state / clearance, speed / 1000 rpm)"},
        {"locate_tolerance_rpm", co.locate_tolerance}}},
      {"bearings", bearings},
      {"from_rpm", *from},
      {"to_rpm", *to},
      {"branch", points},
      {"bifurcations", bifurcations},
      {"stop_reason", branch.stop_reason},
      {"reached_end", branch.reached_end},
      {"map_evaluations", branch.map_evaluations},
      {"elapsed_s", elapsed}};
  const std::string body = args.has("compact") ? out.dump() : out.dump(2);
  if (const auto file = args.get("out")) {
    std::ofstream f(*file);
    f << body << "\n";
    if (!f) {
      std::cerr << "rotordem continue: --out: cannot write " << *file << "\n";
      return kExitOutput;
    }
  } else {
    std::cout << body << std::endl;
  }
  return branch.points.empty() ? kExitDiverged : kExitOk;
}

}  // namespace rotordem::cli
