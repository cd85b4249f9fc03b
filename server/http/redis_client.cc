#include "server/http/redis_client.h"

#include <hiredis/hiredis.h>
#include <sys/time.h>

#include <charconv>

namespace rotordem::server {

namespace {

timeval to_timeval(std::chrono::milliseconds ms) {
  timeval tv{};
  tv.tv_sec = static_cast<time_t>(ms.count() / 1000);
  tv.tv_usec = static_cast<suseconds_t>((ms.count() % 1000) * 1000);
  return tv;
}

RedisValue convert(const redisReply* reply) {
  RedisValue v;
  switch (reply->type) {
    case REDIS_REPLY_STRING:
      v.type = RedisValue::Type::string;
      v.str.assign(reply->str, reply->len);
      break;
    case REDIS_REPLY_STATUS:
      v.type = RedisValue::Type::status;
      v.str.assign(reply->str, reply->len);
      break;
    case REDIS_REPLY_ERROR:
      v.type = RedisValue::Type::error;
      v.str.assign(reply->str, reply->len);
      break;
    case REDIS_REPLY_INTEGER:
      v.type = RedisValue::Type::integer;
      v.integer = reply->integer;
      break;
    case REDIS_REPLY_ARRAY:
      v.type = RedisValue::Type::array;
      v.elements.reserve(reply->elements);
      for (std::size_t i = 0; i < reply->elements; ++i) {
        v.elements.push_back(convert(reply->element[i]));
      }
      break;
    default:
      v.type = RedisValue::Type::nil;
      break;
  }
  return v;
}

bool parse_int(const std::string& text, int lo, int hi, int& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return !text.empty() && ec == std::errc() && ptr == end && out >= lo && out <= hi;
}

}  // namespace

std::string RedisUrl::text() const {
  return "redis://" + host + ":" + std::to_string(port) + "/" + std::to_string(db);
}

std::optional<RedisUrl> parse_redis_url(const std::string& text, std::string& error) {
  const std::string scheme = "redis://";
  const std::string expected = "must be redis://HOST:PORT[/DB], got \"" + text + "\"";
  if (!text.starts_with(scheme)) {
    error = expected;
    return std::nullopt;
  }
  std::string rest = text.substr(scheme.size());
  RedisUrl url;
  if (const auto slash = rest.find('/'); slash != std::string::npos) {
    const std::string db = rest.substr(slash + 1);
    rest = rest.substr(0, slash);
    if (!db.empty() && !parse_int(db, 0, 15, url.db)) {
      error = "database \"" + db + "\" must be an integer in [0, 15] (" + expected + ")";
      return std::nullopt;
    }
  }
  if (rest.find('@') != std::string::npos) {
    error = "passwords in the URL are not supported (" + expected + ")";
    return std::nullopt;
  }
  if (const auto colon = rest.rfind(':'); colon != std::string::npos) {
    if (!parse_int(rest.substr(colon + 1), 1, 65535, url.port)) {
      error = "port \"" + rest.substr(colon + 1) + "\" must be in [1, 65535] (" + expected + ")";
      return std::nullopt;
    }
    rest = rest.substr(0, colon);
  }
  if (rest.size() >= 2 && rest.front() == '[' && rest.back() == ']') {
    rest = rest.substr(1, rest.size() - 2);
  }
  if (rest.empty()) {
    error = expected;
    return std::nullopt;
  }
  url.host = rest == "localhost" ? "127.0.0.1" : rest;
  return url;
}

RedisConnection::RedisConnection(RedisUrl url, std::chrono::milliseconds timeout)
    : url_(std::move(url)), timeout_(timeout) {}

RedisConnection::~RedisConnection() { disconnect(); }

void RedisConnection::disconnect() {
  if (context_ != nullptr) redisFree(context_);
  context_ = nullptr;
}

void RedisConnection::connect() {
  disconnect();
  redisContext* c = redisConnectWithTimeout(url_.host.c_str(), url_.port, to_timeval(timeout_));
  if (c == nullptr) throw RedisError("redis " + url_.text() + ": cannot allocate a connection");
  if (c->err != 0) {
    const std::string reason = c->errstr;
    redisFree(c);
    throw RedisError("redis " + url_.text() + ": " + reason);
  }
  redisSetTimeout(c, to_timeval(timeout_));
  context_ = c;
  if (url_.db != 0) checked({"SELECT", std::to_string(url_.db)});
}

RedisValue RedisConnection::command(const std::vector<std::string>& args) {
  if (context_ == nullptr) connect();
  std::vector<const char*> argv;
  std::vector<std::size_t> lengths;
  for (const std::string& a : args) {
    argv.push_back(a.data());
    lengths.push_back(a.size());
  }
  auto* reply = static_cast<redisReply*>(redisCommandArgv(
      context_, static_cast<int>(argv.size()), argv.data(), lengths.data()));
  if (reply == nullptr) {
    const std::string reason = context_->errstr[0] != '\0' ? context_->errstr : "no reply";
    disconnect();
    throw RedisError("redis " + url_.text() + ": " + reason);
  }
  RedisValue value = convert(reply);
  freeReplyObject(reply);
  return value;
}

RedisValue RedisConnection::checked(const std::vector<std::string>& args) {
  RedisValue v = command(args);
  if (v.is_error()) {
    throw std::runtime_error("redis " + (args.empty() ? std::string() : args.front()) + ": " +
                             v.str);
  }
  return v;
}

}  // namespace rotordem::server
