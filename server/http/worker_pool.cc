#include "server/http/worker_pool.h"

#include <iostream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <sstream>
#include <system_error>

#include "api/job_json.h"
#include "api/sweep_output.h"
#include "core/study/sweep.h"
#include "server/http/broker.h"
#include "server/http/cpu_quota.h"
#include "server/http/log.h"
#include "server/http/problem.h"
#include "server/http/result_files.h"

namespace rotordem::server {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string issues_text(const std::vector<api::Issue>& issues) {
  std::ostringstream out;
  for (std::size_t i = 0; i < issues.size(); ++i) {
    out << (i == 0 ? "" : "; ") << (issues[i].pointer.empty() ? "(document)" : issues[i].pointer)
        << ": " << issues[i].message;
  }
  return out.str();
}

std::int64_t total_steps(const core::SweepResult& result) {
  return std::accumulate(
      result.speeds.begin(), result.speeds.end(), std::int64_t{0},
      [](std::int64_t sum, const core::SpeedResult& s) { return sum + s.run.steps; });
}

}  // namespace

WorkerPool::WorkerPool(JobStore& store, JobQueue& queue, Metrics& metrics,
                       const ServerConfig& config, fs::path jobs_dir)
    : store_(store),
      queue_(queue),
      metrics_(metrics),
      config_(config),
      jobs_dir_(std::move(jobs_dir)) {}

WorkerPool::~WorkerPool() {
  if (!threads_.empty()) drain(std::chrono::seconds(0));
}

void WorkerPool::start(int num_workers) {
  num_workers_ = num_workers;
  for (int i = 0; i < num_workers; ++i) {
    threads_.emplace_back([this] { worker_main(); });
  }
}

int WorkerPool::busy() const {
  const std::lock_guard lock(mutex_);
  return static_cast<int>(running_.size());
}

bool WorkerPool::running() const {
  const std::lock_guard lock(mutex_);
  return !draining_ && num_workers_.load() > 0 && alive_.load() == num_workers_.load();
}

bool WorkerPool::cancel_running(const std::string& id) {
  const std::lock_guard lock(mutex_);
  const auto it = running_.find(id);
  if (it == running_.end()) return false;
  it->second->cancel = true;
  return true;
}

void WorkerPool::worker_main() {
  ++alive_;
  while (const std::optional<std::string> id = queue_.pop()) {
    auto running = std::make_shared<RunningJob>();
    {
      // Registered before the job is marked running, so that a cancel that sees `running`
      // in the store always finds the flag to set.
      const std::lock_guard lock(mutex_);
      running_[*id] = running;
    }
    try {
      run_one(*id, *running);
    } catch (const std::exception& e) {
      // Only the store can throw here (run_one records every other failure in it); the job
      // stays `running` in the store and is run again on the next start.
      log_line("job " + *id + ": the job store failed: " + e.what());
    }
    {
      const std::lock_guard lock(mutex_);
      running_.erase(*id);
    }
    idle_.notify_all();
  }
  --alive_;
}

