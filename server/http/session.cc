#include "server/http/session.h"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <algorithm>
#include <chrono>
#include <optional>
#include <string>

#include "server/http/log.h"

namespace rotordem::server {

namespace {

using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kFirstReadBytes = 4096;
constexpr std::size_t kLingerBytes = 64u << 20;  // discarded at most after an early answer
constexpr auto kLingerTimeout = std::chrono::seconds(2);
constexpr auto kAcceptBackoff = std::chrono::milliseconds(100);

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket&& socket, SessionContext& context)
      : stream_(std::move(socket)), context_(context) {}
  ~Session() {
    leave_idle();
    context_.connections.closed();
  }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  void run() {
    net::dispatch(stream_.get_executor(),
                  beast::bind_front_handler(&Session::wait_for_request, shared_from_this()));
  }

 private:
  // Keep-alive: the idle timeout runs until the first byte of the next request.
  void wait_for_request() {
    if (buffer_.size() > 0) {
      read_header();
      return;
    }
    stream_.expires_after(seconds(context_.config.idle_timeout_s));
    // Idle: may be shed for a new connection at the cap (closed on this session's strand).
    idle_ticket_ = context_.connections.enter_idle(
        [weak = weak_from_this(), executor = stream_.get_executor()] {
          net::post(executor, [weak] {
            if (auto self = weak.lock()) self->close();
          });
        });
    stream_.async_read_some(buffer_.prepare(kFirstReadBytes),
                            [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                              self->leave_idle();
                              if (ec) return self->close();
                              self->buffer_.commit(n);
                              self->read_header();
                            });
  }

  void leave_idle() {
    if (idle_ticket_ != 0) context_.connections.leave_idle(idle_ticket_);
    idle_ticket_ = 0;
  }

  void read_header() {
    parser_.emplace();
    parser_->header_limit(context_.config.max_header_bytes);
    // The body limit is applied once the header is read (on_header), so that a 413 can name
    // the request it answers.
    parser_->body_limit(boost::none);
    stream_.expires_after(seconds(context_.config.header_timeout_s));
    http::async_read_header(stream_, buffer_, *parser_,
                            beast::bind_front_handler(&Session::on_header, shared_from_this()));
  }

  void on_header(beast::error_code ec, std::size_t /*bytes*/) {
    if (ec) return read_failed(ec);
    const Request& request = parser_->get();
    const auto length = parser_->content_length();
    // A worker's shard result (broker.h) may be far larger than a job document.
    body_limit_ = std::string_view(request.target()).starts_with("/v1/worker/") &&
                          !context_.config.broker.empty()
                      ? context_.config.max_result_bytes
                      : context_.config.max_body_bytes;
    if (length && *length > body_limit_) {
      return reject(body_too_large());
    }
    parser_->body_limit(body_limit_);  // chunked bodies
    if (beast::iequals(request[http::field::expect], "100-continue")) {
      auto proceed = std::make_shared<http::response<http::empty_body>>(http::status::continue_,
                                                                        request.version());
      stream_.expires_after(seconds(context_.config.write_timeout_s));
      http::async_write(stream_, *proceed,
                        [self = shared_from_this(), proceed](beast::error_code e, std::size_t) {
                          if (e) return self->close();
                          self->read_body();
                        });
      return;
    }
    read_body();
  }

