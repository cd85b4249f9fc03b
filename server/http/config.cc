#include "server/http/config.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>
#include <system_error>
#include <thread>
#include <type_traits>

#include "server/http/auth.h"
#include "server/http/cors.h"
#include "server/http/cpu_quota.h"
#include "server/http/redis_client.h"

namespace rotordem::server {

namespace {

using nlohmann::json;

// The JSON type a config file key must have: a string, a number, a boolean (a flag without
// a value on the command line) or a list (an array of strings; comma-separated as a flag).
enum class Kind { text, number, boolean, list };

struct Option {
  std::string_view flag;     // "queue-size"; the config key is "queue_size"
  std::string_view metavar;  // for --help
  std::string_view help;
  Kind kind = Kind::number;
  // Sets the option from its text; returns "" or the reason it is invalid.
  std::function<std::string(ServerConfig&, const std::string&)> set;
  std::function<std::string(ServerConfig&)> show;  // the current value, for --help defaults
};

std::string config_key(std::string_view flag) {
  std::string key(flag);
  std::replace(key.begin(), key.end(), '-', '_');
  return key;
}

std::string parse_integer(const std::string& text, long long lo, long long hi, long long& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  if (ec != std::errc() || ptr != end || text.empty()) {
    return "must be an integer, got \"" + text + "\"";
  }
  if (out < lo || out > hi) {
    return "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + text;
  }
  return {};
}

std::string format_number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

std::string parse_number(const std::string& text, double lo, double hi, bool exclusive_lo,
                         double& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  if (ec != std::errc() || ptr != end || text.empty() || !std::isfinite(out)) {
    return "must be a finite number, got \"" + text + "\"";
  }
  if ((exclusive_lo ? out <= lo : out < lo) || out > hi) {
    return std::string("must be in ") + (exclusive_lo ? "(" : "[") + format_number(lo) + ", " +
           format_number(hi) + "], got " + text;
  }
  return {};
}

template <class Get>
Option integer_option(std::string_view flag, std::string_view help, Get get, long long lo,
                      long long hi) {
  return {flag,
          "N",
          help,
          Kind::number,
          [=](ServerConfig& c, const std::string& text) {
            long long value = 0;
            std::string error = parse_integer(text, lo, hi, value);
            using T = std::remove_reference_t<decltype(get(c))>;
            if (error.empty()) get(c) = static_cast<T>(value);
            return error;
          },
          [=](ServerConfig& c) { return std::to_string(get(c)); }};
}

template <class Get>
Option number_option(std::string_view flag, std::string_view metavar, std::string_view help,
                     Get get, double lo, double hi, bool exclusive_lo) {
  return {flag,
          metavar,
          help,
          Kind::number,
          [=](ServerConfig& c, const std::string& text) {
            double value = 0.0;
            std::string error = parse_number(text, lo, hi, exclusive_lo, value);
            if (error.empty()) get(c) = value;
            return error;
          },
          [=](ServerConfig& c) { return format_number(get(c)); }};
}

std::string set_listen(ServerConfig& c, const std::string& text) {
  const std::string expected =
      "must be HOST:PORT (e.g. 127.0.0.1:8080, [::1]:8080), got \"" + text + "\"";
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) return expected;
  std::string host = text.substr(0, colon);
  if (host.front() == '[') {
    if (host.size() < 3 || host.back() != ']') return expected;
    host = host.substr(1, host.size() - 2);
  }
  long long port = 0;
  const std::string error = parse_integer(text.substr(colon + 1), 0, 65535, port);
  if (!error.empty()) return "port " + error;
  c.listen_host = host == "localhost" ? "127.0.0.1" : host;
  c.listen_port = static_cast<std::uint16_t>(port);
  return {};
}

constexpr double kDay = 86400.0;  // [s] upper bound of every timeout
constexpr long long kMaxThreads = 1024;
constexpr long long kGiB = 1ll << 30;

const std::vector<Option>& options() {
  static const std::vector<Option> table = {
      {"listen", "HOST:PORT",
       "Address to listen on; port 0 picks a free port (the bound address is printed on "
       "stdout)",
       Kind::text, set_listen,
       [](ServerConfig& c) {
         const bool v6 = c.listen_host.find(':') != std::string::npos;
         return (v6 ? "[" + c.listen_host + "]" : c.listen_host) + ":" +
                std::to_string(c.listen_port);
       }},
      {"data", "DIR", "Data directory: the SQLite job store and the jobs' result files", Kind::text,
       [](ServerConfig& c, const std::string& text) {
         if (text.empty()) return std::string("must not be empty");
         c.data_dir = text;
         return std::string();
       },
       [](ServerConfig& c) { return c.data_dir.string(); }},
      integer_option(
          "workers", "Worker threads running jobs; 0 = one per core",
          [](ServerConfig& c) -> int& { return c.workers; }, 0, kMaxThreads),
      integer_option(
          "threads-per-job",
          "Threads inside one job's sweep; 0 = one per core (the pool already "
          "spreads jobs over the cores)",
          [](ServerConfig& c) -> int& { return c.threads_per_job; }, 0, kMaxThreads),
      integer_option(
          "io-threads", "Threads doing socket I/O (they never simulate)",
          [](ServerConfig& c) -> int& { return c.io_threads; }, 1, 64),
      integer_option(
          "handler-threads", "Threads handling requests (validation, job store, HDF5 slice reads)",
          [](ServerConfig& c) -> int& { return c.handler_threads; }, 1, 256),
      integer_option(
          "queue-size", "Queued jobs accepted; beyond that POST /v1/jobs is 503",
          [](ServerConfig& c) -> int& { return c.queue_size; }, 1, 1000000),
      integer_option(
          "max-body-bytes", "Largest request body (bigger: 413)",
          [](ServerConfig& c) -> std::uint64_t& { return c.max_body_bytes; }, 1024, 4 * kGiB),
      integer_option(
          "max-header-bytes", "Largest request header (bigger: 431)",
          [](ServerConfig& c) -> std::uint32_t& { return c.max_header_bytes; }, 1024, 1 << 20),
      number_option(
          "header-timeout", "SECONDS",
          "Time to receive a request's header once its first byte arrived",
          [](ServerConfig& c) -> double& { return c.header_timeout_s; }, 0.0, kDay, true),
      number_option(
          "body-timeout", "SECONDS", "Time to receive a request's body",
          [](ServerConfig& c) -> double& { return c.body_timeout_s; }, 0.0, kDay, true),
      number_option(
          "idle-timeout", "SECONDS", "Keep-alive: an idle connection is closed after this time",
          [](ServerConfig& c) -> double& { return c.idle_timeout_s; }, 0.0, kDay, true),
      number_option(
          "write-timeout", "SECONDS",
          "A client that accepts no byte of a response for this time is dropped",
          [](ServerConfig& c) -> double& { return c.write_timeout_s; }, 0.0, kDay, true),
      number_option(
          "drain-grace", "SECONDS",
          "SIGTERM/SIGINT: running jobs may finish within this time, then they are "
          "stopped and queued again for the next start",
          [](ServerConfig& c) -> double& { return c.drain_grace_s; }, 0.0, kDay, false),
      integer_option(
          "retry-after", "Retry-After (seconds) of a 503",
          [](ServerConfig& c) -> int& { return c.retry_after_s; }, 1, 86400),
      integer_option(
          "max-points", "Samples per response of a series slice (a hard cap)",
          [](ServerConfig& c) -> int& { return c.max_points_per_response; }, 1, 100000000),
      integer_option(
          "max-attempts", "Runs of a job interrupted by a crash or kill before it is failed",
          [](ServerConfig& c) -> int& { return c.max_attempts; }, 1, 1000),
      integer_option(
          "max-speeds", "Job limit: speeds of one job",
          [](ServerConfig& c) -> int& { return c.limits.max_speeds; }, 1, 10000000),
      number_option(
          "max-revolutions", "N", "Job limit: revolutions over all speeds",
          [](ServerConfig& c) -> double& { return c.limits.max_revolutions; }, 0.0, 1e300, true),
      number_option(
          "max-steps", "N", "Job limit: integration steps over all speeds",
          [](ServerConfig& c) -> double& { return c.limits.max_steps; }, 0.0, 1e300, true),
      number_option(
          "max-output-points", "N", "Job limit: stored samples over all speeds",
          [](ServerConfig& c) -> double& { return c.limits.max_output_points; }, 0.0, 1e300, true),
      number_option(
          "max-estimated-seconds", "SECONDS", "Job limit: estimated run time; 0 = no limit",
          [](ServerConfig& c) -> double& { return c.limits.max_estimated_seconds; }, 0.0, 1e300,
          false),
      // Scale-out (broker.h).
      {"broker", "redis://HOST:PORT[/DB]",
       "Run jobs on `rotordem worker` processes through Redis Streams: jobs are split into "
       "shards of shard-speeds speeds; this node keeps the job store and merges the results "
       "(default: none, jobs run in this process)",
       Kind::text,
       [](ServerConfig& c, const std::string& text) {
         std::string error;
         if (!parse_redis_url(text, error)) return error;
         c.broker = text;
         return std::string();
       },
       [](ServerConfig& c) { return c.broker.empty() ? std::string("none") : c.broker; }},
      integer_option(
          "shard-speeds",
          "With --broker: speeds per shard (a continuation sweep is always one shard)",
          [](ServerConfig& c) -> int& { return c.shard_speeds; }, 1, 10000000),
      integer_option(
          "max-result-bytes", "With --broker: largest shard result a worker may send",
          [](ServerConfig& c) -> std::uint64_t& { return c.max_result_bytes; }, 1024,
          64 * kGiB),
      // Security (auth.h, cors.h).
      {"tokens", "FILE",
       "API tokens file (JSON: name, scopes, sha256 of each token; see rotordem token-hash). "
       "Requests then need Authorization: Bearer <token>. Required on a non-loopback address "
       "unless --insecure-no-auth",
       Kind::text,
       [](ServerConfig& c, const std::string& text) {
         if (text.empty()) return std::string("must not be empty");
         c.tokens_file = text;
         return std::string();
       },
       [](ServerConfig& c) {
         return c.tokens_file.empty() ? std::string("none") : c.tokens_file.string();
       }},
      {"insecure-no-auth", "",
       "Serve without API tokens on a non-loopback address (only behind a proxy that "
       "authenticates every request)",
       Kind::boolean,
       [](ServerConfig& c, const std::string& text) {
         if (text != "true" && text != "false") {
           return "must be true or false, got \"" + text + "\"";
         }
         c.insecure_no_auth = text == "true";
         return std::string();
       },
       [](ServerConfig& c) { return std::string(c.insecure_no_auth ? "true" : "false"); }},
      {"cors-origins", "ORIGIN,...",
       "Browser origins (scheme://host[:port]) allowed to call the API cross-origin (CORS); "
       "comma-separated, a JSON array in the config file",
       Kind::list,
       [](ServerConfig& c, const std::string& text) {
         std::vector<std::string> origins;
         std::string_view rest = text;
         while (!rest.empty()) {
           const auto comma = rest.find(',');
           std::string origin(rest.substr(0, comma));
           while (!origin.empty() && origin.front() == ' ') origin.erase(origin.begin());
           while (!origin.empty() && origin.back() == ' ') origin.pop_back();
           if (const std::string error = validate_origin(origin); !error.empty()) return error;
           origins.push_back(std::move(origin));
           if (comma == std::string_view::npos) break;
           rest.remove_prefix(comma + 1);
         }
         c.cors_origins = std::move(origins);
         return std::string();
       },
       [](ServerConfig& c) {
         std::string out;
         for (const std::string& o : c.cors_origins) out += (out.empty() ? "" : ",") + o;
         return out.empty() ? std::string("none") : out;
       }},
  };
  return table;
}

const Option* find_option(std::string_view flag) {
  for (const Option& o : options()) {
    if (o.flag == flag) return &o;
  }
  return nullptr;
}

void apply_config_file(const std::string& file, ServerConfig& config,
                       std::vector<std::string>& errors) {
  const std::string where = "--config " + file;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    errors.push_back(where + ": cannot read the file: " +
                     std::error_code(errno, std::generic_category()).message());
    return;
  }
  std::ostringstream text;
  text << in.rdbuf();
  json doc;
  try {
    doc = json::parse(text.str());
  } catch (const json::parse_error& e) {
    errors.push_back(where + ": invalid JSON at byte " + std::to_string(e.byte) + ": " + e.what());
    return;
  }
  if (!doc.is_object()) {
    errors.push_back(where + ": must be a JSON object of options");
    return;
  }
  for (const auto& [key, value] : doc.items()) {
    const std::string pointer = where + ": /" + key;
    const Option* option = nullptr;
    for (const Option& o : options()) {
      if (config_key(o.flag) == key) option = &o;
    }
    if (option == nullptr) {
      errors.push_back(pointer + ": unknown option (see rotordem serve --help)");
      continue;
    }
    std::string text_value;
    bool typed = true;
    switch (option->kind) {
      case Kind::text:
        typed = value.is_string();
        if (typed) text_value = value.get<std::string>();
        break;
      case Kind::number:
        typed = value.is_number();
        if (typed) text_value = value.dump();
        break;
      case Kind::boolean:
        typed = value.is_boolean();
        if (typed) text_value = value.get<bool>() ? "true" : "false";
        break;
      case Kind::list:
        typed = value.is_array() && std::all_of(value.begin(), value.end(),
                                                [](const json& v) { return v.is_string(); });
        for (std::size_t i = 0; typed && i < value.size(); ++i) {
          text_value += (i == 0 ? "" : ",") + value[i].get<std::string>();
        }
        break;
    }
    if (!typed) {
      const char* expected = "string";
      switch (option->kind) {
        case Kind::text:
          break;
        case Kind::number:
          expected = "number";
          break;
        case Kind::boolean:
          expected = "boolean";
          break;
        case Kind::list:
          expected = "array of strings";
          break;
      }
      errors.push_back(pointer + ": must be a " + std::string(expected) + ", got " + value.dump());
      continue;
    }
    const std::string error = option->set(config, text_value);
    if (!error.empty()) errors.push_back(pointer + ": " + error);
  }
}

}  // namespace

