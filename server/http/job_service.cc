#include "server/http/job_service.h"

#include <cstdio>
#include <ctime>
#include <system_error>

#include "api/job_json.h"
#include "api/json_text.h"
#include "core/study/sweep.h"
#include "server/http/log.h"
#include "server/http/result_files.h"

namespace rotordem::server {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr std::size_t kMaxIdempotencyKeyLength = 255;

// Records where a parse failed: the 1-based index of the last character read.
class ErrorPosition : public json::json_sax_t {
 public:
  bool null() override { return true; }
  bool boolean(bool /*value*/) override { return true; }
  bool number_integer(number_integer_t /*value*/) override { return true; }
  bool number_unsigned(number_unsigned_t /*value*/) override { return true; }
  bool number_float(number_float_t /*value*/, const string_t& /*text*/) override { return true; }
  bool string(string_t& /*value*/) override { return true; }
  bool binary(binary_t& /*value*/) override { return true; }
  bool start_object(std::size_t /*size*/) override { return true; }
  bool key(string_t& /*value*/) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t /*size*/) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t position, const std::string& /*last_token*/,
                   const json::exception& /*error*/) override {
    position_ = position;
    return false;
  }
  std::size_t position() const { return position_; }

 private:
  std::size_t position_ = 0;
};

Problem malformed_json(std::string_view body) {
  ErrorPosition where;
  json::sax_parse(body.begin(), body.end(), &where);
  const std::size_t offset = where.position() > 0 ? where.position() - 1 : 0;
  std::vector<api::Issue> issues;
  api::parse_json_text(body, issues);
  const std::string reason = issues.empty() ? "invalid JSON" : issues.front().message;
  Problem p = make_problem("malformed-json", "the body is not valid JSON at byte offset " +
                                                 std::to_string(offset) + ": " + reason);
  p.extensions["offset"] = offset;
  p.extensions["errors"] = issues_json(issues);
  return p;
}

json cost_json(const core::JobCost& cost) {
  return {{"speeds", cost.speeds},
          {"revolutions", cost.revolutions},
          {"steps", cost.steps},
          {"output_points", cost.output_points},
          {"estimated_seconds", cost.estimated_seconds}};
}

std::string format_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

// Every limit the cost exceeds; empty when the job fits.
json exceeded_limits(const core::JobCost& cost, const JobLimitsConfig& limits) {
  json errors = json::array();
  const auto check = [&](const char* limit, const char* what, double value, double maximum) {
    if (maximum > 0.0 && value > maximum) {
      errors.push_back({{"limit", limit},
                        {"value", value},
                        {"maximum", maximum},
                        {"message", format_number(value) + " " + what + ", more than the " + limit +
                                        " of " + format_number(maximum)}});
    }
  };
  check("max_speeds", "speeds", cost.speeds, limits.max_speeds);
  check("max_revolutions", "revolutions", cost.revolutions, limits.max_revolutions);
  check("max_steps", "integration steps", cost.steps, limits.max_steps);
  check("max_output_points", "stored output points", cost.output_points, limits.max_output_points);
  check("max_estimated_seconds", "seconds (estimated)", cost.estimated_seconds,
        limits.max_estimated_seconds);
  return errors;
}

bool valid_idempotency_key(const std::string& key) {
  if (key.empty() || key.size() > kMaxIdempotencyKeyLength) return false;
  for (const char c : key) {
    if (c < 0x21 || c > 0x7e) return false;  // visible ASCII only
  }
  return true;
}

json optional_number(const std::optional<double>& value) {
  return value ? json(*value) : json(nullptr);
}

json optional_time(std::int64_t ms) { return ms > 0 ? json(iso8601_ms(ms)) : json(nullptr); }

json parse_stored(const std::string& text, json fallback) {
  try {
    return json::parse(text);
  } catch (const json::exception&) {
    return fallback;
  }
}

}  // namespace

