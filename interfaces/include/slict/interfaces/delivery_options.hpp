#pragma once
// How keyframes reach the map server durably (config group `delivery`): the map server acknowledges every
// keyframe it has committed to its keyframe store (rt/slict/keyframe_acks); with keep_until_acknowledged the
// odometry keeps each keyframe until then and re-sends the unacknowledged ones, so a map server that was down,
// unreachable or restarted loses nothing.
#include "slict/interfaces/options.hpp"

namespace slict {

/// Keyframe clouds the map and the loop server keep in memory when they have a store (delivery.cached_clouds;
/// config/README.md says why 100).
inline constexpr int kDefaultCachedClouds = 100;

/// The keyframe store's SQLite synchronous policy (mapping/io keyframe_store.hpp says what each survives).
enum class StoreSyncPolicy { kFull = 0, kNormal = 1 };

struct DeliveryOptions final : Options {
  bool keep_until_acknowledged = false;
  Duration resend_interval = Duration::seconds(2);  // an unacknowledged keyframe is sent again this long after
  int max_unacknowledged = 100000;                  // keyframes kept waiting; past it the oldest is dropped, counted
  StoreSyncPolicy store_sync = StoreSyncPolicy::kFull;
  int cached_clouds = kDefaultCachedClouds;

  void describe(FieldVisitor& v) override {
    v.field("keep_until_acknowledged", keep_until_acknowledged,
            "odometry: keep every keyframe until the map server acknowledges it is in its store, and re-send the "
            "unacknowledged ones every resend_interval");
    v.field("resend_interval", resend_interval, Range::closed(0.05, 3600),
            "s: an unacknowledged keyframe is sent again this long after it was last sent");
    v.field("max_unacknowledged", max_unacknowledged, Range::closed(1, 10000000),
            "most keyframes the odometry keeps waiting for an acknowledgement; one more drops the oldest (counted "
            "as lost and reported)");
    v.choice_enum("store_sync", store_sync, {"full", "normal"},
                  "map and loop server store: full: an acknowledged keyframe survives a power loss (fsync per "
                  "keyframe); normal: it survives a process crash, the last ones may be lost with the power");
    v.field("cached_clouds", cached_clouds, Range::closed(0, 10000000),
            "map and loop server with a store: most keyframe clouds each keeps in memory (the most recently used); "
            "the others are read back from its store when a correction moves them (map) or a registration needs "
            "them (loop). 0: all stay in memory, as without a store");
  }
};

}  // namespace slict