int ServerConfig::effective_workers() const {
  if (workers > 0) return workers;
  return available_cpus();  // the cgroup CPU quota of a container, not the host's cores
}

ConfigOutcome parse_serve_arguments(int argc, char** argv) {
  ConfigOutcome outcome;
  struct FlagValue {
    const Option* option;
    std::string flag;
    std::string value;
  };
  std::vector<FlagValue> flags;
  std::optional<std::string> config_file;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      outcome.help = true;
      return outcome;
    }
    if (arg.rfind("--", 0) != 0) {
      outcome.errors.push_back("unexpected argument \"" + arg + "\" (see rotordem serve --help)");
      continue;
    }
    const auto equals = arg.find('=');
    const std::string name = arg.substr(2, equals == std::string::npos ? arg.npos : equals - 2);
    std::optional<std::string> value;
    const Option* option = find_option(name);
    if (equals != std::string::npos) {
      value = arg.substr(equals + 1);
    } else if (option != nullptr && option->kind == Kind::boolean) {
      value = "true";  // a flag: --insecure-no-auth
    } else if (i + 1 < argc) {
      value = argv[++i];
    }
    if (option == nullptr && name != "config") {
      outcome.errors.push_back("unknown option --" + name + " (see rotordem serve --help)");
      continue;
    }
    if (!value) {
      outcome.errors.push_back("--" + name + " needs a value");
      continue;
    }
    if (option == nullptr) {
      config_file = *value;
    } else {
      flags.push_back({option, "--" + name, *value});
    }
  }
  ServerConfig config;
  if (config_file) apply_config_file(*config_file, config, outcome.errors);
  for (const FlagValue& f : flags) {
    const std::string error = f.option->set(config, f.value);
    if (!error.empty()) outcome.errors.push_back(f.flag + ": " + error);
  }
  if (outcome.errors.empty()) {
    for (std::string& e : apply_security_options(config)) outcome.errors.push_back(std::move(e));
  }
  if (outcome.errors.empty()) outcome.config = std::move(config);
  return outcome;
}

std::string help_text() {
  std::ostringstream out;
  out << "Usage: rotordem serve [OPTIONS]\n\n"
         "Runs the rotordem HTTP/JSON service (API v1, OpenAPI document at /v1/openapi.json).\n"
         "Jobs are kept in DIR/rotordem.sqlite3 and their results in DIR/jobs/<id>/; after a\n"
         "restart with the same DIR, finished jobs are served again and interrupted ones run\n"
         "again. SIGTERM or SIGINT drains: no new connections or jobs, running jobs get\n"
         "--drain-grace seconds, then they are stopped and queued again; exit status 0.\n\n"
         "Options (each can also be set in the --config file under the key shown, e.g.\n"
         "{\"queue_size\": 16}; a flag overrides the file):\n"
         "  --config FILE\n"
         "      JSON object of options (keys as below)\n"
         "  --help\n"
         "      This text\n";
  ServerConfig defaults;
  for (const Option& o : options()) {
    out << "  --" << o.flag << " " << o.metavar << "    [key \"" << config_key(o.flag)
        << "\", default " << o.show(defaults) << "]\n      " << o.help << "\n";
  }
  return out.str();
}

}  // namespace rotordem::server
