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

template <class S>
json columns(const S& series) {
  json out = json::object();
  detail::for_each_column(series,
                          [&](std::string_view name, std::string_view unit, const auto& values) {
                            out[std::string(name)] = {{"unit", unit}, {"values", values}};
                          });
  return out;
}

json contact_columns(const core::ContactSeries& series) {
  json out = columns(series);
  json codes = json::array();
  for (std::string_view name : detail::contact_phase_codes()) codes.push_back(name);
  out["phase"]["codes"] = std::move(codes);
  return out;
}

template <class S, class Key, class Columns>
json keyed(const std::vector<S>& all, Key key, Columns make_columns) {
  json out = json::object();
  for (const S& series : all) out[key(series)] = make_columns(series);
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
  const auto by_element = [](const auto& s) { return s.element; };
  const auto by_name = [](const auto& s) { return s.name; };
  const auto plain = [](const auto& s) { return columns(s); };
  return {{"orbits", keyed(result.orbits, by_element, plain)},
          {"poincare", keyed(result.poincare, by_element, plain)},
          {"contacts", keyed(result.contacts, by_name, contact_columns)},
          {"bearings", keyed(result.bearings, by_name, plain)}};
}

}  // namespace rotordem::api
