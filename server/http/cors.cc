#include "server/http/cors.h"

#include <algorithm>
#include <boost/asio/ip/address.hpp>

#include "server/http/auth.h"

namespace rotordem::server {

namespace {

constexpr std::string_view kAllowHeaders =
    "Authorization, Content-Type, If-None-Match, If-Range, Range, Idempotency-Key";
constexpr std::string_view kExposeHeaders =
    "ETag, Retry-After, Content-Disposition, Location, Content-Range, Accept-Ranges, "
    "Idempotent-Replayed, WWW-Authenticate";
constexpr std::string_view kMaxAge = "600";  // [s] browsers cache a preflight this long

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

bool safe_method(http::verb method) {
  return method == http::verb::get || method == http::verb::head || method == http::verb::options;
}

// "host" of "host:port", "[v6]:port", "host".
std::string host_name(std::string_view authority) {
  if (authority.starts_with("[")) {
    const auto close = authority.find(']');
    return std::string(
        authority.substr(1, close == std::string_view::npos ? authority.npos : close - 1));
  }
  return std::string(authority.substr(0, authority.rfind(':')));
}

// The authority (host[:port]) of an origin "scheme://authority".
std::string_view origin_authority(std::string_view origin) {
  const auto scheme_end = origin.find("://");
  return scheme_end == std::string_view::npos ? std::string_view() : origin.substr(scheme_end + 3);
}

bool is_ip_literal(const std::string& host) {
  boost::system::error_code ec;
  boost::asio::ip::make_address(host, ec);
  return !ec;
}

bool is_json_media_type(std::string_view content_type) {
  const std::string media = lower(content_type.substr(0, content_type.find(';')));
  std::string_view m = media;
  while (!m.empty() && (m.front() == ' ' || m.front() == '\t')) m.remove_prefix(1);
  while (!m.empty() && (m.back() == ' ' || m.back() == '\t')) m.remove_suffix(1);
  return m == "application/json" ||
         (m.starts_with("application/") && m.ends_with("+json") && m.size() > 17);
}

}  // namespace

std::string validate_origin(const std::string& origin) {
  const std::string expected =
      "must be scheme://host[:port] exactly as a browser sends it in Origin (e.g. "
      "http://127.0.0.1:5173), got \"" +
      origin + "\"";
  const bool http = origin.starts_with("http://");
  const bool https = origin.starts_with("https://");
  if (!http && !https) return expected;
  const std::string_view authority = origin_authority(origin);
  if (authority.empty() || authority.find_first_of("/?#@ ") != std::string_view::npos) {
    return expected;
  }
  if (origin != lower(origin))
    return "must be lower case (as browsers send it), got \"" + origin + "\"";
  if ((http && authority.ends_with(":80")) || (https && authority.ends_with(":443"))) {
    return "must not name the scheme's default port (browsers omit it), got \"" + origin + "\"";
  }
  return {};
}

bool origin_allowed(const ServerConfig& config, std::string_view origin) {
  return std::find(config.cors_origins.begin(), config.cors_origins.end(), origin) !=
         config.cors_origins.end();
}

std::optional<Problem> check_browser_rules(const Request& request, const ServerConfig& config) {
  const auto host_field = request.find(http::field::host);
  const std::string_view host = host_field == request.end() ? "" : host_field->value();
  const bool auth_off = config.tokens == nullptr;
  if (auth_off && is_loopback_host(config.listen_host) && !host.empty()) {
    const std::string name = lower(host_name(host));
    bool known = name == "localhost" || is_ip_literal(name);
    for (const std::string& o : config.cors_origins) {
      known = known || host_name(origin_authority(o)) == name;
    }
    if (!known) {
      return make_problem("host-not-allowed",
                          "Host " + std::string(host) +
                              ": this server has no API tokens and answers only requests for "
                              "localhost, an IP address or an allowed origin's host");
    }
  }
  if (safe_method(request.method())) return std::nullopt;
  const auto origin_field = request.find(http::field::origin);
  if (origin_field != request.end()) {
    const std::string_view origin = origin_field->value();
    const bool same_origin = !host.empty() && lower(origin_authority(origin)) == lower(host) &&
                             (origin.starts_with("http://") || origin.starts_with("https://"));
    if (!origin_allowed(config, origin) && !same_origin) {
      Problem p = make_problem("origin-not-allowed",
                               "Origin " + std::string(origin) +
                                   " may not change state here: it is not one of the server's "
                                   "allowed origins (cors_origins)");
      p.extensions["origin"] = std::string(origin);
      return p;
    }
  }
  const bool has_body = !request.body().empty();
  const auto content_type = request.find(http::field::content_type);
  // A worker's shard result (broker.h) is binary. Its media type is not one a browser may send
  // without a preflight (which a foreign origin does not pass), so the rule's point holds.
  const bool shard_result =
      std::string_view(request.target()).starts_with("/v1/worker/") &&
      content_type != request.end() && lower(content_type->value()) == kShardMediaType;
  if (has_body && !shard_result &&
      (content_type == request.end() || !is_json_media_type(content_type->value()))) {
    const std::string sent = content_type == request.end()
                                 ? "no Content-Type"
                                 : "Content-Type " + std::string(content_type->value());
    return make_problem("unsupported-media-type",
                        sent +
                            ": send the body as application/json (curl: -H 'Content-Type: "
                            "application/json')");
  }
  return std::nullopt;
}

std::variant<StringResponse, Problem> options_response(const Request& request,
                                                       const ServerConfig& config,
                                                       const std::string& allow) {
  const auto origin = request.find(http::field::origin);
  const auto method = request.find(http::field::access_control_request_method);
  StringResponse res{http::status::no_content, request.version()};
  res.set(http::field::allow, allow + ", OPTIONS");
  res.keep_alive(request.keep_alive());
  if (origin == request.end() || method == request.end()) return res;  // not a preflight
  if (!origin_allowed(config, origin->value())) {
    Problem p = make_problem("origin-not-allowed",
                             "Origin " + std::string(origin->value()) +
                                 " is not one of the server's allowed origins (cors_origins)");
    p.extensions["origin"] = std::string(origin->value());
    return p;
  }
  res.set(http::field::access_control_allow_origin, origin->value());
  res.set(http::field::access_control_allow_methods, allow);
  res.set(http::field::access_control_allow_headers, kAllowHeaders);
  res.set(http::field::access_control_max_age, kMaxAge);
  res.set(http::field::vary, "Origin");
  return res;
}

void add_cors_headers(http::fields& response, const Request& request, const ServerConfig& config) {
  if (config.cors_origins.empty()) return;
  const auto vary = response.find(http::field::vary);
  if (vary == response.end()) {
    response.set(http::field::vary, "Origin");
  } else if (lower(vary->value()).find("origin") == std::string::npos) {
    response.set(http::field::vary, std::string(vary->value()) + ", Origin");
  }
  const auto origin = request.find(http::field::origin);
  if (origin == request.end() || !origin_allowed(config, origin->value())) return;
  response.set(http::field::access_control_allow_origin, origin->value());
  response.set(http::field::access_control_expose_headers, kExposeHeaders);
}

}  // namespace rotordem::server
