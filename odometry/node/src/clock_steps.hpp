#pragma once
// Steps of a sensor clock. A live stream's stamps may step: the clock that stamps them was set (NTP, PTP, an
// operator), forwards or back, while the data itself went on without a break. Left alone, a forward step is
// an IMU gap of its size (the estimator integrates it as motion) and everything after a backward step lies in
// time already processed (dropped as late). ClockSteps, ahead of the SensorMerge, takes such steps out: each
// stream (0 the IMU, 1 + i lidar i) has an offset, subtracted from its stamps, so that its own timeline goes
// on one period after its last sample ("internal" time); and it maps the primary lidar's internal stamps back
// to the stamps it was given, for what the odometry publishes.
//
// When a step is the clock's and when it is a gap:
// - Back by more than `backward`: the clock (no transport reorders that much: SensorMerge's window).
// - Forward by more than `forward`: a gap if another stream's samples went on through it (its newest internal
//   stamp lies past the middle of the step: the IMU during a lidar stop, the lidars during an IMU outage).
//   Otherwise the clock. The IMU decides by itself (it is dense: a lidar that kept running has delivered scans
//   stamped inside the step by then); a lidar's scan waits (held, with the lidar's later scans) until the IMU
//   decides it: by stepping as well (the clock), or by passing the middle of the step (a gap: the lidar
//   stopped). A stop of every sensor at once looks like a clock step and is taken for one.
// - Streams on one clock step by the same amount: a step within a period (+ 10 ms) of one another stream took
//   near the same instant takes exactly that offset, so the streams stay aligned with each other to the
//   nanosecond. A stream on another clock that does not step is left as it is.
// - The first stream to deliver waits (up to `forward` of its own data, the oldest going on as they are) until a
//   second stream delivers: until then nothing tells its clock. The second stream's first stamp judges the
//   waiting samples: if some lie within `forward` of it, those that do not were strays (a second publisher on
//   the topic that started before the data) and are dropped and reported; if none do, all go on as they are.
// - A step is the clock's only once the stream stays on the new clock while the data goes on: the IMU's stepped
//   samples wait until `kConfirm` of them in a row are on it and another stream went on past the step (its
//   newest lies more than a period of the IMU past the IMU's last sample on the old clock, or it waits on a step
//   of its own); a lidar's wait until the IMU steps the same way, or (back) until `kConfirm` scans in a row are
//   on it and the IMU went on past them. A sample on the stream's old clock meanwhile shows the waiting ones
//   were strays (a second publisher on the topic with its own clock, one wild stamp): they are dropped and
//   reported, never taken as a step, so two clocks interleaved on one topic cannot make the offset flip. So are
//   samples on a new clock that no other stream goes on beside (a second publisher that goes on after the data
//   ended): they wait, bounded (three of the slowest stream's periods of their own data, at least `max_held`),
//   and are then dropped and reported, and so at the end.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "slict/interfaces/time.hpp"

namespace slict::odometry::detail {

template <class Event>
class ClockSteps {
 public:
  /// What happened to one stream's step, for the caller's counts and messages.
  enum class Kind { kClock, kGap, kStray };
  struct Step {
    size_t stream = 0;
    Duration step;      // internal stamp of the (first) sample minus the stream's newest before it
    Kind kind = Kind::kClock;  // a clock step (taken out), a gap (left as it is), strays (dropped)
    Duration offset;    // the stream's offset after it (subtracted from its stamps)
    size_t dropped = 0; // kStray: how many samples were dropped
  };
  /// Samples in a row on a stream's new clock that make its step the clock's.
  static constexpr size_t kConfirm = 3;

  /// periods[s]: stream s's nominal sample period (the IMU's 1/rate, a lidar's sweep period).
  ClockSteps(std::vector<Duration> periods, Duration forward, Duration backward, size_t max_held = 64)
      : streams_(periods.size()), forward_(forward), backward_(backward), max_held_(max_held) {
    for (size_t s = 0; s < periods.size(); ++s) streams_[s].period = periods[s];
  }

