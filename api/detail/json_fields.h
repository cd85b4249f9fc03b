// Field tables: one description of each JSON object drives the parser, the serializer and the
// JSON Schema, so that names, required fields, defaults, ranges and enums cannot drift apart.
//
// A table is a specialisation of FieldsOf<T> (see scene_fields.h, job_fields.h):
//
//   template <> struct FieldsOf<core::SupportDesc> {
//     static constexpr std::string_view kName = "Support";          // the $defs name
//     static constexpr std::string_view kDescription = "...";
//     template <class V, class S> static void visit(V& v, S& s) {  // S = T or const T
//       v.field("stiffness_x", s.stiffness_x, {.description = "...", .unit = "N/m", .min = 0.0});
//     }
//   };
//
// and the three visitors are
//   Reader        JSON -> T, appending {pointer, message} for every problem (never stops early);
//                 unknown fields are errors; absent optional fields keep the C++ default.
//   Writer        T -> JSON, every field written (absent std::optional fields omitted).
//   SchemaWriter  a default-constructed T -> JSON Schema 2020-12 (its defaults are the C++ ones).
//
// Member types understood: double (finite), int, bool, std::string, core::Vec2, the enums of
// api/enum_names.h, std::optional<X>, std::vector<X>, and any T with a FieldsOf<T>.
#pragma once

#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "api/enum_names.h"
#include "api/load_result.h"
#include "core/model/scene.h"

namespace rotordem::api::detail {

using nlohmann::json;

// What a field is and which values it accepts. For arrays, the number and string constraints
// apply to the items; `min_items` to the array.
struct Spec {
  std::string_view description{};  // for the schema and for "is required" messages
  std::string_view unit{};         // "" = not a quantity, "-" = dimensionless
  bool required = false;
  std::optional<double> min{};
  bool exclusive_min = false;
  std::optional<double> max{};
  bool exclusive_max = false;
  std::optional<double>
      sentinel{};          // one more accepted value outside [min, max] (e.g. -1 = inherit)
  bool non_empty = false;  // strings: at least one character
  bool name = false;       // strings: an object name, so no '/' and no ':' (they build
                           // HDF5 paths and the "inner:outer" pair names)
  int min_items = 0;       // arrays
};

template <class T>
struct FieldsOf;

template <class T>
concept Described = requires {
  FieldsOf<T>::kName;
};

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

// ---- helpers (json_fields.cc) ----

std::string child_pointer(std::string_view parent, std::string_view key);  // RFC 6901 escaping
std::string child_pointer(std::string_view parent, std::size_t index);
std::string format_number(double x);        // shortest round-trip form: -1, 1.5, 2.5e-05
std::string describe_value(const json& j);  // for "got ...": `string "abc"`, `array`, `null`
std::string description_with_unit(const Spec& spec);
bool in_range(double x, const Spec& spec);
std::string range_text(const Spec& spec);  // "> 0", "in (0, 1]", ">= 0 or -1"
// "unknown field "masss"; did you mean "mass"?" (or the list of allowed fields).
std::string unknown_field_message(std::string_view key, const std::vector<std::string_view>& known);
json finite_number_ref();  // {"$ref": "#/$defs/finite_number"}
void add_finite_number_def(json& defs);

// ---- Reader ----

class Reader {
 public:
  Reader(const json& object, std::string pointer, std::vector<Issue>& errors)
      : object_(object), pointer_(std::move(pointer)), errors_(errors) {}

  template <class T>
  void field(std::string_view key, T& out, const Spec& spec);
  // An accepted free-text string that is not stored (the documents' top-level "description").
  void ignored(std::string_view key, const Spec& spec);
  // Exactly one of `keys` must be present (the schema's oneOf of `required`).
  void exactly_one_of(std::initializer_list<std::string_view> keys);
  // Reports every field of the object that no field()/ignored() call named.
  void finish();

 private:
  void error(std::string pointer, std::string message) {
    errors_.push_back({std::move(pointer), std::move(message)});
  }

