// ServerConfig: everything `rotordem serve` can be told, from a JSON config file and flags.
//
// One option table (config.cc) drives the flags, the config file keys and `--help`, so the
// three cannot disagree: flag `--queue-size` is key "queue_size". Precedence: built-in
// defaults < config file < flags. Every error names the option (flag or JSON Pointer into the
// config file) and the server exits non-zero.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace rotordem::server {

class TokenSet;  // auth.h

struct JobLimitsConfig {
  int max_speeds = 5000;               // speeds of one job (also load_job's JobLimits)
  double max_revolutions = 2.0e6;      // upper bound over all speeds (estimate_cost)
  double max_steps = 2.0e10;           // upper bound over all speeds
  double max_output_points = 2.0e8;    // stored samples over all speeds (~1.6 GB of doubles)
  // [s] estimated run time; 0 = no limit. Half an hour by default: one job cannot hold a worker
  // for hours unless the operator says so (the bundled 501-speed sweep is estimated well below).
  double max_estimated_seconds = 1800.0;
};

struct ServerConfig {
  std::string listen_host = "127.0.0.1";
  std::uint16_t listen_port = 8080;  // 0 = an ephemeral port (printed on stdout)
  std::filesystem::path data_dir = "rotordem-data";
  int workers = 0;          // 0 = one per core
  int threads_per_job = 1;  // run_sweep threads inside one job
  int io_threads = 1;       // socket I/O only
  int handler_threads = 2;  // request handling (validation, SQLite, HDF5 reads)
  int queue_size = 64;      // queued jobs accepted before 503
  std::uint64_t max_body_bytes = 8u << 20;
  std::uint32_t max_header_bytes = 16u << 10;
  double header_timeout_s = 10.0;        // [s] to read a request's header once it began
  double body_timeout_s = 60.0;          // [s] to read a request's body
  double idle_timeout_s = 30.0;          // [s] keep-alive: wait for the next request
  double write_timeout_s = 30.0;         // [s] a client reading no byte of the response
  double drain_grace_s = 30.0;           // [s] SIGTERM: running jobs may finish, then re-queued
  int retry_after_s = 5;                 // Retry-After of a 503
  int max_points_per_response = 100000;  // series slices: samples per response (hard cap)
  int max_attempts = 3;                  // runs of a job interrupted by a crash before it fails
  JobLimitsConfig limits;
  // Security (auth.h, cors.h).
  std::filesystem::path tokens_file;       // API tokens; "" = authentication off
  bool insecure_no_auth = false;           // allows authentication off on a non-loopback address
  std::vector<std::string> cors_origins;   // browser origins allowed to call the API
  std::shared_ptr<const TokenSet> tokens;  // tokens_file as loaded by parse_serve_arguments
  // Scale-out (broker.h): "" = embedded (this process runs the jobs); else redis://HOST:PORT[/DB]
  // and `rotordem worker` processes run the shards.
  std::string broker;
  int shard_speeds = 8;                        // speeds per shard (continuation: one shard)
  std::uint64_t max_result_bytes = 1ull << 30;  // largest shard result a worker may POST

  int effective_workers() const;  // workers, or the number of cores when 0
};

struct ConfigOutcome {
  std::optional<ServerConfig> config;  // set when the arguments were valid and not --help
  bool help = false;                   // --help was given: print help_text() and exit 0
  std::vector<std::string> errors;     // each names the option
};

// argv[0] is "serve" (or the program name); the options follow.
ConfigOutcome parse_serve_arguments(int argc, char** argv);

std::string help_text();

}  // namespace rotordem::server
