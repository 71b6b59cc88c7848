#pragma once
// The executor of a process's components (like rclcpp's single-threaded executor): one thread waits on a
// DDS waitset and calls, in turn, the handler of every reader with data and every timer that is due. All
// handlers run on that thread, so a component needs no locks for state only its handlers touch.
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <dds/dds.h>

#include "slict/dds/participant.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/time.hpp"

namespace slict::dds {

class Executor {
 public:
  static Result<std::unique_ptr<Executor>> create(std::shared_ptr<Participant> participant);
  ~Executor();  // stops the thread
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  /// Calls `on_data` whenever `reader` has samples (the handler must take them). Before start() or from a
  /// handler.
  Status add_reader(dds_entity_t reader, std::function<void()> on_data);
  /// Calls `f` every `period` (the first call one period after start()).
  void add_timer(Duration period, std::function<void()> f);
  /// Runs `f` on the executor thread as soon as it is free (from any thread).
  void post(std::function<void()> f);

  Status start();
  /// Wakes the thread and joins it; handlers already running finish first. Idempotent.
  void stop();
  bool running() const { return running_; }
  /// Runs the handlers of what is ready, once, on the calling thread (for tests without start()).
  void spin_once(Duration timeout);

 private:
  explicit Executor(std::shared_ptr<Participant> participant) : participant_(std::move(participant)) {}
  void run();
  Duration due_timers(int64_t now_ns);

  struct Attached {
    dds_entity_t condition = 0;
    std::function<void()> on_data;
  };
  struct Timer {
    Duration period;
    int64_t next_ns = 0;
    std::function<void()> f;
  };

  std::shared_ptr<Participant> participant_;
  dds_entity_t waitset_ = 0;
  dds_entity_t wake_ = 0;  // guard condition: stop() and post()
  std::vector<Attached> attached_;
  std::vector<Timer> timers_;
  std::mutex posted_mutex_;
  std::vector<std::function<void()>> posted_;
  std::atomic<bool> running_{false};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace slict::dds
