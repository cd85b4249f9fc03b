// JSON text -> nlohmann::json, with a JSON Pointer for syntax errors.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <vector>

#include "api/load_result.h"

namespace rotordem::api {

// Parses strict JSON (RFC 8259: no comments, no NaN/Infinity). On a syntax error, or on a
// number that overflows a double (1e999), returns nullopt and appends one Issue whose pointer
// is the value being read when it failed ("" = the document) and whose message gives the line
// and column.
std::optional<nlohmann::json> parse_json_text(std::string_view text, std::vector<Issue>& errors);

}  // namespace rotordem::api
