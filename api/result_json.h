// core::RunResult -> JSON: a summary (small, for a job status or the CLI) and, separately, the
// columnar series.
//
// Summary: {"status", "integrator", "speed_rpm", "dt", "steps_per_revolution", "steps",
//   "force_evaluations", "record_start_time", "end_time", "wall_time_s",
//   "divergence": {...} (only when status is "diverged"), "extremes": [{"element", ...}],
//   "rub": [{"name", "impacts", ...}], "warnings": [...], "units": {field: unit, ...}}.
// Series: {"orbits": {element: {"t": {"unit": "s", "values": [...]}, "x": ...}},
//   "poincare": {element: {...}}, "contacts": {"inner:outer": {..., "phase": {"unit": "-",
//   "values": [...], "codes": ["separated", "stick", "slip"]}}}, "bearings": {...}}.
// Non-finite values (a diverged run's last samples) are written as null, as JSON has no NaN.
#pragma once

#include <nlohmann/json.hpp>

#include "core/run/run.h"

namespace rotordem::api {

nlohmann::json run_summary_to_json(const core::RunResult& result);
nlohmann::json run_series_to_json(const core::RunResult& result);

}  // namespace rotordem::api
