// The study job kinds (api/study_job.h: continuation, campbell, runup) in the service: what
// JobService::submit checks on an HTTP thread (validation, cost against the limits: no
// simulation) and what a worker thread runs (api::run_study, the result documents and the
// HDF5 file). A sweep document (no "kind", or "kind": "sweep") never comes here.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "api/load_result.h"
#include "server/http/config.h"
#include "server/http/job_store.h"
#include "server/http/problem.h"

namespace rotordem::server {

struct StudyAdmission {
  std::optional<Problem> problem;  // invalid-job (every error with its pointer), limit-exceeded
  std::string name;
  nlohmann::json cost;             // the job resource's `cost`
  std::vector<api::Issue> warnings;
};

// `doc` has a study "kind" (api::study_kind); the kind's own error is reported by the caller.
StudyAdmission admit_study_job(const nlohmann::json& doc, const JobLimitsConfig& limits);

// Runs the stored study document on the calling (worker) thread and writes its files into
// `directory`; the outcome for JobStore::finish. `progress` gets (fraction, speed_rpm).
JobOutcome run_study_job(const std::string& id, const nlohmann::json& doc,
                         const std::filesystem::path& directory,
                         const std::atomic<bool>& cancel,
                         const std::function<void(double, double)>& progress);

}  // namespace rotordem::server
