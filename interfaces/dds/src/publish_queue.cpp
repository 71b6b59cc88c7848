#include "slict/dds/publish_queue.hpp"

#include <chrono>

namespace slict::dds {

PublishQueue::PublishQueue(std::string name, Duration retry_period)
    : name_(std::move(name)), retry_period_(retry_period), thread_([this] { run(); }) {}

PublishQueue::~PublishQueue() { stop(Duration()); }

void PublishQueue::push(std::function<Status()> write) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) {
      ++stats_.dropped;
      return;
    }
    queue_.push_back(std::move(write));
    stats_.queued = queue_.size();
  }
  cv_.notify_all();
}

size_t PublishQueue::stop(Duration flush) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!thread_.joinable()) return 0;
  cv_.wait_for(lock, std::chrono::nanoseconds(flush.ns()), [this] { return queue_.empty() && !busy_; });
  stop_ = true;
  const size_t left = queue_.size();
  stats_.dropped += left;
  queue_.clear();
  stats_.queued = 0;
  lock.unlock();
  cv_.notify_all();
  thread_.join();
  return left;
}

PublishQueue::Stats PublishQueue::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void PublishQueue::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (stop_) return;
    std::function<Status()> write = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    for (;;) {
      lock.unlock();
      const Status s = write();
      lock.lock();
      if (s.ok()) {
        ++stats_.written;
        break;
      }
      ++stats_.retries;
      stats_.last_error = s.error().message;
      if (cv_.wait_for(lock, std::chrono::nanoseconds(retry_period_.ns()), [this] { return stop_; })) {
        ++stats_.dropped;
        break;
      }
    }
    busy_ = false;
    stats_.queued = queue_.size();
    cv_.notify_all();
  }
}

}  // namespace slict::dds
