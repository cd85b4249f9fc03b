#include "server/http/serve.h"

#include <H5Cpp.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/thread_pool.hpp>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <functional>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "server/http/broker.h"
#include "server/http/config.h"
#include "server/http/job_queue.h"
#include "server/http/job_service.h"
#include "server/http/job_store.h"
#include "server/http/log.h"
#include "server/http/metrics.h"
#include "server/http/result_files.h"
#include "server/http/router.h"
#include "server/http/session.h"
#include "server/http/worker_pool.h"

namespace rotordem::server {

namespace {

namespace fs = std::filesystem;
using tcp = net::ip::tcp;

// After the workers have drained, in-flight HTTP requests get this long to be answered.
constexpr auto kRequestDrain = std::chrono::seconds(5);
constexpr auto kPoll = std::chrono::milliseconds(20);

// An exclusive lock on DATA/lock for the life of the process: two servers on one data
// directory would run the same queued jobs twice and race on their files.
class DataDirectoryLock {
 public:
  explicit DataDirectoryLock(const fs::path& file) {
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      throw std::system_error(errno, std::generic_category(), "cannot open " + file.string());
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw std::runtime_error("the data directory " + file.parent_path().string() +
                               " is in use by another rotordem serve (" + file.string() +
                               " is locked)");
    }
  }
  ~DataDirectoryLock() { ::close(fd_); }
  DataDirectoryLock(const DataDirectoryLock&) = delete;
  DataDirectoryLock& operator=(const DataDirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

std::string endpoint_text(const tcp::endpoint& endpoint) {
  const std::string host = endpoint.address().to_string();
  return (endpoint.address().is_v6() ? "[" + host + "]" : host) + ":" +
         std::to_string(endpoint.port());
}

int run_server(const ServerConfig& config) {
  H5::Exception::dontPrint();  // HDF5 errors become exceptions with messages, not stderr dumps
  std::signal(SIGPIPE, SIG_IGN);

  fs::create_directories(config.data_dir);
  const DataDirectoryLock lock(config.data_dir / "lock");
  const fs::path jobs_dir = config.data_dir / "jobs";
  fs::create_directories(jobs_dir);

  JobStore store(config.data_dir / "rotordem.sqlite3");
  const RecoveryReport recovery = store.recover(config.max_attempts);
  const int stale = remove_stale_files(jobs_dir, store.all_ids());
  log_line("data directory " + config.data_dir.string() + ": " +
           std::to_string(recovery.queued.size()) + " jobs queued (" +
           std::to_string(recovery.requeued) + " interrupted and queued again, " +
           std::to_string(recovery.failed) + " failed after max_attempts, " +
           std::to_string(recovery.cancelled) + " cancelled), " + std::to_string(stale) +
           " stale files removed");

  JobQueue queue(static_cast<std::size_t>(config.queue_size));
  for (const std::string& id : recovery.queued) queue.push_recovered(id);
  Metrics metrics;
  WorkerPool pool(store, queue, metrics, config, jobs_dir);
  JobService service(store, queue, pool, config, jobs_dir);
  std::unique_ptr<Broker> broker;
  if (!config.broker.empty()) {
    std::string error;
    const std::optional<RedisUrl> url = parse_redis_url(config.broker, error);
    if (!url) throw std::runtime_error("--broker: " + error);
    broker = std::make_unique<Broker>(*url, store, metrics, config, jobs_dir);
    pool.set_broker(broker.get());
    service.set_broker(broker.get());
    broker->start();
    log_line("broker " + url->text() + ": jobs run on `rotordem worker`s in shards of " +
             std::to_string(config.shard_speeds) + " speeds");
  }
  Router router(service, metrics, config);
  net::thread_pool handlers(static_cast<std::size_t>(config.handler_threads));
  SessionContext context{router, metrics, config, handlers, {0}, {}};
  {
    struct rlimit limit {};
    const std::uint64_t descriptors =
        ::getrlimit(RLIMIT_NOFILE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY
            ? static_cast<std::uint64_t>(limit.rlim_cur)
            : std::uint64_t{1} << 20;
    context.connections.set_max(connection_cap(descriptors));
  }

  net::io_context ioc(config.io_threads);
  // Registered before the address is printed: a signal from then on is queued for the handler
  // below, never the default action.
  net::signal_set signals(ioc, SIGINT, SIGTERM);
  beast::error_code ec;
  const net::ip::address address = net::ip::make_address(config.listen_host, ec);
  if (ec) {
    throw std::runtime_error("--listen: \"" + config.listen_host +
                             "\" is not an IP address: " + ec.message());
  }
  const tcp::endpoint wanted(address, config.listen_port);
  auto listener = std::make_shared<Listener>(ioc, wanted, context, ec);
  if (ec) {
    throw std::runtime_error("cannot listen on " + endpoint_text(wanted) + ": " + ec.message());
  }
  pool.start(config.effective_workers());
  listener->run();
  const std::string bound = endpoint_text(listener->local_endpoint());
  log_line("listening on http://" + bound + " with " + std::to_string(pool.size()) +
           " workers, queue of " + std::to_string(config.queue_size) + ", at most " +
           std::to_string(context.connections.max()) + " connections");
  std::cout << "rotordem serve: listening on http://" << bound << std::endl;

  // SIGTERM/SIGINT: stop accepting, refuse new jobs, let the workers drain, answer the
  // requests in flight, stop. A second signal ends the grace period at once.
  std::atomic<int> signals_seen{0};
  std::thread drainer;
  std::function<void()> wait_for_signal = [&] {
    signals.async_wait([&](const beast::error_code& e, int signal) {
      if (e) return;
      if (++signals_seen == 1) {
        log_line(std::string("signal ") + strsignal(signal) + ": draining (grace " +
                 std::to_string(config.drain_grace_s) + " s)");
        listener->stop();
        service.set_draining();
        drainer = std::thread([&] {
          pool.drain(std::chrono::duration<double>(config.drain_grace_s));
          const auto deadline = std::chrono::steady_clock::now() + kRequestDrain;
          while (context.requests_in_flight > 0 && std::chrono::steady_clock::now() < deadline) {
            std::this_thread::sleep_for(kPoll);
          }
          ioc.stop();
        });
      } else {
        log_line(std::string("signal ") + strsignal(signal) + " again: ending the grace period");
        pool.expedite();
      }
      wait_for_signal();
    });
  };
  wait_for_signal();

  std::vector<std::thread> io_threads;
  for (int i = 1; i < config.io_threads; ++i) io_threads.emplace_back([&] { ioc.run(); });
  ioc.run();
  for (std::thread& t : io_threads) t.join();
  if (drainer.joinable()) drainer.join();
  handlers.join();
  if (broker) broker->stop();
  log_line("stopped");
  return 0;
}

}  // namespace

int serve_main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  if (args.size() >= 2 && std::strcmp(args[1], "serve") == 0) args.erase(args.begin() + 1);
  const ConfigOutcome parsed = parse_serve_arguments(static_cast<int>(args.size()), args.data());
  if (parsed.help) {
    std::cout << help_text();
    return 0;
  }
  if (!parsed.errors.empty()) {
    for (const std::string& e : parsed.errors) std::cerr << "rotordem serve: " << e << '\n';
    std::cerr << "rotordem serve: see rotordem serve --help\n";
    return 2;
  }
  try {
    return run_server(*parsed.config);
  } catch (const std::exception& e) {
    std::cerr << "rotordem serve: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace rotordem::server
