// Broker: the API node's side of scale-out over Redis Streams (`rotordem serve --broker`).
//
// A job (marked running by a WorkerPool thread, which then returns: the API node simulates
// nothing) is split into shards, consecutive blocks of `shard_speeds` speeds in the job's
// order. A continuation sweep is ONE shard: each of its speeds starts from the previous one's
// final state, so it cannot be cut without changing its result. Cold speeds are independent
// (run_speed depends on the speed alone), so a block run by core::run_sweep on a worker gives
// the same SpeedResults as the single-node sweep.
//
// Redis (key prefix "rotordem:"):
//   stream  rotordem:shards, consumer group "workers": one entry per shard to run, fields job,
//           shard, first, count, document (the job as submitted: workers need no file system).
//           Entries are acknowledged and deleted by the worker after its result was accepted,
//           so the stream holds exactly the shards not yet finished.
//   string  rotordem:cancel:<job>  set on cancel (1 day); workers poll it and stop.
//   zset    rotordem:workers       worker name -> expiry of its heartbeat [Unix ms].
//
// Results come back over HTTP (POST /v1/worker/jobs/{id}/shards/{k}, scope `worker`) as the
// exact bytes of shard_codec.h and are kept as DATA/jobs/<id>/shards/<k>.bin; the first result
// per shard wins (later ones are answered as duplicates), so a shard run twice (a worker that
// was presumed dead, a republished entry) cannot double a speed. When every shard is in, the
// shards are merged in speed order into one SweepResult and written by the same writers as a
// single-node run (result.h5, result.json): identical files bit for bit (wall times aside).
//
// The background thread keeps the books once a second (or when told): (re)connects, creates
// the group, publishes every shard of a running job that has no result and no entry in the
// stream (the first publication, a Redis that restarted empty, an API node restarted with
// results on disk: one rule for all three), finishes cancelled and failed jobs, and reads the
// gauges (workers, stream length, pending, lag) so that HTTP requests never wait on Redis.
#pragma once

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "core/study/job.h"
#include "core/study/sweep.h"
#include "server/http/config.h"
#include "server/http/job_store.h"
#include "server/http/metrics.h"
#include "server/http/redis_client.h"

namespace rotordem::server {

inline constexpr std::string_view kShardStream = "rotordem:shards";
inline constexpr std::string_view kWorkerGroup = "workers";
inline constexpr std::string_view kWorkersSet = "rotordem:workers";
inline constexpr std::string_view kCancelPrefix = "rotordem:cancel:";
inline constexpr std::string_view kHeartbeatPrefix = "rotordem:worker:";

struct ShardRange {
  int first = 0;
  int count = 0;
};
// The shards of a job: one for a continuation sweep, else blocks of `shard_speeds` speeds.
std::vector<ShardRange> split_shards(const core::JobDesc& job, int shard_speeds);

struct BrokerState {
  bool connected = false;
  std::string url;
  std::string last_error;          // of the last failed Redis call ("" while connected)
  std::int64_t workers = 0;        // live heartbeats
  std::int64_t stream_length = 0;  // XLEN: shards not finished
  std::int64_t pending = 0;        // delivered to a worker, not acknowledged
  std::int64_t lag = 0;            // not yet delivered (the queue depth to scale workers on)
  std::int64_t active_jobs = 0;
};

enum class ShardAcceptance { accepted, duplicate, not_found, not_running, invalid };

struct ShardAnswer {
  ShardAcceptance acceptance = ShardAcceptance::invalid;
  std::string detail;
};

class Broker {
 public:
  Broker(RedisUrl url, JobStore& store, Metrics& metrics, const ServerConfig& config,
         std::filesystem::path jobs_dir);
  ~Broker();
  Broker(const Broker&) = delete;
  Broker& operator=(const Broker&) = delete;

  void start();
  void stop();

  // A WorkerPool thread, after store.mark_running: the job's shards go out; returns at once.
  // Results already on disk (an API node restarted mid-job) are kept, and not run again.
  void dispatch(const std::string& id, const std::string& document, core::JobDesc job);
  // The job went running -> cancelling: workers stop its shards, it ends `cancelled`.
  void cancel(const std::string& id);
  // A worker's POST (the request thread): decodes, checks and keeps the first result per shard.
  ShardAnswer accept(const std::string& id, int shard, std::string_view body);

  BrokerState state() const;

 private:
  struct Active {
    std::string document;
    core::JobDesc job;
    std::vector<ShardRange> shards;
    std::vector<bool> resolved;  // a result (or a cancelled/failed report) is in
    int speeds_done = 0;
    int summaries_stored = 0;
    bool cancelling = false;
    std::optional<std::string> failure;  // a shard failed: the job fails with this reason
    std::int64_t started_ms = 0;
  };

  void run();
  void tick();
  void finish_merged(const std::string& id, const Active& job);
  void finish_other(const std::string& id, const Active& job);
  void store_summaries(const std::string& id, Active& job, const std::vector<int>& indices,
                       const std::vector<core::SpeedResult>& speeds);
  std::filesystem::path shard_file(const std::string& id, int shard) const;

  RedisConnection redis_;  // the background thread's only
  JobStore& store_;
  Metrics& metrics_;
  const ServerConfig& config_;
  const std::filesystem::path jobs_dir_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  bool poke_ = false;
  std::map<std::string, Active> active_;
  std::vector<std::string> cancels_;  // cancel keys to set
  BrokerState state_;
  std::thread thread_;
};

}  // namespace rotordem::server
