#include "server/http/broker.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <system_error>

#include "api/sweep_output.h"
#include "core/study/sweep.h"
#include "server/http/log.h"
#include "server/http/problem.h"
#include "server/http/result_files.h"
#include "server/http/shard_codec.h"

namespace rotordem::server {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr auto kTick = std::chrono::seconds(1);
constexpr auto kRedisTimeout = std::chrono::milliseconds(3000);
constexpr int kCancelKeySeconds = 86400;
constexpr const char* kPendingScan = "100000";  // XPENDING / XRANGE page: more shards than any queue holds

std::string document_key(const std::string& id) { return "rotordem:job:" + id; }

std::string read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The flat [field, value, ...] array of a stream entry or an XINFO reply, as a map.
std::map<std::string, const RedisValue*> field_map(const RedisValue& flat) {
  std::map<std::string, const RedisValue*> out;
  for (std::size_t i = 0; i + 1 < flat.elements.size(); i += 2) {
    out[flat.elements[i].str] = &flat.elements[i + 1];
  }
  return out;
}

int to_int(const RedisValue* v, int fallback) {
  if (v == nullptr) return fallback;
  if (v->type == RedisValue::Type::integer) return static_cast<int>(v->integer);
  try {
    return std::stoi(v->str);
  } catch (const std::exception&) {
    return fallback;
  }
}

std::string shard_text(const ShardRange& r) {
  return "speeds " + std::to_string(r.first) + ".." + std::to_string(r.first + r.count - 1);
}

}  // namespace

std::vector<ShardRange> split_shards(const core::JobDesc& job, int shard_speeds) {
  const int total = static_cast<int>(job.sweep.speeds_rpm.size());
  std::vector<ShardRange> shards;
  if (job.sweep.start == core::SweepStart::continuation || shard_speeds <= 0) {
    shards.push_back({0, total});
    return shards;
  }
  for (int first = 0; first < total; first += shard_speeds) {
    shards.push_back({first, std::min(shard_speeds, total - first)});
  }
  return shards;
}

Broker::Broker(RedisUrl url, JobStore& store, Metrics& metrics, const ServerConfig& config,
               fs::path jobs_dir)
    : redis_(std::move(url), kRedisTimeout),
      store_(store),
      metrics_(metrics),
      config_(config),
      jobs_dir_(std::move(jobs_dir)) {
  state_.url = redis_.url().text();
}

Broker::~Broker() { stop(); }

void Broker::start() {
  thread_ = std::thread([this] { run(); });
}

void Broker::stop() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

BrokerState Broker::state() const {
  const std::lock_guard lock(mutex_);
  BrokerState s = state_;
  s.active_jobs = static_cast<std::int64_t>(active_.size());
  return s;
}

fs::path Broker::shard_file(const std::string& id, int shard) const {
  return job_directory(jobs_dir_, id) / "shards" / (std::to_string(shard) + ".bin");
}

void Broker::store_summaries(const std::string& id, Active& job, const std::vector<int>& indices,
                             const std::vector<core::SpeedResult>& speeds) {
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    SpeedSummary summary;
    summary.speed_index = indices[i];
    json entry = api::speed_summary_json(speeds[i]);
    summary.full_json = json_text(entry);
    apply_view(entry, ResultView::bifurcation);
    summary.bifurcation_json = json_text(entry);
    apply_view(entry, ResultView::summary);
    summary.summary_json = json_text(entry);
    summary.done_seq = job.summaries_stored + 1;
    try {
      if (store_.add_speed_summary(id, summary)) ++job.summaries_stored;
    } catch (const std::exception& e) {
      log_line("job " + id + ": speed " + std::to_string(indices[i]) +
               " not stored: " + e.what());
    }
  }
  JobProgress p;
  p.speeds_done = job.speeds_done;
  p.speeds_total = static_cast<int>(job.job.sweep.speeds_rpm.size());
  if (!speeds.empty()) p.last_speed_rpm = speeds.back().speed_rpm;
  const double elapsed = static_cast<double>(now_ms() - job.started_ms) / 1000.0;
  if (job.speeds_done > 0) {
    p.eta_s = elapsed * static_cast<double>(p.speeds_total - job.speeds_done) /
              static_cast<double>(job.speeds_done);
  }
  try {
    store_.set_progress(id, p);
  } catch (const std::exception& e) {
    log_line("job " + id + ": progress not recorded: " + e.what());
  }
}

