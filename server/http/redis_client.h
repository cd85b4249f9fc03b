// RedisConnection: one synchronous connection to Redis through hiredis (Redis's own C client),
// for the Streams broker (broker.h, `rotordem worker`).
//
// Every command has a deadline (connect and each reply); a failed connection is dropped and the
// next command connects again, so a Redis restart costs the caller one RedisError and no more.
// Replies are copied into RedisValue trees (small at this scale) so that no hiredis type leaves
// this file. Not thread-safe: one connection per thread.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

struct redisContext;  // hiredis

namespace rotordem::server {

// redis://HOST:PORT[/DB] (PORT defaults to 6379, DB to 0). No password or TLS: Redis is reached
// on a private network (README "Many machines").
struct RedisUrl {
  std::string host;
  int port = 6379;
  int db = 0;
  std::string text() const;
};
// The URL, or nullopt with `error` saying what is wrong with it.
std::optional<RedisUrl> parse_redis_url(const std::string& text, std::string& error);

struct RedisValue {
  enum class Type { nil, string, integer, array, status, error };
  Type type = Type::nil;
  std::string str;  // string, status, error
  long long integer = 0;
  std::vector<RedisValue> elements;

  bool is_error() const { return type == Type::error; }
  bool is_nil() const { return type == Type::nil; }
};

// The connection failed (refused, timed out, closed); the message names the address.
class RedisError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RedisConnection {
 public:
  RedisConnection(RedisUrl url, std::chrono::milliseconds timeout);
  ~RedisConnection();
  RedisConnection(const RedisConnection&) = delete;
  RedisConnection& operator=(const RedisConnection&) = delete;

  // Runs one command (connecting first if needed). An error reply is returned (is_error());
  // a connection failure throws RedisError and drops the connection.
  RedisValue command(const std::vector<std::string>& args);
  // command(), and an error reply throws std::runtime_error with the command's name.
  RedisValue checked(const std::vector<std::string>& args);
  bool connected() const { return context_ != nullptr; }
  void disconnect();
  const RedisUrl& url() const { return url_; }

 private:
  void connect();

  RedisUrl url_;
  std::chrono::milliseconds timeout_;
  redisContext* context_ = nullptr;
};

}  // namespace rotordem::server
