#include "slict/dds/executor.hpp"

#include <algorithm>
#include <chrono>

namespace slict::dds {
namespace {

int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

constexpr dds_attach_t kWake = -1;

}  // namespace

Result<std::unique_ptr<Executor>> Executor::create(std::shared_ptr<Participant> participant) {
  if (!participant) return make_error(ErrorCode::kInvalidArgument, "executor: no participant");
  std::unique_ptr<Executor> e(new Executor(participant));
  e->waitset_ = dds_create_waitset(participant->handle());
  if (e->waitset_ < 0) return make_error(ErrorCode::kIo, "cannot create a DDS waitset: " + retcode_string(e->waitset_));
  e->wake_ = dds_create_guardcondition(participant->handle());
  if (e->wake_ < 0) return make_error(ErrorCode::kIo, "cannot create a DDS guard condition: " + retcode_string(e->wake_));
  const dds_return_t rc = dds_waitset_attach(e->waitset_, e->wake_, kWake);
  if (rc < 0) return make_error(ErrorCode::kIo, "cannot attach to the DDS waitset: " + retcode_string(rc));
  return e;
}

Executor::~Executor() {
  stop();
  for (const Attached& a : attached_) dds_delete(a.condition);
  if (wake_ > 0) dds_delete(wake_);
  if (waitset_ > 0) dds_delete(waitset_);
}

Status Executor::add_reader(dds_entity_t reader, std::function<void()> on_data) {
  const dds_entity_t cond = dds_create_readcondition(reader, DDS_ANY_STATE);
  if (cond < 0) return make_error(ErrorCode::kIo, "cannot create a DDS read condition: " + retcode_string(cond));
  const dds_return_t rc = dds_waitset_attach(waitset_, cond, static_cast<dds_attach_t>(attached_.size()));
  if (rc < 0) {
    dds_delete(cond);
    return make_error(ErrorCode::kIo, "cannot attach a reader to the DDS waitset: " + retcode_string(rc));
  }
  attached_.push_back(Attached{cond, std::move(on_data)});
  return ok_status();
}

void Executor::add_timer(Duration period, std::function<void()> f) {
  timers_.push_back(Timer{period, steady_ns() + period.ns(), std::move(f)});
}

void Executor::post(std::function<void()> f) {
  {
    std::lock_guard<std::mutex> lock(posted_mutex_);
    posted_.push_back(std::move(f));
  }
  dds_set_guardcondition(wake_, true);
}

Status Executor::start() {
  if (running_) return ok_status();
  stop_ = false;
  const int64_t now = steady_ns();
  for (Timer& t : timers_) t.next_ns = now + t.period.ns();
  running_ = true;
  thread_ = std::thread([this] { run(); });
  return ok_status();
}

void Executor::stop() {
  stop_ = true;
  if (wake_ > 0) dds_set_guardcondition(wake_, true);
  if (thread_.joinable()) thread_.join();
  running_ = false;
}

Duration Executor::due_timers(int64_t now_ns) {
  int64_t next = now_ns + Duration::milliseconds(200).ns();
  for (Timer& t : timers_) {
    if (t.next_ns <= now_ns) {
      t.f();
      t.next_ns = std::max(t.next_ns + t.period.ns(), now_ns + 1);
    }
    next = std::min(next, t.next_ns);
  }
  return Duration::nanoseconds(std::max<int64_t>(next - steady_ns(), 0));
}

void Executor::spin_once(Duration timeout) {
  std::vector<dds_attach_t> xs(attached_.size() + 1);
  const dds_return_t n = dds_waitset_wait(waitset_, xs.data(), xs.size(), timeout.ns());
  for (dds_return_t i = 0; i < n && !stop_; ++i) {
    const dds_attach_t x = xs[static_cast<size_t>(i)];
    if (x == kWake) {
      bool triggered = false;
      dds_take_guardcondition(wake_, &triggered);
      std::vector<std::function<void()>> posted;
      {
        std::lock_guard<std::mutex> lock(posted_mutex_);
        posted.swap(posted_);
      }
      for (auto& f : posted) f();
    } else if (x >= 0 && static_cast<size_t>(x) < attached_.size()) {
      attached_[static_cast<size_t>(x)].on_data();
    }
  }
}

void Executor::run() {
  while (!stop_) {
    const Duration wait = due_timers(steady_ns());
    if (stop_) break;
    spin_once(wait);
  }
}

}  // namespace slict::dds