  /// One sample of `stream`, stamped `stamp` as received. `restamp(e, internal)` sets the event's stamps
  /// (called for every event that goes on); `pass(e)` takes it on to the merge; `report` hears every step.
  template <class Restamp, class Pass, class Report>
  void add(size_t stream, Event e, Time stamp, Restamp&& restamp, Pass&& pass, Report&& report) {
    Stream& st = streams_[stream];
    ++st.received;
    if (!others_received(stream)) {  // the first stream: nothing tells its clock yet
      st.early.emplace_back(std::move(e), stamp);
      if (st.early.size() > early_bound(stream)) {
        auto [x, s] = std::move(st.early.front());
        st.early.pop_front();
        go(stream, std::move(x), s - st.offset, restamp, pass);
      }
      return;
    }
    if (st.received == 1) judge_early(stream, stamp, restamp, pass, report);
    if (st.held) {
      if (continues(st, stamp - st.offset)) {
        drop_held(stream, report);  // the old clock goes on: what waited was stray; this one goes on below
      } else if (!st.held->continues(stamp, forward_, backward_)) {
        drop_held(stream, report);  // a third clock: what waited was stray; this one may be a step below
      } else {
        st.held->events.emplace_back(std::move(e), stamp);
        if (confirmed(stream)) {
          resolve(stream, true, restamp, pass, report);
        } else if (st.held->events.size() > held_bound(stream)) {
          if (confirmable(stream)) {
            drop_held(stream, report);  // on a new clock with no other stream going on beside: strays
          } else {
            resolve(stream, false, restamp, pass, report);
          }
        }
        return;
      }
    }
    const Time t = stamp - st.offset;
    if (!st.newest) {
      go(stream, std::move(e), t, restamp, pass);
      return;
    }
    const Duration step = t - *st.newest;  // another stream has delivered by now (judge_early)
    if (step > forward_ && covered(stream, *st.newest + step / 2)) {
      report(Step{stream, step, Kind::kGap, st.offset});
    } else if (step > forward_ || step < -backward_) {
      if (matching(stream, step)) {
        take_clock_step(stream, step, report);
        go(stream, std::move(e), stamp - st.offset, restamp, pass);
        if (stream == 0) decide_held(restamp, pass, report);
      } else {
        st.held = Held{step, {}};
        st.held->events.emplace_back(std::move(e), stamp);
      }
      return;
    }
    go(stream, std::move(e), t, restamp, pass);
    if (stream == 0) decide_held(restamp, pass, report);
  }

  /// The stamp, as received, of `internal` on `stream`'s timeline (its offsets over time).
  Time received(size_t stream, Time internal) const {
    const auto& h = streams_[stream].history;
    for (auto it = h.rbegin(); it != h.rend(); ++it) {
      if (internal >= it->first) return internal + it->second;
    }
    return internal;
  }

  /// Everything held goes on (the streams' end: nothing more will decide it), reported: a forward step of a
  /// lidar as a gap; the IMU's step, or a lidar's step back, as a clock step if `kConfirm` samples are on the
  /// new clock and another stream went on beside them, else as strays (dropped: nothing went on beside them);
  /// what the first stream delivered while it was alone as it is.
  template <class Restamp, class Pass, class Report>
  void flush(Restamp&& restamp, Pass&& pass, Report&& report) {
    for (size_t s = 0; s < streams_.size(); ++s) {
      Stream& st = streams_[s];
      while (!st.early.empty()) {
        auto [x, stamp] = std::move(st.early.front());
        st.early.pop_front();
        go(s, std::move(x), stamp - st.offset, restamp, pass);
      }
      if (!st.held) continue;
      if (!confirmable(s)) {
        resolve(s, false, restamp, pass, report);
      } else if (confirmed(s)) {
        resolve(s, true, restamp, pass, report);
      } else {
        drop_held(s, report);
      }
    }
  }

  size_t held() const {
    size_t n = 0;
    for (const Stream& s : streams_) n += (s.held ? s.held->events.size() : 0) + s.early.size();
    return n;
  }

