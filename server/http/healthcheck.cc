// `rotordem healthcheck`: GET /livez (or --path) on a running server, exit 0 on 200.
//
// The container's HEALTHCHECK runs this instead of curl: the runtime image then needs no HTTP
// client and its libraries, and the check cannot hang (one deadline over connect, write and
// read).
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "server/http/config.h"
#include "server/http/http_client.h"
#include "server/http/serve.h"

namespace rotordem::server {

namespace {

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

  HttpUrl url;
  url.host = host;
  url.port = port;
  const HttpAnswer answer = http_get(url, path, "rotordem-healthcheck", timeout_s);
  if (!answer.ok) {
    std::cerr << "rotordem healthcheck: http://" << host << ":" << port << path << ": "
              << answer.error << '\n';
    return 1;
  }
  if (answer.status != 200) {
    std::cerr << "rotordem healthcheck: http://" << host << ":" << port << path << ": HTTP "
              << answer.status << '\n';
    return 1;
  }
  return 0;
}

}  // namespace rotordem::server