  void read_body() {
    stream_.expires_after(seconds(context_.config.body_timeout_s));
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&Session::on_body, shared_from_this()));
  }

  void on_body(beast::error_code ec, std::size_t /*bytes*/) {
    if (ec) return read_failed(ec);
    stream_.expires_never();
    Request request = parser_->release();
    parser_.reset();
    method_ = std::string(request.method_string());
    started_ = Clock::now();
    ++context_.requests_in_flight;
    // The handler pool does the work; the reply comes back to this session's strand.
    net::post(context_.handlers, [self = shared_from_this(), request = std::move(request)] {
      auto reply = std::make_shared<Reply>(self->context_.router.handle(request));
      net::post(self->stream_.get_executor(), [self, reply] { self->send(std::move(*reply)); });
    });
  }

  // A request that could not be read whole: answer what we can, then close.
  void read_failed(beast::error_code ec) {
    const auto& http_category = beast::error_code(http::error::bad_target).category();
    std::optional<Problem> problem;
    if (ec == http::error::body_limit) {
      problem = body_too_large();
    } else if (ec == http::error::header_limit) {
      problem =
          make_problem("header-too-large", "the request header is larger than the limit of " +
                                               std::to_string(context_.config.max_header_bytes) +
                                               " bytes (max_header_bytes)");
    } else if (ec.category() == http_category && ec != http::error::end_of_stream &&
               ec != http::error::partial_message) {
      problem = make_problem("bad-request", "the request is not valid HTTP/1.1: " + ec.message());
    }
    // Timeouts, resets and a client that closed: nothing to answer.
    if (!problem) return close();
    reject(*problem);
  }

  Problem body_too_large() const {
    const bool results = body_limit_ != context_.config.max_body_bytes;
    return make_problem("body-too-large", "the request body is larger than the limit of " +
                                              std::to_string(body_limit_) +
                                              (results ? " bytes (max_result_bytes)"
                                                       : " bytes (max_body_bytes)"));
  }

  // Answers `problem` and closes the connection (the request was not read whole).
  void reject(const Problem& problem) {
    const bool has_header = parser_ && parser_->is_header_done();
    const std::string target = has_header ? std::string(parser_->get().target()) : "";
    method_ = has_header ? std::string(parser_->get().method_string()) : "UNKNOWN";
    started_ = Clock::now();
    ++context_.requests_in_flight;
    Reply reply;
    reply.route = "unread";
    reply.message =
        context_.router.problem_response(problem, target.substr(0, target.find('?')),
                                         has_header ? parser_->get().version() : 11, false);
    lingering_ = true;
    send(std::move(reply));
  }

  void send(Reply reply) {
    route_ = std::move(reply.route);
    std::visit(
        [this](auto& message) {
          using Message = std::decay_t<decltype(message)>;
          auto owned = std::make_shared<Message>(std::move(message));
          using Serializer = http::serializer<false, typename Message::body_type>;
          auto serializer = std::make_shared<Serializer>(*owned);
          write_some(std::move(owned), std::move(serializer));
        },
        reply.message);
  }

  // Writes the response piece by piece, each piece within write_timeout.
  template <class Message, class Serializer>
  void write_some(std::shared_ptr<Message> message, std::shared_ptr<Serializer> serializer) {
    stream_.expires_after(seconds(context_.config.write_timeout_s));
    http::async_write_some(
        stream_, *serializer,
        [self = shared_from_this(), message, serializer](beast::error_code ec, std::size_t) {
          if (!ec && !serializer->is_done()) {
            self->write_some(message, serializer);
            return;
          }
          self->finished(message->result_int(), !ec && message->keep_alive());
        });
  }

  void finished(unsigned status, bool keep_alive) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - started_).count();
    context_.metrics.observe_request(route_, method_, status, elapsed);
    --context_.requests_in_flight;
    if (lingering_) return linger();
    if (!keep_alive) return close();
    wait_for_request();
  }

  // After an early answer (413, 431, 400): stop sending, read and drop what the client still
  // sends, for a while, so that its write completes and it reads the answer instead of a reset.
  void linger() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    buffer_.clear();
    linger_read();
  }

  void linger_read() {
    if (lingered_ >= kLingerBytes) return close();
    stream_.expires_after(kLingerTimeout);
    stream_.async_read_some(buffer_.prepare(kFirstReadBytes),
                            [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                              if (ec) return self->close();
                              self->lingered_ += n;
                              self->linger_read();
                            });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
    stream_.socket().close(ec);
  }

  beast::tcp_stream stream_;
  SessionContext& context_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::string method_;
  std::string route_;
  std::uint64_t body_limit_ = 0;  // of the request being read
  Clock::time_point started_;
  bool lingering_ = false;
  std::size_t lingered_ = 0;
  std::uint64_t idle_ticket_ = 0;  // while waiting for a request (Connections)
};

