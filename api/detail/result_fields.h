// The columns and scalar fields of a core::RunResult with their units: one table for the JSON
// and the HDF5 writers, so that names and units agree between the two formats.
//
// Each for_each_*() calls f(name, unit, value) in a fixed order. Units are SI ("-" for
// dimensionless, "" for text).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "api/enum_names.h"
#include "core/run/integrators/traits.h"
#include "core/run/run.h"
#include "core/run/series.h"

namespace rotordem::api::detail {

// f(name, unit, values) for every column of a series, in the order of the registry
// (core/run/series.h), which holds the names and units.
template <class S, class F>
void for_each_column(const S& series, F&& f) {
  core::for_each_column(series, [&](const core::ColumnInfo& column, const auto& values) {
    f(column.name, column.unit, values);
  });
}

// names[code] is the name of core::ContactPhase code `code` (the codes are 0, 1, 2, ...).
inline std::vector<std::string_view> contact_phase_codes() {
  const auto& table = EnumNames<core::ContactPhase>::kNames;
  std::vector<std::string_view> names(table.size());
  for (const auto& [phase, name] : table) names.at(static_cast<std::size_t>(phase)) = name;
  return names;
}

// The names of the codes of a coded column (empty for a plain one).
inline std::vector<std::string_view> column_codes(core::ColumnCodes codes) {
  switch (codes) {
    case core::ColumnCodes::none:
      return {};
    case core::ColumnCodes::contact_phase:
      return contact_phase_codes();
  }
  return {};
}

template <class F>
void for_each_field(const core::RubStats& r, F&& f) {
  f("impacts", "-", r.impacts);
  f("impacts_per_revolution", "-", r.impacts_per_revolution);
  f("contact_time_fraction", "-", r.contact_time_fraction);
  f("sliding_fraction", "-", r.sliding_fraction);
  f("peak_normal_force", "N", r.peak_normal_force);
  f("mean_impulse_per_impact", "N s", r.mean_impulse_per_impact);
  f("peak_penetration", "m", r.peak_penetration);
}

template <class F>
void for_each_field(const core::ElementExtremes& e, F&& f) {
  f("max_radius", "m", e.max_radius);
  f("min_x", "m", e.min_x);
  f("max_x", "m", e.max_x);
  f("min_y", "m", e.min_y);
  f("max_y", "m", e.max_y);
}

template <class F>
void for_each_field(const core::Divergence& d, F&& f) {
  f("time", "s", d.time);
  f("revolution", "-", d.revolution);
  f("element", "", d.element);
  f("reason", "", d.reason);
  f("suggested_dt", "s", d.suggested_dt);
}

// The run's scalars (status and integrator as their names).
template <class F>
void for_each_summary_field(const core::RunResult& r, F&& f) {
  f("status", "", std::string(to_string(r.status)));
  f("integrator", "", std::string(core::integrator_traits(r.integrator).name));
  f("integrator_reason", "", r.integrator_reason);
  f("resolution_error", "length scale", r.resolution_error);
  f("speed_rpm", "rpm", r.speed_rpm);
  f("dt", "s", r.dt);
  f("steps_per_revolution", "-", r.steps_per_revolution);
  f("step_limited_by", "", r.step_limited_by);
  f("steps", "-", r.steps);
  f("force_evaluations", "-", r.force_evaluations);
  f("record_start_time", "s", r.record_start_time);
  f("end_time", "s", r.end_time);
  f("wall_time_s", "s", r.wall_time_s);
}

}  // namespace rotordem::api::detail
