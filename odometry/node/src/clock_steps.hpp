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
// - Until another stream has delivered a sample a jump is left as it is (nothing to tell it by).
// - A step is the clock's only once the stream stays on the new clock: the IMU's stepped samples wait until
//   `kConfirm` of them in a row are on it; a lidar's wait until the IMU steps the same way, or (back) until
//   `kConfirm` scans in a row are on it. A sample on the stream's old clock meanwhile shows the waiting ones
//   were strays (a second publisher on the topic with its own clock, one wild stamp): they are dropped and
//   reported, never taken as a step, so two clocks interleaved on one topic cannot make the offset flip.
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
    if (st.held) {
      if (continues(st, stamp - st.offset)) {
        drop_held(stream, report);  // the old clock goes on: what waited was stray; this one goes on below
      } else if (!st.held->continues(stamp, forward_, backward_)) {
        drop_held(stream, report);  // a third clock: what waited was stray; this one may be a step below
      } else {
        st.held->events.emplace_back(std::move(e), stamp);
        if (confirmed(stream)) {
          resolve(stream, true, restamp, pass, report);
        } else if (st.held->events.size() > max_held_) {
          resolve(stream, false, restamp, pass, report);
        }
        return;
      }
    }
    const Time t = stamp - st.offset;
    if (!st.newest) {
      go(stream, std::move(e), t, restamp, pass);
      return;
    }
    const Duration step = t - *st.newest;
    if (!others_started(stream)) {  // nothing to tell a clock step from a gap or a stray by: as it is
      go(stream, std::move(e), t, restamp, pass);
      return;
    }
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

  /// Everything held goes on (the streams' end: nothing more will decide it): a forward step of a lidar as a
  /// gap, the others as clock steps (the samples are kept either way), reported.
  template <class Restamp, class Pass, class Report>
  void flush(Restamp&& restamp, Pass&& pass, Report&& report) {
    for (size_t s = 0; s < streams_.size(); ++s) {
      if (streams_[s].held) resolve(s, s == 0 || streams_[s].held->step < Duration(), restamp, pass, report);
    }
  }

  size_t held() const {
    size_t n = 0;
    for (const Stream& s : streams_) n += s.held ? s.held->events.size() : 0;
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

  /// The held samples' step is the clock's by themselves: kConfirm in a row on the new clock (the IMU, or a
  /// lidar's step back; a lidar's step forward waits for the IMU, which tells a step from a stop).
  bool confirmed(size_t stream) const {
    const Held& h = *streams_[stream].held;
    return (stream == 0 || h.step < Duration()) && h.events.size() >= kConfirm;
  }

  template <class Report>
  void drop_held(size_t stream, Report& report) {
    Stream& st = streams_[stream];
    report(Step{stream, st.held->step, Kind::kStray, st.offset, st.held->events.size()});
    st.held.reset();
  }

  /// Some other stream has delivered a sample (before, a stream's jump is left as it is: a second publisher
  /// that started before the data would otherwise make the data's start look like a step of its clock).
  bool others_started(size_t stream) const {
    for (size_t s = 0; s < streams_.size(); ++s) {
      if (s != stream && streams_[s].newest) return true;
    }
    return false;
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
