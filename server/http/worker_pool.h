// WorkerPool: the threads that run jobs (core::run_sweep), fed by the JobQueue.
//
// Workers never touch sockets; they talk to the rest of the server through the JobStore only
// (state, progress, outcome). Each job's sweep runs on `threads_per_job` threads (default 1:
// the pool already spreads jobs over the cores, and one thread keeps the speeds in order, so
// the progress can name the speed being run).
//
// A worker turns every exception into a failed job with the reason (STYLE.md rule 7); a job
// whose stored document no longer loads fails with load_job's errors. Results are written to
// temporary names, fsynced and renamed (api::write_sweep_hdf5, write_file_durably) before the
// job is marked succeeded, so a succeeded job always has its whole files.
//
// Drain: the queue is closed (queued jobs stay queued in the store), running jobs may finish
// within the grace period; after it they are cancelled and put back to `queued` in the store,
// with nothing written, to run again on the next start.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/http/config.h"
#include "server/http/job_queue.h"
#include "server/http/job_store.h"
#include "server/http/metrics.h"

namespace rotordem::server {

class WorkerPool {
 public:
  WorkerPool(JobStore& store, JobQueue& queue, Metrics& metrics, const ServerConfig& config,
             std::filesystem::path jobs_dir);
  ~WorkerPool();  // drains with no grace if still running
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void start(int num_workers);
  // Asks a running job to stop (its sweep checks the flag every few thousand steps).
  bool cancel_running(const std::string& id);
  // Blocks: closes the queue, waits up to `grace` for running jobs, re-queues the rest, joins.
  void drain(std::chrono::duration<double> grace);
  void expedite();  // a second signal: end the grace period now

  // With --broker: a job is handed to the broker once marked running (nothing runs here).
  void set_broker(class Broker* broker) { broker_ = broker; }

  int size() const { return num_workers_.load(); }
  int busy() const;
  bool running() const;  // started, not draining, every worker alive

 private:
  struct RunningJob {
    std::atomic<bool> cancel{false};
    std::atomic<bool> requeue{false};  // the cancel comes from a drain: queue it again
  };

  void worker_main();
  void run_one(const std::string& id, RunningJob& running);

  JobStore& store_;
  JobQueue& queue_;
  Metrics& metrics_;
  const ServerConfig& config_;
  const std::filesystem::path jobs_dir_;

  mutable std::mutex mutex_;
  std::condition_variable idle_;
  std::map<std::string, std::shared_ptr<RunningJob>> running_;
  bool draining_ = false;
  bool expedite_ = false;
  std::atomic<int> alive_{0};
  std::atomic<int> num_workers_{0};
  std::vector<std::thread> threads_;
  class Broker* broker_ = nullptr;
};

}  // namespace rotordem::server
