#include "server/http/problem.h"

#include <stdexcept>

namespace rotordem::server {

const std::vector<ProblemType>& problem_types() {
  static const std::vector<ProblemType> types = {
      {"malformed-json", 400, "Malformed JSON",
       "The body is not JSON (RFC 8259). `offset` is the byte offset where parsing failed, "
       "`errors[0].pointer` the value being read."},
      {"bad-request", 400, "Bad request",
       "A query parameter or header is invalid; `errors` names each `parameter` or `header`."},
      {"invalid-job", 422, "Invalid job document",
       "The job document is JSON but not a valid job: `errors` holds every problem found, each "
       "with the JSON Pointer of the offending value in the document and the reason."},
      {"limit-exceeded", 422, "Job exceeds the server's limits",
       "The job's estimated cost (speeds, revolutions, steps, stored output points, run time) "
       "is above a limit of this server. `errors` names each `limit`, the job's `value` and "
       "the `maximum`. Split the job or ask for fewer revolutions or outputs."},
      {"idempotency-key-reused", 422, "Idempotency-Key reused with a different body",
       "A job was already submitted with this Idempotency-Key and a different body. Use a new "
       "key for a new job."},
      {"unsupported-media-type", 415, "Unsupported media type",
       "POST /v1/jobs takes application/json."},
      {"body-too-large", 413, "Request body too large",
       "The body is larger than the server's max_body_bytes."},
      {"header-too-large", 431, "Request header too large",
       "The request header is larger than the server's max_header_bytes."},
      {"not-found", 404, "Not found", "No such route, job, speed or series."},
      {"method-not-allowed", 405, "Method not allowed",
       "The route exists but not for this method; `Allow` lists the methods it takes."},
      {"result-not-ready", 409, "Result not ready",
       "The job has no result (yet): it is queued, running or being cancelled, or it failed "
       "or was cancelled. `state` is its state; poll the job until it has succeeded."},
      {"job-not-finished", 409, "Job not finished",
       "Only finished jobs (succeeded, failed, cancelled) can be deleted: cancel it first."},
      {"job-finished", 409, "Job already finished", "A finished job cannot be cancelled."},
      {"job-not-running", 409, "Job not running",
       "A worker sent a shard result for a job that is no longer running (finished, cancelled "
       "or deleted): the result is not needed."},
      {"invalid-shard-result", 422, "Invalid shard result",
       "A worker's shard result does not decode, or names another job, shard or speed range "
       "than the URL's (version mismatch between worker and API node?)."},
      {"range-not-satisfiable", 416, "Range not satisfiable",
       "The Range header selects no byte of the file; `Content-Range` gives its size."},
      {"queue-full", 503, "Job queue full",
       "The server's job queue is full: retry after `Retry-After` seconds."},
      {"shutting-down", 503, "Server shutting down",
       "The server is draining (SIGTERM) and takes no new jobs; retry on its next start."},
      {"too-many-connections", 503, "Too many connections",
       "The server holds as many connections as its descriptor limit allows and none is idle; "
       "retry after `Retry-After` seconds."},
      {"not-ready", 503, "Not ready",
       "GET /readyz: the job store is closed, the workers are not running, the server is "
       "draining or the data directory cannot take results (read-only, full); `checks` says "
       "which. A full queue is not a readiness failure (submissions get `queue-full`)."},
      {"unauthorized", 401, "API token missing or invalid",
       "The server has API tokens and this request sent none, or one it does not know. Send "
       "`Authorization: Bearer <token>`; `WWW-Authenticate` names the scheme."},
      {"forbidden", 403, "Scope missing",
       "The token is valid but lacks the scope the request needs (`scope`: read, submit or "
       "admin)."},
      {"origin-not-allowed", 403, "Origin not allowed",
       "A browser request from an origin that is not in the server's cors_origins: preflights "
       "are refused and it may not change state (`origin` is the one sent)."},
      {"host-not-allowed", 403, "Host not allowed",
       "The server runs without API tokens on a loopback address and answers only requests for "
       "localhost, an IP address or an allowed origin's host (a defence against DNS "
       "rebinding)."},
      {"internal-error", 500, "Internal server error",
       "A bug or an I/O failure on the server; `detail` has the reason."},
  };
  return types;
}

const ProblemType* find_problem_type(std::string_view slug) {
  for (const ProblemType& t : problem_types()) {
    if (t.slug == slug) return &t;
  }
  return nullptr;
}

std::string problem_type_uri(std::string_view slug) { return "/v1/problems/" + std::string(slug); }

Problem make_problem(std::string_view slug, std::string detail) {
  const ProblemType* type = find_problem_type(slug);
  if (type == nullptr) throw std::logic_error("unknown problem type " + std::string(slug));
  Problem p;
  p.status = type->status;
  p.slug = std::string(slug);
  p.title = std::string(type->title);
  p.detail = std::move(detail);
  return p;
}

std::string json_text(const nlohmann::json& value) {
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json issues_json(const std::vector<core::CompileIssue>& issues) {
  nlohmann::json out = nlohmann::json::array();
  for (const core::CompileIssue& i : issues) {
    out.push_back({{"pointer", i.pointer}, {"message", i.message}});
  }
  return out;
}

nlohmann::json problem_json(const Problem& problem, std::string_view instance) {
  nlohmann::json body = {{"type", problem_type_uri(problem.slug)},
                         {"title", problem.title},
                         {"status", problem.status},
                         {"detail", problem.detail}};
  if (!instance.empty()) body["instance"] = std::string(instance);
  for (const auto& [key, value] : problem.extensions.items()) body[key] = value;
  return body;
}

}  // namespace rotordem::server
