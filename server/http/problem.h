// Problem details (RFC 9457): every error response of the server is one of these, sent as
// application/problem+json.
//
//   {"type": "/v1/problems/<slug>", "title", "status", "detail", "instance": <request path>,
//    "errors": [{"pointer": "/scene/elements/0/mass", "message": "..."}], ...extensions}
//
// The types form a fixed catalogue (problem_types()); each is documented at
// GET /v1/problems/<slug>, in api/openapi.json and in README.md ("The service").
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/model/compile.h"

namespace rotordem::server {

struct ProblemType {
  std::string_view slug;
  unsigned status;
  std::string_view title;
  std::string_view description;  // when a client meets it and what to do
};

const std::vector<ProblemType>& problem_types();
const ProblemType* find_problem_type(std::string_view slug);

struct Problem {
  unsigned status = 500;
  std::string slug;  // a problem_types() slug
  std::string title;
  std::string detail;                                        // this occurrence, for a human
  nlohmann::json extensions = nlohmann::json::object();      // "errors", "limits", "offset", ...
  std::vector<std::pair<std::string, std::string>> headers;  // Retry-After, Allow, ...
};

// A problem of catalogue type `slug` (its status and title) with `detail`.
Problem make_problem(std::string_view slug, std::string detail);

// The body, with `instance` the request target's path.
nlohmann::json problem_json(const Problem& problem, std::string_view instance);

// [{"pointer", "message"}, ...]: load_job's (and compile()'s) issues as problem `errors`.
nlohmann::json issues_json(const std::vector<core::CompileIssue>& issues);

// JSON text for the wire and the store: any invalid UTF-8 (a message quoting a client's bytes)
// is replaced by U+FFFD instead of throwing.
std::string json_text(const nlohmann::json& value);

inline constexpr std::string_view kProblemContentType = "application/problem+json";
std::string problem_type_uri(std::string_view slug);

}  // namespace rotordem::server