  const json& object_;
  std::string pointer_;
  std::vector<Issue>& errors_;
  std::vector<std::string_view> known_;
};

// Each read_value() checks `j` (found at `pointer`), stores it in `out` when valid and returns
// whether it was; every problem is appended to `errors`.
bool read_value(const json& j, const std::string& pointer, double& out, const Spec& spec,
                std::vector<Issue>& errors);
bool read_value(const json& j, const std::string& pointer, int& out, const Spec& spec,
                std::vector<Issue>& errors);
bool read_value(const json& j, const std::string& pointer, bool& out, const Spec& spec,
                std::vector<Issue>& errors);
bool read_value(const json& j, const std::string& pointer, std::string& out, const Spec& spec,
                std::vector<Issue>& errors);
bool read_value(const json& j, const std::string& pointer, core::Vec2& out, const Spec& spec,
                std::vector<Issue>& errors);
template <NamedEnum E>
bool read_value(const json& j, const std::string& pointer, E& out, const Spec& spec,
                std::vector<Issue>& errors);
template <class T>
bool read_value(const json& j, const std::string& pointer, std::optional<T>& out, const Spec& spec,
                std::vector<Issue>& errors);
template <class T>
bool read_value(const json& j, const std::string& pointer, std::vector<T>& out, const Spec& spec,
                std::vector<Issue>& errors);
template <Described T>
bool read_value(const json& j, const std::string& pointer, T& out, const Spec& spec,
                std::vector<Issue>& errors);

// The names of E as `"a", "b", "c"`.
template <NamedEnum E>
std::string enum_name_list() {
  std::string list;
  for (const auto& [e, name] : EnumNames<E>::kNames) {
    if (!list.empty()) list += ", ";
    list += '"';
    list += name;
    list += '"';
  }
  return list;
}

template <NamedEnum E>
bool read_value(const json& j, const std::string& pointer, E& out, const Spec& /*spec*/,
                std::vector<Issue>& errors) {
  std::optional<E> value;
  if (j.is_string()) value = enum_from_string<E>(j.get_ref<const std::string&>());
  if (!value) {
    errors.push_back(
        {pointer, "must be one of " + enum_name_list<E>() + ", got " + describe_value(j)});
    return false;
  }
  out = *value;
  return true;
}

template <class T>
bool read_value(const json& j, const std::string& pointer, std::optional<T>& out, const Spec& spec,
                std::vector<Issue>& errors) {
  T value{};
  if (!read_value(j, pointer, value, spec, errors)) return false;
  out = std::move(value);
  return true;
}

template <class T>
bool read_value(const json& j, const std::string& pointer, std::vector<T>& out, const Spec& spec,
                std::vector<Issue>& errors) {
  if (!j.is_array()) {
    errors.push_back({pointer, "must be an array, got " + describe_value(j)});
    return false;
  }
  bool ok = true;
  if (j.size() < static_cast<std::size_t>(spec.min_items)) {
    errors.push_back({pointer, "must have at least " + std::to_string(spec.min_items) +
                                   " item(s), got " + std::to_string(j.size())});
    ok = false;
  }
  out.clear();
  out.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    T item{};
    ok = read_value(j[i], child_pointer(pointer, i), item, spec, errors) && ok;
    out.push_back(std::move(item));  // keeps indices aligned with the document
  }
  return ok;
}

template <Described T>
bool read_value(const json& j, const std::string& pointer, T& out, const Spec& /*spec*/,
                std::vector<Issue>& errors) {
  if (!j.is_object()) {
    errors.push_back({pointer, "must be an object, got " + describe_value(j)});
    return false;
  }
  const std::size_t errors_before = errors.size();
  Reader reader(j, pointer, errors);
  FieldsOf<T>::visit(reader, out);
  reader.finish();
  return errors.size() == errors_before;
}

template <class T>
void Reader::field(std::string_view key, T& out, const Spec& spec) {
  known_.push_back(key);
  const auto it = object_.find(key);
  if (it == object_.end()) {
    if (spec.required) {
      error(child_pointer(pointer_, key), "is required: " + description_with_unit(spec));
    }
    return;
  }
  read_value(*it, child_pointer(pointer_, key), out, spec, errors_);
}

// Reads a whole document (or sub-document) of type T found at `pointer`.
template <Described T>
bool read_document(const json& j, const std::string& pointer, T& out, std::vector<Issue>& errors) {
  return read_value(j, pointer, out, Spec{}, errors);
}

// ---- Writer ----

inline json to_json_value(double x) { return x; }
inline json to_json_value(int x) { return x; }
inline json to_json_value(bool x) { return x; }
inline json to_json_value(const std::string& x) { return x; }
inline json to_json_value(const core::Vec2& x) { return json::array({x[0], x[1]}); }
template <NamedEnum E>
json to_json_value(E x) {
  return std::string(to_string(x));
}
template <class T>
json to_json_value(const std::optional<T>& x);
template <class T>
json to_json_value(const std::vector<T>& x);
template <Described T>
json to_json_value(const T& x);

