// libFuzzer target: the HTTP request path without sockets. Raw bytes go through Beast's
// request parser with the session's limits (server/http/session.cc), each complete request
// (pipelined ones too) through Router::handle, and the reply is serialised as the session
// would write it. A request the parser refuses gets the session's problem response.
//
// The first input byte picks the server: bit 0 set = API tokens on (reader: read, submitter:
// read+submit, boss: admin; tokens "reader-token", "submitter-token", "boss-token") and an
// allowed origin http://allowed.test; clear = the loopback default (no tokens). Each input
// gets a fresh in-memory job store holding two jobs of known ids (aaaa... queued, owned by
// submitter; bbbb... succeeded, owned by boss, with no result files), so runs are repeatable
// and ownership, cancel and delete are reachable.
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include "server/http/auth.h"
#include "server/http/config.h"
#include "server/http/job_queue.h"
#include "server/http/job_service.h"
#include "server/http/job_store.h"
#include "server/http/metrics.h"
#include "server/http/router.h"
#include "server/http/sha256.h"
#include "server/http/worker_pool.h"

namespace {

using namespace rotordem::server;
namespace fs = std::filesystem;

constexpr std::uint32_t kHeaderLimit = 16u << 10;  // the defaults of ServerConfig
constexpr std::uint64_t kBodyLimit = 1u << 20;     // smaller than the default: faster runs
constexpr int kMaxRequestsPerInput = 8;

const fs::path& jobs_dir() {
  static const fs::path dir = [] {
    char pattern[] = "/tmp/rotordem-fuzz-http-XXXXXX";
    const char* made = mkdtemp(pattern);
    if (made == nullptr) std::abort();
    return fs::path(made);
  }();
  return dir;
}

ServerConfig make_config(bool auth) {
  ServerConfig c;
  c.queue_size = 4;
  c.max_body_bytes = kBodyLimit;
  c.max_header_bytes = kHeaderLimit;
  c.limits.max_speeds = 64;
  if (auth) {
    std::string file = "{\"tokens\": [";
    const char* entries[][2] = {
        {"reader", "\"read\""}, {"submitter", "\"read\", \"submit\""}, {"boss", "\"admin\""}};
    for (int i = 0; i < 3; ++i) {
      file += std::string(i == 0 ? "" : ",") + "{\"name\": \"" + entries[i][0] +
              "\", \"scopes\": [" + entries[i][1] + "], \"sha256\": \"" +
              sha256_hex(std::string(entries[i][0]) + "-token") + "\"}";
    }
    file += "]}";
    std::vector<std::string> errors;
    auto tokens = TokenSet::parse(file, "fuzz", errors);
    if (!tokens) std::abort();
    c.tokens = std::make_shared<const TokenSet>(std::move(*tokens));
    c.cors_origins = {"http://allowed.test"};
  }
  return c;
}

JobRecord known_job(char digit, JobState state, const std::string& owner) {
  JobRecord r;
  r.id = std::string(32, digit);
  r.name = std::string("known-") + digit;
  r.state = state;
  r.document = "{}";
  r.submitted_ms = 1;
  r.speeds_total = 1;
  r.owner = owner;
  return r;
}

void serialise(Reply& reply) {
  // What the session writes: every byte of a string body; a file body is not opened here.
  if (auto* s = std::get_if<StringResponse>(&reply.message)) {
    std::ostringstream out;
    out << *s;
    if (out.str().empty()) std::abort();
  }
  const unsigned status = reply.status();
  if (status < 100 || status > 599) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const ServerConfig open_config = make_config(false);
  static const ServerConfig auth_config = make_config(true);
  const ServerConfig& config = (data[0] & 1) != 0 ? auth_config : open_config;

  JobStore store(":memory:");
  store.insert(known_job('a', JobState::queued, "submitter"));
  store.insert(known_job('b', JobState::succeeded, "boss"));
  JobQueue queue(static_cast<std::size_t>(config.queue_size));
  queue.push_recovered(std::string(32, 'a'));
  Metrics metrics;
  WorkerPool pool(store, queue, metrics, config, jobs_dir());  // never started: nothing runs
  JobService service(store, queue, pool, config, jobs_dir());
  Router router(service, metrics, config);

  beast::flat_buffer buffer;
  if (size > 1) {  // memcpy of nothing from an empty buffer's null pointer is undefined
    auto space = buffer.prepare(size - 1);
    std::memcpy(space.data(), data + 1, size - 1);
    buffer.commit(size - 1);
  }
  for (int n = 0; n < kMaxRequestsPerInput && buffer.size() > 0; ++n) {
    http::request_parser<http::string_body> parser;
    parser.header_limit(kHeaderLimit);
    parser.body_limit(kBodyLimit);
    parser.eager(true);
    beast::error_code ec;
    while (!ec && !parser.is_done() && buffer.size() > 0) {
      const std::size_t used = parser.put(buffer.data(), ec);
      buffer.consume(used);
      if (ec == http::error::need_more) {
        ec = {};
        if (used == 0) break;  // the input ends inside the message
      }
    }
    if (!parser.is_done()) {
      if (!ec) parser.put_eof(ec);
      if (!ec && !parser.is_done()) return 0;
    }
    if (ec) {
      // The session answers a request it cannot read with a problem and closes.
      const Problem p = make_problem("bad-request", "not valid HTTP/1.1: " + ec.message());
      Reply reply;
      reply.message = router.problem_response(p, "", 11, false);
      serialise(reply);
      return 0;
    }
    Reply reply = router.handle(parser.release());
    serialise(reply);
  }
  return 0;
}
