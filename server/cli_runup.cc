// rotordem runup SCENE.json --from RPM --to RPM --rate RPM_PER_S [options]: one transient
// through the speed range at constant angular acceleration (a coast-down is a negative rate),
// order tracking of the response (Bode / polar data) and its waterfall (core/study/runup.h).
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/study_json.h"
#include "core/study/runup.h"
#include "server/cli_args.h"
#include "server/cli_commands.h"

namespace rotordem::cli {

int runup_main(int argc, char** argv);

namespace {

const std::vector<OptionSpec>& runup_options() {
  static const std::vector<OptionSpec> specs = {
      {"from", "RPM", "start speed [rpm] > 0 (required)"},
      {"to", "RPM", "end speed [rpm] > 0, != --from (required)"},
      {"rate", "RPM_PER_S", "drive acceleration [rpm/s]: > 0 for a run-up (to > from), < 0 for "
                            "a coast-down (required)"},
      {"orders", "K,K,...", "orders of the running speed to track (default 1); each a multiple "
                            "of 1 / --window"},
      {"elements", "A,B,...", "elements whose x and y are tracked (default: every moving one)"},
      {"steps-per-rev", "N", "RK4 steps per revolution at the highest speed (default 400)"},
      {"settle", "N", "revolutions at the start speed before the ramp (default 200)"},
      {"samples-per-rev", "N", "angle-domain samples per revolution (default 64)"},
      {"window", "N", "revolutions per order-tracking window (default 8)"},
      {"hop", "N", "revolutions between window starts (default 2)"},
      {"waterfall-max-order", "K", "highest order in the waterfall (default 4)"},
      {"out", "FILE", "write the JSON there instead of stdout"},
      {"compact", "", "one-line JSON instead of indented"},
  };
  return specs;
}

}  // namespace

int runup_main(int argc, char** argv) {
  const std::string synopsis =
      "rotordem runup SCENE.json --from RPM --to RPM --rate RPM_PER_S [options]";
  ParsedArgs args = parse_args(argc, argv, 2, runup_options());
  if (args.help) {
    std::cout << usage(
        synopsis,
        "Runs the scene through the speed range at a constant drive acceleration (RK4, fixed "
        "steps, oil films and rub contacts in the loop) after settling at the start speed, and "
        "tracks the orders of the running speed: the response of each channel resampled at "
        "equal shaft-angle increments and a Hann-windowed DFT per window of --window "
        "revolutions gives the amplitude and phase of each order against speed (Bode and polar "
        "plots) and the waterfall of order spectra. A coast-down is a negative --rate.",
        runup_options());
    return kExitOk;
  }
  if (args.positional.size() != 1) args.errors.push_back("expected exactly one SCENE.json");
  const std::optional<double> from = args.number("from");
  const std::optional<double> to = args.number("to");
  const std::optional<double> rate = args.number("rate");
  if (!args.has("from")) args.errors.push_back("--from: required (start speed in rpm)");
  if (!args.has("to")) args.errors.push_back("--to: required (end speed in rpm)");
  if (!args.has("rate")) args.errors.push_back("--rate: required (acceleration in rpm/s)");
  core::RunupOptions o;
  if (const auto list = args.get("orders")) {
    o.orders.clear();
    for (const std::string& item : split_list(*list)) {
      try {
        std::size_t used = 0;
        o.orders.push_back(std::stod(item, &used));
        if (used != item.size()) throw std::invalid_argument(item);
      } catch (const std::exception&) {
        args.errors.push_back("--orders: \"" + item + "\" is not a number");
      }
    }
  }
  if (const auto list = args.get("elements")) o.elements = split_list(*list);
  const std::optional<int> steps = args.integer("steps-per-rev", 8);
  const std::optional<int> settle = args.integer("settle", 0);
  const std::optional<int> spr = args.integer("samples-per-rev", 8);
  const std::optional<int> window = args.integer("window", 1);
  const std::optional<int> hop = args.integer("hop", 1);
  const std::optional<double> wmax = args.number("waterfall-max-order");
  if (report_usage_errors(args.errors, "runup")) return kExitUsage;
  o.from_rpm = *from;
  o.to_rpm = *to;
  o.rate_rpm_per_s = *rate;
  o.steps_per_revolution = steps.value_or(o.steps_per_revolution);
  o.settle_revolutions = settle.value_or(o.settle_revolutions);
  o.samples_per_revolution = spr.value_or(o.samples_per_revolution);
  o.window_revolutions = window.value_or(o.window_revolutions);
  o.hop_revolutions = hop.value_or(o.hop_revolutions);
  o.waterfall_max_order = wmax.value_or(o.waterfall_max_order);

  const std::string& path = args.positional[0];
  const std::optional<api::LoadResult<core::Scene>> loaded = load_scene_file(path);
  if (!loaded) return kExitInvalidInput;
  const core::Model& model = *loaded->model;
  try {
    core::check_runup_options(model, o);
  } catch (const std::invalid_argument& e) {
    // The core names the job fields; say the CLI's option instead.
    static const std::vector<std::pair<std::string, std::string>> kNames = {
        {"from_rpm", "--from"}, {"to_rpm", "--to"}, {"rate_rpm_per_s", "--rate"},
        {"orders", "--orders"}, {"elements", "--elements"},
        {"steps_per_revolution", "--steps-per-rev"}, {"settle_revolutions", "--settle"},
        {"samples_per_revolution", "--samples-per-rev"}, {"window_revolutions", "--window"},
        {"hop_revolutions", "--hop"}, {"waterfall_max_order", "--waterfall-max-order"}};
    std::string message = e.what();
    for (const auto& [field, option] : kNames) {
      if (message.rfind(field, 0) == 0) {
        message = option + message.substr(field.size());
        break;
      }
    }
    std::cerr << "rotordem runup: " << message << "\n";
    return kExitUsage;
  }
  const core::RunupResult r = core::runup(model, o);
  const nlohmann::json out = api::runup_to_json(o, r);
  const std::string body = args.has("compact") ? out.dump() : out.dump(2);
  if (const auto file = args.get("out")) {
    std::ofstream f(*file);
    f << body << "\n";
    if (!f) {
      std::cerr << "rotordem runup: --out: cannot write " << *file << "\n";
      return kExitOutput;
    }
  } else {
    std::cout << body << std::endl;
  }
  for (const std::string& w : r.warnings) std::cerr << "rotordem runup: warning: " << w << "\n";
  if (r.status != core::RunupResult::Status::completed) {
    std::cerr << "rotordem runup: " << core::to_string(r.status) << ": " << r.reason << "\n";
    return kExitDiverged;
  }
  return kExitOk;
}

}  // namespace rotordem::cli
