#include "server/http/broker_worker.h"

#include <H5Cpp.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "api/job_json.h"
#include "core/study/sweep.h"
#include "server/http/broker.h"
#include "server/http/http_client.h"
#include "server/http/log.h"
#include "server/http/redis_client.h"
#include "server/http/shard_codec.h"

namespace rotordem::server {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kUsage =
    "Usage: rotordem worker --broker redis://HOST:PORT[/DB] --api http://HOST:PORT\n"
    "                       (--token TOKEN | --token-file FILE) [options]\n"
    "       rotordem worker --check --broker redis://HOST:PORT[/DB] [--name NAME]\n"
    "Runs the shards of `rotordem serve --broker` jobs and sends their results to the API node.\n"
    "Needs no shared file system and writes no file. Options (environment variable in []):\n"
    "  --broker URL              Redis of the API node [ROTORDEM_BROKER]\n"
    "  --api URL                 the API node, http://HOST:PORT [ROTORDEM_API]\n"
    "  --token TOKEN             API token with scope `worker` [ROTORDEM_TOKEN]\n"
    "  --token-file FILE         the token in a file (first line) [ROTORDEM_TOKEN_FILE]\n"
    "  --threads N               run_sweep threads inside one shard (default 1)\n"
    "  --name NAME               consumer name, unique per worker (default HOSTNAME-PID)\n"
    "                            [ROTORDEM_WORKER_NAME]\n"
    "  --visibility-timeout S    a shard untouched this long is taken by another worker\n"
    "                            (default 60; running shards are touched every S/4)\n"
    "  --max-deliveries N        a shard delivered more often fails its job (default 3)\n"
    "  --heartbeat S             heartbeat period (default 5)\n"
    "  --check                   exit 0 if Redis answers and (with --name) that worker's\n"
    "                            heartbeat is fresh; else 1 (a container health check)\n"
    "SIGTERM/SIGINT: no new shard; the running one is abandoned to another worker.\n";

constexpr auto kRedisTimeout = std::chrono::milliseconds(5000);
constexpr int kBlockMs = 2000;  // XREADGROUP BLOCK (below kRedisTimeout)
constexpr auto kCancelPoll = std::chrono::milliseconds(500);
constexpr double kPostTimeout = 120.0;  // [s] one result upload
constexpr auto kMaxBackoff = std::chrono::milliseconds(2000);

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

struct WorkerOptions {
  RedisUrl broker;
  HttpUrl api;
  std::string token;
  int threads = 1;
  std::string name;
  double visibility_s = 60.0;
  int max_deliveries = 3;
  double heartbeat_s = 5.0;
  bool check = false;
};

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::string(v) : std::string();
}

std::string default_name() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "worker");
  return std::string(host) + "-" + std::to_string(::getpid());
}

