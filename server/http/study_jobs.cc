#include "server/http/study_jobs.h"

#include "api/study_job.h"
#include "server/http/result_files.h"

namespace rotordem::server {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string format_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

}  // namespace

StudyAdmission admit_study_job(const json& doc, const JobLimitsConfig& limits) {
  StudyAdmission out;
  api::LoadResult<api::StudyJob> loaded = api::load_study_job(doc);
  if (!loaded.ok()) {
    const api::Issue& first = loaded.errors.front();
    Problem p = make_problem(
        "invalid-job", "the job document has " + std::to_string(loaded.errors.size()) +
                           (loaded.errors.size() == 1 ? " error" : " errors") + ", first " +
                           (first.pointer.empty() ? std::string("(document)") : first.pointer) +
                           ": " + first.message);
    p.extensions["errors"] = issues_json(loaded.errors);
    out.problem = std::move(p);
    return out;
  }
  const api::StudyCost cost = api::estimate_study_cost(*loaded.value, *loaded.model);
  out.cost = {{"speeds", cost.speeds},
              {"revolutions", cost.revolutions},
              {"steps", cost.steps},
              {"output_points", 0},
              {"estimated_seconds", cost.estimated_seconds}};
  json errors = json::array();
  const auto check = [&](const char* limit, const char* what, double value, double maximum) {
    if (maximum > 0.0 && value > maximum) {
      errors.push_back({{"limit", limit},
                        {"value", value},
                        {"maximum", maximum},
                        {"message", format_number(value) + " " + what + ", more than the " +
                                        limit + " of " + format_number(maximum)}});
    }
  };
  check("max_revolutions", "revolutions", cost.revolutions, limits.max_revolutions);
  check("max_steps", "integration steps", cost.steps, limits.max_steps);
  check("max_estimated_seconds", "seconds (estimated)", cost.estimated_seconds,
        limits.max_estimated_seconds);
  if (!errors.empty()) {
    std::string detail = "the job exceeds the server's limits: it needs ";
    for (std::size_t i = 0; i < errors.size(); ++i) {
      detail += (i == 0 ? "" : "; ") + errors[i]["message"].get<std::string>();
    }
    Problem p = make_problem("limit-exceeded", detail);
    p.extensions["errors"] = errors;
    p.extensions["cost"] = out.cost;
    out.problem = std::move(p);
    return out;
  }
  out.name = loaded.value->name;
  out.warnings = loaded.warnings;
  return out;
}

JobOutcome run_study_job(const std::string& id, const json& doc, const fs::path& directory,
                         const std::atomic<bool>& cancel,
                         const std::function<void(double, double)>& progress) {
  JobOutcome outcome;
  api::LoadResult<api::StudyJob> loaded = api::load_study_job(doc);
  if (!loaded.ok()) {
    outcome.state = JobState::failed;
    outcome.error_reason = "the stored job document can no longer be loaded: " +
                           loaded.errors.front().pointer + ": " + loaded.errors.front().message;
    outcome.error_details_json = json_text(issues_json(loaded.errors));
    return outcome;
  }
  api::StudyHooks hooks;
  hooks.cancel = &cancel;
  hooks.progress = progress;
  api::StudyOutcome r = api::run_study(*loaded.value, *loaded.model, hooks);
  outcome.steps = r.steps;
  if (r.cancelled) {
    outcome.state = JobState::cancelled;
    outcome.error_reason = "cancelled on request";
    return outcome;
  }
  if (r.failed) {
    outcome.state = JobState::failed;
    outcome.error_reason = "the job failed while running: " + r.reason;
    return outcome;
  }
  fs::create_directories(directory);
  const fs::path result_file = directory / kResultFileName;
  api::write_study_hdf5(result_file, doc, *loaded.value, r.result);
  write_result_documents(directory, result_document(id, r.result));
  outcome.state = JobState::succeeded;
  outcome.result_bytes = static_cast<std::int64_t>(fs::file_size(result_file));
  outcome.speeds_done = 1;
  return outcome;
}

}  // namespace rotordem::server
