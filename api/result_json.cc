#include "api/result_json.h"

#include <string>
#include <string_view>

#include "api/detail/result_fields.h"

namespace rotordem::api {

namespace {

using nlohmann::json;

// Writes the fields of `item` into `out` and their units into `units`.
template <class T>
void add_fields(const T& item, json& out, json& units) {
  detail::for_each_field(item,
                         [&](std::string_view name, std::string_view unit, const auto& value) {
                           out[std::string(name)] = value;
                           if (!unit.empty()) units[std::string(name)] = unit;
                         });
}

// {column: {"unit", "values"(, "codes")}} of one series, in the registry's order.
template <class S>
json columns(const S& series) {
  json out = json::object();
  core::for_each_column(series, [&](const core::ColumnInfo& column, const auto& values) {
    json entry = {{"unit", column.unit}, {"values", values}};
    const std::vector<std::string_view> codes = detail::column_codes(column.codes);
    if (!codes.empty()) entry["codes"] = codes;
    out[std::string(column.name)] = std::move(entry);
  });
  return out;
}

}  // namespace

json run_summary_to_json(const core::RunResult& result) {
  json out = json::object();
  json units = json::object();
  detail::for_each_summary_field(
      result, [&](std::string_view name, std::string_view unit, const auto& value) {
        out[std::string(name)] = value;
        if (!unit.empty()) units[std::string(name)] = unit;
      });
  if (result.status == core::RunStatus::diverged || result.status == core::RunStatus::step_limit) {
    add_fields(result.divergence, out["divergence"], units["divergence"]);
  }
  out["extremes"] = json::array();
  for (const core::ElementExtremes& e : result.extremes) {
    json item = {{"element", e.element}};
    add_fields(e, item, units["extremes"]);
    out["extremes"].push_back(std::move(item));
  }
  out["rub"] = json::array();
  for (const core::RubStats& r : result.rub) {
    json item = {{"name", r.name}};
    add_fields(r, item, units["rub"]);
    out["rub"].push_back(std::move(item));
  }
  out["warnings"] = result.warnings;
  out["units"] = std::move(units);
  return out;
}

json run_series_to_json(const core::RunResult& result) {
  json out = json::object();
  core::for_each_series(result, [&](const core::SeriesInfo& info, const auto& all) {
    json& kind = out[std::string(info.json_key)] = json::object();
    for (const auto& series : all) kind[core::series_name(series)] = columns(series);
  });
  return out;
}

}  // namespace rotordem::api