void sleep_unless_stopped(std::chrono::milliseconds d) {
  const auto until = Clock::now() + d;
  while (!g_stop && Clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

// One entry of the stream, as delivered.
struct Delivery {
  std::string entry;  // stream id
  std::string job;
  int shard = -1, first = 0, count = 0;
};

std::optional<Delivery> parse_entry(const RedisValue& e) {
  if (e.elements.size() < 2 || e.elements[1].type != RedisValue::Type::array) return std::nullopt;
  Delivery d;
  d.entry = e.elements[0].str;
  const RedisValue& f = e.elements[1];
  for (std::size_t i = 0; i + 1 < f.elements.size(); i += 2) {
    const std::string& k = f.elements[i].str;
    const std::string& v = f.elements[i + 1].str;
    try {
      if (k == "job") d.job = v;
      if (k == "shard") d.shard = std::stoi(v);
      if (k == "first") d.first = std::stoi(v);
      if (k == "count") d.count = std::stoi(v);
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  if (d.job.empty() || d.shard < 0 || d.count < 1) return std::nullopt;
  return d;
}

class Worker {
 public:
  explicit Worker(WorkerOptions o)
      : o_(std::move(o)), redis_(o_.broker, kRedisTimeout), side_(o_.broker, kRedisTimeout) {}

  int run();

 private:
  std::optional<Delivery> next_shard();
  void process(const Delivery& d);
  void finish(const Delivery& d, const ShardResult& result);
  bool post(const Delivery& d, const ShardResult& result);
  void acknowledge(const Delivery& d);
  void heartbeat_loop();
  void ensure_group();
  std::string stream() const { return std::string(kShardStream); }
  std::string group() const { return std::string(kWorkerGroup); }

  WorkerOptions o_;
  RedisConnection redis_;  // the main loop's
  RedisConnection side_;   // the keep-alive and cancel thread's (one per thread)
  std::mutex state_mutex_;
  std::string state_ = "idle";
  bool refused_ = false;  // the API node refused the token: stop
};

void Worker::ensure_group() {
  const RedisValue v = redis_.command({"XGROUP", "CREATE", stream(), group(), "0", "MKSTREAM"});
  if (v.is_error() && !v.str.starts_with("BUSYGROUP")) {
    throw std::runtime_error("XGROUP CREATE: " + v.str);
  }
}

std::optional<Delivery> Worker::next_shard() {
  const std::string idle_ms =
      std::to_string(static_cast<long long>(o_.visibility_s * 1000.0));
  // A shard whose worker stopped touching it first (XAUTOCLAIM counts a delivery).
  RedisValue claimed = redis_.command(
      {"XAUTOCLAIM", stream(), group(), o_.name, idle_ms, "0-0", "COUNT", "1"});
  if (claimed.is_error() && claimed.str.starts_with("NOGROUP")) {
    ensure_group();  // a Redis that restarted empty
    return std::nullopt;
  }
  if (claimed.is_error()) throw std::runtime_error("XAUTOCLAIM: " + claimed.str);
  if (claimed.elements.size() >= 2) {
    for (const RedisValue& e : claimed.elements[1].elements) {
      if (auto d = parse_entry(e)) {
        log_line("worker " + o_.name + ": claimed shard " + std::to_string(d->shard) +
                 " of job " + d->job + " from a worker that stopped touching it");
        return d;
      }
    }
  }
  RedisValue read = redis_.command({"XREADGROUP", "GROUP", group(), o_.name, "COUNT", "1",
                                    "BLOCK", std::to_string(kBlockMs), "STREAMS", stream(), ">"});
  if (read.is_error() && read.str.starts_with("NOGROUP")) {
    ensure_group();
    return std::nullopt;
  }
  if (read.is_error()) throw std::runtime_error("XREADGROUP: " + read.str);
  if (read.is_nil() || read.elements.empty()) return std::nullopt;
  for (const RedisValue& s : read.elements) {
    if (s.elements.size() < 2) continue;
    for (const RedisValue& e : s.elements[1].elements) {
      if (auto d = parse_entry(e)) return d;
    }
  }
  return std::nullopt;
}

void Worker::acknowledge(const Delivery& d) {
  std::chrono::milliseconds backoff(100);
  while (true) {
    try {
      redis_.checked({"XACK", stream(), group(), d.entry});
      redis_.checked({"XDEL", stream(), d.entry});
      return;
    } catch (const std::exception& e) {
      if (g_stop) return;  // left pending: its result is in, a later delivery is a duplicate
      log_line("worker " + o_.name + ": XACK of " + d.entry + " failed (" + e.what() +
               "), retrying");
      sleep_unless_stopped(backoff);
      backoff = std::min(backoff * 2, kMaxBackoff);
    }
  }
}

bool Worker::post(const Delivery& d, const ShardResult& result) {
  const std::string body = encode_shard(result);
  const std::string path = "/v1/worker/jobs/" + d.job + "/shards/" + std::to_string(d.shard);
  std::chrono::milliseconds backoff(200);
  while (true) {
    const auto sent = Clock::now();
    const HttpAnswer a =
        http_post(o_.api, path, o_.token, "application/vnd.rotordem.shard", body, kPostTimeout);
    if (a.ok && a.status == 200) {
      char ms[32];
      std::snprintf(ms, sizeof ms, "%.2f",
                    std::chrono::duration<double, std::milli>(Clock::now() - sent).count());
      log_line("worker " + o_.name + ": job " + d.job + " shard " + std::to_string(d.shard) +
               ": posted " + std::to_string(body.size()) + " bytes in " + ms + " ms (" +
               a.body + ")");
      return true;
    }
    if (a.ok && (a.status == 404 || a.status == 409)) {
      log_line("worker " + o_.name + ": job " + d.job + " shard " + std::to_string(d.shard) +
               ": the API node does not need it (" + std::to_string(a.status) + ")");
      return true;
    }
    if (a.ok && (a.status == 401 || a.status == 403)) {
      log_line("worker " + o_.name + ": the API node refused the token (" +
               std::to_string(a.status) + "): " + a.body);
      refused_ = true;
      g_stop = true;
      return false;
    }
    if (a.ok && a.status >= 400 && a.status < 500 && result.status == ShardStatus::done) {
      // Too large or refused as invalid: the job cannot get this result; it fails with why.
      ShardResult failed;
      failed.job_id = result.job_id;
      failed.shard = result.shard;
      failed.first = result.first;
      failed.count = result.count;
      failed.worker = result.worker;
      failed.status = ShardStatus::failed;
      failed.reason = "the API node refused the result (HTTP " + std::to_string(a.status) +
                      "): " + a.body;
      return post(d, failed);
    }
    if (a.ok && a.status >= 400 && a.status < 500) return true;  // nothing better to send
    log_line("worker " + o_.name + ": POST " + path + " failed (" +
             (a.ok ? "HTTP " + std::to_string(a.status) : a.error) + "), retrying");
    if (g_stop) return false;
    sleep_unless_stopped(backoff);
    backoff = std::min(backoff * 2, kMaxBackoff);
  }
}

void Worker::finish(const Delivery& d, const ShardResult& result) {
  if (post(d, result)) acknowledge(d);
}

void Worker::process(const Delivery& d) {
  ShardResult result;
  result.job_id = d.job;
  result.shard = d.shard;
  result.first = d.first;
  result.count = d.count;
  result.worker = o_.name;
  const auto fail = [&](const std::string& reason) {
    result.status = ShardStatus::failed;
    result.reason = reason;
    log_line("worker " + o_.name + ": job " + d.job + " shard " + std::to_string(d.shard) +
             " failed: " + reason);
    finish(d, result);
  };

  const RedisValue cancelled = redis_.checked({"EXISTS", std::string(kCancelPrefix) + d.job});
  if (cancelled.integer > 0) {
    result.status = ShardStatus::cancelled;
    log_line("worker " + o_.name + ": job " + d.job + " shard " + std::to_string(d.shard) +
             " cancelled before it ran");
    return finish(d, result);
  }
  int deliveries = 1;
  const RedisValue p = redis_.checked({"XPENDING", stream(), group(), d.entry, d.entry, "1"});
  if (!p.elements.empty() && p.elements[0].elements.size() >= 4) {
    deliveries = static_cast<int>(p.elements[0].elements[3].integer);
  }
  if (deliveries > o_.max_deliveries) {
    return fail("delivered " + std::to_string(deliveries) + " times (max_deliveries " +
                std::to_string(o_.max_deliveries) +
                "): every worker that took it stopped without a result (killed, out of memory, "
                "or a lost node)");
  }
  const RedisValue document = redis_.checked({"GET", "rotordem:job:" + d.job});
  if (document.is_nil()) {
    log_line("worker " + o_.name + ": job " + d.job + " has no document in Redis (finished or "
             "deleted): shard dropped");
    return acknowledge(d);
  }
  api::LoadResult<core::JobDesc> loaded = api::load_job_text(document.str);
  if (!loaded.ok()) {
    std::string reason = "the job document does not load on the worker:";
    for (const api::Issue& i : loaded.errors) reason += " " + i.pointer + ": " + i.message + ";";
    return fail(reason);
  }
  core::JobDesc job = *loaded.value;
  const std::vector<double>& all = job.sweep.speeds_rpm;
  if (d.first < 0 || d.first + d.count > static_cast<int>(all.size())) {
    return fail("the shard's speeds " + std::to_string(d.first) + "+" + std::to_string(d.count) +
                " are outside the job's " + std::to_string(all.size()));
  }
  job.sweep.speeds_rpm =
      std::vector<double>(all.begin() + d.first, all.begin() + d.first + d.count);
  {
    const std::lock_guard lock(state_mutex_);
    state_ = "running job " + d.job + " shard " + std::to_string(d.shard);
  }
  log_line("worker " + o_.name + ": job " + d.job + " shard " + std::to_string(d.shard) + " (" +
           std::to_string(d.count) + " speeds from index " + std::to_string(d.first) +
           ", delivery " + std::to_string(deliveries) + ")");

  // Keep the claim alive and watch for a cancel while the core runs.
  std::atomic<bool> stop_run{false};
  std::atomic<bool> cancel_seen{false};
  std::atomic<bool> done{false};
  std::thread keeper([&] {
    const auto touch_every = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(o_.visibility_s / 4.0));
    auto next_touch = Clock::now() + touch_every;
    while (!done) {
      std::this_thread::sleep_for(kCancelPoll);
      if (g_stop) stop_run = true;
      try {
        if (side_.checked({"EXISTS", std::string(kCancelPrefix) + d.job}).integer > 0) {
          cancel_seen = true;
          stop_run = true;
        }
        if (Clock::now() >= next_touch) {
          side_.checked({"XCLAIM", stream(), group(), o_.name, "0", d.entry, "JUSTID"});
          next_touch = Clock::now() + touch_every;
        }
      } catch (const std::exception& e) {
        // Redis away: the run goes on; its result is posted and acknowledged when it is back.
        side_.disconnect();
      }
    }
  });
  core::SweepResult sweep;
  std::string error;
  try {
    core::SweepHooks hooks;
    hooks.cancel = &stop_run;
    sweep = core::run_sweep(job, loaded.model, o_.threads, hooks);
  } catch (const std::exception& e) {
    error = e.what();
  }
  done = true;
  keeper.join();
  {
    const std::lock_guard lock(state_mutex_);
    state_ = "idle";
  }
  if (!error.empty()) return fail("the run failed: " + error);
  if (sweep.cancelled) {
    if (!cancel_seen) {
      log_line("worker " + o_.name + ": stopping; job " + d.job + " shard " +
               std::to_string(d.shard) + " is left to another worker");
      return;  // pending: claimed by another after the visibility timeout
    }
    result.status = ShardStatus::cancelled;
    log_line("worker " + o_.name + ": job " + d.job + " shard " + std::to_string(d.shard) +
             " cancelled while running");
    return finish(d, result);
  }
  result.status = ShardStatus::done;
  result.threads = sweep.threads;
  result.wall_time_s = sweep.wall_time_s;
  result.warnings = std::move(sweep.warnings);
  result.speeds = std::move(sweep.speeds);
  finish(d, result);
  log_line("worker " + o_.name + ": job " + d.job + " shard " + std::to_string(d.shard) +
           " done");
}

void Worker::heartbeat_loop() {
  RedisConnection redis(o_.broker, kRedisTimeout);
  const auto period = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::duration<double>(o_.heartbeat_s));
  const long long ttl_ms = 3 * period.count();
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  while (!g_stop) {
    try {
      std::string state;
      {
        const std::lock_guard lock(state_mutex_);
        state = state_;
      }
      const json info = {{"name", o_.name}, {"host", host},        {"pid", ::getpid()},
                         {"threads", o_.threads}, {"state", state}, {"at_ms", now_ms()}};
      redis.checked({"SET", std::string(kHeartbeatPrefix) + o_.name, info.dump(), "PX",
                     std::to_string(ttl_ms)});
      redis.checked({"ZADD", std::string(kWorkersSet), std::to_string(now_ms() + ttl_ms),
                     o_.name});
    } catch (const std::exception&) {
      redis.disconnect();
    }
    sleep_unless_stopped(period);
  }
  try {
    redis.command({"DEL", std::string(kHeartbeatPrefix) + o_.name});
    redis.command({"ZREM", std::string(kWorkersSet), o_.name});
  } catch (const std::exception&) {
  }
}

int Worker::run() {
  log_line("worker " + o_.name + ": broker " + o_.broker.text() + ", API http://" + o_.api.host +
           ":" + o_.api.port + o_.api.base_path + ", " + std::to_string(o_.threads) +
           " threads per shard");
  std::thread heartbeat([this] { heartbeat_loop(); });
  std::chrono::milliseconds backoff(100);
  bool connected = false;
  while (!g_stop) {
    try {
      if (!connected) ensure_group();
      if (!connected) log_line("worker " + o_.name + ": connected to " + o_.broker.text());
      connected = true;
      backoff = std::chrono::milliseconds(100);
      if (const std::optional<Delivery> d = next_shard()) process(*d);
    } catch (const std::exception& e) {
      if (connected) log_line("worker " + o_.name + ": " + e.what() + " (reconnecting)");
      connected = false;
      redis_.disconnect();
      sleep_unless_stopped(backoff);
      backoff = std::min(backoff * 2, kMaxBackoff);
    }
  }
  heartbeat.join();
  log_line("worker " + o_.name + ": stopped");
  return refused_ ? 1 : 0;
}

int check(const WorkerOptions& o) {
  try {
    RedisConnection redis(o.broker, std::chrono::milliseconds(3000));
    const RedisValue pong = redis.checked({"PING"});
    if (o.name.empty()) return 0;
    const RedisValue hb = redis.checked({"GET", std::string(kHeartbeatPrefix) + o.name});
    if (hb.is_nil()) {
      std::cerr << "rotordem worker --check: no fresh heartbeat of worker " << o.name << '\n';
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "rotordem worker --check: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace

int worker_main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && args.front() == "worker") args.erase(args.begin());
  std::map<std::string, std::string> values = {
      {"--broker", env("ROTORDEM_BROKER")},
      {"--api", env("ROTORDEM_API")},
      {"--token", env("ROTORDEM_TOKEN")},
      {"--token-file", env("ROTORDEM_TOKEN_FILE")},
      {"--name", env("ROTORDEM_WORKER_NAME")},
      {"--threads", "1"},
      {"--visibility-timeout", "60"},
      {"--max-deliveries", "3"},
      {"--heartbeat", "5"}};
  WorkerOptions o;
  std::vector<std::string> errors;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (a == "--check") {
      o.check = true;
      continue;
    }
    if (values.count(a) == 0) {
      errors.push_back("unknown option " + a);
      continue;
    }
    if (i + 1 >= args.size()) {
      errors.push_back(a + " needs a value");
      continue;
    }
    values[a] = args[++i];
  }
  std::string error;
  if (values["--broker"].empty()) {
    errors.push_back("--broker is required (or ROTORDEM_BROKER)");
  } else if (auto url = parse_redis_url(values["--broker"], error)) {
    o.broker = *url;
  } else {
    errors.push_back("--broker " + error);
  }
  const auto number = [&](const std::string& flag, double lo, double hi) {
    try {
      std::size_t used = 0;
      const double v = std::stod(values[flag], &used);
      if (used == values[flag].size() && v >= lo && v <= hi) return v;
    } catch (const std::exception&) {
    }
    std::ostringstream range;
    range << flag << " must be a number in [" << lo << ", " << hi << "], got \"" << values[flag]
          << "\"";
    errors.push_back(range.str());
    return lo;
  };
  o.threads = static_cast<int>(number("--threads", 1, 1024));
  o.visibility_s = number("--visibility-timeout", 1, 86400);
  o.max_deliveries = static_cast<int>(number("--max-deliveries", 1, 1000));
  o.heartbeat_s = number("--heartbeat", 0.1, 3600);
  o.name = values["--name"];
  if (!o.check) {
    if (o.name.empty()) o.name = default_name();
    if (values["--api"].empty()) {
      errors.push_back("--api is required (or ROTORDEM_API)");
    } else if (auto url = parse_http_url(values["--api"], error)) {
      o.api = *url;
    } else {
      errors.push_back("--api " + error);
    }
    o.token = values["--token"];
    if (o.token.empty() && !values["--token-file"].empty()) {
      std::ifstream in(values["--token-file"]);
      if (!in || !std::getline(in, o.token) || o.token.empty()) {
        errors.push_back("--token-file " + values["--token-file"] +
                         ": cannot read a token from its first line");
      }
    }
  }
  if (!errors.empty()) {
    for (const std::string& e : errors) std::cerr << "rotordem worker: " << e << '\n';
    std::cerr << "rotordem worker: see rotordem worker --help\n";
    return 2;
  }
  if (o.check) return check(o);
  H5::Exception::dontPrint();
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  Worker worker(std::move(o));
  return worker.run();
}

}  // namespace rotordem::server