 private:
  struct Held {
    Duration step;                                // the first held sample's step
    std::deque<std::pair<Event, Time>> events;    // the samples, with their stamps as received
    /// `stamp` (as received) follows the newest held one within the thresholds: on the held samples' clock.
    bool continues(Time stamp, Duration forward, Duration backward) const {
      const Duration d = stamp - events.back().second;
      return d >= -backward && d <= forward;
    }
  };
  struct Stream {
    Duration period;
    Duration offset;
    std::optional<Time> newest;                   // newest internal stamp that went on
    std::optional<Held> held;
    std::deque<std::pair<Event, Time>> early;     // the first stream's samples, until a second stream delivers
    uint64_t received = 0;                        // samples given to add()
    std::vector<std::pair<Time, Duration>> history;  // (internal stamp from which, offset)
  };
  /// A clock step some stream took: its offset change, where on the internal timeline, and which streams
  /// took it. Another stream takes it only near that instant (within `backward`, the merge's window: streams on
  /// one clock step within transport lag of each other); later it is stale.
  struct Taken {
    Duration change;
    Time at;
    std::vector<bool> by;
  };

  template <class Restamp, class Pass>
  void go(size_t stream, Event e, Time internal, Restamp& restamp, Pass& pass) {
    Stream& st = streams_[stream];
    if (!st.newest || internal > *st.newest) st.newest = internal;
    restamp(e, internal);
    pass(std::move(e));
  }

  /// Internal stamp `t` follows the stream's newest within the thresholds: its clock as it was goes on.
  bool continues(const Stream& st, Time t) const {
    const Duration d = t - *st.newest;
    return d >= -backward_ && d <= forward_;
  }

  /// The held samples' step can be the clock's by themselves: the IMU's, or a lidar's step back (a lidar's
  /// step forward waits for the IMU, which tells a step from a stop).
  bool confirmable(size_t stream) const { return stream == 0 || streams_[stream].held->step < Duration(); }
  /// ... and is: kConfirm in a row on the new clock, while another stream goes on beside them.
  bool confirmed(size_t stream) const {
    return confirmable(stream) && streams_[stream].held->events.size() >= kConfirm && others_go_on(stream);
  }
  /// Another stream went on past `stream`'s last sample on its old clock: its newest lies more than a period
  /// of `stream` past it, or it holds a step of its own. Not so when the data ended and a second publisher
  /// on `stream`'s topic goes on alone.
  bool others_go_on(size_t stream) const {
    const Stream& st = streams_[stream];
    for (size_t s = 0; s < streams_.size(); ++s) {
      if (s == stream) continue;
      if (streams_[s].held) return true;
      if (streams_[s].newest && *streams_[s].newest > *st.newest + st.period) return true;
    }
    return false;
  }
  /// How many samples a step may hold: three periods of the slowest stream at `stream`'s rate (the IMU waits
  /// for a lidar scan past its step), at least max_held.
  size_t held_bound(size_t stream) const {
    Duration slowest;
    for (const Stream& s : streams_) slowest = std::max(slowest, s.period);
    const Duration own = streams_[stream].period;
    const auto n = own > Duration() ? static_cast<size_t>(3 * slowest.ns() / own.ns()) : size_t{0};
    return std::max(max_held_, n);
  }
  /// How many samples the first stream holds while it is alone: `forward` of its own data, at least max_held.
  size_t early_bound(size_t stream) const {
    const Duration own = streams_[stream].period;
    const auto n = own > Duration() ? static_cast<size_t>(forward_.ns() / own.ns()) : size_t{0};
    return std::max(max_held_, n);
  }
  /// Some other stream has received a sample.
  bool others_received(size_t stream) const {
    for (size_t s = 0; s < streams_.size(); ++s) {
      if (s != stream && streams_[s].received > 0) return true;
    }
    return false;
  }
  /// `stream`'s first sample, stamped `first`, judges what the first stream holds: the samples within
  /// `forward` of it go on; if there are any, the others were strays (dropped and reported), else all go on.
  template <class Restamp, class Pass, class Report>
  void judge_early(size_t stream, Time first, Restamp& restamp, Pass& pass, Report& report) {
    for (size_t s = 0; s < streams_.size(); ++s) {
      Stream& st = streams_[s];
      if (s == stream || st.early.empty()) continue;
      auto near = [&](Time stamp) {
        const Duration d = stamp - first;
        return d >= -forward_ && d <= forward_;
      };
      const bool any = std::any_of(st.early.begin(), st.early.end(), [&](const auto& x) { return near(x.second); });
      size_t dropped = 0;
      std::optional<Duration> off;
      for (auto& [x, stamp] : st.early) {
        if (!any || near(stamp)) {
          go(s, std::move(x), stamp - st.offset, restamp, pass);
        } else {
          if (!off) off = stamp - first;
          ++dropped;
        }
      }
      st.early.clear();
      if (dropped > 0) report(Step{s, *off, Kind::kStray, st.offset, dropped});
    }
  }