void Broker::dispatch(const std::string& id, const std::string& document, core::JobDesc job) {
  Active a;
  a.document = document;
  a.shards = split_shards(job, config_.shard_speeds);
  a.job = std::move(job);
  a.resolved.assign(a.shards.size(), false);
  a.started_ms = now_ms();
  // Results kept by an earlier run of this API node count (and are shown again: mark_running
  // cleared the stored speeds).
  for (std::size_t k = 0; k < a.shards.size(); ++k) {
    const fs::path file = shard_file(id, static_cast<int>(k));
    std::error_code ec;
    if (!fs::exists(file, ec)) continue;
    try {
      const ShardResult shard = decode_shard(read_file(file));
      a.resolved[k] = true;
      a.speeds_done += a.shards[k].count;
      std::vector<int> indices;
      for (int i = 0; i < shard.count; ++i) indices.push_back(shard.first + i);
      store_summaries(id, a, indices, shard.speeds);
    } catch (const std::exception& e) {
      log_line("job " + id + ": shard " + std::to_string(k) + " on disk is unusable (" +
               e.what() + "), running it again");
      fs::remove(file, ec);
    }
  }
  const std::size_t kept = static_cast<std::size_t>(std::count(a.resolved.begin(), a.resolved.end(), true));
  log_line("job " + id + ": " + std::to_string(a.shards.size()) + " shards for the broker (" +
           std::to_string(kept) + " already done)");
  {
    const std::lock_guard lock(mutex_);
    active_[id] = std::move(a);
    poke_ = true;
  }
  wake_.notify_all();
  // A cancel between mark_running and the line above found no active job: look again.
  const std::optional<JobRecord> record = store_.get(id);
  if (record && record->state == JobState::cancelling) cancel(id);
}

void Broker::cancel(const std::string& id) {
  {
    const std::lock_guard lock(mutex_);
    const auto it = active_.find(id);
    if (it == active_.end()) return;
    it->second.cancelling = true;
    cancels_.push_back(id);
    poke_ = true;
  }
  wake_.notify_all();
}

ShardAnswer Broker::accept(const std::string& id, int shard, std::string_view body) {
  ShardResult result;
  try {
    result = decode_shard(body);
  } catch (const std::exception& e) {
    return {ShardAcceptance::invalid, e.what()};
  }
  if (result.job_id != id || result.shard != shard) {
    return {ShardAcceptance::invalid, "the body is the result of job " + result.job_id +
                                          " shard " + std::to_string(result.shard) +
                                          ", not of the URL's"};
  }
  ShardAnswer answer;
  {
    const std::lock_guard lock(mutex_);
    const auto it = active_.find(id);
    if (it == active_.end()) {
      const std::optional<JobRecord> record = store_.get(id);
      if (!record) return {ShardAcceptance::not_found, "no job " + id};
      return {ShardAcceptance::not_running,
              "job " + id + " is " + std::string(to_string(record->state)) +
                  ": the result is not needed"};
    }
    Active& job = it->second;
    if (shard < 0 || static_cast<std::size_t>(shard) >= job.shards.size()) {
      return {ShardAcceptance::invalid, "job " + id + " has " + std::to_string(job.shards.size()) +
                                            " shards, no shard " + std::to_string(shard)};
    }
    const ShardRange& range = job.shards[static_cast<std::size_t>(shard)];
    if (result.first != range.first || result.count != range.count) {
      return {ShardAcceptance::invalid, "shard " + std::to_string(shard) + " is " +
                                            shard_text(range) + ", the body says first " +
                                            std::to_string(result.first) + " count " +
                                            std::to_string(result.count)};
    }
    if (job.resolved[static_cast<std::size_t>(shard)]) {
      return {ShardAcceptance::duplicate, "shard " + std::to_string(shard) +
                                              " already has its result; this one is ignored"};
    }
    switch (result.status) {
      case ShardStatus::done: {
        // Durable before it counts: a 200 to the worker means the result survives a crash.
        fs::create_directories(shard_file(id, shard).parent_path());
        write_file_durably(shard_file(id, shard), body);
        job.speeds_done += range.count;
        std::vector<int> indices;
        for (int i = 0; i < range.count; ++i) indices.push_back(range.first + i);
        store_summaries(id, job, indices, result.speeds);
        log_line("job " + id + ": shard " + std::to_string(shard) + " (" + shard_text(range) +
                 ") from worker " + result.worker);
        break;
      }
      case ShardStatus::cancelled:
        break;
      case ShardStatus::failed:
        if (!job.failure) {
          job.failure = "shard " + std::to_string(shard) + " (" + shard_text(range) + ", " +
                        std::to_string(range.count) + " speeds from " +
                        std::to_string(job.job.sweep.speeds_rpm[static_cast<std::size_t>(
                            range.first)]) +
                        " rpm) failed on worker " + result.worker + ": " + result.reason;
        }
        break;
    }
    job.resolved[static_cast<std::size_t>(shard)] = true;
    answer = {ShardAcceptance::accepted, "shard " + std::to_string(shard) + " accepted"};
    poke_ = true;
  }
  wake_.notify_all();
  return answer;
}

