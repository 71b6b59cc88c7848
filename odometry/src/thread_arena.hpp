#pragma once
// The estimator's parallel stages (association, the map update) run in one TBB arena of
// EstimatorOptions::threads threads; an observer counts the distinct threads that ever worked in it, which
// EstimatorStatistics reports (the key's effect, visible without timing).
#include <mutex>
#include <set>
#include <thread>

#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>

namespace slict::odometry {

class ThreadArena {
 public:
  /// threads 0: TBB's default (every core).
  explicit ThreadArena(int threads)
      : arena_(threads > 0 ? threads : tbb::task_arena::automatic), observer_(arena_, *this) {
    observer_.observe(true);
  }
  ~ThreadArena() { observer_.observe(false); }
  ThreadArena(const ThreadArena&) = delete;
  ThreadArena& operator=(const ThreadArena&) = delete;

  template <typename F>
  void run(F&& f) {
    arena_.execute(std::forward<F>(f));
  }
  int max_concurrency() { return arena_.max_concurrency(); }
  int threads_used() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<int>(seen_.size());
  }

 private:
  class Observer final : public tbb::task_scheduler_observer {
   public:
    Observer(tbb::task_arena& a, ThreadArena& owner) : tbb::task_scheduler_observer(a), owner_(owner) {}
    void on_scheduler_entry(bool) override {
      std::lock_guard<std::mutex> lock(owner_.mutex_);
      owner_.seen_.insert(std::this_thread::get_id());
    }

   private:
    ThreadArena& owner_;
  };

  tbb::task_arena arena_;
  mutable std::mutex mutex_;
  std::set<std::thread::id> seen_;
  Observer observer_;
};

}  // namespace slict::odometry
