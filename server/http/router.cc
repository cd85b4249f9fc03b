#include "server/http/router.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <optional>
#include <set>

#include "api/version.h"
#include "server/http/auth.h"
#include "server/http/cors.h"
#include "server/http/gzip.h"
#include "server/http/router_context.h"
#include "server/http/log.h"
#include "server/http/result_files.h"

namespace rotordem::server {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr int kDefaultPageSize = 50;
constexpr int kMaxPageSize = 500;
constexpr std::string_view kJson = "application/json";
constexpr std::string_view kHdf5 = "application/x-hdf5";
constexpr std::string_view kPrometheusText = "text/plain; version=0.0.4; charset=utf-8";
constexpr std::size_t kJobIdLength = 32;

// FNV-1a, 64 bit: a strong validator of a representation's bytes (not a security hash).
std::string strong_etag(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string tag = "\"";
  for (int shift = 60; shift >= 0; shift -= 4) tag += kHex[(h >> shift) & 0xf];
  tag += '"';
  return tag;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// If-None-Match (RFC 9110 §13.1.2): weak comparison, "*" matches any current representation.
bool none_match(std::string_view header, std::string_view etag) {
  const auto opaque = [](std::string_view tag) {
    tag = trim(tag);
    if (tag.starts_with("W/")) tag.remove_prefix(2);
    return tag;
  };
  while (!header.empty()) {
    const auto comma = header.find(',');
    const std::string_view item = trim(header.substr(0, comma));
    if (item == "*" || (!item.empty() && opaque(item) == opaque(etag))) return true;
    if (comma == std::string_view::npos) break;
    header.remove_prefix(comma + 1);
  }
  return false;
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Percent-decoding; `plus_is_space` for query components. nullopt on a bad escape.
std::optional<std::string> percent_decode(std::string_view s, bool plus_is_space) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%') {
      if (i + 2 >= s.size()) return std::nullopt;
      const int hi = hex_value(s[i + 1]);
      const int lo = hex_value(s[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else if (s[i] == '+' && plus_is_space) {
      out += ' ';
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string percent_encode(std::string_view s) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) != 0 || c == '-' || c == '_' || c == '.' || c == '~' || c == ',') {
      out += ch;
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
  }
  return out;
}

bool is_job_id(std::string_view s) {
  return s.size() == kJobIdLength && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

std::optional<std::uint64_t> parse_unsigned(std::string_view text) {
  std::uint64_t value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

// A file name for Content-Disposition: the job's name reduced to [A-Za-z0-9._-].
std::string download_name(const JobRecord& job) {
  std::string name;
  for (const char c : job.name) {
    const auto u = static_cast<unsigned char>(c);
    name += (std::isalnum(u) != 0 || c == '-' || c == '_' || c == '.') ? c : '_';
  }
  if (name.empty()) name = "job";
  return name + "-" + job.id.substr(0, 8) + ".h5";
}

// 400 for invalid query parameters: errors = [{"parameter", "message"}, ...].
Problem bad_parameters(const json& errors) {
  Problem p = make_problem("bad-request", errors.front()["parameter"].get<std::string>() + ": " +
                                              errors.front()["message"].get<std::string>());
  p.extensions["errors"] = errors;
  return p;
}

std::string verb_name(http::verb v) { return std::string(http::to_string(v)); }

}  // namespace

Router::Router(JobService& jobs, Metrics& metrics, const ServerConfig& config)
    : jobs_(jobs), metrics_(metrics), config_(config) {
  const auto route = [&](std::string pattern, std::vector<std::pair<http::verb, Handler>> m) {
    Route r;
    r.pattern = pattern;
    std::string_view p = pattern;
    p.remove_prefix(1);
    while (true) {
      const auto slash = p.find('/');
      r.segments.emplace_back(p.substr(0, slash));
      if (slash == std::string_view::npos) break;
      p.remove_prefix(slash + 1);
    }
    r.methods = std::move(m);
    routes_.push_back(std::move(r));
  };
  using V = http::verb;
  route("/livez", {{V::get, &Router::livez}});
  route("/readyz", {{V::get, &Router::readyz}});
  route("/metrics", {{V::get, &Router::metrics}});
  route("/v1/openapi.json", {{V::get, &Router::openapi}});
  route("/v1/problems/{slug}", {{V::get, &Router::problem_type}});
  route("/v1/jobs", {{V::get, &Router::list}, {V::post, &Router::submit}});
  route("/v1/jobs/{id}", {{V::get, &Router::get_job}, {V::delete_, &Router::delete_job}});
  route("/v1/jobs/{id}/cancel", {{V::post, &Router::cancel}});
  route("/v1/jobs/{id}/result", {{V::get, &Router::result}});
  route("/v1/jobs/{id}/result.h5", {{V::get, &Router::result_h5}});
  route("/v1/jobs/{id}/speeds/{k}/{series}", {{V::get, &Router::series}});
  // router_live.cc: partial results, the bundled examples, the dashboard.
  route("/v1/jobs/{id}/speeds", {{V::get, &Router::speeds}});
  route("/v1/jobs/{id}/document", {{V::get, &Router::job_document}});
  route("/v1/examples", {{V::get, &Router::examples}});
  route("/v1/worker/jobs/{id}/shards/{k}", {{V::post, &Router::worker_shard}});
  route("/v1/examples/{name}", {{V::get, &Router::example}});
  route("/", {{V::get, &Router::dashboard_index}});
  route("/dashboard/{file}", {{V::get, &Router::dashboard_file}});
}

Reply Router::handle(const Request& request) const {
  Reply reply = handle_uncors(request);
  std::visit([&](auto& m) { add_cors_headers(m.base(), request, config_); }, reply.message);
  return reply;
}

Reply Router::handle_uncors(const Request& request) const {
  try {
    Reply reply = dispatch(request);
    if (request.method() == http::verb::head) {
      // The GET response's header with no body (Content-Length is the GET's).
      if (auto* file = std::get_if<FileResponse>(&reply.message)) {
        StringResponse head{file->result(), file->version()};
        for (const auto& field : file->base()) head.set(field.name_string(), field.value());
        head.keep_alive(file->keep_alive());
        reply.message = std::move(head);
      } else {
        std::get<StringResponse>(reply.message).body().clear();
      }
    }
    return reply;
  } catch (const std::exception& e) {
    log_line(std::string("internal error on ") + std::string(request.target()) + ": " + e.what());
    Reply reply;
    reply.route = "error";
    const std::string target(request.target());
    reply.message = problem_response(
        make_problem("internal-error", redact_paths(e.what(), jobs_.data_dir())),
                                     target.substr(0, target.find('?')), request.version(), false);
    return reply;
  }
}

Reply Router::dispatch(const Request& request) const {
  const std::string_view target = request.target();
  const auto question = target.find('?');
  Context c{request, std::string(target.substr(0, question)), {}, {}, "unmatched", {}};

  const auto bad_target = [&](const std::string& detail) {
    Reply reply;
    reply.route = "unmatched";
    reply.message = problem_response(make_problem("bad-request", detail), c.path, request.version(),
                                     request.keep_alive());
    return reply;
  };
  if (!c.path.starts_with("/")) return bad_target("the request target must be an absolute path");
  if (question != std::string_view::npos) {
    std::string_view q = target.substr(question + 1);
    while (!q.empty()) {
      const auto amp = q.find('&');
      const std::string_view item = q.substr(0, amp);
      if (!item.empty()) {
        const auto eq = item.find('=');
        auto key = percent_decode(item.substr(0, eq), true);
        auto value = percent_decode(eq == std::string_view::npos ? "" : item.substr(eq + 1), true);
        if (!key || !value) return bad_target("bad percent-encoding in the query");
        c.query.emplace_back(std::move(*key), std::move(*value));
      }
      if (amp == std::string_view::npos) break;
      q.remove_prefix(amp + 1);
    }
  }
  std::vector<std::string> segments;
  {
    std::string_view p = c.path;
    p.remove_prefix(1);
    while (true) {
      const auto slash = p.find('/');
      auto segment = percent_decode(p.substr(0, slash), false);
      if (!segment) return bad_target("bad percent-encoding in the path");
      segments.push_back(std::move(*segment));
      if (slash == std::string_view::npos) break;
      p.remove_prefix(slash + 1);
    }
  }

  for (const Route& r : routes_) {
    if (r.segments.size() != segments.size()) continue;
    std::map<std::string, std::string> params;
    bool match = true;
    for (std::size_t i = 0; i < segments.size() && match; ++i) {
      if (r.segments[i].starts_with("{")) {
        params[r.segments[i].substr(1, r.segments[i].size() - 2)] = segments[i];
      } else {
        match = r.segments[i] == segments[i];
      }
    }
    if (!match) continue;
    c.params = std::move(params);
    c.route = r.pattern;
    const http::verb method =
        request.method() == http::verb::head ? http::verb::get : request.method();
    std::string allow;
    for (const auto& [verb, handler] : r.methods) {
      allow += (allow.empty() ? "" : ", ") + verb_name(verb);
      if (verb == http::verb::get) allow += ", HEAD";
    }
    if (method == http::verb::options) return options(c, allow);
    for (const auto& [verb, handler] : r.methods) {
      if (verb != method) continue;
      // Browser rules (cors.h), then the token and its scope (auth.h), then the handler.
      if (auto refused = check_browser_rules(request, config_)) return problem_reply(c, *refused);
      auto who = authenticate(request, config_.tokens.get(), required_scope(r.pattern, method));
      if (auto* problem = std::get_if<Problem>(&who)) return problem_reply(c, *problem);
      c.principal = std::move(std::get<Principal>(who));
      return handler(*this, c);
    }
    Problem p = make_problem("method-not-allowed", std::string(request.method_string()) +
                                                       " is not allowed on " + r.pattern +
                                                       "; allowed: " + allow);
    p.headers.emplace_back("Allow", allow);
    return problem_reply(c, p);
  }
  return problem_reply(c, make_problem("not-found", "no route " + c.path));
}

Reply Router::options(const Context& c, const std::string& allow) const {
  auto answer = options_response(c.request, config_, allow);
  if (auto* problem = std::get_if<Problem>(&answer)) return problem_reply(c, *problem);
  Reply reply;
  reply.route = c.route;
  auto& res = std::get<StringResponse>(answer);
  res.set(http::field::server, "rotordem/" + std::string(api::rotordem_version()));
  res.keep_alive(c.request.keep_alive() && !jobs_.draining());
  reply.message = std::move(res);
  return reply;
}

StringResponse Router::respond(const Context& c, http::status status, std::string body,
                               std::string_view content_type) const {
  StringResponse res{status, c.request.version()};
  res.set(http::field::server, "rotordem/" + std::string(api::rotordem_version()));
  res.set(http::field::content_type, content_type);
  res.keep_alive(c.request.keep_alive() && !jobs_.draining());
  res.body() = std::move(body);
  res.prepare_payload();
  return res;
}

StringResponse Router::problem_response(const Problem& problem, std::string_view instance,
                                        unsigned version, bool keep_alive) const {
  StringResponse res{static_cast<http::status>(problem.status), version};
  res.set(http::field::server, "rotordem/" + std::string(api::rotordem_version()));
  res.set(http::field::content_type, kProblemContentType);
  res.set(http::field::cache_control, "no-store");
  for (const auto& [name, value] : problem.headers) res.set(name, value);
  res.keep_alive(keep_alive && !jobs_.draining());
  res.body() = json_text(problem_json(problem, instance));
  res.prepare_payload();
  return res;
}

Reply Router::problem_reply(const Context& c, const Problem& problem) const {
  Reply reply;
  reply.route = c.route;
  reply.message = problem_response(problem, c.path, c.request.version(), c.request.keep_alive());
  return reply;
}

Reply Router::json_reply(const Context& c, http::status status, const json& body) const {
  return bytes_reply(c, status, json_text(body), kJson);
}

Reply Router::bytes_reply(const Context& c, http::status status, std::string text,
                          std::string_view content_type) const {
  Reply reply;
  reply.route = c.route;
  if (status == http::status::ok && c.request.method() != http::verb::post) {
    const bool gzip =
        text.size() >= kGzipMinBytes && accepts_gzip(c.header(http::field::accept_encoding));
    const std::string etag = gzip ? gzip_etag(strong_etag(text)) : strong_etag(text);
    const auto inm = c.request.find(http::field::if_none_match);
    if (inm != c.request.end() && none_match(inm->value(), etag)) {
      StringResponse res = respond(c, http::status::not_modified, {}, kJson);
      res.erase(http::field::content_type);
      res.erase(http::field::content_length);
      res.set(http::field::etag, etag);
      res.set(http::field::cache_control, "no-cache");
      res.set(http::field::vary, "Accept-Encoding");
      reply.message = std::move(res);
      return reply;
    }
    StringResponse res = respond(
        c, status, gzip ? gzip_compress(text, kGzipLevelResponse) : std::move(text), content_type);
    if (gzip) res.set(http::field::content_encoding, "gzip");
    res.set(http::field::etag, etag);
    res.set(http::field::cache_control, "no-cache");
    res.set(http::field::vary, "Accept-Encoding");
    reply.message = std::move(res);
    return reply;
  }
  StringResponse res = respond(c, status, std::move(text), content_type);
  res.set(http::field::cache_control, "no-store");
  reply.message = std::move(res);
  return reply;
}

Reply Router::file_reply(const Context& c, const fs::path& file, std::string_view content_type,
                         const std::string& disposition, bool ranges) const {
  std::uint64_t size = 0;
  std::string etag;
  try {
    etag = file_etag(file, size);
  } catch (const std::exception& e) {
    return problem_reply(c, make_problem("internal-error",
                                         "the result file " + file.filename().string() +
                                             " is missing: " + redact_paths(e.what(), jobs_.data_dir())));
  }
  const auto header = [&](auto& res) {
    res.set(http::field::server, "rotordem/" + std::string(api::rotordem_version()));
    res.set(http::field::etag, etag);
    res.set(http::field::cache_control, "no-cache");
    if (ranges) res.set(http::field::accept_ranges, "bytes");
    if (!disposition.empty()) res.set(http::field::content_disposition, disposition);
    res.keep_alive(c.request.keep_alive() && !jobs_.draining());
  };
  Reply reply;
  reply.route = c.route;
  const auto inm = c.request.find(http::field::if_none_match);
  if (inm != c.request.end() && none_match(inm->value(), etag)) {
    StringResponse res{http::status::not_modified, c.request.version()};
    header(res);
    reply.message = std::move(res);
    return reply;
  }
  std::uint64_t first = 0;
  std::uint64_t length = size;
  bool partial = false;
  const auto range = c.request.find(http::field::range);
  const auto if_range = c.request.find(http::field::if_range);
  // If-Range with another validator: the file changed, send all of it (RFC 9110 §13.1.5).
  const bool range_applies = ranges && range != c.request.end() &&
                             (if_range == c.request.end() || trim(if_range->value()) == etag);
  if (range_applies) {
    const auto parsed = parse_range(range->value(), size);
    if (std::holds_alternative<RangeUnsatisfiable>(parsed)) {
      Problem p = make_problem("range-not-satisfiable",
                               "the file has " + std::to_string(size) + " bytes; Range " +
                                   std::string(range->value()) + " selects none of them");
      p.headers.emplace_back("Content-Range", "bytes */" + std::to_string(size));
      return problem_reply(c, p);
    }
    if (const auto* r = std::get_if<ByteRange>(&parsed)) {
      first = r->first;
      length = r->last - r->first + 1;
      partial = true;
    }
  }
  FileResponse res{partial ? http::status::partial_content : http::status::ok, c.request.version()};
  header(res);
  res.set(http::field::content_type, content_type);
  if (partial) {
    res.set(http::field::content_range, "bytes " + std::to_string(first) + "-" +
                                            std::to_string(first + length - 1) + "/" +
                                            std::to_string(size));
  }
  beast::error_code ec;
  res.body().file.open(file.c_str(), beast::file_mode::scan, ec);
  if (ec) {
    return problem_reply(
        c, make_problem("internal-error", "cannot open the result file: " + ec.message()));
  }
  res.body().offset = first;
  res.body().length = length;
  res.prepare_payload();
  reply.message = std::move(res);
  return reply;
}

std::variant<JobRecord, Reply> Router::find_job(const Context& c, bool succeeded) const {
  const std::string& id = c.param("id");
  std::optional<JobRecord> job = is_job_id(id) ? jobs_.get(id) : std::nullopt;
  // Another owner's job is answered exactly as a job that does not exist (auth.h).
  if (job && !c.principal.may_see(job->owner)) job.reset();
  if (!job) return problem_reply(c, make_problem("not-found", "no job " + id));
  if (succeeded && job->state != JobState::succeeded) {
    const std::string state(to_string(job->state));
    std::string detail = "job " + id + " is " + state;
    if (job->state == JobState::failed || job->state == JobState::cancelled) {
      detail += " and has no result";
    } else {
      detail += "; its result is ready when it has succeeded";
    }
    Problem p = make_problem("result-not-ready", detail);
    p.extensions["state"] = state;
    p.extensions["job"] = "/v1/jobs/" + id;
    return problem_reply(c, p);
  }
  return std::move(*job);
}

// A succeeded job whose file is gone or damaged on disk: never served as 200.
Reply Router::damaged_result(const Context& c, const JobRecord& job,
                             const std::string& damage) const {
  log_line("job " + job.id + ": result not served: " + damage);
  Problem p = make_problem("internal-error", "the result of job " + job.id +
                                                 " cannot be served: " + damage +
                                                 "; the server's data directory lost it");
  p.extensions["job"] = "/v1/jobs/" + job.id;
  return problem_reply(c, p);
}

Reply Router::livez(const Context& c) const {
  return json_reply(c, http::status::ok, {{"status", "ok"}});
}

Reply Router::readyz(const Context& c) const {
  const Readiness r = jobs_.readiness();
  const json checks = {{"store_open", r.store_open},
                       {"workers_running", r.workers_running},
                       {"not_draining", r.not_draining},
                       {"data_dir_writable", r.data_dir_writable}};
  // Informational: a full queue refuses submissions (503 queue-full), not status polls.
  const json queue = {{"full", r.queue_full}};
  // Informational too: while Redis is away jobs wait in the store and nothing is lost.
  json broker = nullptr;
  if (r.broker) {
    broker = {{"url", r.broker->url},
              {"connected", r.broker->connected},
              {"error", r.broker->last_error.empty() ? json(nullptr) : json(r.broker->last_error)},
              {"workers", r.broker->workers},
              {"stream_length", r.broker->stream_length},
              {"pending", r.broker->pending},
              {"lag", r.broker->lag}};
  }
  if (r.ok()) {
    json body = {{"status", "ready"}, {"checks", checks}, {"queue", queue}};
    if (r.broker) body["broker"] = broker;
    return json_reply(c, http::status::ok, body);
  }
  std::string failing;
  for (const auto& [name, ok] : checks.items()) {
    if (!ok.get<bool>()) failing += (failing.empty() ? "" : ", ") + name;
  }
  if (!r.data_dir_writable) failing += " (" + r.data_dir_reason + ")";
  Problem p = make_problem("not-ready", "not ready: " + failing);
  p.extensions["checks"] = checks;
  p.extensions["queue"] = queue;
  if (r.broker) p.extensions["broker"] = broker;
  p.headers.emplace_back("Retry-After", std::to_string(config_.retry_after_s));
  return problem_reply(c, p);
}

// A `rotordem worker`'s result of one shard (broker.h): the first per shard is kept (200
// accepted), a later one is a 200 duplicate, so a worker can always retry safely.
Reply Router::worker_shard(const Context& c) const {
  Broker* broker = jobs_.broker();
  if (broker == nullptr) {
    return problem_reply(c, make_problem("not-found", "this server runs without --broker"));
  }
  int shard = -1;
  try {
    shard = std::stoi(c.param("k"));
  } catch (const std::exception&) {
    shard = -1;
  }
  const ShardAnswer a = broker->accept(c.param("id"), shard, c.request.body());
  switch (a.acceptance) {
    case ShardAcceptance::accepted:
      return json_reply(c, http::status::ok, {{"accepted", true}, {"detail", a.detail}});
    case ShardAcceptance::duplicate:
      return json_reply(c, http::status::ok, {{"accepted", false}, {"detail", a.detail}});
    case ShardAcceptance::not_found:
      return problem_reply(c, make_problem("not-found", a.detail));
    case ShardAcceptance::not_running:
      return problem_reply(c, make_problem("job-not-running", a.detail));
    case ShardAcceptance::invalid:
      return problem_reply(c, make_problem("invalid-shard-result", a.detail));
  }
  return problem_reply(c, make_problem("invalid-shard-result", a.detail));
}

Reply Router::metrics(const Context& c) const {
  Reply reply;
  reply.route = c.route;
  StringResponse res =
      respond(c, http::status::ok, metrics_.render(jobs_.gauges()), kPrometheusText);
  res.set(http::field::cache_control, "no-store");
  reply.message = std::move(res);
  return reply;
}

Reply Router::openapi(const Context& c) const {
  return json_reply(c, http::status::ok, json::parse(openapi_document()));
}

Reply Router::problem_type(const Context& c) const {
  const ProblemType* type = find_problem_type(c.param("slug"));
  if (type == nullptr) {
    return problem_reply(c, make_problem("not-found", "no problem type " + c.param("slug")));
  }
  return json_reply(c, http::status::ok,
                    {{"type", problem_type_uri(type->slug)},
                     {"title", type->title},
                     {"status", type->status},
                     {"description", type->description}});
}

Reply Router::submit(const Context& c) const {
  const auto content_type = c.request.find(http::field::content_type);
  if (content_type != c.request.end()) {
    std::string media(trim(content_type->value().substr(0, content_type->value().find(';'))));
    std::transform(media.begin(), media.end(), media.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    if (media != kJson && !media.ends_with("+json")) {
      return problem_reply(c,
                           make_problem("unsupported-media-type",
                                        "Content-Type " + std::string(content_type->value()) +
                                            ": send the job document as application/json (curl: -H "
                                            "'Content-Type: application/json')"));
    }
  }
  const auto key = c.request.find("Idempotency-Key");
  SubmitResult r = jobs_.submit(c.request.body(),
                                key == c.request.end() ? std::string() : std::string(key->value()),
                                c.principal.owner());
  if (r.problem) return problem_reply(c, *r.problem);
  Reply reply =
      json_reply(c, r.created ? http::status::accepted : http::status::ok, jobs_.resource(*r.job));
  auto& res = std::get<StringResponse>(reply.message);
  res.set(http::field::location, "/v1/jobs/" + r.job->id);
  if (!r.created) res.set("Idempotent-Replayed", "true");
  return reply;
}

Reply Router::list(const Context& c) const {
  int limit = kDefaultPageSize;
  std::optional<std::int64_t> cursor;
  std::int64_t offset = 0;
  std::vector<JobState> states;
  std::string state_text;
  json errors = json::array();
  const auto error = [&](const std::string& parameter, const std::string& message) {
    errors.push_back({{"parameter", parameter}, {"message", message}});
  };
  for (const auto& [key, value] : c.query) {
    // An integer parameter in [lo, hi], or an error.
    const auto bounded = [&, &key = key, &value = value](std::uint64_t lo, std::uint64_t hi,
                                                         const char* message) {
      const auto v = parse_unsigned(value);
      if (!v || *v < lo || *v > hi) error(key, message);
      return v && *v >= lo && *v <= hi ? v : std::nullopt;
    };
    if (key == "limit") {
      const std::string message = "must be an integer from 1 to " + std::to_string(kMaxPageSize);
      if (const auto v = bounded(1, kMaxPageSize, message.c_str())) limit = static_cast<int>(*v);
    } else if (key == "cursor") {
      if (const auto v = bounded(0, INT64_MAX, "must be a next_cursor of a previous page")) {
        cursor = static_cast<std::int64_t>(*v);
      }
    } else if (key == "offset") {
      if (const auto v = bounded(0, INT32_MAX, "must be a non-negative integer")) {
        offset = static_cast<std::int64_t>(*v);
      }
    } else if (key == "state") {
      state_text = value;
      std::string_view rest = value;
      while (true) {
        const auto comma = rest.find(',');
        const std::string_view name = trim(rest.substr(0, comma));
        if (const auto s = parse_job_state(name)) {
          states.push_back(*s);
        } else {
          error(key, "unknown state \"" + std::string(name) +
                         "\"; states: queued, running, succeeded, failed, cancelling, "
                         "cancelled (comma-separated)");
        }
        if (comma == std::string_view::npos) break;
        rest.remove_prefix(comma + 1);
      }
    } else {
      error(key, "unknown parameter; GET /v1/jobs takes limit, cursor, offset, state");
    }
  }
  if (!errors.empty()) return problem_reply(c, bad_parameters(errors));
  // Non-admin tokens list their own jobs only.
  const std::optional<std::string> owner =
      c.principal.admin() ? std::nullopt : std::optional<std::string>(c.principal.owner());
  const JobPage page = jobs_.list(states, limit, cursor, offset, owner);
  json items = json::array();
  for (const JobRecord& job : page.jobs) items.push_back(jobs_.resource(job));
  json body = {{"jobs", std::move(items)}, {"limit", limit}};
  if (page.next_cursor) {
    const std::string next_cursor = std::to_string(*page.next_cursor);
    body["next_cursor"] = next_cursor;
    std::string next = "/v1/jobs?limit=" + std::to_string(limit) + "&cursor=" + next_cursor;
    if (!state_text.empty()) next += "&state=" + percent_encode(state_text);
    body["links"] = {{"next", next}};
  } else {
    body["next_cursor"] = nullptr;
    body["links"] = json::object();
  }
  return json_reply(c, http::status::ok, body);
}

Reply Router::get_job(const Context& c) const {
  auto found = find_job(c, false);
  if (auto* reply = std::get_if<Reply>(&found)) return std::move(*reply);
  return json_reply(c, http::status::ok, jobs_.resource(std::get<JobRecord>(found)));
}

Reply Router::delete_job(const Context& c) const {
  const std::string& id = c.param("id");
  if (auto found = find_job(c, false); std::holds_alternative<Reply>(found)) {
    return std::move(std::get<Reply>(found));
  }
  const RemoveOutcome outcome = is_job_id(id) ? jobs_.remove(id) : RemoveOutcome::not_found;
  if (outcome == RemoveOutcome::not_found) {
    return problem_reply(c, make_problem("not-found", "no job " + id));
  }
  if (outcome == RemoveOutcome::not_finished) {
    const std::optional<JobRecord> job = jobs_.get(id);
    const std::string state = job ? std::string(to_string(job->state)) : "unknown";
    Problem p = make_problem("job-not-finished", "job " + id + " is " + state +
                                                     "; cancel it (POST /v1/jobs/" + id +
                                                     "/cancel) and delete it when cancelled");
    p.extensions["state"] = state;
    return problem_reply(c, p);
  }
  Reply reply;
  reply.route = c.route;
  StringResponse res = respond(c, http::status::no_content, {}, kJson);
  res.erase(http::field::content_type);
  reply.message = std::move(res);
  return reply;
}

Reply Router::cancel(const Context& c) const {
  const std::string& id = c.param("id");
  if (auto found = find_job(c, false); std::holds_alternative<Reply>(found)) {
    return std::move(std::get<Reply>(found));
  }
  const CancelResult r = is_job_id(id) ? jobs_.cancel(id) : CancelResult{};
  if (r.outcome == CancelOutcome::not_found || !r.job) {
    return problem_reply(c, make_problem("not-found", "no job " + id));
  }
  if (r.outcome == CancelOutcome::finished) {
    const std::string state(to_string(r.job->state));
    Problem p = make_problem("job-finished",
                             "job " + id + " has already " +
                                 (r.job->state == JobState::succeeded ? "succeeded" : "failed"));
    p.extensions["state"] = state;
    return problem_reply(c, p);
  }
  // cancelling: the sweep stops at its next check; cancelled: done.
  return json_reply(
      c, r.outcome == CancelOutcome::cancelling ? http::status::accepted : http::status::ok,
      jobs_.resource(*r.job));
}

Reply Router::result(const Context& c) const {
  auto found = find_job(c, true);
  if (auto* reply = std::get_if<Reply>(&found)) return std::move(*reply);
  return result_document_reply(c, std::get<JobRecord>(found));
}

Reply Router::result_h5(const Context& c) const {
  auto found = find_job(c, true);
  if (auto* reply = std::get_if<Reply>(&found)) return std::move(*reply);
  const JobRecord& job = std::get<JobRecord>(found);
  const fs::path file = jobs_.job_dir(job.id) / kResultFileName;
  if (const std::string damage = check_result_file(file, job.result_bytes); !damage.empty()) {
    return damaged_result(c, job, damage);
  }
  return file_reply(c, file, kHdf5,
                    "attachment; filename=\"" + download_name(job) + "\"", true);
}

Reply Router::series(const Context& c) const {
  const std::optional<SeriesKind> kind = parse_series_kind(c.param("series"));
  if (!kind) {
    return problem_reply(
        c, make_problem("not-found", "no series " + c.param("series") +
                                         "; series: " + series_segments()));
  }
  auto found = find_job(c, true);
  if (auto* reply = std::get_if<Reply>(&found)) return std::move(*reply);
  const JobRecord& job = std::get<JobRecord>(found);
  const std::optional<std::uint64_t> k = parse_unsigned(c.param("k"));
  if (!k) {
    return problem_reply(c, make_problem("not-found", "no speed index " + c.param("k") +
                                                          " (speeds are numbered from 0)"));
  }
  SliceRequest request;
  request.kind = *kind;
  request.speed_index = *k;
  request.max_points = static_cast<std::uint64_t>(config_.max_points_per_response);
  json errors = json::array();
  for (const auto& [key, value] : c.query) {
    const auto number = [&, &key = key, &value = value](std::uint64_t min) {
      const auto v = parse_unsigned(value);
      if (!v || *v < min || *v > (1ull << 53)) {
        errors.push_back({{"parameter", key},
                          {"message", "must be an integer >= " + std::to_string(min) + ", got \"" +
                                          value + "\""}});
        return min;
      }
      return *v;
    };
    if (key == "start") {
      request.start = number(0);
    } else if (key == "count") {
      request.count = number(1);
    } else if (key == "stride") {
      request.stride = number(1);
    } else if (key == "element" || key == "name") {
      request.name = value;
    } else {
      errors.push_back({{"parameter", key},
                        {"message",
                         "unknown parameter; series take start, count, stride and "
                         "element (or name, for contacts and bearings)"}});
    }
  }
  if (!errors.empty()) return problem_reply(c, bad_parameters(errors));
  const fs::path file = jobs_.job_dir(job.id) / kResultFileName;
  if (const std::string damage = check_result_file(file, job.result_bytes); !damage.empty()) {
    return damaged_result(c, job, damage);
  }
  const SliceResult slice = read_series_slice(file, request);
  if (!slice.body) return problem_reply(c, make_problem("not-found", slice.not_found));
  json body = *slice.body;
  body["job"] = job.id;
  std::set<std::uint64_t> next_starts;
  for (const auto& [name, s] : body["series"].items()) {
    if (!s["next_start"].is_null()) next_starts.insert(s["next_start"].get<std::uint64_t>());
  }
  json links = json::object();
  if (next_starts.size() == 1) {
    std::string next = c.path + "?start=" + std::to_string(*next_starts.begin()) +
                       "&stride=" + std::to_string(request.stride);
    if (request.count) next += "&count=" + std::to_string(*request.count);
    if (request.name) next += "&element=" + percent_encode(*request.name);
    links["next"] = next;
  }
  body["links"] = std::move(links);
  return json_reply(c, http::status::ok, body);
}

}  // namespace rotordem::server
