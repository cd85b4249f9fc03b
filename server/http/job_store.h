// JobStore: the job records of the server, in SQLite under the data directory.
//
// Why SQLite: every state change of a job is a transaction (a job is never half-submitted or
// half-finished), the file survives a crash or SIGKILL intact (WAL journal, synchronous=FULL:
// a 202 Accepted means the job is on disk), and it needs no server running next to us (an
// embedded library, one file, nothing to deploy).
//
// Transitions are compare-and-set (`UPDATE ... WHERE state IN (...)`), so a cancel racing a
// worker's finish cannot resurrect or lose a job: whichever commits first wins and the other
// sees that its transition no longer applies.
//
//   queued -> running -> succeeded | failed | cancelled        (worker)
//   queued -> cancelled, running -> cancelling -> cancelled     (cancel)
//   running -> queued                                          (drain after the grace period;
//                                                               restart after a crash)
// One connection, serialised by a mutex: the server's writes are small and few.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;

namespace rotordem::server {

enum class JobState { queued, running, succeeded, failed, cancelling, cancelled };

std::string_view to_string(JobState state);
std::optional<JobState> parse_job_state(std::string_view text);
bool is_finished(JobState state);  // succeeded, failed, cancelled
const std::vector<JobState>& all_job_states();

std::int64_t now_ms();  // Unix time [ms]

struct JobRecord {
  std::string id;
  std::int64_t seq = 0;  // submission order (never reused)
  std::string name;
  JobState state = JobState::queued;
  std::string document;         // the job document as submitted, verbatim
  std::string idempotency_key;  // "" = none
  std::int64_t submitted_ms = 0;
  std::int64_t started_ms = 0;   // 0 = not started (of the latest attempt)
  std::int64_t finished_ms = 0;  // 0 = not finished
  std::int64_t updated_ms = 0;
  std::string cost_json = "{}";      // core::estimate_cost as JSON
  std::string warnings_json = "[]";  // load_job's warnings [{pointer, message}]
  int speeds_done = 0;
  int speeds_total = 0;
  std::optional<double> current_speed_rpm;  // the speed being run
  std::optional<double> last_speed_rpm;     // the last speed finished
  std::optional<double> eta_s;              // [s] estimated time left
  int attempts = 0;                         // runs started (a restart after a crash adds one)
  std::string error_reason;                 // failed (or cancelled by the server): why
  std::string error_details_json = "[]";    // [{pointer, message}] when the input was invalid
  std::int64_t steps = 0;                   // integration steps simulated (finished jobs)
  std::int64_t result_bytes = 0;            // size of result.h5
};

struct JobPage {
  std::vector<JobRecord> jobs;              // newest first
  std::optional<std::int64_t> next_cursor;  // seq to continue below; none = last page
};

struct JobProgress {
  int speeds_done = 0;
  int speeds_total = 0;
  std::optional<double> current_speed_rpm;
  std::optional<double> last_speed_rpm;
  std::optional<double> eta_s;
};

struct JobOutcome {
  JobState state = JobState::failed;  // succeeded, failed or cancelled
  std::string error_reason;
  std::string error_details_json = "[]";
  std::int64_t steps = 0;
  std::int64_t result_bytes = 0;
  std::optional<int> speeds_done;  // final progress when known
};

// A finished speed of a job, stored as it finishes (GET /v1/jobs/{id}/speeds serves them while
// the job runs): its entry of the result's `speeds` (api::speed_summary_json) as JSON text, in
// the three views of result_files.h (stored apart so that a request parses nothing).
struct SpeedSummary {
  int done_seq = 0;     // 1, 2, ...: the order in which the speeds finished (the `since` cursor)
  int speed_index = 0;  // position in the job's list of speeds
  std::string full_json;
  std::string bifurcation_json;  // Poincare points of the observed element only
  std::string summary_json;      // no Poincare points
};
enum class SpeedColumn { full, bifurcation, summary };

enum class CancelOutcome { not_found, cancelled, cancelling, finished };
enum class RemoveOutcome { removed, not_found, not_finished };

struct RecoveryReport {
  std::vector<std::string> queued;  // ids to run again, in submission order
  int requeued = 0;                 // were running, queued again
  int failed = 0;                   // were running and reached max_attempts
  int cancelled = 0;                // were being cancelled
};

class JobStore {
 public:
  explicit JobStore(const std::filesystem::path& file);  // creates or opens; throws on error
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  // Inserts a new job (seq is assigned); returns its seq. Throws std::runtime_error.
  std::int64_t insert(const JobRecord& job);
  std::optional<JobRecord> get(const std::string& id);
  std::optional<JobRecord> find_by_idempotency_key(const std::string& key);
  // Newest first; `states` empty = all; below_seq (a cursor) or offset.
  JobPage list(const std::vector<JobState>& states, int limit,
               std::optional<std::int64_t> below_seq, std::int64_t offset);
  std::map<JobState, std::int64_t> count_by_state();
  bool ping();

  // queued -> running (attempts + 1, started now, progress and stored speeds reset). False if
  // not queued.
  bool mark_running(const std::string& id, int speeds_total);
  // While running or cancelling.
  void set_progress(const std::string& id, const JobProgress& progress);
  // Stores a finished speed of a running (or cancelling) job; false (nothing stored) otherwise.
  bool add_speed_summary(const std::string& id, const SpeedSummary& speed);
  // The job's stored speeds with done_seq > since, in done_seq order, with only `column` read
  // (into the member of that name).
  std::vector<SpeedSummary> speed_summaries(const std::string& id, int since, SpeedColumn column);
  // running | cancelling -> outcome.state. False if the job was in neither state.
  bool finish(const std::string& id, const JobOutcome& outcome);
  // Drain: running -> queued (started cleared); cancelling -> cancelled. False otherwise.
  bool requeue(const std::string& id);
  // queued -> cancelled; running -> cancelling; cancelling/cancelled unchanged.
  CancelOutcome cancel(const std::string& id);
  // Deletes a finished job's record (and its stored speeds).
  RemoveOutcome remove(const std::string& id);
  // At start-up: running -> queued (or failed once max_attempts runs were interrupted);
  // cancelling -> cancelled; returns what is queued.
  RecoveryReport recover(int max_attempts);
  std::vector<std::string> all_ids();

 private:
  class Statement;
  void exec(const char* sql);

  std::mutex mutex_;
  sqlite3* db_ = nullptr;
};

}  // namespace rotordem::server
