// `rotordem healthcheck`: GET /livez (or --path) on a running server, exit 0 on 200.
//
// The container's HEALTHCHECK runs this instead of curl: the runtime image then needs no HTTP
// client and its libraries, and the check cannot hang (one deadline over connect, write and
// read).
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <chrono>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "server/http/config.h"
#include "server/http/http_types.h"
#include "server/http/serve.h"

namespace rotordem::server {

namespace {

using tcp = net::ip::tcp;

constexpr const char* kUsage =
    "Usage: rotordem healthcheck [--listen HOST:PORT] [--path PATH] [--timeout SECONDS]\n"
    "GET PATH (default /livez) from a rotordem serve at HOST:PORT (default 127.0.0.1:8080);\n"
    "exit 0 when it answers 200 within the timeout (default 3 s), else 1 (2: bad options).\n";

}  // namespace

int healthcheck_main(int argc, char** argv) {
  std::string host = "127.0.0.1";
  std::string port = "8080";
  std::string path = "/livez";
  double timeout_s = 3.0;
  int first = argc >= 2 && std::strcmp(argv[1], "healthcheck") == 0 ? 2 : 1;
  for (int i = first; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (i + 1 >= argc) {
      std::cerr << "rotordem healthcheck: " << arg << " needs a value\n" << kUsage;
      return 2;
    }
    const std::string value = argv[++i];
    if (arg == "--listen") {
      // The same HOST:PORT syntax as `rotordem serve --listen`; 0.0.0.0 means this machine.
      std::vector<char*> args = {argv[0], const_cast<char*>("--listen"),
                                 const_cast<char*>(value.c_str())};
      const ConfigOutcome parsed = parse_serve_arguments(3, args.data());
      if (!parsed.config) {
        std::cerr << "rotordem healthcheck: " << parsed.errors.front() << '\n';
        return 2;
      }
      host = parsed.config->listen_host;
      if (host == "0.0.0.0") host = "127.0.0.1";
      if (host == "::") host = "::1";
      port = std::to_string(parsed.config->listen_port);
    } else if (arg == "--path") {
      path = value;
    } else if (arg == "--timeout") {
      try {
        timeout_s = std::stod(value);
      } catch (const std::exception&) {
        timeout_s = -1.0;
      }
      if (!(timeout_s > 0.0)) {
        std::cerr << "rotordem healthcheck: --timeout must be a positive number of seconds\n";
        return 2;
      }
    } else {
      std::cerr << "rotordem healthcheck: unknown option " << arg << '\n' << kUsage;
      return 2;
    }
  }

  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  beast::flat_buffer buffer;
  http::request<http::empty_body> request{http::verb::get, path, 11};
  request.set(http::field::host, host);
  request.set(http::field::user_agent, "rotordem-healthcheck");
  request.keep_alive(false);
  http::response<http::string_body> response;
  beast::error_code failure;
  tcp::resolver resolver(ioc);
  const auto deadline = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(timeout_s));
  stream.expires_after(deadline);
  resolver.async_resolve(host, port, [&](beast::error_code ec, tcp::resolver::results_type r) {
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
        http::async_read(stream, buffer, response,
                         [&](beast::error_code re, std::size_t) { failure = re; });
      });
    });
  });
  ioc.run_for(deadline + std::chrono::seconds(1));
  if (failure || !ioc.stopped()) {
    std::cerr << "rotordem healthcheck: http://" << host << ":" << port << path << ": "
              << (failure ? failure.message() : "timed out") << '\n';
    return 1;
  }
  if (response.result() != http::status::ok) {
    std::cerr << "rotordem healthcheck: http://" << host << ":" << port << path << ": HTTP "
              << response.result_int() << '\n';
    return 1;
  }
  return 0;
}

}  // namespace rotordem::server
