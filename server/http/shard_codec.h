// The result of one shard (a block of a job's speeds) as bytes, from `rotordem worker` to the
// API node (POST /v1/worker/jobs/{id}/shards/{k}, broker.h).
//
// Binary and exact: every double is its 8 IEEE-754 bytes (little-endian, as the x86-64 and
// arm64 nodes store them), so the API node rebuilds the very core::SpeedResult the worker's
// run_sweep produced and writes the merged result.h5 and summary through the same writers as a
// single-node run: the files are identical bit for bit whatever the number of workers and the
// order in which shards finish. The whole SpeedResult is carried (not only what today's
// writers read), and static_asserts on the structs' sizes make a new field a compile error
// here until it is added to the codec.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/study/sweep.h"

namespace rotordem::server {

enum class ShardStatus : std::uint8_t {
  done = 0,       // every speed of the shard ran (a diverged speed is a result too)
  cancelled = 1,  // the job was cancelled while the shard waited or ran: no speeds
  failed = 2,     // the shard could not run (reason), e.g. it kept killing workers
};

struct ShardResult {
  std::string job_id;
  int shard = 0;
  int first = 0;  // index of the shard's first speed in the job's speed list
  int count = 0;  // speeds in the shard
  ShardStatus status = ShardStatus::done;
  std::string reason;   // failed: why
  std::string worker;   // the worker's name (logs, metrics)
  int threads = 1;      // run_sweep's threads on the worker
  double wall_time_s = 0.0;
  std::vector<std::string> warnings;      // run_sweep's warnings for the shard
  std::vector<core::SpeedResult> speeds;  // done: `count` speeds in the job's order
};

std::string encode_shard(const ShardResult& shard);
// Throws std::runtime_error naming what is wrong (truncated, bad magic, counts).
ShardResult decode_shard(std::string_view bytes);

}  // namespace rotordem::server