std::string iso8601_ms(std::int64_t unix_ms) {
  const std::time_t seconds = static_cast<std::time_t>(unix_ms / 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char buffer[40];
  const std::size_t n = std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%S", &utc);
  std::string out(buffer, n);
  const auto millis = static_cast<int>(unix_ms % 1000);
  out += '.';
  out += static_cast<char>('0' + millis / 100);
  out += static_cast<char>('0' + millis / 10 % 10);
  out += static_cast<char>('0' + millis % 10);
  out += 'Z';
  return out;
}

JobService::JobService(JobStore& store, JobQueue& queue, WorkerPool& pool,
                       const ServerConfig& config, fs::path jobs_dir)
    : store_(store),
      queue_(queue),
      pool_(pool),
      config_(config),
      jobs_dir_(std::move(jobs_dir)),
      random_(std::random_device{}()),
      probe_(jobs_dir_) {}

std::string JobService::new_id() {
  const std::lock_guard lock(random_mutex_);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id;
  for (int word = 0; word < 2; ++word) {
    std::uint64_t bits = random_();
    for (int i = 0; i < 16; ++i, bits >>= 4) id += kHex[bits & 0xf];
  }
  return id;
}

fs::path JobService::job_dir(const std::string& id) const { return job_directory(jobs_dir_, id); }

SubmitResult JobService::submit(std::string_view body, const std::string& idempotency_key,
                                const std::string& owner) {
  SubmitResult out;
  if (!idempotency_key.empty() && !valid_idempotency_key(idempotency_key)) {
    Problem p =
        make_problem("bad-request", "Idempotency-Key must be 1 to 255 visible ASCII characters");
    p.extensions["errors"] = json::array(
        {{{"header", "Idempotency-Key"}, {"message", "1 to 255 visible ASCII characters"}}});
    out.problem = std::move(p);
    return out;
  }
  // Linear before anything else: the parser, its error position and the pointer of the error
  // would otherwise follow every level of a body of 400000 '[' (superlinear in the depth).
  if (const auto offset = api::find_excess_nesting(body)) {
    const api::Issue issue = api::excess_nesting_issue(*offset);
    Problem p = make_problem("malformed-json", "the body is not accepted as JSON at byte offset " +
                                                   std::to_string(*offset) + ": " + issue.message);
    p.extensions["offset"] = *offset;
    p.extensions["errors"] = issues_json({issue});
    out.problem = std::move(p);
    return out;
  }
  json doc;
  try {
    doc = json::parse(body.begin(), body.end());
  } catch (const json::exception&) {
    out.problem = malformed_json(body);
    return out;
  }
  api::JobLimits limits;
  limits.max_speeds = config_.limits.max_speeds;
  api::LoadResult<core::JobDesc> loaded = api::load_job(doc, limits);
  if (!loaded.ok()) {
    Problem p = make_problem(
        "invalid-job", "the job document has " + std::to_string(loaded.errors.size()) +
                           (loaded.errors.size() == 1 ? " error" : " errors") + ", first " +
                           (loaded.errors.front().pointer.empty() ? std::string("(document)")
                                                                  : loaded.errors.front().pointer) +
                           ": " + loaded.errors.front().message);
    p.extensions["errors"] = issues_json(loaded.errors);
    out.problem = std::move(p);
    return out;
  }
  const core::JobDesc& job = *loaded.value;
  const core::JobCost cost = core::estimate_cost(job, *loaded.model);
  const json exceeded = exceeded_limits(cost, config_.limits);
  if (!exceeded.empty()) {
    std::string detail = "the job exceeds the server's limits: it needs ";
    for (std::size_t i = 0; i < exceeded.size(); ++i) {
      detail += (i == 0 ? "" : "; ") + exceeded[i]["message"].get<std::string>();
    }
    Problem p = make_problem("limit-exceeded", detail);
    p.extensions["errors"] = exceeded;
    p.extensions["cost"] = cost_json(cost);
    out.problem = std::move(p);
    return out;
  }

  const std::lock_guard lock(submit_mutex_);
  if (!idempotency_key.empty()) {
    if (std::optional<JobRecord> existing = store_.find_by_idempotency_key(idempotency_key)) {
      if (existing->owner != owner) {
        // Keys are unique over the store: another owner's key is refused without naming its
        // job (auth.h: jobs of other owners are invisible).
        out.problem = make_problem("idempotency-key-reused",
                                   "Idempotency-Key \"" + idempotency_key +
                                       "\" is already in use; use a new key for a new job");
        return out;
      }
      if (parse_stored(existing->document, nullptr) == doc) {
        out.job = std::move(existing);
        return out;
      }
      Problem p = make_problem("idempotency-key-reused",
                               "job " + existing->id + " was submitted with Idempotency-Key \"" +
                                   idempotency_key + "\" and a different body");
      p.extensions["job"] = "/v1/jobs/" + existing->id;
      out.problem = std::move(p);
      return out;
    }
  }
  const std::string retry_after = std::to_string(config_.retry_after_s);
  if (draining_) {
    Problem p = make_problem("shutting-down", "the server is shutting down and takes no new jobs");
    p.headers.emplace_back("Retry-After", retry_after);
    out.problem = std::move(p);
    return out;
  }
  if (queue_.full()) {
    Problem p =
        make_problem("queue-full", "the job queue is full (" + std::to_string(queue_.capacity()) +
                                       " jobs waiting); retry after " + retry_after + " s");
    p.headers.emplace_back("Retry-After", retry_after);
    out.problem = std::move(p);
    return out;
  }
  JobRecord record;
  record.id = new_id();
  record.name = job.name;
  record.state = JobState::queued;
  record.document = std::string(body);
  record.idempotency_key = idempotency_key;
  record.owner = owner;
  record.submitted_ms = now_ms();
  record.cost_json = json_text(cost_json(cost));
  record.warnings_json = json_text(issues_json(loaded.warnings));
  record.speeds_total = static_cast<int>(job.sweep.speeds_rpm.size());
  record.seq = store_.insert(record);
  record.updated_ms = record.submitted_ms;
  // Cannot fail: only submissions push, under this mutex, and the queue is not full.
  queue_.try_push(record.id);
  out.job = std::move(record);
  out.created = true;
  return out;
}

CancelResult JobService::cancel(const std::string& id) {
  CancelResult out;
  out.outcome = store_.cancel(id);
  if (out.outcome == CancelOutcome::cancelled) queue_.remove(id);
  if (out.outcome == CancelOutcome::cancelling) {
    pool_.cancel_running(id);
    if (broker_ != nullptr) broker_->cancel(id);
  }
  if (out.outcome == CancelOutcome::cancelled || out.outcome == CancelOutcome::cancelling) {
    log_line("job " + id + " " +
             (out.outcome == CancelOutcome::cancelled ? "cancelled" : "cancelling"));
  }
  if (out.outcome != CancelOutcome::not_found) out.job = store_.get(id);
  return out;
}

RemoveOutcome JobService::remove(const std::string& id) {
  const RemoveOutcome outcome = store_.remove(id);
  if (outcome == RemoveOutcome::removed) {
    std::error_code ec;
    fs::remove_all(job_dir(id), ec);
    if (ec) {
      // The record is gone; the start-up clean-up removes what is left.
      log_line("job " + id + ": files not removed: " + ec.message());
    }
    log_line("job " + id + " deleted");
  }
  return outcome;
}

json JobService::resource(const JobRecord& job) const {
  const std::string self = "/v1/jobs/" + job.id;
  const json cost = parse_stored(job.cost_json, json::object());
  json progress = {{"speeds_done", job.speeds_done},
                   {"speeds_total", job.speeds_total},
                   {"fraction", job.speeds_total > 0 ? static_cast<double>(job.speeds_done) /
                                                           static_cast<double>(job.speeds_total)
                                                     : 0.0},
                   {"current_speed_rpm", optional_number(job.current_speed_rpm)},
                   {"last_speed_rpm", optional_number(job.last_speed_rpm)}};
  // Computed when progress is recorded, never at request time, so that an unchanged job has an
  // unchanged representation (and ETag). Before the first speed: the cost estimate.
  json eta = nullptr;
  if (job.state == JobState::queued ||
      (job.state == JobState::running && !job.eta_s && job.speeds_done == 0)) {
    if (cost.contains("estimated_seconds")) eta = cost["estimated_seconds"];
  } else if (job.state == JobState::running || job.state == JobState::cancelling) {
    eta = optional_number(job.eta_s);
  } else {
    eta = 0.0;
  }
  progress["estimated_seconds_left"] = eta;

  json timings = {{"submitted", iso8601_ms(job.submitted_ms)},
                  {"started", optional_time(job.started_ms)},
                  {"finished", optional_time(job.finished_ms)}};
  if (job.started_ms > 0 && job.finished_ms >= job.started_ms) {
    timings["run_seconds"] = static_cast<double>(job.finished_ms - job.started_ms) / 1000.0;
  } else {
    timings["run_seconds"] = nullptr;
  }
  json error = nullptr;
  if (!job.error_reason.empty()) {
    error = {{"reason", job.error_reason},
             {"errors", parse_stored(job.error_details_json, json::array())}};
  }
  json links = {{"self", self}, {"cancel", self + "/cancel"}};
  if (job.state == JobState::succeeded) {
    links["result"] = self + "/result";
    links["hdf5"] = self + "/result.h5";
  }
  return {
      {"id", job.id},
      {"name", job.name},
      {"state", std::string(to_string(job.state))},
      {"progress", std::move(progress)},
      {"timings", std::move(timings)},
      {"cost", cost},
      {"attempts", job.attempts},
      {"steps", job.steps},
      {"result_bytes", job.state == JobState::succeeded ? json(job.result_bytes) : json(nullptr)},
      {"error", std::move(error)},
      {"warnings", parse_stored(job.warnings_json, json::array())},
      {"idempotency_key", job.idempotency_key.empty() ? json(nullptr) : json(job.idempotency_key)},
      {"owner", job.owner.empty() ? json(nullptr) : json(job.owner)},
      {"links", std::move(links)}};
}

void JobService::set_draining() {
  const std::lock_guard lock(submit_mutex_);
  draining_ = true;
}

Readiness JobService::readiness() {
  Readiness r;
  r.store_open = store_.ping();
  r.workers_running = pool_.running();
  r.not_draining = !draining_;
  r.data_dir_writable = probe_.writable(r.data_dir_reason);
  r.queue_full = queue_.full();
  if (broker_ != nullptr) r.broker = broker_->state();
  return r;
}

GaugeSnapshot JobService::gauges() {
  GaugeSnapshot g;
  for (const auto& [state, n] : store_.count_by_state()) {
    g.jobs_by_state[std::string(to_string(state))] = n;
  }
  g.queue_depth = static_cast<std::int64_t>(queue_.size());
  g.queue_capacity = static_cast<std::int64_t>(queue_.capacity());
  g.workers = pool_.size();
  g.workers_busy = pool_.busy();
  if (broker_ != nullptr) {
    // The pool only dispatches and merges: the workers that simulate are the remote ones.
    const BrokerState b = broker_->state();
    g.broker = true;
    g.broker_connected = b.connected;
    g.workers = b.workers;
    g.workers_busy = b.pending;
    g.broker_stream_length = b.stream_length;
    g.broker_pending = b.pending;
    g.broker_lag = b.lag;
  }
  g.draining = draining_;
  return g;
}

}  // namespace rotordem::server
