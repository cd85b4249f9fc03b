// rotordem simulate SCENE.json --rpm N --revolutions R [--discard D] [--out FILE.h5|FILE.json]
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "api/enum_names.h"
#include "api/job_json.h"
#include "api/result_hdf5.h"
#include "api/result_json.h"
#include "api/scene_json.h"
#include "core/model/shaft_modal_reduction.h"
#include "core/run/integrators/integrator.h"
#include "core/run/simulate.h"
#include "server/cli_args.h"
#include "server/cli_commands.h"

namespace rotordem::cli {

namespace {

const std::vector<OptionSpec>& simulate_options() {
  static const std::vector<OptionSpec> specs = {
      {"rpm", "N", "drive speed [rpm] (default: the scene's drive.speed_rpm)"},
      {"revolutions", "R", "revolutions recorded (default 100)"},
      {"discard", "D", "transient revolutions discarded before recording (default 0)"},
      {"duration", "S", "run length [s] when the drive speed is 0"},
      {"out", "FILE", "write the result: .h5 (HDF5, see api/HDF5_LAYOUT.md) or .json"},
      {"integrator", "NAME", "automatic | central_difference | leapfrog | rk4 | dopri5 | bdf (default automatic)"},
      {"tolerance", "TOL", "accuracy asked of automatic, dopri5 and bdf, units of the clearance (1e-6)"},
      {"dt", "S", "fixed time step [s] (rounded to an integer number of steps per revolution)"},
      {"steps-per-rev", "N", "fixed steps per revolution (instead of --dt)"},
      {"safety", "F", "fraction of the estimated stability limit used by the automatic step (0.5)"},
      {"section-phase", "RAD", "drive phase of the once-per-revolution samples [rad] (0)"},
      {"orbit", "LIST", "elements whose orbit is stored: comma list, 'all' (default) or 'none'"},
      {"decimation", "N", "keep every N-th step of the orbit and force series (default 1)"},
      {"poincare", "LIST", "elements with once-per-revolution samples: list, 'all' (default), 'none'"},
      {"no-contacts", "", "do not store the contact force series"},
      {"no-bearings", "", "do not store the oil-film force series"},
      {"shaft-reduction", "HZ",
       "Craig-Bampton reduction of the shafts: stations and every node a force acts on stay "
       "physical, the meshed interior nodes become fixed-interface modes up to HZ (results carry "
       "no interior nodes; SHAFT/modeK, SHAFT/torsion_modeK are modal coordinates; not with bdf)"},
  };
  return specs;
}

std::vector<std::string> element_list(const std::string& text, const core::Scene& scene) {
  if (text == "none") return {};
  if (text != "all") return split_list(text);
  std::vector<std::string> all;
  for (const core::ElementDesc& e : scene.elements) {
    if (e.support.kind != core::SupportKind::fixed) all.push_back(e.name);
  }
  return all;
}

// The flag that sets each RunConfig field, for error messages.
std::string flag_of(const std::string& pointer) {
  static const std::vector<std::pair<std::string, std::string>> map = {
      {"/speed_rpm", "--rpm"}, {"/revolutions", "--revolutions"},
      {"/discard_revolutions", "--discard"}, {"/duration", "--duration"},
      {"/integrator", "--integrator"}, {"/dt", "--dt"},
      {"/steps_per_revolution", "--steps-per-rev"}, {"/safety_factor", "--safety"},
      {"/section_phase", "--section-phase"}, {"/tolerance", "--tolerance"},
      {"/outputs/orbit_elements", "--orbit"},
      {"/outputs/orbit_decimation", "--decimation"}, {"/outputs/poincare_elements", "--poincare"}};
  for (const auto& [p, flag] : map) {
    if (pointer.rfind(p, 0) == 0) return flag;
  }
  return pointer;
}

}  // namespace

std::optional<std::string> read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::cerr << "rotordem: cannot read " << path << ": " << std::strerror(errno) << "\n";
    return std::nullopt;
  }
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void print_issues(const std::string& file, const std::vector<api::Issue>& issues,
                  const char* kind) {
  for (const api::Issue& e : issues) {
    std::cerr << file << ": " << kind << ": " << (e.pointer.empty() ? "/" : e.pointer) << ": "
              << e.message << "\n";
  }
}

