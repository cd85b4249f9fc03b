// The routes a browser dashboard needs beside the job API (router.h lists them all):
//   GET /v1/jobs/{id}/speeds?since=N&view=...  the speeds finished so far, while the job runs
//   GET /v1/jobs/{id}/result?view=...          the result in a view (result_files.h)
//   GET /v1/jobs/{id}/document                 the job document as submitted, byte for byte
//   GET /v1/examples, /v1/examples/{name}      the bundled examples (compiled in)
//   GET /, /dashboard/{file}                   the dashboard (compiled in; clients/dashboard)
#include <charconv>
#include <fstream>
#include <sstream>

#include "server/http/embedded.h"
#include "server/http/gzip.h"
#include "server/http/result_files.h"
#include "server/http/router.h"
#include "server/http/router_context.h"

namespace rotordem::server {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr std::string_view kJson = "application/json";
constexpr std::string_view kHtml = "text/html; charset=utf-8";
// The dashboard loads only its own files and talks only to its own origin.
constexpr std::string_view kDashboardPolicy =
    "default-src 'self'; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'; "
    "object-src 'none'; base-uri 'none'; frame-ancestors 'none'";

std::optional<std::uint64_t> parse_count(std::string_view text) {
  std::uint64_t value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

Problem bad_parameters(const json& errors) {
  Problem p = make_problem("bad-request", errors.front()["parameter"].get<std::string>() + ": " +
                                              errors.front()["message"].get<std::string>());
  p.extensions["errors"] = errors;
  return p;
}

SpeedColumn column_of(ResultView view) {
  switch (view) {
    case ResultView::full:
      return SpeedColumn::full;
    case ResultView::bifurcation:
      return SpeedColumn::bifurcation;
    case ResultView::summary:
      return SpeedColumn::summary;
  }
  return SpeedColumn::full;
}

const std::string& column_text(const SpeedSummary& s, ResultView view) {
  switch (view) {
    case ResultView::full:
      return s.full_json;
    case ResultView::bifurcation:
      return s.bifurcation_json;
    case ResultView::summary:
      return s.summary_json;
  }
  return s.full_json;
}

// A stored speed's JSON object with done_seq, index and links appended (no parse: the stored
// text is an object that nlohmann::json wrote, so it ends in '}').
std::string speed_entry_text(const std::string& id, const SpeedSummary& s, ResultView view) {
  std::string text = column_text(s, view);
  if (text.size() < 2 || text.back() != '}') return text;
  text.pop_back();
  json extra = json::object();
  add_speed_links(extra, id, static_cast<std::size_t>(s.speed_index));
  extra["done_seq"] = s.done_seq;
  std::string tail = json_text(extra);  // {"done_seq":...,"index":...,"links":{...}}
  text += text.size() > 1 ? "," : "";
  text.append(tail, 1, std::string::npos);
  return text;
}

std::optional<std::string> read_text_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

const EmbeddedFile* find_file(std::span<const EmbeddedFile> files, std::string_view name) {
  for (const EmbeddedFile& f : files) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

std::string html_escape(std::string_view text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

Reply Router::speeds(const Context& c) const {
  auto found = find_job(c, false);
  if (auto* reply = std::get_if<Reply>(&found)) return std::move(*reply);
  const JobRecord& job = std::get<JobRecord>(found);
  int since = 0;
  ResultView view = ResultView::full;
  json errors = json::array();
  for (const auto& [key, value] : c.query) {
    if (key == "since") {
      const auto v = parse_count(value);
      if (!v || *v > static_cast<std::uint64_t>(INT32_MAX)) {
        errors.push_back({{"parameter", key},
                          {"message",
                           "must be a non-negative integer (a next_since of a previous "
                           "response, or 0), got \"" +
                               value + "\""}});
      } else {
        since = static_cast<int>(*v);
      }
    } else if (key == "view") {
      if (const auto v = parse_result_view(value)) {
        view = *v;
      } else {
        errors.push_back(
            {{"parameter", key},
             {"message", "unknown view \"" + value + "\"; views: full, bifurcation, summary"}});
      }
    } else {
      errors.push_back(
          {{"parameter", key}, {"message", "unknown parameter; speeds take since and view"}});
    }
  }
  if (!errors.empty()) return problem_reply(c, bad_parameters(errors));

  std::string items;
  int next_since = since;
  const std::vector<SpeedSummary> rows = jobs_.speed_summaries(job.id, since, column_of(view));
  for (const SpeedSummary& s : rows) {
    items += items.empty() ? "" : ",";
    items += speed_entry_text(job.id, s, view);
    next_since = s.done_seq;
  }
  if (rows.empty() && job.state == JobState::succeeded && since < job.speeds_total) {
    // A job finished by a rotordem that stored no speeds: its result document has them all.
    const fs::path dir = jobs_.job_dir(job.id);
    std::optional<std::string> text = read_text_file(dir / result_file_name(view));
    if (!text) text = read_text_file(dir / kSummaryFileName);
    const json document = text ? json::parse(*text, nullptr, false) : json();
    if (document.is_object() && document.contains("speeds") && document["speeds"].is_array()) {
      const json& speeds = document["speeds"];
      for (std::size_t k = static_cast<std::size_t>(since); k < speeds.size(); ++k) {
        json entry = speeds[k];
        apply_view(entry, view);
        add_speed_links(entry, job.id, k);
        entry["done_seq"] = k + 1;
        items += items.empty() ? "" : ",";
        items += json_text(entry);
        next_since = static_cast<int>(k + 1);
      }
    }
  }
  const std::string self = "/v1/jobs/" + job.id;
  const std::string view_query =
      view == ResultView::full ? "" : "&view=" + std::string(to_string(view));
  json head = {{"job", job.id},
               {"state", to_string(job.state)},
               {"attempt", job.attempts},
               {"complete", is_finished(job.state)},
               {"since", since},
               {"next_since", next_since},
               {"speeds_total", job.speeds_total},
               {"view", to_string(view)}};
  json links = {{"job", self},
                {"next", self + "/speeds?since=" + std::to_string(next_since) + view_query}};
  if (job.state == JobState::succeeded) {
    links["result"] = self + "/result";
    links["hdf5"] = self + "/result.h5";
  }
  head["links"] = std::move(links);
  // {"...head...","speeds":[items]}
  std::string body = json_text(head);
  body.pop_back();
  body += ",\"speeds\":[" + items + "]}";
  return bytes_reply(c, http::status::ok, std::move(body), kJson);
}

Reply Router::job_document(const Context& c) const {
  auto found = find_job(c, false);
  if (auto* reply = std::get_if<Reply>(&found)) return std::move(*reply);
  return bytes_reply(c, http::status::ok, std::get<JobRecord>(found).document, kJson);
}

Reply Router::result_document_reply(const Context& c, const JobRecord& job) const {
  ResultView view = ResultView::full;
  json errors = json::array();
  for (const auto& [key, value] : c.query) {
    if (key == "view") {
      if (const auto v = parse_result_view(value)) {
        view = *v;
      } else {
        errors.push_back(
            {{"parameter", key},
             {"message", "unknown view \"" + value + "\"; views: full, bifurcation, summary"}});
      }
    } else {
      errors.push_back({{"parameter", key}, {"message", "unknown parameter; result takes view"}});
    }
  }
  if (!errors.empty()) return problem_reply(c, bad_parameters(errors));
  const fs::path dir = jobs_.job_dir(job.id);
  const fs::path file = dir / result_file_name(view);
  const fs::path gz = dir / (result_file_name(view) + std::string(kGzipSuffix));
  std::error_code ec;
  const auto vary = [](Reply& reply, bool encoded) {
    std::visit(
        [&](auto& m) {
          m.set(http::field::vary, "Accept-Encoding");
          if (encoded && m.result() == http::status::ok)
            m.set(http::field::content_encoding, "gzip");
        },
        reply.message);
    return std::move(reply);
  };
  if (fs::exists(file, ec)) {
    if (accepts_gzip(c.header(http::field::accept_encoding)) && fs::exists(gz, ec)) {
      Reply reply = file_reply(c, gz, kJson, {}, false);
      return vary(reply, true);
    }
    Reply reply = file_reply(c, file, kJson, {}, false);
    return vary(reply, false);
  }
  // A job finished by a rotordem that wrote only summary.json: the view is made here.
  const std::optional<std::string> text = read_text_file(dir / kSummaryFileName);
  if (!text) {
    return problem_reply(c, make_problem("internal-error", "the result document of job " + job.id +
                                                               " cannot be read"));
  }
  json document = json::parse(*text, nullptr, false);
  if (document.is_object() && document.contains("speeds") && document["speeds"].is_array()) {
    for (json& speed : document["speeds"]) apply_view(speed, view);
  }
  return json_reply(c, http::status::ok, document);
}

Reply Router::examples(const Context& c) const {
  json items = json::array();
  for (const EmbeddedFile& f : example_files()) {
    const json document = json::parse(f.bytes, nullptr, false);
    std::string name(f.name.substr(0, f.name.rfind(".json")));
    json item = {{"name", name},
                 {"file", "api/examples/" + std::string(f.name)},
                 {"kind", document.is_object() && document.contains("sweep") ? "job" : "scene"},
                 {"title", document.is_object() && document.contains("name") ? document["name"]
                                                                             : json(name)},
                 {"description", document.is_object() && document.contains("description")
                                     ? document["description"]
                                     : json("")},
                 {"links", {{"self", "/v1/examples/" + name}}}};
    items.push_back(std::move(item));
  }
  return json_reply(c, http::status::ok, {{"examples", std::move(items)}});
}

Reply Router::example(const Context& c) const {
  std::string name = c.param("name");
  if (!name.ends_with(".json")) name += ".json";
  const EmbeddedFile* f = find_file(example_files(), name);
  if (f == nullptr) {
    return problem_reply(c, make_problem("not-found", "no example " + c.param("name") +
                                                          "; GET /v1/examples lists them"));
  }
  return bytes_reply(c, http::status::ok, std::string(f->bytes), kJson);
}

Reply Router::dashboard_index(const Context& c) const {
  const EmbeddedFile* index = find_file(dashboard_files(), "index.html");
  if (index == nullptr) {
    const std::string reason(dashboard_files_not_built_reason());
    std::string page =
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        "<title>rotordem: no dashboard</title></head><body>\n<h1>rotordem: no dashboard in this "
        "build</h1>\n<p>" +
        html_escape(reason.empty() ? "the dashboard assets were not built" : reason) +
        "</p>\n<p>The API works without it: <a href=\"/v1/openapi.json\">/v1/openapi.json</a>, "
        "<a href=\"/v1/jobs\">/v1/jobs</a>.</p>\n</body></html>\n";
    Reply reply;
    reply.route = c.route;
    StringResponse res = respond(c, http::status::not_found, std::move(page), kHtml);
    res.set(http::field::cache_control, "no-store");
    reply.message = std::move(res);
    return reply;
  }
  Reply reply = bytes_reply(c, http::status::ok, std::string(index->bytes), index->content_type);
  auto& res = std::get<StringResponse>(reply.message);
  res.set("Content-Security-Policy", kDashboardPolicy);
  res.set("X-Content-Type-Options", "nosniff");
  return reply;
}

Reply Router::dashboard_file(const Context& c) const {
  const EmbeddedFile* f = find_file(dashboard_files(), c.param("file"));
  if (f == nullptr || f->name == "index.html") {
    return problem_reply(c, make_problem("not-found", "no dashboard file " + c.param("file")));
  }
  Reply reply = bytes_reply(c, http::status::ok, std::string(f->bytes), f->content_type);
  std::get<StringResponse>(reply.message).set("X-Content-Type-Options", "nosniff");
  return reply;
}

}  // namespace rotordem::server