void Broker::run() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    lock.unlock();
    tick();
    lock.lock();
    wake_.wait_for(lock, kTick, [&] { return stop_ || poke_; });
    poke_ = false;
  }
}

void Broker::tick() {
  const std::string stream(kShardStream);
  const std::string group(kWorkerGroup);
  try {
    {
      const RedisValue created = redis_.command({"XGROUP", "CREATE", stream, group, "0", "MKSTREAM"});
      if (created.is_error() && !created.str.starts_with("BUSYGROUP")) {
        throw std::runtime_error("XGROUP CREATE: " + created.str);
      }
    }
    std::vector<std::string> cancels;
    {
      const std::lock_guard lock(mutex_);
      cancels.swap(cancels_);
    }
    for (const std::string& id : cancels) {
      redis_.checked({"SET", std::string(kCancelPrefix) + id, "1", "EX",
                      std::to_string(kCancelKeySeconds)});
    }
    // The stream first, the results second: a shard in neither is truly lost (a worker posts
    // its result before it deletes the entry).
    const RedisValue entries = redis_.checked({"XRANGE", stream, "-", "+", "COUNT", kPendingScan});
    std::map<std::string, std::map<int, std::string>> in_stream;  // job -> shard -> entry id
    for (const RedisValue& e : entries.elements) {
      if (e.elements.size() < 2) continue;
      const auto f = field_map(e.elements[1]);
      const auto job = f.find("job");
      if (job == f.end()) continue;
      const auto shard = f.find("shard");
      in_stream[job->second->str][to_int(shard == f.end() ? nullptr : shard->second, -1)] =
          e.elements[0].str;
    }
    std::set<std::string> pending_ids;
    const RedisValue pending =
        redis_.checked({"XPENDING", stream, group, "-", "+", kPendingScan});
    for (const RedisValue& p : pending.elements) {
      if (!p.elements.empty()) pending_ids.insert(p.elements[0].str);
    }

    std::vector<std::string> merge, fail, cancelled;
    std::vector<std::vector<std::string>> commands;
    {
      const std::lock_guard lock(mutex_);
      for (auto& [id, job] : active_) {
        const auto& entries_of = in_stream[id];
        if (job.failure) {
          fail.push_back(id);
          continue;
        }
        if (job.cancelling) {
          bool all_gone = true;
          for (std::size_t k = 0; k < job.shards.size(); ++k) {
            const auto e = entries_of.find(static_cast<int>(k));
            if (job.resolved[k] || e == entries_of.end()) continue;
            if (pending_ids.count(e->second) == 0) {
              // Never delivered: nobody runs it; gone from the stream it counts as stopped.
              commands.push_back({"XDEL", stream, e->second});
            } else {
              all_gone = false;
            }
          }
          if (all_gone) cancelled.push_back(id);
          continue;
        }
        if (std::all_of(job.resolved.begin(), job.resolved.end(), [](bool b) { return b; })) {
          merge.push_back(id);
          continue;
        }
        bool document_set = false;
        for (std::size_t k = 0; k < job.shards.size(); ++k) {
          if (job.resolved[k] || entries_of.count(static_cast<int>(k)) != 0) continue;
          if (!document_set) {
            commands.push_back({"SET", document_key(id), job.document});
            document_set = true;
          }
          commands.push_back({"XADD", stream, "*", "job", id, "shard", std::to_string(k),
                              "first", std::to_string(job.shards[k].first), "count",
                              std::to_string(job.shards[k].count), "shards",
                              std::to_string(job.shards.size())});
        }
      }
    }
    for (const auto& c : commands) redis_.checked(c);

    const auto finish = [&](const std::vector<std::string>& ids, bool merged) {
      for (const std::string& id : ids) {
        Active job;
        {
          const std::lock_guard lock(mutex_);
          const auto it = active_.find(id);
          if (it == active_.end()) continue;
          job = it->second;
        }
        if (merged) {
          finish_merged(id, job);
        } else {
          finish_other(id, job);
        }
        // Workers still holding a shard of it stop; the rest of its entries go.
        redis_.checked({"SET", std::string(kCancelPrefix) + id, "1", "EX",
                        std::to_string(kCancelKeySeconds)});
        for (const auto& [k, entry] : in_stream[id]) {
          if (pending_ids.count(entry) == 0) redis_.checked({"XDEL", stream, entry});
        }
        redis_.checked({"DEL", document_key(id)});
        std::error_code ec;
        fs::remove_all(job_directory(jobs_dir_, id) / "shards", ec);
        const std::lock_guard lock(mutex_);
        active_.erase(id);
      }
    };
    finish(merge, true);
    finish(fail, false);
    finish(cancelled, false);

    // Gauges.
    const std::string now = std::to_string(now_ms());
    redis_.checked({"ZREMRANGEBYSCORE", std::string(kWorkersSet), "-inf", now});
    const RedisValue workers = redis_.checked({"ZCARD", std::string(kWorkersSet)});
    const RedisValue length = redis_.checked({"XLEN", stream});
    const RedisValue groups = redis_.checked({"XINFO", "GROUPS", stream});
    std::int64_t lag = 0;
    for (const RedisValue& g : groups.elements) {
      const auto f = field_map(g);
      const auto name = f.find("name");
      if (name == f.end() || name->second->str != group) continue;
      const auto l = f.find("lag");
      if (l != f.end() && l->second->type == RedisValue::Type::integer) lag = l->second->integer;
    }
    const std::lock_guard lock(mutex_);
    if (!state_.connected) log_line("broker " + state_.url + ": connected");
    state_.connected = true;
    state_.last_error.clear();
    state_.workers = workers.integer;
    state_.stream_length = length.integer;
    state_.pending = static_cast<std::int64_t>(pending_ids.size());
    state_.lag = lag;
  } catch (const std::exception& e) {
    redis_.disconnect();
    const std::lock_guard lock(mutex_);
    if (state_.connected || state_.last_error != e.what()) {
      log_line(std::string("broker: ") + e.what() + " (retrying every second)");
    }
    state_.connected = false;
    state_.last_error = e.what();
  }
}