bool report_usage_errors(const std::vector<std::string>& errors, const char* command) {
  if (errors.empty()) return false;
  for (const std::string& e : errors) std::cerr << "rotordem " << command << ": " << e << "\n";
  std::cerr << "Try `rotordem " << command << " --help`.\n";
  return true;
}

std::optional<api::LoadResult<core::Scene>> load_scene_file(const std::string& path) {
  const auto text = read_text_file(path);
  if (!text) return std::nullopt;
  api::LoadResult<core::Scene> scene = api::load_scene_text(*text);
  print_issues(path, scene.warnings, "warning");
  if (!scene.ok()) {
    print_issues(path, scene.errors, "error");
    return std::nullopt;
  }
  return scene;
}

int simulate_main(int argc, char** argv) {
  const std::string synopsis =
      "rotordem simulate SCENE.json [--rpm N] [--revolutions R] [--discard D] "
      "[--out FILE.h5|FILE.json] [options]";
  ParsedArgs args = parse_args(argc, argv, 2, simulate_options());
  if (args.help) {
    std::cout << usage(synopsis,
                       "Runs one scene at one speed and prints a one-line JSON summary (status, "
                       "steps, dt, wall time, max orbit radius, impacts). With --out the orbits, "
                       "every contact's normal and tangential force with its stick/slip phase, "
                       "the oil-film forces and the once-per-revolution samples are written.",
                       simulate_options());
    return kExitOk;
  }
  if (args.positional.size() != 1) args.errors.push_back("expected exactly one SCENE.json");
  const auto out_path = args.get("out");
  if (out_path && !(out_path->ends_with(".h5") || out_path->ends_with(".json"))) {
    args.errors.push_back("--out: the file name must end in .h5 or .json, got \"" + *out_path + "\"");
  }
  if (report_usage_errors(args.errors, "simulate")) return kExitUsage;
  const std::string& scene_path = args.positional[0];
  const std::optional<api::LoadResult<core::Scene>> loaded = load_scene_file(scene_path);
  if (!loaded) return kExitInvalidInput;
  const api::LoadResult<core::Scene>& scene = *loaded;

  // Flags -> a RunConfig document, validated by the same code as a job's numerics.
  nlohmann::json doc = nlohmann::json::object();
  nlohmann::json outputs = nlohmann::json::object();
  auto put_number = [&](const char* flag, nlohmann::json& target, const char* field) {
    if (auto v = args.number(flag)) target[field] = *v;
  };
  put_number("rpm", doc, "speed_rpm");
  put_number("revolutions", doc, "revolutions");
  put_number("discard", doc, "discard_revolutions");
  put_number("duration", doc, "duration");
  put_number("dt", doc, "dt");
  put_number("safety", doc, "safety_factor");
  put_number("section-phase", doc, "section_phase");
  put_number("tolerance", doc, "tolerance");
  if (auto v = args.integer("steps-per-rev", 1)) doc["steps_per_revolution"] = *v;
  if (auto v = args.get("integrator")) doc["integrator"] = *v;
  const std::optional<double> reduction_hz = args.number("shaft-reduction");
  if (reduction_hz && !(std::isfinite(*reduction_hz) && *reduction_hz > 0.0)) {
    args.errors.push_back("--shaft-reduction: the cutoff must be a frequency > 0 Hz, got " +
                          std::to_string(*reduction_hz));
  }
  if (reduction_hz && args.get("integrator") == std::optional<std::string>("bdf")) {
    args.errors.push_back(
        "--shaft-reduction: not with --integrator bdf (its Jacobian assumes a diagonal mass; "
        "use automatic, leapfrog, rk4 or dopri5)");
  }
  if (auto v = args.integer("decimation", 1)) outputs["orbit_decimation"] = *v;
  outputs["orbit_elements"] = element_list(args.get("orbit").value_or("all"), *scene.value);
  outputs["poincare_elements"] = element_list(args.get("poincare").value_or("all"), *scene.value);
  outputs["contact_forces"] = !args.has("no-contacts");
  outputs["bearing_forces"] = !args.has("no-bearings");
  doc["outputs"] = outputs;
  if (!args.errors.empty()) {
    for (const std::string& e : args.errors) std::cerr << "rotordem simulate: " << e << "\n";
    return kExitUsage;
  }
  const api::LoadResult<core::RunConfig> cfg = api::parse_run_config(doc, &*scene.value);
  if (!cfg.ok()) {
    for (const api::Issue& e : cfg.errors) {
      std::cerr << "rotordem simulate: " << flag_of(e.pointer) << ": " << e.message << "\n";
    }
    return kExitInvalidInput;
  }

  std::shared_ptr<const core::Model> model = scene.model;
  if (reduction_hz) {
    try {
      model = std::make_shared<const core::Model>(core::reduce_shafts(*model, {*reduction_hz}));
    } catch (const std::invalid_argument& e) {
      std::cerr << "rotordem simulate: --shaft-reduction: " << e.what() << "\n";
      return kExitInvalidInput;
    }
  }
  const core::RunResult result = core::simulate(*model, *cfg.value);

  // A run stopped at a step limit did not finish either: the same exit code as a divergence,
  // its status and reason say which.
  int code = result.status == core::RunStatus::diverged || result.status == core::RunStatus::step_limit
                 ? kExitDiverged
                 : kExitOk;
  if (out_path) {
    try {
      if (out_path->ends_with(".h5")) {
        api::write_run_file(*out_path, *scene.value, result);
      } else {
        nlohmann::json all = {{"scene", api::scene_to_json(*scene.value)},
                              {"summary", api::run_summary_to_json(result)},
                              {"series", api::run_series_to_json(result)}};
        const std::string tmp = *out_path + ".tmp";
        {
          std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
          f << all.dump() << "\n";
          f.close();  // the buffered tail is written here: check it too
          if (!f) {
            std::filesystem::remove(tmp);
            throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
          }
        }
        std::filesystem::rename(tmp, *out_path);
      }
    } catch (const std::exception& e) {
      std::cerr << "rotordem simulate: cannot write " << *out_path << ": " << e.what() << "\n";
      code = kExitOutput;
    }
  }

  double max_radius = 0.0;
  nlohmann::json radii = nlohmann::json::object();
  for (const core::ElementExtremes& x : result.extremes) {
    radii[x.element] = x.max_radius;
    max_radius = std::max(max_radius, x.max_radius);
  }
  std::int64_t impacts = 0;
  for (const core::RubStats& r : result.rub) impacts += r.impacts;
  nlohmann::json line = {{"status", std::string(api::to_string(result.status))},
                         {"integrator", core::integrator_name(result.integrator)},
                         {"integrator_reason", result.integrator_reason},
                         {"speed_rpm", result.speed_rpm},
                         {"steps", result.steps},
                         {"dt_s", result.dt},
                         {"steps_per_revolution", result.steps_per_revolution},
                         {"step_limited_by", result.step_limited_by},
                         {"resolution_error", result.resolution_error},
                         {"wall_time_s", result.wall_time_s},
                         {"max_orbit_radius_m", max_radius},
                         {"orbit_radius_m", radii},
                         {"impacts", impacts},
                         {"warnings", result.warnings}};
  if (result.status == core::RunStatus::diverged || result.status == core::RunStatus::step_limit) {
    line["divergence"] = {{"time_s", result.divergence.time},
                          {"revolution", result.divergence.revolution},
                          {"element", result.divergence.element},
                          {"reason", result.divergence.reason},
                          {"suggested_dt_s", result.divergence.suggested_dt}};
  }
  if (model->reduction.active) {
    const core::ShaftReductionInfo& info = model->reduction;
    line["shaft_reduction"] = {{"cutoff_hz", info.cutoff_hz},
                               {"lateral_modes", info.lateral_modes},
                               {"torsion_modes", info.torsion_modes},
                               {"lateral_kept_max_hz", info.lateral_kept_max_hz},
                               {"lateral_dropped_min_hz", info.lateral_dropped_min_hz},
                               {"torsion_kept_max_hz", info.torsion_kept_max_hz},
                               {"torsion_dropped_min_hz", info.torsion_dropped_min_hz},
                               {"removed_nodes", info.removed_nodes},
                               {"num_dof", model->num_dof},
                               {"full_num_dof", info.full_num_dof}};
  }
  if (out_path && code != kExitOutput) line["out"] = *out_path;
  std::cout << line.dump() << std::endl;
  return code;
}

}  // namespace rotordem::cli