// At the cap with nothing idle: a fixed 503, written without waiting, then the socket closes.
void refuse(tcp::socket& socket, int retry_after_s) {
  const std::string body =
      "{\"type\": \"/v1/problems/too-many-connections\", \"title\": \"Too many connections\", "
      "\"status\": 503, \"detail\": \"the server has as many connections as it serves; retry "
      "later\"}";
  const std::string response = "HTTP/1.1 503 Service Unavailable\r\nContent-Type: "
                               "application/problem+json\r\nRetry-After: " +
                               std::to_string(retry_after_s) +
                               "\r\nConnection: close\r\nContent-Length: " +
                               std::to_string(body.size()) + "\r\n\r\n" + body;
  beast::error_code ec;
  socket.non_blocking(true, ec);
  if (!ec) socket.write_some(net::buffer(response), ec);
  socket.shutdown(tcp::socket::shutdown_both, ec);
  socket.close(ec);
}

}  // namespace

int Connections::open() const {
  const std::lock_guard lock(mutex_);
  return open_;
}

bool Connections::admit() {
  std::function<void()> shed;
  {
    const std::lock_guard lock(mutex_);
    if (max_ > 0 && open_ >= max_) {
      if (idle_.empty()) return false;
      shed = std::move(idle_.begin()->second);
      idle_.erase(idle_.begin());
    }
    ++open_;  // the shed one is counted until it has closed
  }
  if (shed) shed();
  return true;
}

void Connections::closed() {
  const std::lock_guard lock(mutex_);
  --open_;
}

std::uint64_t Connections::enter_idle(std::function<void()> shed) {
  const std::lock_guard lock(mutex_);
  const std::uint64_t ticket = next_ticket_++;
  idle_.emplace(ticket, std::move(shed));
  return ticket;
}

void Connections::leave_idle(std::uint64_t ticket) {
  const std::lock_guard lock(mutex_);
  idle_.erase(ticket);
}

int connection_cap(std::uint64_t descriptor_limit) {
  const std::uint64_t usable =
      descriptor_limit > 2 * kReservedDescriptors ? descriptor_limit - kReservedDescriptors
                                                  : descriptor_limit / 2;
  return static_cast<int>(std::clamp<std::uint64_t>(usable / 2, 1, kMaxConnections));
}

Listener::Listener(net::io_context& ioc, const tcp::endpoint& endpoint, SessionContext& context,
                   beast::error_code& ec)
    : ioc_(ioc), acceptor_(net::make_strand(ioc)), backoff_(ioc), context_(context) {
  acceptor_.open(endpoint.protocol(), ec);
  if (ec) return;
  acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  if (ec) return;
  acceptor_.bind(endpoint, ec);
  if (ec) return;
  acceptor_.listen(net::socket_base::max_listen_connections, ec);
}

tcp::endpoint Listener::local_endpoint() const {
  beast::error_code ec;
  return acceptor_.local_endpoint(ec);
}

void Listener::run() { accept(); }

void Listener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    self->acceptor_.close(ec);
    self->backoff_.cancel();
  });
}

void Listener::accept() {
  acceptor_.async_accept(net::make_strand(ioc_),
                         beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
}

void Listener::on_accept(beast::error_code ec, tcp::socket socket) {
  if (!acceptor_.is_open()) return;  // stopped
  if (ec) {
    // E.g. out of file descriptors: wait a little instead of spinning, then accept again.
    log_line("accept failed: " + ec.message());
    backoff_.expires_after(kAcceptBackoff);
    backoff_.async_wait([self = shared_from_this()](beast::error_code e) {
      if (!e) self->accept();
    });
    return;
  }
  if (!context_.connections.admit()) {
    log_line("connection refused: " + std::to_string(context_.connections.max()) +
             " connections open, none idle");
    refuse(socket, context_.config.retry_after_s);
    accept();
    return;
  }
  beast::error_code ignored;
  socket.set_option(tcp::no_delay(true), ignored);
  std::make_shared<Session>(std::move(socket), context_)->run();
  accept();
}

}  // namespace rotordem::server
