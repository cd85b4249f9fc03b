#include "server/http/http_client.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <chrono>

#include "server/http/http_types.h"

namespace rotordem::server {

using tcp = net::ip::tcp;

std::optional<HttpUrl> parse_http_url(const std::string& text, std::string& error) {
  const std::string scheme = "http://";
  if (!text.starts_with(scheme)) {
    error = "must be http://HOST[:PORT][/PATH], got \"" + text + "\"";
    return std::nullopt;
  }
  std::string rest = text.substr(scheme.size());
  HttpUrl url;
  if (const auto slash = rest.find('/'); slash != std::string::npos) {
    url.base_path = rest.substr(slash);
    rest = rest.substr(0, slash);
    while (!url.base_path.empty() && url.base_path.back() == '/') url.base_path.pop_back();
  }
  const auto bracket = rest.rfind(']');
  const auto colon = rest.rfind(':');
  if (colon != std::string::npos && (bracket == std::string::npos || colon > bracket)) {
    url.port = rest.substr(colon + 1);
    rest = rest.substr(0, colon);
  }
  if (rest.size() >= 2 && rest.front() == '[' && rest.back() == ']') {
    rest = rest.substr(1, rest.size() - 2);
  }
  if (rest.empty() || url.port.empty()) {
    error = "must be http://HOST[:PORT][/PATH], got \"" + text + "\"";
    return std::nullopt;
  }
  url.host = rest;
  return url;
}

namespace {

// One request on a fresh connection, resolve to read within one deadline.
HttpAnswer exchange(const HttpUrl& url, http::request<http::string_body>& request,
                    double timeout_s) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  beast::flat_buffer buffer;
  request.set(http::field::host, url.host);
  request.keep_alive(false);
  request.prepare_payload();
  http::response_parser<http::string_body> parser;
  parser.body_limit(64u << 20);
  beast::error_code failure;
  bool done = false;
  tcp::resolver resolver(ioc);
  const auto deadline = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(timeout_s));
  stream.expires_after(deadline);
  resolver.async_resolve(url.host, url.port,
                         [&](beast::error_code ec, tcp::resolver::results_type r) {
    if (ec) {
      failure = ec;
      return;
    }
    stream.async_connect(r, [&](beast::error_code e, const tcp::endpoint&) {
      if (e) {
        failure = e;
        return;
      }
      http::async_write(stream, request, [&](beast::error_code we, std::size_t) {
        if (we) {
          failure = we;
          return;
        }
        http::async_read(stream, buffer, parser, [&](beast::error_code re, std::size_t) {
          failure = re;
          done = !re;
        });
      });
    });
  });
  ioc.run_for(deadline + std::chrono::seconds(1));
  HttpAnswer answer;
  if (!done) {
    answer.error = failure ? failure.message() : "timed out";
    return answer;
  }
  answer.ok = true;
  answer.status = static_cast<int>(parser.get().result_int());
  answer.body = parser.get().body();
  return answer;
}

}  // namespace

HttpAnswer http_post(const HttpUrl& url, const std::string& path, const std::string& token,
                     const std::string& content_type, const std::string& body,
                     double timeout_s) {
  http::request<http::string_body> request{http::verb::post, url.base_path + path, 11};
  request.set(http::field::user_agent, "rotordem-worker");
  request.set(http::field::content_type, content_type);
  if (!token.empty()) request.set(http::field::authorization, "Bearer " + token);
  request.body() = body;
  return exchange(url, request, timeout_s);
}

HttpAnswer http_get(const HttpUrl& url, const std::string& path, const std::string& user_agent,
                    double timeout_s) {
  http::request<http::string_body> request{http::verb::get, url.base_path + path, 11};
  request.set(http::field::user_agent, user_agent);
  return exchange(url, request, timeout_s);
}

}  // namespace rotordem::server
