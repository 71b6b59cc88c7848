#pragma once
// Internal: the bounded reorder buffer behind SensorSource (sensor_source.hpp, "Event order").
#include <cstdint>
#include <vector>

#include "slict/io/sensor_source.hpp"

namespace slict::io::detail {

class EventReorderBuffer {
 public:
  EventReorderBuffer(Duration window, SourceStats& stats) : window_(window), stats_(stats) {}

  /// Queues `event` of stream `stream` (tie priority: lower first). Events older than the last one
  /// delivered are dropped and counted. Delivers what the window releases; false when `fn` said stop.
  Result<bool> push(SensorEvent event, size_t stream, int priority, const SensorEventCallback& fn);
  /// Delivers everything left.
  Result<bool> flush(const SensorEventCallback& fn);

 private:
  struct Item {
    SensorEvent event;
    size_t stream = 0;
    int priority = 0;
    uint64_t sequence = 0;
  };
  struct Later {
    bool operator()(const Item& a, const Item& b) const;
  };
  Result<bool> release_until(Time limit, bool all, const SensorEventCallback& fn);

  Duration window_;
  SourceStats& stats_;
  std::vector<Item> heap_;  // a min-heap under Later (std::push_heap / std::pop_heap)
  uint64_t sequence_ = 0;
  bool any_seen_ = false;
  Time newest_;
  bool any_delivered_ = false;
  Time last_delivered_;
};

}  // namespace slict::io::detail
