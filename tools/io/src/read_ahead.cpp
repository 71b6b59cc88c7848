#include "slict/io/read_ahead.hpp"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

namespace slict::io {
namespace {

/// The bounded queue between the reader thread and the caller.
class EventQueue {
 public:
  explicit EventQueue(size_t capacity) : capacity_(std::max<size_t>(capacity, 1)) {}

  /// Reader side: false once the consumer has stopped (the event is then discarded).
  bool push(SensorEvent&& e) {
    std::unique_lock lock(mutex_);
    not_full_.wait(lock, [&] { return queue_.size() < capacity_ || stopped_; });
    if (stopped_) return false;
    queue_.push_back(std::move(e));
    not_empty_.notify_one();
    return true;
  }
  void finish(Status status) {
    const std::lock_guard lock(mutex_);
    done_ = true;
    status_ = std::move(status);
    not_empty_.notify_one();
  }
  /// Caller side: the next event, or false when the reader has finished and the queue is empty.
  bool pop(SensorEvent& out) {
    std::unique_lock lock(mutex_);
    not_empty_.wait(lock, [&] { return !queue_.empty() || done_; });
    if (queue_.empty()) return false;
    out = std::move(queue_.front());
    queue_.pop_front();
    not_full_.notify_one();
    return true;
  }
  void stop() {
    const std::lock_guard lock(mutex_);
    stopped_ = true;
    not_full_.notify_all();
  }
  Status status() {
    const std::lock_guard lock(mutex_);
    return status_;
  }

 private:
  const size_t capacity_;
  std::mutex mutex_;
  std::condition_variable not_full_, not_empty_;
  std::deque<SensorEvent> queue_;
  bool done_ = false, stopped_ = false;
  Status status_;
};

}  // namespace

Status read_ahead(SensorSource& source, size_t capacity, const SensorEventCallback& fn) {
  EventQueue queue(capacity);
  std::thread reader([&] {
    Status s = source.read([&](SensorEvent& e) -> Result<bool> { return queue.push(std::move(e)); });
    queue.finish(std::move(s));
  });
  Status result;
  SensorEvent event;
  while (queue.pop(event)) {
    Result<bool> go_on = fn(event);
    if (!go_on.ok()) {
      result = go_on.error();
      break;
    }
    if (!*go_on) break;
  }
  queue.stop();
  reader.join();
  if (!result.ok()) return result;
  return queue.status();
}

}  // namespace slict::io
