#include "api/detail/json_fields.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cstdio>
#include <limits>

namespace rotordem::api::detail {

namespace {

constexpr std::size_t kMaxShownStringLength = 40;  // longer strings are cut in messages
constexpr std::size_t kMaxSuggestionDistance = 2;  // edits for a "did you mean" suggestion

void append_escaped(std::string& out, std::string_view key) {
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

bool is_integral(double x) { return std::isfinite(x) && std::floor(x) == x; }

void add_range(json& schema, const Spec& spec) {
  if (spec.min) schema[spec.exclusive_min ? "exclusiveMinimum" : "minimum"] = *spec.min;
  if (spec.max) schema[spec.exclusive_max ? "exclusiveMaximum" : "maximum"] = *spec.max;
}

}  // namespace

std::string child_pointer(std::string_view parent, std::string_view key) {
  std::string out(parent);
  out += '/';
  append_escaped(out, key);
  return out;
}

std::string child_pointer(std::string_view parent, std::size_t index) {
  std::string out(parent);
  out += '/';
  out += std::to_string(index);
  return out;
}

std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

std::string describe_value(const json& j) {
  switch (j.type()) {
    case json::value_t::string: {
      const auto& s = j.get_ref<const std::string&>();
      if (s.size() <= kMaxShownStringLength) return "string \"" + s + "\"";
      return "string \"" + s.substr(0, kMaxShownStringLength) + "...\"";
    }
    case json::value_t::boolean:
      return j.get<bool>() ? "true" : "false";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return "number " + format_number(j.get<double>());
    default:
      return j.type_name();  // "object", "array", "null"
  }
}

std::string description_with_unit(const Spec& spec) {
  std::string out(spec.description);
  if (!spec.unit.empty()) {
    out += " [";
    out += spec.unit;
    out += ']';
  }
  return out;
}

bool in_range(double x, const Spec& spec) {
  if (spec.sentinel && x == *spec.sentinel) return true;
  if (spec.min && (spec.exclusive_min ? !(x > *spec.min) : !(x >= *spec.min))) return false;
  if (spec.max && (spec.exclusive_max ? !(x < *spec.max) : !(x <= *spec.max))) return false;
  return true;
}

std::string range_text(const Spec& spec) {
  std::string out;
  if (spec.min && spec.max) {
    out = std::string("in ") + (spec.exclusive_min ? "(" : "[") + format_number(*spec.min) + ", " +
          format_number(*spec.max) + (spec.exclusive_max ? ")" : "]");
  } else if (spec.min) {
    out = std::string(spec.exclusive_min ? "> " : ">= ") + format_number(*spec.min);
  } else if (spec.max) {
    out = std::string(spec.exclusive_max ? "< " : "<= ") + format_number(*spec.max);
  } else {
    out = "a finite number";
  }
  if (spec.sentinel) out += " or " + format_number(*spec.sentinel);
  return out;
}

std::string unknown_field_message(std::string_view key,
                                  const std::vector<std::string_view>& known) {
  std::string message = "unknown field \"" + std::string(key) + "\"";
  std::string_view best;
  std::size_t best_distance = kMaxSuggestionDistance + 1;
  for (std::string_view candidate : known) {
    const std::size_t d = edit_distance(key, candidate);
    if (d < best_distance) {
      best = candidate;
      best_distance = d;
    }
  }
  if (!best.empty()) return message + "; did you mean \"" + std::string(best) + "\"?";
  message += "; allowed fields: ";
  for (std::size_t i = 0; i < known.size(); ++i) {
    if (i > 0) message += ", ";
    message += known[i];
  }
  return message;
}

json finite_number_ref() { return {{"$ref", "#/$defs/finite_number"}}; }

void add_finite_number_def(json& defs) {
  constexpr double kMax = std::numeric_limits<double>::max();
  defs["finite_number"] = {
      {"description", "A finite number (JSON has no NaN or infinity; 1e999 overflows)"},
      {"type", "number"},
      {"minimum", -kMax},
      {"maximum", kMax}};
}

// ---- Reader ----

void Reader::ignored(std::string_view key, const Spec& /*spec*/) {
  known_.push_back(key);
  const auto it = object_.find(key);
  if (it != object_.end() && !it->is_string()) {
    error(child_pointer(pointer_, key), "must be a string, got " + describe_value(*it));
  }
}

void Reader::exactly_one_of(std::initializer_list<std::string_view> keys) {
  std::size_t present = 0;
  std::string names;
  for (std::string_view key : keys) {
    if (object_.contains(key)) ++present;
    if (!names.empty()) names += ", ";
    names += "\"" + std::string(key) + "\"";
  }
  if (present != 1) {
    error(pointer_, "exactly one of " + names + " is required, got " +
                        (present == 0 ? std::string("none") : std::to_string(present)));
  }
}

void Reader::finish() {
  for (const auto& [key, value] : object_.items()) {
    if (std::find(known_.begin(), known_.end(), key) == known_.end()) {
      error(child_pointer(pointer_, key), unknown_field_message(key, known_));
    }
  }
}

// ---- read_value ----

bool read_value(const json& j, const std::string& pointer, double& out, const Spec& spec,
                std::vector<Issue>& errors) {
  if (!j.is_number()) {
    errors.push_back(
        {pointer, "must be a number (" + range_text(spec) + "), got " + describe_value(j)});
    return false;
  }
  const double x = j.get<double>();
  if (!std::isfinite(x)) {
    errors.push_back({pointer, "must be a finite number, got " + format_number(x)});
    return false;
  }
  if (!in_range(x, spec)) {
    errors.push_back({pointer, "must be " + range_text(spec) + ", got " + format_number(x)});
    return false;
  }
  out = x;
  return true;
}

bool read_value(const json& j, const std::string& pointer, int& out, const Spec& spec,
                std::vector<Issue>& errors) {
  const double x = j.is_number() ? j.get<double>() : 0.0;
  if (!j.is_number() || !is_integral(x)) {
    errors.push_back(
        {pointer, "must be an integer (" + range_text(spec) + "), got " + describe_value(j)});
    return false;
  }
  // The field's own range first, then what an int holds (named with the field's range).
  Spec int_range = spec;
  if (!int_range.min) int_range.min = INT_MIN;
  if (!int_range.max) int_range.max = INT_MAX;
  const Spec* violated = !in_range(x, spec)        ? &spec
                         : !in_range(x, int_range) ? &int_range
                                                   : nullptr;
  if (violated != nullptr) {
    errors.push_back({pointer, "must be " + range_text(*violated) + ", got " + format_number(x)});
    return false;
  }
  out = static_cast<int>(x);
  return true;
}

bool read_value(const json& j, const std::string& pointer, bool& out, const Spec& /*spec*/,
                std::vector<Issue>& errors) {
  if (!j.is_boolean()) {
    errors.push_back({pointer, "must be true or false, got " + describe_value(j)});
    return false;
  }
  out = j.get<bool>();
  return true;
}

bool read_value(const json& j, const std::string& pointer, std::string& out, const Spec& spec,
                std::vector<Issue>& errors) {
  if (!j.is_string()) {
    errors.push_back({pointer, "must be a string, got " + describe_value(j)});
    return false;
  }
  const auto& s = j.get_ref<const std::string&>();
  if ((spec.non_empty || spec.name) && s.empty()) {
    errors.push_back({pointer, "must be a non-empty string, got \"\""});
    return false;
  }
  const bool is_name = spec.name || spec.non_empty;
  const std::size_t max_bytes = is_name ? kMaxNameBytes : kMaxStringBytes;
  if (s.size() > max_bytes) {
    errors.push_back({pointer, "must be at most " + std::to_string(max_bytes) + " bytes long" +
                                   (is_name ? " (a name)" : "") + ", got " +
                                   std::to_string(s.size()) + " bytes"});
    return false;
  }
  if (spec.name && s.find_first_of("/:") != std::string::npos) {
    errors.push_back({pointer, "must be a name without '/' or ':', got " + describe_value(j)});
    return false;
  }
  // NUL ends a C string (HDF5 group names, SQLite text); names carry no control characters.
  const auto control = std::find_if(s.begin(), s.end(), [&](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    return c == 0 || (is_name && (c < 0x20 || c == 0x7f));
  });
  if (control != s.end()) {
    char code[8];
    std::snprintf(code, sizeof code, "U+%04X", static_cast<unsigned>(static_cast<unsigned char>(*control)));
    errors.push_back({pointer, std::string("must not contain ") +
                                   (is_name ? "control characters" : "NUL characters") +
                                   ", got " + code + " at byte " +
                                   std::to_string(control - s.begin())});
    return false;
  }
  out = s;
  return true;
}

bool read_value(const json& j, const std::string& pointer, core::Vec2& out, const Spec& spec,
                std::vector<Issue>& errors) {
  if (!j.is_array() || j.size() != 2) {
    errors.push_back({pointer, "must be an array [x, y] of 2 numbers, got " +
                                   (j.is_array() ? "an array of " + std::to_string(j.size())
                                                 : describe_value(j))});
    return false;
  }
  bool ok = read_value(j[0], child_pointer(pointer, 0), out[0], spec, errors);
  ok = read_value(j[1], child_pointer(pointer, 1), out[1], spec, errors) && ok;
  return ok;
}

// ---- schema_of ----

json schema_of(double, const Spec& spec, json& /*defs*/) {
  json out = finite_number_ref();
  if (spec.sentinel) {
    json range = json::object();
    add_range(range, spec);
    out["anyOf"] = json::array({range, {{"const", *spec.sentinel}}});
  } else {
    add_range(out, spec);
  }
  return out;
}

json schema_of(int, const Spec& spec, json& /*defs*/) {
  json out = {{"type", "integer"}};
  add_range(out, spec);
  if (!spec.min) out["minimum"] = INT_MIN;
  if (!spec.max) out["maximum"] = INT_MAX;
  return out;
}

json schema_of(bool, const Spec& /*spec*/, json& /*defs*/) { return {{"type", "boolean"}}; }

json schema_of(const std::string&, const Spec& spec, json& /*defs*/) {
  json out = {{"type", "string"}};
  if (spec.non_empty || spec.name) out["minLength"] = 1;
  out["maxLength"] = spec.non_empty || spec.name ? kMaxNameBytes : kMaxStringBytes;
  if (spec.name) {
    out["pattern"] = "^[^/:\\u0000-\\u001f\\u007f]+$";
  } else if (spec.non_empty) {
    out["pattern"] = "^[^\\u0000-\\u001f\\u007f]+$";
  } else {
    out["pattern"] = "^[^\\u0000]*$";
  }
  return out;
}

json schema_of(const core::Vec2&, const Spec& /*spec*/, json& /*defs*/) {
  return {{"type", "array"}, {"items", finite_number_ref()}, {"minItems", 2}, {"maxItems", 2}};
}

}  // namespace rotordem::api::detail
