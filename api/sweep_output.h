// Sweep results out: the JSON summary and the HDF5 file of a whole job.
//
// Written by the CLI (`rotordem sweep`) and by the server's workers; the layout of the HDF5
// file is the per-run layout of api/result_hdf5.h (one run group per speed) plus a `sweep`
// group (see api/HDF5_LAYOUT.md).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/study/job.h"
#include "core/study/sweep.h"

namespace rotordem::api {

// One entry per speed: rpm, regime, period, confidence, evidence (period mismatch, clusters,
// spectrum components as fractions of the running speed, LLE, 0-1 K, rotation number, notes),
// run summary (status, divergence, steps, dt, wall time), orbit extremes, rub statistics.
nlohmann::json sweep_summary_json(const core::JobDesc& job, const core::SweepResult& result);

// The entry of one speed in sweep_summary_json["speeds"] (the server stores it as each speed
// finishes, for GET /v1/jobs/{id}/speeds while the job runs).
nlohmann::json speed_summary_json(const core::SpeedResult& speed);

// The whole job as one HDF5 file at `path` (written to a temporary name, fsynced, renamed).
// `job_document` is the job as submitted (stored verbatim in the file).
void write_sweep_hdf5(const std::string& path, const nlohmann::json& job_document,
                      const core::JobDesc& job, const core::SweepResult& result);

}  // namespace rotordem::api
