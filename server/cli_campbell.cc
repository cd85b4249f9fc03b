// rotordem modes SCENE.json --rpm FROM:TO:STEP: the Campbell diagram (core/study/campbell.h) as
// JSON: per speed the damped lateral modes (frequency, damping ratio, log decrement, whirl),
// the critical speeds (crossings with the --orders of the running speed) and the stability
// threshold speed.
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/scene_json.h"
#include "api/study_job.h"
#include "core/study/campbell.h"
#include "server/cli_args.h"
#include "server/cli_commands.h"

namespace rotordem::cli {

int campbell_main(ParsedArgs& args, const std::string& grid);

int campbell_main(ParsedArgs& args, const std::string& grid) {
  using nlohmann::json;
  core::CampbellOptions o;
  {
    std::vector<double> v;
    std::size_t start = 0;
    bool ok = true;
    while (ok) {
      const std::size_t colon = grid.find(':', start);
      const std::string part = grid.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
      char* end = nullptr;
      const double x = std::strtod(part.c_str(), &end);
      ok = !part.empty() && *end == '\0';
      v.push_back(x);
      if (colon == std::string::npos) break;
      start = colon + 1;
    }
    if (!ok || v.size() != 3 || !(v[0] > 0.0) || !(v[1] > v[0]) || !(v[2] > 0.0)) {
      args.errors.push_back("--rpm: expected N or FROM:TO:STEP with 0 < FROM < TO and STEP > 0, got \"" + grid + "\"");
    } else {
      o.from_rpm = v[0];
      o.to_rpm = v[1];
      o.step_rpm = v[2];
      if ((v[1] - v[0]) / v[2] > 10000.0) args.errors.push_back("--rpm: more than 10000 speeds");
    }
  }
  if (const auto orders = args.get("orders")) {
    o.orders.clear();
    for (const std::string& s : split_list(*orders)) {
      char* end = nullptr;
      const double k = std::strtod(s.c_str(), &end);
      if (s.empty() || *end != '\0' || !(k > 0.0)) {
        args.errors.push_back("--orders: expected a comma-separated list of orders > 0, got \"" + *orders + "\"");
        break;
      }
      o.orders.push_back(k);
    }
  }
  if (const std::optional<int> mm = args.integer("max-modes", 1)) o.max_modes = *mm;
  if (args.positional.size() != 1) args.errors.push_back("expected exactly one SCENE.json");
  if (report_usage_errors(args.errors, "modes")) return kExitUsage;
  const std::string& path = args.positional[0];
  const std::optional<api::LoadResult<core::Scene>> loaded = load_scene_file(path);
  if (!loaded) return kExitInvalidInput;
  const api::LoadResult<core::Scene>& scene = *loaded;
  if (scene.model->bearings.empty()) {
    std::cerr << "rotordem modes: " << path
              << ": /bearings: a Campbell diagram needs oil-film bearings (without them the "
                 "lateral modes do not depend on the speed)\n";
    return kExitInvalidInput;
  }
  core::CampbellResult r;
  try {
    r = core::campbell(*scene.value, *scene.model, o);
  } catch (const std::exception& e) {
    std::cerr << "rotordem modes: " << path << ": " << e.what() << "\n";
    return kExitInvalidInput;
  }
  const json out = {{"scene", scene.value->name}, {"campbell", api::campbell_json(o, r)}};
  std::cout << (args.has("compact") ? out.dump() : out.dump(2)) << std::endl;
  return kExitOk;
}

}  // namespace rotordem::cli