class Writer {
 public:
  explicit Writer(json& out) : out_(out) {}

  template <class T>
  void field(std::string_view key, const T& value, const Spec& /*spec*/) {
    if constexpr (IsOptional<T>::value) {
      if (!value) return;
    }
    out_[std::string(key)] = to_json_value(value);
  }
  void ignored(std::string_view /*key*/, const Spec& /*spec*/) {}
  void exactly_one_of(std::initializer_list<std::string_view> /*keys*/) {}

 private:
  json& out_;
};

template <class T>
json to_json_value(const std::optional<T>& x) {
  return x ? to_json_value(*x) : json(nullptr);
}

template <class T>
json to_json_value(const std::vector<T>& x) {
  json out = json::array();
  for (const T& item : x) out.push_back(to_json_value(item));
  return out;
}

template <Described T>
json to_json_value(const T& x) {
  json out = json::object();
  Writer writer(out);
  FieldsOf<T>::visit(writer, x);
  return out;
}

// ---- SchemaWriter ----

json schema_of(double, const Spec& spec, json& defs);
json schema_of(int, const Spec& spec, json& defs);
json schema_of(bool, const Spec& spec, json& defs);
json schema_of(const std::string&, const Spec& spec, json& defs);
json schema_of(const core::Vec2&, const Spec& spec, json& defs);
template <NamedEnum E>
json schema_of(E, const Spec& /*spec*/, json& /*defs*/) {
  json names = json::array();
  for (const auto& [e, name] : EnumNames<E>::kNames) names.push_back(std::string(name));
  return {{"type", "string"}, {"enum", names}};
}
template <class T>
json schema_of(const std::optional<T>&, const Spec& spec, json& defs);
template <class T>
json schema_of(const std::vector<T>&, const Spec& spec, json& defs);
template <Described T>
json schema_of(const T&, const Spec& spec, json& defs);

class SchemaWriter {
 public:
  // Fills `object_schema` (an object schema) and adds the $defs it refers to to `defs`.
  SchemaWriter(json& object_schema, json& defs) : schema_(object_schema), defs_(defs) {
    schema_["type"] = "object";
    schema_["additionalProperties"] = false;
    schema_["properties"] = json::object();
  }

  template <class T>
  void field(std::string_view key, const T& default_value, const Spec& spec) {
    json property = schema_of(default_value, spec, defs_);
    property["description"] = description_with_unit(spec);
    if (spec.required) {
      schema_["required"].push_back(std::string(key));
    } else if constexpr (!IsOptional<T>::value) {
      property["default"] = to_json_value(default_value);
    }
    schema_["properties"][std::string(key)] = std::move(property);
  }
  void ignored(std::string_view key, const Spec& spec) {
    schema_["properties"][std::string(key)] = {{"type", "string"},
                                               {"description", description_with_unit(spec)}};
  }
  void exactly_one_of(std::initializer_list<std::string_view> keys) {
    json alternatives = json::array();
    for (std::string_view key : keys) {
      alternatives.push_back({{"required", json::array({std::string(key)})}});
    }
    schema_["oneOf"] = std::move(alternatives);
  }

 private:
  json& schema_;
  json& defs_;
};

template <class T>
json schema_of(const std::optional<T>&, const Spec& spec, json& defs) {
  return schema_of(T{}, spec, defs);
}

template <class T>
json schema_of(const std::vector<T>&, const Spec& spec, json& defs) {
  json out = {{"type", "array"}, {"items", schema_of(T{}, spec, defs)}};
  if (spec.min_items > 0) out["minItems"] = spec.min_items;
  return out;
}

template <Described T>
json schema_of(const T&, const Spec& /*spec*/, json& defs) {
  const std::string name(FieldsOf<T>::kName);
  if (!defs.contains(name)) {
    defs[name] = json::object();  // reserve the name first: the visit may add further defs
    json object_schema = {{"description", std::string(FieldsOf<T>::kDescription)}};
    SchemaWriter writer(object_schema, defs);
    const T defaults{};
    FieldsOf<T>::visit(writer, defaults);
    defs[name] = std::move(object_schema);
  }
  return {{"$ref", "#/$defs/" + name}};
}

// A complete schema document whose root is T.
template <Described T>
json document_schema(std::string_view title) {
  json defs = json::object();
  add_finite_number_def(defs);
  json root = schema_of(T{}, Spec{}, defs);
  return {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
          {"title", std::string(title)},
          {"$ref", root["$ref"]},
          {"$defs", std::move(defs)}};
}

}  // namespace rotordem::api::detail
