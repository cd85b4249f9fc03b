// Router: one HTTP request -> one Reply (API v1). Synchronous; runs on the request-handling
// threads, never on the I/O threads, and never throws (a failure is a 500 problem).
//
// Routes (HEAD is accepted wherever GET is; a known path with another method is 405 + Allow):
//   GET  /livez  /readyz  /metrics  /v1/openapi.json  /v1/problems/{slug}
//   POST /v1/jobs                      GET /v1/jobs
//   GET  /v1/jobs/{id}                 DELETE /v1/jobs/{id}
//   POST /v1/jobs/{id}/cancel
//   GET  /v1/jobs/{id}/result          GET /v1/jobs/{id}/result.h5
//   GET  /v1/jobs/{id}/speeds/{k}/{series}   (every series of core/run/series.h)
//   GET  /v1/jobs/{id}/speeds?since=N  (the speeds finished so far, while the job runs)
//   GET  /v1/jobs/{id}/document        (the job document as submitted)
//   GET  /v1/examples  /v1/examples/{name}   GET /  /dashboard/{file}  (router_live.cc)
//   POST /v1/worker/jobs/{id}/shards/{k}  (a `rotordem worker`'s shard result, broker.h)
// OPTIONS on every route (CORS preflight, cors.h). Before a handler runs: the browser rules
// (cors.h), then the bearer token and its scope (auth.h); a job of another token is 404.
// JSON GET responses carry a strong ETag (a hash of the bytes) and answer If-None-Match with
// 304, so a polling dashboard transfers nothing while a job does not change.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "server/http/config.h"
#include "server/http/http_types.h"
#include "server/http/job_service.h"
#include "server/http/metrics.h"
#include "server/http/problem.h"

namespace rotordem::server {

std::string_view openapi_document();  // api/openapi.json, embedded at build time

class Router {
 public:
  Router(JobService& jobs, Metrics& metrics, const ServerConfig& config);

  Reply handle(const Request& request) const;

  // For a request that could not be read whole (413, 431, 400): answered, then closed.
  StringResponse problem_response(const Problem& problem, std::string_view instance,
                                  unsigned version, bool keep_alive) const;

 private:
  struct Context;
  using Handler = std::function<Reply(const Router&, const Context&)>;
  struct Route {
    std::string pattern;                // "/v1/jobs/{id}": the metrics label
    std::vector<std::string> segments;  // "{...}" matches any one segment
    std::vector<std::pair<http::verb, Handler>> methods;
  };

  Reply handle_uncors(const Request& request) const;
  Reply dispatch(const Request& request) const;
  Reply options(const Context& c, const std::string& allow) const;  // cors.h

  Reply livez(const Context& c) const;
  Reply readyz(const Context& c) const;
  Reply metrics(const Context& c) const;
  Reply openapi(const Context& c) const;
  Reply problem_type(const Context& c) const;
  Reply submit(const Context& c) const;
  Reply list(const Context& c) const;
  Reply get_job(const Context& c) const;
  Reply delete_job(const Context& c) const;
  Reply cancel(const Context& c) const;
  Reply result(const Context& c) const;
  Reply result_h5(const Context& c) const;
  Reply series(const Context& c) const;
  // router_live.cc
  Reply speeds(const Context& c) const;
  Reply job_document(const Context& c) const;
  Reply result_document_reply(const Context& c, const JobRecord& job) const;
  Reply examples(const Context& c) const;
  Reply worker_shard(const Context& c) const;
  Reply example(const Context& c) const;
  Reply dashboard_index(const Context& c) const;
  Reply dashboard_file(const Context& c) const;

  StringResponse respond(const Context& c, http::status status, std::string body,
                         std::string_view content_type) const;
  Reply json_reply(const Context& c, http::status status, const nlohmann::json& body) const;
  // A 200 GET with a strong ETag (304 on If-None-Match), gzip-encoded when accepted.
  Reply bytes_reply(const Context& c, http::status status, std::string body,
                    std::string_view content_type) const;
  Reply problem_reply(const Context& c, const Problem& problem) const;
  Reply file_reply(const Context& c, const std::filesystem::path& file,
                   std::string_view content_type, const std::string& disposition,
                   bool ranges) const;
  // The job, or a 404 reply; with `succeeded`, a 409 reply unless the job has succeeded.
  std::variant<JobRecord, Reply> find_job(const Context& c, bool succeeded) const;
  Reply damaged_result(const Context& c, const JobRecord& job, const std::string& damage) const;

  JobService& jobs_;
  Metrics& metrics_;
  const ServerConfig& config_;
  std::vector<Route> routes_;
};

}  // namespace rotordem::server
