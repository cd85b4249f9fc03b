#include "server/http/job_store.h"

#include <sqlite3.h>

#include <array>
#include <chrono>
#include <stdexcept>
#include <utility>

namespace rotordem::server {

namespace {

constexpr int kSchemaVersion = 1;
constexpr int kBusyTimeoutMs = 5000;

constexpr std::array<std::pair<JobState, std::string_view>, 6> kStateNames{{
    {JobState::queued, "queued"},
    {JobState::running, "running"},
    {JobState::succeeded, "succeeded"},
    {JobState::failed, "failed"},
    {JobState::cancelling, "cancelling"},
    {JobState::cancelled, "cancelled"},
}};

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS jobs (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  name TEXT NOT NULL,
  state TEXT NOT NULL,
  document TEXT NOT NULL,
  idempotency_key TEXT UNIQUE,
  submitted_ms INTEGER NOT NULL,
  started_ms INTEGER NOT NULL DEFAULT 0,
  finished_ms INTEGER NOT NULL DEFAULT 0,
  updated_ms INTEGER NOT NULL,
  cost TEXT NOT NULL,
  warnings TEXT NOT NULL,
  speeds_done INTEGER NOT NULL DEFAULT 0,
  speeds_total INTEGER NOT NULL DEFAULT 0,
  current_speed_rpm REAL,
  last_speed_rpm REAL,
  eta_s REAL,
  attempts INTEGER NOT NULL DEFAULT 0,
  error_reason TEXT NOT NULL DEFAULT '',
  error_details TEXT NOT NULL DEFAULT '[]',
  steps INTEGER NOT NULL DEFAULT 0,
  result_bytes INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX IF NOT EXISTS jobs_by_state ON jobs(state, seq);
CREATE TABLE IF NOT EXISTS speed_summaries (
  job_id TEXT NOT NULL,
  done_seq INTEGER NOT NULL,
  speed_index INTEGER NOT NULL,
  full TEXT NOT NULL,
  bifurcation TEXT NOT NULL,
  summary TEXT NOT NULL,
  PRIMARY KEY (job_id, done_seq)
) WITHOUT ROWID;
)sql";

constexpr const char* kColumns =
    "id, seq, name, state, document, idempotency_key, submitted_ms, started_ms, finished_ms, "
    "updated_ms, cost, warnings, speeds_done, speeds_total, current_speed_rpm, last_speed_rpm, "
    "eta_s, attempts, error_reason, error_details, steps, result_bytes";

}  // namespace

std::string_view to_string(JobState state) {
  for (const auto& [s, name] : kStateNames) {
    if (s == state) return name;
  }
  return "unknown";
}

std::optional<JobState> parse_job_state(std::string_view text) {
  for (const auto& [s, name] : kStateNames) {
    if (name == text) return s;
  }
  return std::nullopt;
}

bool is_finished(JobState state) {
  return state == JobState::succeeded || state == JobState::failed || state == JobState::cancelled;
}

const std::vector<JobState>& all_job_states() {
  static const std::vector<JobState> states = [] {
    std::vector<JobState> v;
    for (const auto& [s, name] : kStateNames) v.push_back(s);
    return v;
  }();
  return states;
}

std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A prepared statement; throws std::runtime_error with SQLite's message on any failure.
class JobStore::Statement {
 public:
  Statement(sqlite3* db, const std::string& sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql.c_str(), static_cast<int>(sql.size()), &stmt_, nullptr) !=
        SQLITE_OK) {
      fail("prepare");
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, std::string_view text) {
    check(
        sqlite3_bind_text(stmt_, i, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Statement& bind(int i, std::int64_t value) {
    check(sqlite3_bind_int64(stmt_, i, value));
    return *this;
  }
  Statement& bind(int i, int value) { return bind(i, static_cast<std::int64_t>(value)); }
  Statement& bind(int i, const std::optional<double>& value) {
    check(value ? sqlite3_bind_double(stmt_, i, *value) : sqlite3_bind_null(stmt_, i));
    return *this;
  }
  Statement& bind_null(int i) {
    check(sqlite3_bind_null(stmt_, i));
    return *this;
  }

  // True while a row is available.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail("step");
  }
  // Runs to completion; returns the number of rows changed.
  int run() {
    while (step()) {
    }
    return sqlite3_changes(db_);
  }

  std::string text(int column) const {
    const auto* p = sqlite3_column_text(stmt_, column);
    if (p == nullptr) return {};
    return std::string(reinterpret_cast<const char*>(p),
                       static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column)));
  }
  std::int64_t integer(int column) const { return sqlite3_column_int64(stmt_, column); }
  std::optional<double> real(int column) const {
    if (sqlite3_column_type(stmt_, column) == SQLITE_NULL) return std::nullopt;
    return sqlite3_column_double(stmt_, column);
  }

