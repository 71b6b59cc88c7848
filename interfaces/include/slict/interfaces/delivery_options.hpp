#pragma once
// How keyframes reach the servers durably (config group `delivery`): the map server acknowledges every
// keyframe it has committed to its keyframe store, the loop server every keyframe it has committed to its store
// (without a store: taken into its pose graph), both on rt/slict/keyframe_acks, each naming itself; with
// keep_until_acknowledged the odometry keeps each keyframe until every server of acknowledged_by has
// acknowledged it and re-sends it until then, so a server that was down, unreachable, frozen or restarted loses
// nothing.
#include "slict/interfaces/options.hpp"

namespace slict {

/// Keyframe clouds the map and the loop server keep in memory when they have a store (delivery.cached_clouds;
/// config/README.md says why 100).
inline constexpr int kDefaultCachedClouds = 100;

/// The keyframe store's SQLite synchronous policy (mapping/io keyframe_store.hpp says what each survives).
enum class StoreSyncPolicy { kFull = 0, kNormal = 1 };

/// The servers whose acknowledgements an odometry waits for (delivery.acknowledged_by).
enum class AcknowledgedBy { kMapServer = 0, kLoopServer = 1, kBoth = 2 };

struct DeliveryOptions final : Options {
  bool keep_until_acknowledged = true;
  Duration resend_interval = Duration::seconds(2);  // an unacknowledged keyframe is sent again this long after
                                                    // (doubling per re-send; odometry resend_policy.hpp)
  int max_unacknowledged = 100000;                  // keyframes kept waiting; past it the oldest is dropped, counted
  int max_unacknowledged_mb = 512;                  // their clouds' bytes (MiB) too
  // The map server alone by default: a setup without a loop server (or whose loop server has no reason to
  // be waited for) keeps working as before, and keyframes do not pile up waiting for a server that never runs.
  AcknowledgedBy acknowledged_by = AcknowledgedBy::kMapServer;
  Duration gap_wait = Duration::seconds(10);  // loop server: how long a missing id may hold up the later ones
  StoreSyncPolicy store_sync = StoreSyncPolicy::kFull;
  int cached_clouds = kDefaultCachedClouds;

  void describe(FieldVisitor& v) override {
    v.field("keep_until_acknowledged", keep_until_acknowledged,
            "odometry: keep every keyframe until every server of acknowledged_by acknowledges it, and re-send the "
            "unacknowledged ones (to a server that (re)joined at once; after resend_interval of silence to one it "
            "heard from), so that a server restart loses nothing; its stop waits (bounded) for the servers it heard "
            "from. false: each keyframe is published once");
    v.choice_enum("acknowledged_by", acknowledged_by, {"map_server", "loop_server", "both"},
                  "odometry with keep_until_acknowledged: the servers that must acknowledge a keyframe before it is "
                  "forgotten (map_server: committed to its store; loop_server: committed to its store, or in its "
                  "pose graph without one; both). Waiting for a server that is not running keeps every keyframe "
                  "until max_unacknowledged or max_unacknowledged_mb");
    v.field("gap_wait", gap_wait, Range::closed(0, 3600),
            "s, loop server: keyframes that arrive before a lower id of their robot wait for it (an odometry that "
            "waits for the loop server re-sends it) so that the pose graph takes keyframes in the order they were "
            "made, until that id has been due this long with nothing more received (the clock restarts whenever "
            "an id goes in); then it is given up, and if it comes later it goes in late (both counted); 0: no "
            "waiting");
    v.field("resend_interval", resend_interval, Range::closed(0.05, 3600),
            "s: an unacknowledged keyframe is sent again when a server it waits for has acknowledged nothing "
            "for this long since it was last sent (a server that goes on acknowledging is working through its "
            "backlog), each such re-send doubling the wait (to 32x at most); one sent before a keyframe a server "
            "then acknowledged is sent again at once (its copy was lost)");
    v.field("max_unacknowledged", max_unacknowledged, Range::closed(1, 10000000),
            "most keyframes the odometry keeps waiting for an acknowledgement; one more drops the oldest (counted "
            "as lost and reported)");
    v.field("max_unacknowledged_mb", max_unacknowledged_mb, Range::closed(1, 10000000),
            "MiB: most bytes of keyframe clouds the odometry keeps waiting for an acknowledgement (with no server "
            "running, what it holds for one that may still come); past it the oldest is dropped as above");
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
