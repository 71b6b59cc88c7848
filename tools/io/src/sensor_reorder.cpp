// Bounded reorder buffer: events leave in delivery-time order once the newest event seen is
// `window` past them (sensor_source.hpp, "Event order").
#include "sensor_reorder.hpp"

#include <algorithm>

namespace slict::io::detail {

bool EventReorderBuffer::Later::operator()(const Item& a, const Item& b) const {
  if (a.event.stamp != b.event.stamp) return a.event.stamp > b.event.stamp;
  if (a.priority != b.priority) return a.priority > b.priority;
  return a.sequence > b.sequence;
}

Result<bool> EventReorderBuffer::push(SensorEvent event, size_t stream, int priority, const SensorEventCallback& fn) {
  if (any_delivered_ && event.stamp < last_delivered_) {
    ++stats_.streams[stream].dropped_late;
    return true;
  }
  if (!any_seen_ || event.stamp > newest_) newest_ = event.stamp;
  any_seen_ = true;
  heap_.push_back(Item{std::move(event), stream, priority, sequence_++});
  std::push_heap(heap_.begin(), heap_.end(), Later());
  return release_until(newest_ - window_, false, fn);
}

Result<bool> EventReorderBuffer::flush(const SensorEventCallback& fn) { return release_until(Time(), true, fn); }

Result<bool> EventReorderBuffer::release_until(Time limit, bool all, const SensorEventCallback& fn) {
  while (!heap_.empty() && (all || heap_.front().event.stamp <= limit)) {
    std::pop_heap(heap_.begin(), heap_.end(), Later());
    Item item = std::move(heap_.back());
    heap_.pop_back();
    last_delivered_ = item.event.stamp;
    if (!any_delivered_) stats_.first_delivered = item.event.stamp;
    any_delivered_ = true;
    stats_.last_delivered = item.event.stamp;
    ++stats_.delivered;
    ++stats_.streams[item.stream].delivered;
    SLICT_ASSIGN_OR_RETURN(const bool go_on, fn(item.event));
    if (!go_on) return false;
  }
  return true;
}

}  // namespace slict::io::detail
