#pragma once
// The order the sensor samples were published in, across streams. slict_odometry takes what its readers hold
// one reader after the other (every lidar's, then the IMU's), and ClockSteps decides from the order samples
// come in whether a stream's jump is its clock's step or a gap (another stream's samples went on through it).
// While the odometry keeps up a turn holds a few milliseconds of data and the reader order is the publication
// order to within that. When it falls behind (a slow machine, a sanitizer build, a burst of work) one turn can
// hold seconds of every stream, and handed over reader by reader the lidar's scans from after a clock step
// arrive before the IMU samples that lead up to it: the step then looks like a gap of one stream covered by the
// other. PublicationOrder holds one turn's samples and hands them on ordered by their DDS source timestamps
// (the writers' clocks when they wrote them: the order they were sent in, whatever their stamps say), each
// stream's own order kept (a publisher's clock may step too). Without a source timestamp on every sample of the
// turn the readers' order stays (no fixed order of whole streams is right for every case: the IMU's samples
// first would make an IMU outage during which the lidar went on look like a clock step).
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "slict/interfaces/time.hpp"

namespace slict::odometry::detail {

template <class Event>
class PublicationOrder {
 public:
  explicit PublicationOrder(size_t streams) : held_(streams) {}

  /// One sample of `stream` as taken, with its stamp as received and its source timestamp in ns (negative:
  /// none).
  void add(size_t stream, Event e, Time stamp, int64_t source_ns) {
    if (source_ns < 0) all_timed_ = false;
    held_[stream].push_back(Held{std::move(e), stamp, source_ns});
  }

  /// Every held sample to f(Event, Time), each stream's in the order it was taken, the streams merged by source
  /// timestamp (the lower stream first on a tie); when some sample has none, in the readers' order: streams
  /// 1.. (the lidars) one after the other, then stream 0 (the IMU). Then empty.
  template <class F>
  void release(F&& f) {
    if (!all_timed_) {
      for (size_t k = 1; k <= held_.size(); ++k) {
        for (Held& h : held_[k % held_.size()]) f(std::move(h.event), h.stamp);
      }
    } else {
      std::vector<size_t> next(held_.size(), 0);
      for (;;) {
        size_t pick = held_.size();
        for (size_t s = 0; s < held_.size(); ++s) {
          if (next[s] == held_[s].size()) continue;
          if (pick == held_.size() || held_[s][next[s]].source_ns < held_[pick][next[pick]].source_ns) pick = s;
        }
        if (pick == held_.size()) break;
        Held& h = held_[pick][next[pick]++];
        f(std::move(h.event), h.stamp);
      }
    }
    for (auto& h : held_) h.clear();
    all_timed_ = true;
  }

  size_t size() const {
    size_t n = 0;
    for (const auto& h : held_) n += h.size();
    return n;
  }

 private:
  struct Held {
    Event event;
    Time stamp;
    int64_t source_ns;
  };
  std::vector<std::vector<Held>> held_;
  bool all_timed_ = true;
};

}  // namespace slict::odometry::detail
