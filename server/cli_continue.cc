// rotordem continue SCENE.json --from RPM --to RPM [options]: pseudo-arclength continuation in
// speed of a period-N orbit (core/study/continuation.h), its Floquet multipliers along the
// branch and the located bifurcations, as JSON.
#include <cmath>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/scene_json.h"
#include "api/study_job.h"
#include "core/run/simulate.h"
#include "core/study/continuation.h"
#include "core/study/floquet.h"
#include "server/cli_args.h"
#include "server/cli_commands.h"

namespace rotordem::cli {

int continue_main(int argc, char** argv);

namespace {

using nlohmann::json;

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
      {"switch", "", "at each period doubling, switch onto the period-2N branch born there and "
                     "trace it too (switched_branches in the JSON)"},
      {"out", "FILE", "write the JSON there instead of stdout"},
      {"compact", "", "one-line JSON instead of indented"},
  };
  return specs;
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

  api::ContinuationDesc d;
  d.from_rpm = *from;
  d.to_rpm = *to;
  d.period = period.value_or(d.period);
  d.step_rpm = step_rpm.value_or(d.step_rpm);
  d.max_step_rpm = max_step_rpm.value_or(d.max_step_rpm);
  d.tolerance_rpm = tol_rpm.value_or(d.tolerance_rpm);
  d.steps_per_revolution = steps.value_or(d.steps_per_revolution);
  d.warmup_revolutions = warmup.value_or(d.warmup_revolutions);
  d.max_points = max_points.value_or(d.max_points);
  d.switch_at_period_doubling = args.has("switch");
  bool found_start = false;
  std::string failure;
  // The same branch and JSON as the server's `continuation` job kind (api/study_job.h).
  json out = api::continuation_json(model, d, nullptr, found_start, failure);
  if (!found_start) {
    std::cerr << "rotordem continue: " << failure << "\n";
    return kExitDiverged;
  }
  out["scene"] = scene.value->name;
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
  return out["branch"].empty() ? kExitDiverged : kExitOk;
}

}  // namespace rotordem::cli
