#include "server/http/metrics.h"

#include <sstream>

namespace rotordem::server {

namespace {

// Label values are our route templates, methods and state names; escaped all the same.
std::string label(const std::string& value) {
  std::string out;
  for (const char c : value) {
    if (c == '\\' || c == '"') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

void header(std::ostringstream& out, const char* name, const char* type, const char* help) {
  out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n';
}

}  // namespace

void Metrics::observe_request(const std::string& route, const std::string& method, unsigned status,
                              double seconds) {
  const std::lock_guard lock(mutex_);
  ++requests_[{route, method, status}];
  Histogram& h = latency_[route];
  for (std::size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) {
      ++h.counts[i];
      break;
    }
  }
  ++h.count;
  h.sum += seconds;
}

void Metrics::job_finished(const std::string& state) {
  const std::lock_guard lock(mutex_);
  ++finished_[state];
}

std::string Metrics::render(const GaugeSnapshot& g) const {
  std::ostringstream out;
  out.precision(15);  // round-trips the bucket bounds as written (0.1, not 0.10000000000000001)
  header(out, "rotordem_jobs", "gauge", "Jobs in the store by state.");
  for (const auto& [state, n] : g.jobs_by_state) {
    out << "rotordem_jobs{state=\"" << label(state) << "\"} " << n << '\n';
  }
  header(out, "rotordem_queue_depth", "gauge", "Jobs waiting in the queue.");
  out << "rotordem_queue_depth " << g.queue_depth << '\n';
  header(out, "rotordem_queue_capacity", "gauge", "Queued jobs accepted before 503.");
  out << "rotordem_queue_capacity " << g.queue_capacity << '\n';
  header(out, "rotordem_workers", "gauge",
         "Worker threads running jobs (with --broker: remote workers with a live heartbeat).");
  out << "rotordem_workers " << g.workers << '\n';
  header(out, "rotordem_workers_busy", "gauge", "Workers running a job now.");
  out << "rotordem_workers_busy " << g.workers_busy << '\n';
  header(out, "rotordem_draining", "gauge", "1 while the server drains after SIGTERM.");
  out << "rotordem_draining " << (g.draining ? 1 : 0) << '\n';
  if (g.broker) {
    header(out, "rotordem_broker_connected", "gauge", "1 while Redis (--broker) answers.");
    out << "rotordem_broker_connected " << (g.broker_connected ? 1 : 0) << '\n';
    header(out, "rotordem_broker_stream_length", "gauge",
           "Shards in the stream (not finished: waiting or running).");
    out << "rotordem_broker_stream_length " << g.broker_stream_length << '\n';
    header(out, "rotordem_broker_pending", "gauge",
           "Shards delivered to a worker and not acknowledged (running).");
    out << "rotordem_broker_pending " << g.broker_pending << '\n';
    header(out, "rotordem_broker_lag", "gauge",
           "Shards not yet delivered to any worker (the queue depth to scale workers on).");
    out << "rotordem_broker_lag " << g.broker_lag << '\n';
  }
  header(out, "rotordem_steps_simulated_total", "counter",
         "Integration steps simulated by this process (finished and cancelled jobs).");
  out << "rotordem_steps_simulated_total " << steps_.load(std::memory_order_relaxed) << '\n';

  const std::lock_guard lock(mutex_);
  header(out, "rotordem_jobs_finished_total", "counter",
         "Jobs this process finished, by final state.");
  for (const auto& [state, n] : finished_) {
    out << "rotordem_jobs_finished_total{state=\"" << label(state) << "\"} " << n << '\n';
  }
  header(out, "rotordem_http_requests_total", "counter",
         "HTTP requests answered, by route template, method and status.");
  for (const auto& [key, n] : requests_) {
    const auto& [route, method, status] = key;
    out << "rotordem_http_requests_total{route=\"" << label(route) << "\",method=\""
        << label(method) << "\",status=\"" << status << "\"} " << n << '\n';
  }
  header(out, "rotordem_http_request_duration_seconds", "histogram",
         "Time from a request fully read to its response fully written, by route template.");
  for (const auto& [route, h] : latency_) {
    std::uint64_t cumulative = 0;
    const std::string r = label(route);
    for (std::size_t i = 0; i < kBuckets.size(); ++i) {
      cumulative += h.counts[i];
      out << "rotordem_http_request_duration_seconds_bucket{route=\"" << r << "\",le=\""
          << kBuckets[i] << "\"} " << cumulative << '\n';
    }
    out << "rotordem_http_request_duration_seconds_bucket{route=\"" << r << "\",le=\"+Inf\"} "
        << h.count << '\n';
    out << "rotordem_http_request_duration_seconds_sum{route=\"" << r << "\"} " << h.sum << '\n';
    out << "rotordem_http_request_duration_seconds_count{route=\"" << r << "\"} " << h.count
        << '\n';
  }
  return out.str();
}

}  // namespace rotordem::server
