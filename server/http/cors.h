// Browsers: CORS for the operator's allowed origins, and the rules that keep a web page of any
// other origin from changing state (README "The service", section "Browsers and CORS").
//
// Allowed origins (--cors-origins, key "cors_origins"): exact "scheme://host[:port]" as a
// browser sends them in `Origin` (no path, no trailing slash, no default port). For them:
//   - a preflight (OPTIONS with Access-Control-Request-Method) on a route is answered 204 with
//     Access-Control-Allow-Origin/-Methods/-Headers/-Max-Age and Vary: Origin; from any other
//     origin it is 403 (origin-not-allowed) with no CORS header;
//   - every response carries Access-Control-Allow-Origin: <origin> and
//     Access-Control-Expose-Headers (ETag, Retry-After, Content-Disposition, Location, ...).
// No credentials mode: tokens travel in Authorization, never in cookies.
//
// State changes (any method but GET, HEAD, OPTIONS), whatever the authentication:
//   - an Origin that is neither allowed nor the server's own (Origin's host:port = Host) is
//     refused 403 before anything runs, so a `no-cors` fetch or a form from another site can
//     never cancel or submit;
//   - a body must be application/json (or +json): 415 otherwise, so a cross-site "simple"
//     request (text/plain, form encodings) cannot carry a job.
// With authentication off on a loopback address (the quick start), the Host must also be
// localhost, an IP address or the host of an allowed origin (403 otherwise): a DNS-rebinding
// page (its own name resolving to 127.0.0.1) would otherwise be "same origin".
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "server/http/config.h"
#include "server/http/http_types.h"
#include "server/http/problem.h"

namespace rotordem::server {

// The body of POST /v1/worker/jobs/{id}/shards/{k} (shard_codec.h).
inline constexpr std::string_view kShardMediaType = "application/vnd.rotordem.shard";

// "" when `origin` is a valid entry of cors_origins, else the reason.
std::string validate_origin(const std::string& origin);

bool origin_allowed(const ServerConfig& config, std::string_view origin);

// The refusal of a request before its handler runs (Host, Origin, Content-Type), if any.
std::optional<Problem> check_browser_rules(const Request& request, const ServerConfig& config);

// OPTIONS on a route whose methods are `allow` ("GET, HEAD, POST"): a preflight from an
// allowed origin or a plain OPTIONS (204 with Allow), or a 403 problem.
std::variant<StringResponse, Problem> options_response(const Request& request,
                                                       const ServerConfig& config,
                                                       const std::string& allow);

// Adds the CORS headers of an actual response (for an allowed Origin) and Vary: Origin.
void add_cors_headers(http::fields& response, const Request& request, const ServerConfig& config);

}  // namespace rotordem::server