  JobRecord record() const {
    JobRecord r;
    r.id = text(0);
    r.seq = integer(1);
    r.name = text(2);
    r.state = parse_job_state(text(3)).value_or(JobState::failed);
    r.document = text(4);
    r.idempotency_key = text(5);
    r.submitted_ms = integer(6);
    r.started_ms = integer(7);
    r.finished_ms = integer(8);
    r.updated_ms = integer(9);
    r.cost_json = text(10);
    r.warnings_json = text(11);
    r.speeds_done = static_cast<int>(integer(12));
    r.speeds_total = static_cast<int>(integer(13));
    r.current_speed_rpm = real(14);
    r.last_speed_rpm = real(15);
    r.eta_s = real(16);
    r.attempts = static_cast<int>(integer(17));
    r.error_reason = text(18);
    r.error_details_json = text(19);
    r.steps = integer(20);
    r.result_bytes = integer(21);
    return r;
  }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) fail("bind");
  }
  [[noreturn]] void fail(const char* what) {
    throw std::runtime_error(std::string("job store: ") + what + ": " + sqlite3_errmsg(db_));
  }

  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

JobStore::JobStore(const std::filesystem::path& file) {
  const int rc =
      sqlite3_open_v2(file.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error("job store " + file.string() + ": cannot open: " + message);
  }
  try {
    sqlite3_busy_timeout(db_, kBusyTimeoutMs);
    exec("PRAGMA journal_mode=WAL");
    exec("PRAGMA synchronous=FULL");
    int version = 0;
    {
      Statement s(db_, "PRAGMA user_version");
      if (s.step()) version = static_cast<int>(s.integer(0));
    }
    if (version > kSchemaVersion) {
      throw std::runtime_error("job store " + file.string() + " has schema version " +
                               std::to_string(version) + ", newer than this rotordem's " +
                               std::to_string(kSchemaVersion));
    }
    exec(kSchema);
    exec(("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str());
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

JobStore::~JobStore() { sqlite3_close(db_); }

void JobStore::exec(const char* sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    std::string message = error != nullptr ? error : sqlite3_errmsg(db_);
    sqlite3_free(error);
    throw std::runtime_error("job store: " + message);
  }
}

std::int64_t JobStore::insert(const JobRecord& job) {
  const std::lock_guard lock(mutex_);
  Statement s(db_,
              "INSERT INTO jobs (id, name, state, document, idempotency_key, submitted_ms, "
              "updated_ms, cost, warnings, speeds_total) VALUES (?,?,?,?,?,?,?,?,?,?)");
  s.bind(1, job.id).bind(2, job.name).bind(3, to_string(job.state)).bind(4, job.document);
  if (job.idempotency_key.empty()) {
    s.bind_null(5);
  } else {
    s.bind(5, job.idempotency_key);
  }
  s.bind(6, job.submitted_ms).bind(7, job.submitted_ms).bind(8, job.cost_json);
  s.bind(9, job.warnings_json).bind(10, job.speeds_total);
  s.run();
  return sqlite3_last_insert_rowid(db_);
}

std::optional<JobRecord> JobStore::get(const std::string& id) {
  const std::lock_guard lock(mutex_);
  Statement s(db_, std::string("SELECT ") + kColumns + " FROM jobs WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return s.record();
}

std::optional<JobRecord> JobStore::find_by_idempotency_key(const std::string& key) {
  const std::lock_guard lock(mutex_);
  Statement s(db_, std::string("SELECT ") + kColumns + " FROM jobs WHERE idempotency_key = ?");
  s.bind(1, key);
  if (!s.step()) return std::nullopt;
  return s.record();
}

JobPage JobStore::list(const std::vector<JobState>& states, int limit,
                       std::optional<std::int64_t> below_seq, std::int64_t offset) {
  std::string sql = std::string("SELECT ") + kColumns + " FROM jobs WHERE 1";
  if (!states.empty()) {
    sql += " AND state IN (";
    for (std::size_t i = 0; i < states.size(); ++i) sql += i == 0 ? "?" : ",?";
    sql += ")";
  }
  if (below_seq) sql += " AND seq < ?";
  sql += " ORDER BY seq DESC LIMIT ? OFFSET ?";
  const std::lock_guard lock(mutex_);
  Statement s(db_, sql);
  int i = 1;
  for (JobState state : states) s.bind(i++, to_string(state));
  if (below_seq) s.bind(i++, *below_seq);
  s.bind(i++, limit + 1);  // one more tells whether there is a next page
  s.bind(i, offset);
  JobPage page;
  while (s.step()) page.jobs.push_back(s.record());
  if (page.jobs.size() > static_cast<std::size_t>(limit)) {
    page.jobs.pop_back();
    page.next_cursor = page.jobs.back().seq;
  }
  return page;
}

std::map<JobState, std::int64_t> JobStore::count_by_state() {
  const std::lock_guard lock(mutex_);
  std::map<JobState, std::int64_t> counts;
  for (JobState state : all_job_states()) counts[state] = 0;
  Statement s(db_, "SELECT state, COUNT(*) FROM jobs GROUP BY state");
  while (s.step()) {
    if (const auto state = parse_job_state(s.text(0))) counts[*state] = s.integer(1);
  }
  return counts;
}

bool JobStore::ping() {
  try {
    const std::lock_guard lock(mutex_);
    Statement s(db_, "SELECT COUNT(*) FROM jobs");
    return s.step();
  } catch (const std::exception&) {
    return false;
  }
}

bool JobStore::mark_running(const std::string& id, int speeds_total) {
  const std::lock_guard lock(mutex_);
  Statement s(db_,
              "UPDATE jobs SET state = 'running', started_ms = ?1, updated_ms = ?1, "
              "finished_ms = 0, attempts = attempts + 1, speeds_done = 0, speeds_total = ?2, "
              "current_speed_rpm = NULL, last_speed_rpm = NULL, eta_s = NULL "
              "WHERE id = ?3 AND state = 'queued'");
  s.bind(1, now_ms()).bind(2, speeds_total).bind(3, id);
  if (s.run() != 1) return false;
  // A run that starts again (after a drain or a crash) recomputes every speed.
  Statement clear(db_, "DELETE FROM speed_summaries WHERE job_id = ?");
  clear.bind(1, id);
  clear.run();
  return true;
}

bool JobStore::add_speed_summary(const std::string& id, const SpeedSummary& speed) {
  const std::lock_guard lock(mutex_);
  Statement s(db_,
              "INSERT OR REPLACE INTO speed_summaries (job_id, done_seq, speed_index, full, "
              "bifurcation, summary) SELECT ?1, ?2, ?3, ?4, ?5, ?6 WHERE EXISTS (SELECT 1 FROM "
              "jobs WHERE id = ?1 AND state IN ('running', 'cancelling'))");
  s.bind(1, id).bind(2, speed.done_seq).bind(3, speed.speed_index).bind(4, speed.full_json);
  s.bind(5, speed.bifurcation_json).bind(6, speed.summary_json);
  return s.run() == 1;
}

std::vector<SpeedSummary> JobStore::speed_summaries(const std::string& id, int since,
                                                    SpeedColumn column) {
  const char* name = "full";
  switch (column) {
    case SpeedColumn::full:
      name = "full";
      break;
    case SpeedColumn::bifurcation:
      name = "bifurcation";
      break;
    case SpeedColumn::summary:
      name = "summary";
      break;
  }
  const std::lock_guard lock(mutex_);
  Statement s(db_, std::string("SELECT done_seq, speed_index, ") + name +
                       " FROM speed_summaries WHERE job_id = ? AND done_seq > ? ORDER BY done_seq");
  s.bind(1, id).bind(2, since);
  std::vector<SpeedSummary> speeds;
  while (s.step()) {
    SpeedSummary speed;
    speed.done_seq = static_cast<int>(s.integer(0));
    speed.speed_index = static_cast<int>(s.integer(1));
    std::string text = s.text(2);
    switch (column) {
      case SpeedColumn::full:
        speed.full_json = std::move(text);
        break;
      case SpeedColumn::bifurcation:
        speed.bifurcation_json = std::move(text);
        break;
      case SpeedColumn::summary:
        speed.summary_json = std::move(text);
        break;
    }
    speeds.push_back(std::move(speed));
  }
  return speeds;
}

void JobStore::set_progress(const std::string& id, const JobProgress& p) {
  const std::lock_guard lock(mutex_);
  Statement s(db_,
              "UPDATE jobs SET speeds_done = ?, speeds_total = ?, current_speed_rpm = ?, "
              "last_speed_rpm = ?, eta_s = ?, updated_ms = ? "
              "WHERE id = ? AND state IN ('running', 'cancelling')");
  s.bind(1, p.speeds_done).bind(2, p.speeds_total).bind(3, p.current_speed_rpm);
  s.bind(4, p.last_speed_rpm).bind(5, p.eta_s).bind(6, now_ms()).bind(7, id);
  s.run();
}

bool JobStore::finish(const std::string& id, const JobOutcome& o) {
  const std::lock_guard lock(mutex_);
  Statement s(db_,
              "UPDATE jobs SET state = ?1, finished_ms = ?2, updated_ms = ?2, "
              "error_reason = ?3, error_details = ?4, steps = ?5, result_bytes = ?6, "
              "speeds_done = COALESCE(?7, speeds_done), current_speed_rpm = NULL, "
              "eta_s = NULL WHERE id = ?8 AND state IN ('running', 'cancelling')");
  s.bind(1, to_string(o.state)).bind(2, now_ms()).bind(3, o.error_reason);
  s.bind(4, o.error_details_json).bind(5, o.steps).bind(6, o.result_bytes);
  if (o.speeds_done) {
    s.bind(7, *o.speeds_done);
  } else {
    s.bind_null(7);
  }
  s.bind(8, id);
  return s.run() == 1;
}

bool JobStore::requeue(const std::string& id) {
  const std::lock_guard lock(mutex_);
  const std::int64_t now = now_ms();
  Statement cancelling(db_,
                       "UPDATE jobs SET state = 'cancelled', finished_ms = ?1, updated_ms = ?1, "
                       "current_speed_rpm = NULL, eta_s = NULL "
                       "WHERE id = ?2 AND state = 'cancelling'");
  cancelling.bind(1, now).bind(2, id);
  if (cancelling.run() == 1) return true;
  Statement running(db_,
                    "UPDATE jobs SET state = 'queued', started_ms = 0, updated_ms = ?1, "
                    "current_speed_rpm = NULL, eta_s = NULL "
                    "WHERE id = ?2 AND state = 'running'");
  running.bind(1, now).bind(2, id);
  return running.run() == 1;
}

CancelOutcome JobStore::cancel(const std::string& id) {
  const std::lock_guard lock(mutex_);
  std::optional<JobState> state;
  {
    Statement s(db_, "SELECT state FROM jobs WHERE id = ?");
    s.bind(1, id);
    if (s.step()) state = parse_job_state(s.text(0));
  }
  if (!state) return CancelOutcome::not_found;
  const std::int64_t now = now_ms();
  switch (*state) {
    case JobState::queued: {
      Statement s(db_,
                  "UPDATE jobs SET state = 'cancelled', finished_ms = ?1, updated_ms = ?1, "
                  "eta_s = NULL WHERE id = ?2 AND state = 'queued'");
      s.bind(1, now).bind(2, id);
      s.run();
      return CancelOutcome::cancelled;
    }
    case JobState::running: {
      Statement s(db_,
                  "UPDATE jobs SET state = 'cancelling', updated_ms = ?1 "
                  "WHERE id = ?2 AND state = 'running'");
      s.bind(1, now).bind(2, id);
      s.run();
      return CancelOutcome::cancelling;
    }
    case JobState::cancelling:
      return CancelOutcome::cancelling;
    case JobState::cancelled:
      return CancelOutcome::cancelled;
    case JobState::succeeded:
    case JobState::failed:
      return CancelOutcome::finished;
  }
  return CancelOutcome::finished;
}

RemoveOutcome JobStore::remove(const std::string& id) {
  const std::lock_guard lock(mutex_);
  Statement s(db_,
              "DELETE FROM jobs WHERE id = ? AND state IN ('succeeded', 'failed', "
              "'cancelled')");
  s.bind(1, id);
  if (s.run() == 1) {
    Statement speeds(db_, "DELETE FROM speed_summaries WHERE job_id = ?");
    speeds.bind(1, id);
    speeds.run();
    return RemoveOutcome::removed;
  }
  Statement exists(db_, "SELECT 1 FROM jobs WHERE id = ?");
  exists.bind(1, id);
  return exists.step() ? RemoveOutcome::not_finished : RemoveOutcome::not_found;
}

RecoveryReport JobStore::recover(int max_attempts) {
  const std::lock_guard lock(mutex_);
  RecoveryReport report;
  const std::int64_t now = now_ms();
  exec("BEGIN IMMEDIATE");
  try {
    {
      Statement s(db_,
                  "UPDATE jobs SET state = 'failed', finished_ms = ?1, updated_ms = ?1, "
                  "current_speed_rpm = NULL, eta_s = NULL, error_reason = "
                  "'the server stopped (crash or kill) while running this job ' || attempts || "
                  "' times; it is not run again (max_attempts ' || ?2 || ')' "
                  "WHERE state = 'running' AND attempts >= ?2");
      s.bind(1, now).bind(2, max_attempts);
      report.failed = s.run();
    }
    {
      Statement s(db_,
                  "UPDATE jobs SET state = 'queued', started_ms = 0, updated_ms = ?1, "
                  "current_speed_rpm = NULL, eta_s = NULL WHERE state = 'running'");
      s.bind(1, now);
      report.requeued = s.run();
    }
    {
      Statement s(db_,
                  "UPDATE jobs SET state = 'cancelled', finished_ms = ?1, updated_ms = ?1, "
                  "current_speed_rpm = NULL, eta_s = NULL, error_reason = "
                  "'the server stopped while the job was being cancelled' "
                  "WHERE state = 'cancelling'");
      s.bind(1, now);
      report.cancelled = s.run();
    }
    Statement s(db_, "SELECT id FROM jobs WHERE state = 'queued' ORDER BY seq");
    while (s.step()) report.queued.push_back(s.text(0));
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  return report;
}

std::vector<std::string> JobStore::all_ids() {
  const std::lock_guard lock(mutex_);
  std::vector<std::string> ids;
  Statement s(db_, "SELECT id FROM jobs");
  while (s.step()) ids.push_back(s.text(0));
  return ids;
}

}  // namespace rotordem::server