void Broker::finish_merged(const std::string& id, const Active& job) {
  JobOutcome outcome;
  try {
    core::SweepResult result;
    result.speeds.reserve(job.job.sweep.speeds_rpm.size());
    for (std::size_t k = 0; k < job.shards.size(); ++k) {
      ShardResult shard = decode_shard(read_file(shard_file(id, static_cast<int>(k))));
      for (core::SpeedResult& s : shard.speeds) result.speeds.push_back(std::move(s));
      for (std::string& w : shard.warnings) result.warnings.push_back(std::move(w));
      result.threads = std::max(result.threads, shard.threads);
    }
    result.wall_time_s = static_cast<double>(now_ms() - job.started_ms) / 1000.0;
    for (const core::SpeedResult& s : result.speeds) outcome.steps += s.run.steps;
    const fs::path directory = job_directory(jobs_dir_, id);
    const fs::path result_file = directory / kResultFileName;
    api::write_sweep_hdf5(result_file.string(), json::parse(job.document), job.job, result);
    write_result_documents(directory, result_document(id, api::sweep_summary_json(job.job, result)));
    outcome.state = JobState::succeeded;
    outcome.result_bytes = static_cast<std::int64_t>(fs::file_size(result_file));
    outcome.speeds_done = static_cast<int>(result.speeds.size());
    metrics_.add_steps(outcome.steps);
  } catch (const std::exception& e) {
    outcome.state = JobState::failed;
    outcome.error_reason = std::string("merging the shards' results failed: ") +
                           redact_paths(e.what(), jobs_dir_.parent_path());
  }
  if (store_.finish(id, outcome)) {
    metrics_.job_finished(std::string(to_string(outcome.state)));
    log_line("job " + id + " " + std::string(to_string(outcome.state)) + " (" +
             std::to_string(job.shards.size()) + " shards merged)" +
             (outcome.error_reason.empty() ? "" : ": " + outcome.error_reason));
  }
}

void Broker::finish_other(const std::string& id, const Active& job) {
  JobOutcome outcome;
  if (job.failure) {
    outcome.state = JobState::failed;
    outcome.error_reason = *job.failure;
  } else {
    outcome.state = JobState::cancelled;
    outcome.error_reason = "cancelled on request";
  }
  outcome.speeds_done = job.speeds_done;
  std::error_code ec;
  if (outcome.state == JobState::failed) fs::remove_all(job_directory(jobs_dir_, id), ec);
  if (store_.finish(id, outcome)) {
    metrics_.job_finished(std::string(to_string(outcome.state)));
    log_line("job " + id + " " + std::string(to_string(outcome.state)) + ": " +
             outcome.error_reason);
  }
}

}  // namespace rotordem::server