void WorkerPool::run_one(const std::string& id, RunningJob& running) {
  const std::optional<JobRecord> record = store_.get(id);
  if (!record || record->state != JobState::queued) return;  // cancelled (or deleted) meanwhile

  api::JobLimits limits;
  limits.max_speeds = config_.limits.max_speeds;
  api::LoadResult<core::JobDesc> loaded = api::load_job_text(record->document, limits);
  if (!loaded.ok()) {
    if (!store_.mark_running(id, 0)) return;
    JobOutcome outcome;
    outcome.state = JobState::failed;
    outcome.error_reason =
        "the stored job document can no longer be loaded: " + issues_text(loaded.errors);
    outcome.error_details_json = json_text(issues_json(loaded.errors));
    store_.finish(id, outcome);
    metrics_.job_finished("failed");
    log_line("job " + id + " failed: " + outcome.error_reason);
    return;
  }
  const core::JobDesc& job = *loaded.value;
  const int total = static_cast<int>(job.sweep.speeds_rpm.size());
  if (!store_.mark_running(id, total)) return;
  log_line("job " + id + " running (attempt " + std::to_string(record->attempts + 1) + ", " +
           std::to_string(total) + " speeds)");
  if (broker_ != nullptr) {
    broker_->dispatch(id, record->document, job);
    return;
  }

  JobOutcome outcome;
  core::SweepResult result;
  try {
    const auto started = std::chrono::steady_clock::now();
    std::mutex progress_mutex;  // the hook may be called from several sweep threads
    core::SweepHooks hooks;
    hooks.cancel = &running.cancel;
    hooks.progress = [&](int done, int speeds, double last_rpm) {
      const std::lock_guard lock(progress_mutex);
      JobProgress p;
      p.speeds_done = done;
      p.speeds_total = speeds;
      p.last_speed_rpm = last_rpm;
      // With one thread the speeds run in order, so the next one is known.
      if (config_.threads_per_job == 1 && done < speeds &&
          static_cast<std::size_t>(done) < job.sweep.speeds_rpm.size()) {
        p.current_speed_rpm = job.sweep.speeds_rpm[static_cast<std::size_t>(done)];
      }
      if (done > 0) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        p.eta_s = elapsed * static_cast<double>(speeds - done) / static_cast<double>(done);
      }
      try {
        store_.set_progress(id, p);
      } catch (const std::exception& e) {
        log_line("job " + id + ": progress not recorded: " + e.what());
      }
    };
    // Each finished speed is stored at once, so GET /v1/jobs/{id}/speeds shows it while the
    // job runs. The JSON is made outside the lock; the lock keeps done_seq in finishing order.
    std::mutex speeds_mutex;
    int speeds_stored = 0;
    hooks.speed_done = [&](int index, const core::SpeedResult& speed) {
      if (speed.run.status == core::RunStatus::cancelled) return;  // stopped part-way: no result
      SpeedSummary summary;
      summary.speed_index = index;
      json entry = api::speed_summary_json(speed);
      summary.full_json = json_text(entry);
      apply_view(entry, ResultView::bifurcation);
      summary.bifurcation_json = json_text(entry);
      apply_view(entry, ResultView::summary);
      summary.summary_json = json_text(entry);
      const std::lock_guard lock(speeds_mutex);
      summary.done_seq = speeds_stored + 1;
      try {
        if (store_.add_speed_summary(id, summary)) ++speeds_stored;
      } catch (const std::exception& e) {
        log_line("job " + id + ": speed " + std::to_string(index) + " not stored: " + e.what());
      }
    };
    const int threads = config_.threads_per_job > 0 ? config_.threads_per_job : available_cpus();
    result = core::run_sweep(job, loaded.model, threads, hooks);
    outcome.steps = total_steps(result);
    metrics_.add_steps(outcome.steps);
    if (result.cancelled) {
      if (running.requeue) {
        store_.requeue(id);
        log_line("job " + id + " stopped by the drain, queued again");
        return;
      }
      outcome.state = JobState::cancelled;
      outcome.error_reason = "cancelled on request";
    } else {
      const fs::path directory = job_directory(jobs_dir_, id);
      fs::create_directories(directory);
      const fs::path result_file = directory / kResultFileName;
      api::write_sweep_hdf5(result_file.string(), json::parse(record->document), job, result);
      write_result_documents(directory,
                             result_document(id, api::sweep_summary_json(job, result)));
      outcome.state = JobState::succeeded;
      outcome.result_bytes = static_cast<std::int64_t>(fs::file_size(result_file));
      outcome.speeds_done = total;
    }
  } catch (const std::exception& e) {
    outcome.state = JobState::failed;
    // Clients see the reason: no absolute server path in it ("DATA/jobs/<id>/...").
    outcome.error_reason = std::string("the job failed while running: ") +
                           redact_paths(e.what(), jobs_dir_.parent_path());
    std::error_code ignored;
    fs::remove_all(job_directory(jobs_dir_, id), ignored);  // a part written is no result
  } catch (...) {
    outcome.state = JobState::failed;
    outcome.error_reason = "the job failed while running: unknown exception";
  }
  if (store_.finish(id, outcome)) {
    metrics_.job_finished(std::string(to_string(outcome.state)));
    log_line("job " + id + " " + std::string(to_string(outcome.state)) +
             (outcome.error_reason.empty() ? "" : ": " + outcome.error_reason));
  }
}

void WorkerPool::drain(std::chrono::duration<double> grace) {
  {
    const std::lock_guard lock(mutex_);
    draining_ = true;
  }
  queue_.close();
  {
    std::unique_lock lock(mutex_);
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(grace);
    idle_.wait_until(lock, deadline, [&] { return running_.empty() || expedite_; });
    for (auto& [id, job] : running_) {
      job->requeue = true;
      job->cancel = true;
      log_line("job " + id + ": drain grace period over, stopping it to run again later");
    }
  }
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
}

void WorkerPool::expedite() {
  {
    const std::lock_guard lock(mutex_);
    expedite_ = true;
  }
  idle_.notify_all();
}

}  // namespace rotordem::server
