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
//
// Before parsing, one linear pass rejects nesting deeper than kMaxJsonDepth (the pointer is "",
// the message names the depth and the byte offset): a body of 400000 '[' is rejected in the
// time of reading it, and nothing downstream (the DOM, the error's pointer, recursion over the
// document) ever sees more than kMaxJsonDepth levels.
std::optional<nlohmann::json> parse_json_text(std::string_view text, std::vector<Issue>& errors);

// Arrays and objects nested deeper than this are rejected (the deepest document of the schemas
// nests 6 levels).
inline constexpr int kMaxJsonDepth = 64;

// The byte offset of the first '[' or '{' (outside strings) that opens level kMaxJsonDepth + 1,
// or nullopt. Linear in the text; a string's escapes are followed, nothing else is checked.
std::optional<std::size_t> find_excess_nesting(std::string_view text,
                                               int max_depth = kMaxJsonDepth);

// The Issue parse_json_text reports for find_excess_nesting's `offset`.
Issue excess_nesting_issue(std::size_t offset, int max_depth = kMaxJsonDepth);

}  // namespace rotordem::api
