#include "server/http/log.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>

namespace rotordem::server {

namespace {
const char* g_program = "rotordem serve";  // set once, before any thread logs
}  // namespace

void set_log_program(const char* program) { g_program = program; }

void log_line(std::string_view message) {
  static std::mutex mutex;
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto millis =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", &utc);
  const std::lock_guard lock(mutex);
  std::fprintf(stderr, "%s.%03dZ %s: %.*s\n", stamp, static_cast<int>(millis), g_program,
               static_cast<int>(message.size()), message.data());
  std::fflush(stderr);
}

}  // namespace rotordem::server
