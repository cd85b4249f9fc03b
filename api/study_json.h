// JSON of the speed-range analyses that are not sweeps: run-up / coast-down (core/study/runup.h).
// One writer for the CLI (`rotordem runup`) and the server's `runup` job kind.
#pragma once

#include <nlohmann/json.hpp>

#include "core/study/runup.h"

namespace rotordem::api {

// {status, reason?, from_rpm, to_rpm, rate_rpm_per_s, method{...}, channels, orders[{channel,
// order, peak_amplitude_m, peak_speed_rpm}], windows{speed_rpm, time_s}, order_tracks[{channel,
// order, amplitude_m, phase_deg}], waterfall{orders, amplitude_m[window][channel][bin]},
// warnings}; see api/openapi.json (RunupResult).
nlohmann::json runup_to_json(const core::RunupOptions& options, const core::RunupResult& result);

}  // namespace rotordem::api
