#pragma once
// Live sensor streams (one per lidar, one IMU) arrive over DDS on separate readers, in no particular order
// between them. The synchroniser wants them as slict_offline's dataset reader gives them: by delivery time (an
// IMU sample's stamp; a scan's last point, the instant a driver could publish it), IMU first on ties, then
// lidars by index. SensorMerge holds each event until every stream has delivered something at least as late
// (so nothing earlier can still come), or until the newest delivery time seen is `window` past it (a stream
// that stopped), and releases events in that order. Within one stream a stamp equal to the previous one is a
// duplicate (dropped); an earlier one is out of order (sorted in). An event older than what was already
// released is late: it is handed back to the caller (who passes it on to the synchroniser, which takes or counts
// it). All three are counted by the caller.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <optional>
#include <set>
#include <variant>
#include <vector>

#include "slict/interfaces/time.hpp"
#include "slict/interfaces/types.hpp"

namespace slict::odometry::detail {

struct SensorEvent {
  Time delivery;
  int priority = 0;     // 0 the IMU, 1 + lidar index
  uint64_t order = 0;   // arrival order, the last tie-break
  size_t lidar = 0;
  std::variant<PointCloud, ImuSample> data;
  bool operator<(const SensorEvent& o) const {
    if (delivery != o.delivery) return delivery < o.delivery;
    if (priority != o.priority) return priority < o.priority;
    return order < o.order;
  }
};

class SensorMerge {
 public:
  SensorMerge(size_t lidars, Duration window) : newest_(lidars + 1), last_stamp_(lidars + 1), window_(window) {}

  enum class Admit { kQueued, kDuplicate, kOutOfOrder, kLate };
  /// `stamp` is the stream's own stamp (an IMU sample's, a cloud's sweep start); kOutOfOrder events are queued,
  /// a kLate one is left in `e` for the caller.
  Admit add(SensorEvent& e, Time stamp) {
    const auto stream = static_cast<size_t>(e.priority);
    Admit verdict = Admit::kQueued;
    if (last_stamp_[stream] && stamp == *last_stamp_[stream]) return Admit::kDuplicate;
    if (last_stamp_[stream] && stamp < *last_stamp_[stream]) verdict = Admit::kOutOfOrder;
    if (released_ && e.delivery < *released_) {
      if (!last_stamp_[stream] || stamp > *last_stamp_[stream]) last_stamp_[stream] = stamp;
      return Admit::kLate;
    }
    if (!last_stamp_[stream] || stamp > *last_stamp_[stream]) last_stamp_[stream] = stamp;
    if (!newest_[stream] || e.delivery > *newest_[stream]) newest_[stream] = e.delivery;
    if (!newest_all_ || e.delivery > *newest_all_) newest_all_ = e.delivery;
    e.order = next_order_++;
    pending_.insert(std::move(e));
    return verdict;
  }

  /// Calls `f` on the events that may go now, in order (all of them when `flush`), at most `max`; true when
  /// more may go.
  bool release(const std::function<void(SensorEvent&)>& f, bool flush = false, size_t max = SIZE_MAX) {
    for (size_t n = 0; !pending_.empty(); ++n) {
      if (!flush && !ready(pending_.begin()->delivery)) return false;
      if (n == max) return true;
      auto node = pending_.extract(pending_.begin());
      released_ = node.value().delivery;
      f(node.value());
    }
    return false;
  }
  size_t pending() const { return pending_.size(); }

 private:
  bool ready(Time t) const {
    if (*newest_all_ - t > window_) return true;
    for (const auto& n : newest_) {
      if (!n || *n < t) return false;
    }
    return true;
  }
  std::multiset<SensorEvent> pending_;
  std::vector<std::optional<Time>> newest_;      // newest delivery time per stream
  std::vector<std::optional<Time>> last_stamp_;  // newest own stamp per stream
  std::optional<Time> newest_all_, released_;
  Duration window_;
  uint64_t next_order_ = 0;
};

}  // namespace slict::odometry::detail
