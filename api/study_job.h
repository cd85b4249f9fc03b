// Study jobs: the analyses over a speed range that are not sweeps, as job documents for
// POST /v1/jobs (and the CLI): "kind": "continuation" | "campbell" | "runup".
//
//   {"kind": "runup", "name": "...", "description"?, "scene": {...},
//    "runup": {from_rpm, to_rpm, rate_rpm_per_s, orders?, elements?, ...}}
//   {"kind": "continuation", ..., "continuation": {from_rpm, to_rpm, period?, step_rpm?, ...}}
//   {"kind": "campbell", ..., "campbell": {from_rpm, to_rpm, step_rpm, orders?, max_modes?, ...}}
//
// A document without "kind" (or with "kind": "sweep") is a sweep job (api/job_json.h). The
// schema is api/schema/study_job.schema.json (from the field tables, as the job's); every error
// has its JSON Pointer. run_study() runs one on a worker thread (never an HTTP thread) and
// polls the cancel flag; write_study_hdf5() writes its result file (api/HDF5_LAYOUT.md,
// "Study files").
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "api/load_result.h"
#include "core/model/scene.h"
#include "core/study/campbell.h"
#include "core/study/runup.h"

namespace rotordem::api {

enum class StudyKind { continuation, campbell, runup };

// The continuation of a period-N orbit in speed (rotordem continue).
struct ContinuationDesc {
  double from_rpm = 0.0, to_rpm = 0.0;
  int period = 1;                   // revolutions per period
  double step_rpm = 25.0;           // initial step as a speed change
  double max_step_rpm = 200.0;
  double tolerance_rpm = 0.01;      // bifurcations located to within this
  int steps_per_revolution = 400;   // RK4 steps of the shooting map
  int warmup_revolutions = 400;
  int max_points = 2000;
  // At each period doubling of the branch, switch onto the period-2N branch born there and
  // trace it too (core::switch_at_period_doubling): `switched_branches` in the result.
  bool switch_at_period_doubling = false;
};

struct StudyJob {
  StudyKind kind = StudyKind::runup;
  std::string name;
  core::Scene scene;
  ContinuationDesc continuation;
  core::CampbellOptions campbell;
  core::RunupOptions runup;
};

std::string_view to_string(StudyKind kind);

// The "kind" of a job document: nullopt for a sweep (absent or "sweep"), else the study kind;
// an unknown kind or a non-string is an error at /kind (then `error` is set).
std::optional<StudyKind> study_kind(const nlohmann::json& doc, std::optional<Issue>& error);

// Every error with its pointer (/runup/orders/1, /scene/elements/0/mass, /kind), the scene
// compiled (errors under /scene); a kind's section is required and the others are errors.
LoadResult<StudyJob> load_study_job(const nlohmann::json& doc);

// A sweep document as load_job reads it: `doc` without its "kind": "sweep" (load_job knows no
// "kind"); any other document unchanged. The text form: unchanged unless it parses to one.
nlohmann::json sweep_document(nlohmann::json doc);
std::string sweep_document(const std::string& text);

nlohmann::json study_job_schema();

// Cost figures for the server's limits: speeds (grid points or 1), revolutions, steps.
struct StudyCost {
  double speeds = 1.0, revolutions = 0.0, steps = 0.0, estimated_seconds = 0.0;
};
StudyCost estimate_study_cost(const StudyJob& job, const core::Model& model);

struct StudyHooks {
  const std::atomic<bool>* cancel = nullptr;
  std::function<void(double fraction, double speed_rpm)> progress;
};

struct StudyOutcome {
  nlohmann::json result;       // the result document (kind, scene, the kind's result)
  bool cancelled = false;
  bool failed = false;         // no result at all (reason says why)
  std::string reason;
  std::int64_t steps = 0;
};

// Runs the study. Never throws for a failed analysis (a diverged run-up is a result with its
// status and reason); throws only for programming errors.
StudyOutcome run_study(const StudyJob& job, const core::Model& model, const StudyHooks& hooks);

// The result file: /job (the document), /scene, and /continuation, /campbell or /runup.
void write_study_hdf5(const std::filesystem::path& path, const nlohmann::json& document,
                      const StudyJob& job, const nlohmann::json& result);

// JSON writers shared with the CLI (rotordem continue / modes --rpm / runup).
nlohmann::json continuation_json(const core::Model& model, const ContinuationDesc& desc,
                                 const std::atomic<bool>* cancel, bool& found_start,
                                 std::string& start_failure);
nlohmann::json campbell_json(const core::CampbellOptions& options, const core::CampbellResult& r);

}  // namespace rotordem::api
