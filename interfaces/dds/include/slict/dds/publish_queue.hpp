#pragma once
// A publisher thread with a queue: a component hands it writes (closures over samples it owns) and goes on.
// A write that fails (a reliable reader's history is full, or a reader died and its lease has not yet run
// out) is retried every `retry_period` until it succeeds or the queue is stopped, so a slow or dead
// subscriber never blocks the component and, while the process lives, no sample is dropped.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"

namespace slict::dds {

class PublishQueue {
 public:
  explicit PublishQueue(std::string name, Duration retry_period = Duration::milliseconds(50));
  ~PublishQueue();  // stop(0)
  PublishQueue(const PublishQueue&) = delete;
  PublishQueue& operator=(const PublishQueue&) = delete;

  void push(std::function<Status()> write);
  /// Waits at most `flush` for the queue to empty, then stops the thread; returns how many writes were left.
  size_t stop(Duration flush);

  struct Stats {
    uint64_t written = 0;
    uint64_t retries = 0;   // failed attempts that were retried
    uint64_t queued = 0;    // waiting now
    uint64_t dropped = 0;   // left in the queue at stop()
    std::string last_error;
  };
  Stats stats() const;

 private:
  void run();

  std::string name_;
  Duration retry_period_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::function<Status()>> queue_;
  bool stop_ = false;
  bool busy_ = false;
  Stats stats_;
  std::thread thread_;
};

}  // namespace slict::dds
