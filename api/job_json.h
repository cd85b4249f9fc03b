// Job JSON -> core::JobDesc, and a single run's configuration (rotordem simulate) -> RunConfig.
//
// Job document (schema: api/schema/job.schema.json):
//   {"name", "description"?, "scene": {...a scene document...},
//    "sweep": {"speeds_rpm": [...]} or {"range_rpm": {"from", "to", "step"}},
//             plus "start": "cold"|"continuation", "direction": "up"|"down",
//    "run": RunLengthDesc, "numerics": RunConfig numerics + "outputs", "analysis": AnalysisDesc}
// Pointers are into the job document (/scene/elements/0/mass, /sweep/range_rpm/step).
//
// SweepDesc::speeds_rpm comes out in run order: ascending for direction up, descending for
// down, for a range and for an explicit list alike (a list is sorted; duplicates are errors).
// A runner iterates it as it is and never reorders it.
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>
#include <vector>

#include "api/load_result.h"
#include "core/study/job.h"
#include "core/run/run.h"
#include "core/model/scene.h"

namespace rotordem::api {

inline constexpr int kDefaultMaxSweepSpeeds = 5000;

struct JobLimits {
  int max_speeds = kDefaultMaxSweepSpeeds;  // speeds of one job, after range expansion
};

// Shape, ranges and the sweep (every error); output and analysis element names must exist in
// the scene; then compile() of the scene (errors under /scene), as load_scene() does.
LoadResult<core::JobDesc> load_job(const nlohmann::json& doc, const JobLimits& limits = {});
LoadResult<core::JobDesc> load_job_text(std::string_view text, const JobLimits& limits = {});

// A RunConfig document: speed_rpm, revolutions, discard_revolutions, duration plus the numerics
// fields of a job (integrator, dt, ..., outputs). With `scene`, the output element names must
// exist in it. For `rotordem simulate` (the CLI maps its flags onto these fields).
LoadResult<core::RunConfig> parse_run_config(const nlohmann::json& doc,
                                             const core::Scene* scene = nullptr);

// Number of speeds from, from + step, ..., ending at the grid point nearest to `to` (so `to`
// is included when a grid point lies within half a step of it; a tie ends below `to`):
// ceil((to - from) / step - 1/2) + 1. Requires step > 0 and to >= from.
double speed_range_count(double from, double to, double step);
// The speeds themselves (from + i step, i = 0 .. count - 1, the last one snapped to `to` when
// it differs only by rounding), ascending.
std::vector<double> expand_speed_range(double from, double to, double step);

}  // namespace rotordem::api
