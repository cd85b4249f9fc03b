// A small blocking HTTP/1.1 client with one deadline per request (connect, write, read), for
// `rotordem worker` (its result uploads to the API node) and `rotordem healthcheck`. http:// only: workers reach the API
// node on a private network or through a TLS-terminating proxy's plain side.
#pragma once

#include <optional>
#include <string>

namespace rotordem::server {

struct HttpUrl {
  std::string host;
  std::string port = "80";
  std::string base_path;  // without a trailing '/'
};
// http://HOST[:PORT][/PATH], or nullopt with `error`.
std::optional<HttpUrl> parse_http_url(const std::string& text, std::string& error);

struct HttpAnswer {
  bool ok = false;   // a response arrived (any status)
  int status = 0;
  std::string body;
  std::string error;  // !ok: why (refused, timed out, ...)
};

// POST `body` to url.base_path + path with `Authorization: Bearer token` (when not empty).
HttpAnswer http_post(const HttpUrl& url, const std::string& path, const std::string& token,
                     const std::string& content_type, const std::string& body,
                     double timeout_s);

// GET url.base_path + path without credentials (the health check of `rotordem healthcheck`).
HttpAnswer http_get(const HttpUrl& url, const std::string& path, const std::string& user_agent,
                    double timeout_s);

}  // namespace rotordem::server