  template <class Report>
  void drop_held(size_t stream, Report& report) {
    Stream& st = streams_[stream];
    report(Step{stream, st.held->step, Kind::kStray, st.offset, st.held->events.size()});
    st.held.reset();
  }

  /// Another stream's samples went past `t` (internal time).
  bool covered(size_t stream, Time t) const {
    for (size_t s = 0; s < streams_.size(); ++s) {
      if (s != stream && streams_[s].newest && *streams_[s].newest > t) return true;
    }
    return false;
  }

  /// The offset change another stream took for a step within this stream's period (+ 10 ms) of `step`.
  std::optional<Duration> shared_change(size_t stream, Duration step) const {
    const Stream& st = streams_[stream];
    for (const Taken& k : taken_) {
      if (k.by[stream] || (st.newest && *st.newest > k.at + backward_)) continue;
      const Duration d = step - st.period - k.change;
      if (std::max(d, -d) <= st.period + Duration::milliseconds(10)) return k.change;
    }
    return std::nullopt;
  }
  bool matching(size_t stream, Duration step) const { return shared_change(stream, step).has_value(); }

  template <class Report>
  void take_clock_step(size_t stream, Duration step, Report& report) {
    Stream& st = streams_[stream];
    // One period after the stream's newest sample, or exactly the change another stream on its clock took.
    const Duration change = shared_change(stream, step).value_or(step - st.period);
    auto it = std::find_if(taken_.begin(), taken_.end(), [&](const Taken& k) { return k.change == change && !k.by[stream]; });
    if (it == taken_.end()) {
      taken_.push_back(Taken{change, *st.newest, std::vector<bool>(streams_.size(), false)});
      it = std::prev(taken_.end());
    }
    it->by[stream] = true;
    if (std::all_of(it->by.begin(), it->by.end(), [](bool b) { return b; })) taken_.erase(it);
    if (taken_.size() > 8) taken_.erase(taken_.begin());  // steps no other stream followed
    st.offset = st.offset + change;
    st.history.emplace_back(*st.newest + (step - change), st.offset);
    report(Step{stream, step, Kind::kClock, st.offset});
  }

  /// After an IMU sample: each held lidar whose step the IMU has now passed the middle of (a gap), or has
  /// stepped by as well (a clock step), goes on.
  template <class Restamp, class Pass, class Report>
  void decide_held(Restamp& restamp, Pass& pass, Report& report) {
    for (size_t s = 1; s < streams_.size(); ++s) {
      Stream& st = streams_[s];
      if (!st.held) continue;
      if (matching(s, st.held->step)) {
        resolve(s, true, restamp, pass, report);
      } else if (st.held->step > Duration() && covered(s, *st.newest + st.held->step / 2)) {
        resolve(s, false, restamp, pass, report);
      }
    }
  }

  template <class Restamp, class Pass, class Report>
  void resolve(size_t stream, bool clock, Restamp& restamp, Pass& pass, Report& report) {
    Stream& st = streams_[stream];
    Held held = std::move(*st.held);
    st.held.reset();
    if (clock) {
      take_clock_step(stream, held.step, report);
    } else {
      report(Step{stream, held.step, Kind::kGap, st.offset});
    }
    for (auto& [e, stamp] : held.events) go(stream, std::move(e), stamp - st.offset, restamp, pass);
    if (stream == 0) decide_held(restamp, pass, report);
  }

  std::vector<Stream> streams_;
  std::vector<Taken> taken_;
  Duration forward_, backward_;
  size_t max_held_;
};

}  // namespace slict::odometry::detail
