// JobService: what the API does with jobs, between the router (HTTP) and the store, the queue
// and the worker pool. Called from the request-handling threads; never simulates.
//
// Submission order (POST /v1/jobs):
//   JSON (400 with the byte offset) -> load_job (422, every error with its JSON Pointer)
//   -> core::estimate_cost against the limits (422 naming each limit and the value)
//   -> Idempotency-Key (same key + same document: the existing job; different: 422)
//   -> draining or queue full (503 + Retry-After) -> stored (durable) and queued (202).
#pragma once

#include <atomic>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "server/http/broker.h"
#include "server/http/config.h"
#include "server/http/job_queue.h"
#include "server/http/job_store.h"
#include "server/http/metrics.h"
#include "server/http/problem.h"
#include "server/http/result_files.h"
#include "server/http/worker_pool.h"

namespace rotordem::server {

struct SubmitResult {
  std::optional<JobRecord> job;  // set unless `problem`
  bool created = false;          // false: an Idempotency-Key replay of an existing job
  std::optional<Problem> problem;
};

struct CancelResult {
  CancelOutcome outcome = CancelOutcome::not_found;
  std::optional<JobRecord> job;
};

// GET /readyz: can this server serve requests? A full queue is not a readiness failure (status
// polls of running jobs must still be routed here); it is a 503 on submission only.
struct Readiness {
  bool store_open = false;
  bool workers_running = false;
  bool not_draining = false;
  bool data_dir_writable = false;
  std::string data_dir_reason;  // why not writable (no absolute path)
  bool queue_full = false;      // reported, not a check
  std::optional<BrokerState> broker;  // with --broker: reported, not a check
  bool ok() const { return store_open && workers_running && not_draining && data_dir_writable; }
};

class JobService {
 public:
  JobService(JobStore& store, JobQueue& queue, WorkerPool& pool, const ServerConfig& config,
             std::filesystem::path jobs_dir);

  // `owner`: the submitting token's name ("" with authentication off); an Idempotency-Key is
  // looked up among the owner's jobs only.
  SubmitResult submit(std::string_view body, const std::string& idempotency_key,
                      const std::string& owner = {});
  std::optional<JobRecord> get(const std::string& id) { return store_.get(id); }
  JobPage list(const std::vector<JobState>& states, int limit, std::optional<std::int64_t> cursor,
               std::int64_t offset, const std::optional<std::string>& owner = std::nullopt) {
    return store_.list(states, limit, cursor, offset, owner);
  }
  std::vector<SpeedSummary> speed_summaries(const std::string& id, int since, SpeedColumn column) {
    return store_.speed_summaries(id, since, column);
  }
  CancelResult cancel(const std::string& id);
  RemoveOutcome remove(const std::string& id);  // the record, then the job's files

  // The job resource (GET /v1/jobs/{id}); its serialisation is the ETag's input.
  nlohmann::json resource(const JobRecord& job) const;

  std::filesystem::path job_dir(const std::string& id) const;
  // The data directory (DATA), for redact_paths.
  std::filesystem::path data_dir() const { return jobs_dir_.parent_path(); }

  void set_draining();
  bool draining() const { return draining_; }
  Readiness readiness();
  GaugeSnapshot gauges();
  const ServerConfig& config() const { return config_; }
  // With --broker: jobs run on `rotordem worker`s (set before the server starts serving).
  void set_broker(Broker* broker) { broker_ = broker; }
  Broker* broker() const { return broker_; }

 private:
  std::string new_id();

  JobStore& store_;
  JobQueue& queue_;
  WorkerPool& pool_;
  const ServerConfig& config_;
  const std::filesystem::path jobs_dir_;

  std::mutex submit_mutex_;  // idempotency check + insert + push are one step
  std::atomic<bool> draining_{false};
  std::mutex random_mutex_;
  std::mt19937_64 random_;
  DataDirectoryProbe probe_;
  Broker* broker_ = nullptr;
};

// The ISO 8601 UTC form of a Unix time in ms ("2025-01-31T12:00:00.123Z").
std::string iso8601_ms(std::int64_t unix_ms);

}  // namespace rotordem::server
