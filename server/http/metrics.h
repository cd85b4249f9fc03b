// Metrics: counters and a latency histogram in the Prometheus text exposition format (0.0.4).
//
// Request counts are labelled by route template ("/v1/jobs/{id}"), never the raw path, so the
// label set stays bounded whatever clients send. Gauges that live elsewhere (jobs by state,
// queue depth, busy workers) are passed in at scrape time.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

namespace rotordem::server {

struct GaugeSnapshot {
  std::map<std::string, std::int64_t> jobs_by_state;
  std::int64_t queue_depth = 0;
  std::int64_t queue_capacity = 0;
  std::int64_t workers = 0;
  std::int64_t workers_busy = 0;
  bool draining = false;
  // With --broker (broker.h).
  bool broker = false;
  bool broker_connected = false;
  std::int64_t broker_stream_length = 0;
  std::int64_t broker_pending = 0;
  std::int64_t broker_lag = 0;
};

class Metrics {
 public:
  void observe_request(const std::string& route, const std::string& method, unsigned status,
                       double seconds);
  void add_steps(std::int64_t steps) { steps_.fetch_add(steps, std::memory_order_relaxed); }
  void job_finished(const std::string& state);

  std::string render(const GaugeSnapshot& gauges) const;

  // Upper bounds [s] of the latency histogram buckets (+Inf is implicit).
  static constexpr std::array<double, 12> kBuckets = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
                                                      0.1,   0.25,   0.5,   1.0,  2.5,   10.0};

 private:
  struct Histogram {
    std::array<std::uint64_t, kBuckets.size()> counts{};  // non-cumulative
    std::uint64_t count = 0;
    double sum = 0.0;
  };

  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, unsigned>, std::uint64_t> requests_;
  std::map<std::string, Histogram> latency_;
  std::map<std::string, std::uint64_t> finished_;
  std::atomic<std::int64_t> steps_{0};
};

}  // namespace rotordem::server
