// Listener and Session: the socket side of the server (Beast's advanced server, HTTP only).
//
// The I/O threads run only this: accept, read, write, timers. A complete request is posted to
// the request-handling pool (Router::handle: validation, SQLite, HDF5 slice reads) and the
// reply is posted back to the session's strand to be written. Nothing here simulates.
//
// Per connection, in order:
//   idle_timeout    waiting for the first byte of a request (keep-alive)
//   header_timeout  from that byte to the end of the header (max_header_bytes, else 431)
//   body_timeout    reading the body (max_body_bytes, else 413; Expect: 100-continue answered)
//   write_timeout   each write of the response must make progress (large downloads are fine,
//                   a stalled reader is dropped)
// A request that cannot be read whole is answered with a problem, then the connection is
// closed after discarding what the client still sends (so that it can read the answer).
//
// Connections are capped below the descriptor limit (Connections): at the cap, the connection
// that has waited longest for its next request is closed to admit the new one (idle keep-alive
// clients reconnect; /livez keeps answering under a flood of idle connections); when none is
// idle, the new connection gets a 503 with Retry-After and is closed.
#pragma once

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>

#include "server/http/config.h"
#include "server/http/http_types.h"
#include "server/http/metrics.h"
#include "server/http/router.h"

namespace rotordem::server {

class Connections {
 public:
  void set_max(int max) { max_ = max; }
  int max() const { return max_; }
  int open() const;
  // A connection was accepted: true when it may be served (an idle one may have been shed for
  // it), false at the cap with nothing idle.
  bool admit();
  void closed();
  // While a session waits for the first byte of a request: `shed` (which closes it on its own
  // strand) may be called to make room. Returns the ticket for leave_idle.
  std::uint64_t enter_idle(std::function<void()> shed);
  void leave_idle(std::uint64_t ticket);

 private:
  mutable std::mutex mutex_;
  int max_ = 0;  // 0: no cap
  int open_ = 0;
  std::uint64_t next_ticket_ = 1;
  std::map<std::uint64_t, std::function<void()>> idle_;  // oldest ticket first
};

// The cap on connections for a descriptor limit: half of what the limit leaves after a
// reserve for the store, result files and HDF5 (a download holds a socket and a file), at
// most kMaxConnections.
inline constexpr int kReservedDescriptors = 64;
inline constexpr int kMaxConnections = 10000;
int connection_cap(std::uint64_t descriptor_limit);

struct SessionContext {
  const Router& router;
  Metrics& metrics;
  const ServerConfig& config;
  net::thread_pool& handlers;
  std::atomic<int> requests_in_flight{0};  // read, not yet answered (the drain waits on it)
  Connections connections;
};

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  // Binds and listens; `ec` is set on failure (address in use, permission, ...).
  Listener(net::io_context& ioc, const net::ip::tcp::endpoint& endpoint, SessionContext& context,
           beast::error_code& ec);
  net::ip::tcp::endpoint local_endpoint() const;
  void run();
  void stop();  // closes the acceptor: no new connections

 private:
  void accept();
  void on_accept(beast::error_code ec, net::ip::tcp::socket socket);

  net::io_context& ioc_;
  net::ip::tcp::acceptor acceptor_;
  net::steady_timer backoff_;
  SessionContext& context_;
};

}  // namespace rotordem::server
