// JobQueue: the ids of queued jobs, in order, between the HTTP side and the worker pool.
//
// Bounded for submissions: try_push() refuses beyond the capacity (the caller answers 503 with
// Retry-After). Jobs recovered at start-up are pushed with push_recovered(), which never
// refuses: a job that was accepted once is never dropped. Thread-safe.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

namespace rotordem::server {

class JobQueue {
 public:
  explicit JobQueue(std::size_t capacity) : capacity_(capacity) {}

  bool try_push(std::string id);        // false when full or closed
  void push_recovered(std::string id);  // ignores the capacity
  // Blocks until an id is available or the queue is closed (then nullopt).
  std::optional<std::string> pop();
  bool remove(const std::string& id);  // a queued job cancelled before it ran
  void close();                        // wakes every pop(); no more pushes

  std::size_t size() const;
  std::size_t capacity() const { return capacity_; }
  bool full() const;

 private:
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::string> ids_;
  bool closed_ = false;
};

}  // namespace rotordem::server
