// rotordem sweep JOB.json [--rpm LIST|FROM:TO:STEP] [--out FILE.h5|FILE.json] [--threads N]
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>

#include <nlohmann/json.hpp>

#include "api/job_json.h"
#include "api/json_text.h"
#include "api/scene_json.h"
#include "api/sweep_output.h"
#include "core/study/sweep.h"
#include "server/cli_args.h"
#include "server/cli_commands.h"

namespace rotordem::cli {


namespace {

const std::vector<OptionSpec>& sweep_options() {
  static const std::vector<OptionSpec> specs = {
      {"rpm", "LIST|FROM:TO:STEP", "speeds [rpm], overriding the job's sweep (e.g. 3000,4600 or 3000:8000:10)"},
      {"out", "FILE", "write the results: .h5 (everything, see api/HDF5_LAYOUT.md) or .json (summary)"},
      {"threads", "N", "worker threads for a cold sweep (default: one per core)"},
      {"start", "MODE", "cold | continuation, overriding the job"},
      {"direction", "DIR", "up | down, overriding the job"},
      {"quiet", "", "no progress on stderr (default: a bar redrawn in place when stderr is a "
                    "terminal, else one line per 10 % of the speeds)"},
  };
  return specs;
}

// "--rpm" text -> the job's "sweep" speeds; false (with a message) when malformed.
bool apply_rpm(const std::string& text, nlohmann::json& sweep, std::vector<std::string>& errors) {
  const std::vector<std::string> colon = [&] {
    std::vector<std::string> parts;
    std::string cur;
    for (char c : text) {
      if (c == ':') {
        parts.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    parts.push_back(cur);
    return parts;
  }();
  auto number = [&](const std::string& s, double* v) {
    char* end = nullptr;
    *v = std::strtod(s.c_str(), &end);
    return !s.empty() && *end == '\0' && std::isfinite(*v);
  };
  sweep.erase("speeds_rpm");
  sweep.erase("range_rpm");
  if (colon.size() == 3) {
    double from = 0, to = 0, step = 0;
    if (!number(colon[0], &from) || !number(colon[1], &to) || !number(colon[2], &step)) {
      errors.push_back("--rpm: FROM:TO:STEP must be three numbers, got \"" + text + "\"");
      return false;
    }
    sweep["range_rpm"] = {{"from", from}, {"to", to}, {"step", step}};
    return true;
  }
  if (colon.size() != 1) {
    errors.push_back("--rpm: expected a comma list or FROM:TO:STEP, got \"" + text + "\"");
    return false;
  }
  nlohmann::json list = nlohmann::json::array();
  for (const std::string& item : split_list(text)) {
    double v = 0;
    if (!number(item, &v)) {
      errors.push_back("--rpm: \"" + item + "\" is not a number");
      return false;
    }
    list.push_back(v);
  }
  sweep["speeds_rpm"] = list;
  return true;
}

// Progress on stderr. On a terminal: one bar redrawn in place with '\r', at most every
// kRedraw seconds (and at the end). Anywhere else (a log file, a pipe): a plain line each time
// another 10 % of the speeds is done, so a log gets about ten lines, not a frame per speed.
class ProgressBar {
 public:
  enum class Mode { none, bar, lines };
  explicit ProgressBar(Mode mode) : mode_(mode), start_(std::chrono::steady_clock::now()) {}

  void update(int done, int total, double rpm) {
    if (mode_ == Mode::none) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = done > 0 ? elapsed * (total - done) / done : 0.0;
    switch (mode_) {
      case Mode::none:
        return;
      case Mode::bar:
        if (done < total && std::chrono::duration<double>(now - last_).count() < kRedraw) return;
        last_ = now;
        bar(done, total, rpm, elapsed, eta);
        return;
      case Mode::lines: {
        const int decile = total > 0 ? done * kLines / total : kLines;
        if (decile <= last_decile_ && done < total) return;
        last_decile_ = decile;
        std::cerr << "rotordem sweep: " << done << "/" << total << " speeds ("
                  << (total > 0 ? 100 * done / total : 100) << " %), last " << std::fixed
                  << std::setprecision(0) << rpm << " rpm, " << std::setprecision(1) << elapsed
                  << " s elapsed, ~" << eta << " s left" << std::defaultfloat
                  << std::setprecision(6) << std::endl;
        return;
      }
    }
  }

 private:
  static constexpr double kRedraw = 0.1;  // [s] between redraws of the bar
  static constexpr int kLines = 10;       // lines per sweep when not on a terminal

  void bar(int done, int total, double rpm, double elapsed, double eta) {
    constexpr int kWidth = 30;
    const int filled = total > 0 ? done * kWidth / total : kWidth;
    std::cerr << "\r[" << std::string(filled, '#') << std::string(kWidth - filled, '.') << "] "
              << done << "/" << total << " speeds, last " << std::fixed << std::setprecision(0)
              << rpm << " rpm, " << std::setprecision(1) << elapsed << " s elapsed, ~" << eta
              << " s left   " << std::defaultfloat << std::setprecision(6) << std::flush;
    if (done == total) std::cerr << "\n";
  }

  Mode mode_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_{};
  int last_decile_ = 0;
  std::mutex mutex_;
};

ProgressBar::Mode progress_mode(bool quiet) {
  if (quiet) return ProgressBar::Mode::none;
  return ::isatty(STDERR_FILENO) == 1 ? ProgressBar::Mode::bar : ProgressBar::Mode::lines;
}

}  // namespace

int sweep_main(int argc, char** argv) {
  const std::string synopsis =
      "rotordem sweep JOB.json [--rpm LIST|FROM:TO:STEP] [--out FILE.h5|FILE.json] [--threads N]";
  ParsedArgs args = parse_args(argc, argv, 2, sweep_options());
  if (args.help) {
    std::cout << usage(synopsis,
                       "Runs a job (scene + sweep + run length + outputs + analysis, see "
                       "api/schema/job.schema.json) over its speeds, in parallel across cores for "
                       "a cold sweep, with progress on stderr (a bar on a terminal, a line per 10 % of "
                       "the speeds otherwise). Each speed is classified as "
                       "period-N, quasi-periodic, chaotic or diverged with its evidence. Without "
                       "--out the JSON summary goes to stdout.",
                       sweep_options());
    return kExitOk;
  }
  if (args.positional.size() != 1) args.errors.push_back("expected exactly one JOB.json");
  const auto out_path = args.get("out");
  if (out_path && !(out_path->ends_with(".h5") || out_path->ends_with(".json"))) {
    args.errors.push_back("--out: the file name must end in .h5 or .json, got \"" + *out_path + "\"");
  }
  const auto threads = args.integer("threads", 1);
  if (report_usage_errors(args.errors, "sweep")) return kExitUsage;
  const std::string& job_path = args.positional[0];
  const auto text = read_text_file(job_path);
  if (!text) return kExitInvalidInput;
  std::vector<api::Issue> syntax;
  std::optional<nlohmann::json> doc = api::parse_json_text(*text, syntax);
  if (!doc) {
    print_issues(job_path, syntax, "error");
    return kExitInvalidInput;
  }
  if (doc->is_object()) {
    nlohmann::json& sweep = (*doc)["sweep"];
    if (!sweep.is_object()) sweep = nlohmann::json::object();
    if (auto rpm = args.get("rpm"); rpm && !apply_rpm(*rpm, sweep, args.errors)) {
      for (const std::string& e : args.errors) std::cerr << "rotordem sweep: " << e << "\n";
      return kExitUsage;
    }
    if (auto v = args.get("start")) sweep["start"] = *v;
    if (auto v = args.get("direction")) sweep["direction"] = *v;
  }
  const api::LoadResult<core::JobDesc> job = api::load_job(*doc);
  print_issues(job_path, job.warnings, "warning");
  if (!job.ok()) {
    print_issues(job_path, job.errors, "error");
    return kExitInvalidInput;
  }

  ProgressBar bar(progress_mode(args.has("quiet")));
  core::SweepHooks hooks;
  hooks.progress = [&](int done, int total, double rpm) { bar.update(done, total, rpm); };
  const core::SweepResult result = core::run_sweep(*job.value, job.model, threads.value_or(0), hooks);

  const nlohmann::json summary = api::sweep_summary_json(*job.value, result);
  int code = kExitOk;
  for (const core::SpeedResult& s : result.speeds) {
    if (s.run.status == core::RunStatus::diverged) code = kExitDiverged;
  }
  if (!out_path) {
    std::cout << summary.dump(2) << std::endl;
    return code;
  }
  try {
    if (out_path->ends_with(".h5")) {
      api::write_sweep_hdf5(*out_path, *doc, *job.value, result);
    } else {
      const std::string tmp = *out_path + ".tmp";
      {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        f << summary.dump(2) << "\n";
        f.close();  // the buffered tail is written here: check it too
        if (!f) {
          std::filesystem::remove(tmp);
          throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
        }
      }
      std::filesystem::rename(tmp, *out_path);
    }
  } catch (const std::exception& e) {
    std::cerr << "rotordem sweep: cannot write " << *out_path << ": " << e.what() << "\n";
    return kExitOutput;
  }
  // A short line on stdout: counts per regime.
  std::map<std::string, int> regimes;
  for (const core::SpeedResult& s : result.speeds) ++regimes[s.classification.regime.empty() ? "unclassified" : s.classification.regime];
  nlohmann::json line = {{"speeds", result.speeds.size()}, {"threads", result.threads},
                         {"wall_time_s", result.wall_time_s}, {"regimes", regimes},
                         {"out", *out_path}};
  std::cout << line.dump() << std::endl;
  return code;
}

int validate_main(int argc, char** argv) {
  ParsedArgs args = parse_args(argc, argv, 2, {});
  if (args.help) {
    std::cout << usage("rotordem validate FILE.json",
                       "Checks a scene document or a job document (one with a \"scene\" member) "
                       "and prints every error with its JSON Pointer. Exit 0 when valid.",
                       {});
    return kExitOk;
  }
  if (args.positional.size() != 1 || !args.errors.empty()) {
    for (const std::string& e : args.errors) std::cerr << "rotordem validate: " << e << "\n";
    std::cerr << "Usage: rotordem validate FILE.json\n";
    return kExitUsage;
  }
  const std::string& path = args.positional[0];
  const auto text = read_text_file(path);
  if (!text) return kExitInvalidInput;
  std::vector<api::Issue> syntax;
  std::optional<nlohmann::json> doc = api::parse_json_text(*text, syntax);
  if (!doc) {
    print_issues(path, syntax, "error");
    return kExitInvalidInput;
  }
  const bool is_job = doc->is_object() && doc->contains("scene");
  std::vector<api::Issue> errors, warnings;
  if (is_job) {
    const auto r = api::load_job(*doc);
    errors = r.errors;
    warnings = r.warnings;
  } else {
    const auto r = api::load_scene(*doc);
    errors = r.errors;
    warnings = r.warnings;
  }
  print_issues(path, warnings, "warning");
  print_issues(path, errors, "error");
  if (!errors.empty()) return kExitInvalidInput;
  std::cout << path << ": valid " << (is_job ? "job" : "scene") << "\n";
  return kExitOk;
}

}  // namespace rotordem::cli
