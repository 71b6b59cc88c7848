#pragma once
// The map server as a DDS component (ARCHITECTURE.md): the authoritative global multi-scale surfel map.
// - Subscribes <ns>/keyframes (one or several odometry processes; robots not in `robots` are counted and
//   ignored) and inserts each keyframe at its world pose: its odometry pose moved by the latest correction
//   of its robot (CorrectionTracker; of several corrections waiting together it applies the newest of each
//   robot alone, each carrying the whole state), so a keyframe heard of after its correction lands where the correction
//   put it. With a keyframe store (store_path), each keyframe is committed to it, then acknowledged on
//   <ns>/keyframe_acks (KeyframeAck); a keyframe already in the map (an odometry re-sending one whose
//   acknowledgement it missed) is not inserted again, only acknowledged again.
// - Memory: with a store, only the `cached_clouds` most recently inserted or moved keyframes keep their cloud in
//   memory; a correction reads the others back from the store in batches of at most that many (so at most that
//   many are in memory at any time), an export or the query dump reads them all back while it writes. Without a
//   store every cloud stays in memory and the server grows with the map.
// - Restart: created on an existing store, the server first rebuilds its map from it: every stored keyframe at
//   its stored world pose, each robot's last correction back in its tracker, so the map and the poses are those
//   the server had when it stopped (or was killed) after its last commit.
// - Subscribes <ns>/corrected_poses: applies the newest of each robot by moving every keyframe whose world pose
//   changed (subtract at the old pose, add at the new one; never a rebuild), all or nothing; the new world poses
//   and the correction go to the store in one transaction.
// - Several robots, one map: the anchor robot's odometry frame is the map frame. Another robot's keyframes are
//   held (kept and counted, not in the map) until its first correction, the loop server's relocalisation of it
//   (its frame's transform into the map frame); then they are inserted at their poses in the map frame, and the
//   robot's later keyframes go straight in. A held keyframe is neither stored nor acknowledged (an odometry
//   that waits for acknowledgements keeps re-sending it, and the copies are counted as duplicates) until it is
//   in the map. The summary names each robot's state.
// - Publishes <ns>/map (transient local) every `snapshot_period` when the map changed: a PointCloud2 of the
//   surfels with N >= the association's min_points, fields x y z (mean), normal_x normal_y normal_z,
//   planarity (float32), count (uint32), depth (uint8); frame "map".
// - Services (ROS 2 layout; interfaces/idl/slict_msgs.idl): <ns>/get_map_stats, <ns>/export_map (OpenVDB, PLY
//   points and surfels, the native map file, the surface mesh, into a folder on the server's machine),
//   <ns>/query_surfels (box or sphere), <ns>/associate (points with the map's association) and
//   <ns>/get_region (a box at one depth as a PointCloud2). Limits: map.server (MapServiceOptions).
// - Consistency: every handler (keyframes, corrections, snapshots, services) runs on the one executor thread,
//   so a query is answered between two changes of the map, never during one; its reply carries the map
//   version (the count of changes) and the keyframe count of that state.
// In the map, keyframe k of robot r has the id (r << 40) | k (map_key()).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "slict/dds/executor.hpp"
#include "slict/dds/participant.hpp"
#include "slict/interfaces/delivery_options.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"
#include "slict/mapping/surfel_map.hpp"
#include "slict/mapping/surfel_map_options.hpp"

namespace slict::mapping {

struct MapServerOptions {
  SurfelMapOptions map;
  std::string ns = "/slict";
  std::vector<uint32_t> robots{0};
  uint32_t anchor_robot = 0;  // its odometry frame is the map frame; others wait for their first correction
  Duration snapshot_period = Duration::seconds(5);  // 0: no snapshots
  std::string store_path;  // keyframe store (one SQLite file for every robot, keyframe_store.hpp); empty: none
  StoreSyncPolicy store_sync = StoreSyncPolicy::kFull;
  /// With a store: at most this many keyframe clouds stay in memory (the most recently inserted or moved);
  /// the others are released and read back from the store, in batches of at most this many, when a correction
  /// moves them. 0: every cloud stays in memory. Without a store every cloud stays in memory whatever it says
  /// (delivery.cached_clouds in config/README.md).
  size_t cached_clouds = static_cast<size_t>(kDefaultCachedClouds);
  /// A keyframe whose world pose changes by less than both is not moved (as the odometry's CorrectionOptions).
  double min_translation = 0;    // m
  double min_rotation_deg = 0;   // deg
  /// Test hook: when set, the map each query was answered from is saved once per map version into this
  /// (existing) folder as map_v<version>.slictmap, so a test can check every answer against that state.
  std::string query_dump_dir;
};

struct MapServerStats {
  uint64_t keyframes = 0;            // inserted
  uint64_t bad_keyframes = 0;        // failed to decode or to insert
  uint64_t duplicate_keyframes = 0;  // an id already in the map
  uint64_t unknown_robot = 0;        // keyframes or corrections of robots not configured
  uint64_t corrections_applied = 0, corrections_stale = 0, corrections_bad = 0;
  uint64_t corrections_superseded = 0;  // not applied: a newer one for the robot waited beside it
  uint64_t keyframes_moved = 0;      // over all corrections
  uint64_t snapshots = 0, requests = 0, bad_requests = 0;  // requests: every service call; bad: error replies
  uint64_t stored = 0;               // committed to the keyframe store
  uint64_t acks = 0;                 // acknowledgements sent (stored keyframes, and again for their copies)
  uint64_t restored = 0;             // keyframes rebuilt from the store at start
  uint64_t store_errors = 0;         // store writes that failed (the keyframe is then not acknowledged)
  double restore_s = 0;              // wall time of the rebuild at start
  uint64_t held_keyframes = 0;       // now waiting for their robot's relocalisation (not in the map)
  uint64_t cloud_bytes = 0;          // cloud data of the inserted keyframes as received (compressed or not)
  uint64_t clouds_in_memory = 0;     // keyframes of the map whose cloud is in memory now
  uint64_t clouds_in_memory_peak = 0;  // the most there ever were (after every insert and every batch read)
  uint64_t clouds_read = 0;          // clouds read back from the store (for corrections and exports)
  uint64_t cloud_reads = 0;          // the batches they were read in
  std::string last_error;
};

/// The map's id of keyframe `id` of robot `robot`; ids of 2^40 or more do not fit (an error upstream).
inline uint64_t map_key(uint32_t robot, uint64_t id) { return (uint64_t{robot} << 40) | id; }

class MapServerComponent {
 public:
  static Result<std::unique_ptr<MapServerComponent>> create(std::shared_ptr<dds::Participant> participant,
                                                            dds::Executor& executor, MapServerOptions options);
  ~MapServerComponent();

  /// After the executor stopped: the keyframes and corrections the readers still hold (delivered before the
  /// stop) are inserted and applied, so a stop loses nothing that arrived. Idempotent.
  void finish();

  MapServerStats stats() const;
  std::string summary() const;
  /// The map and the keyframes of `robot` with their current world poses, in id order (after the executor
  /// stopped, or from the executor thread). A keyframe whose cloud was released (cached_clouds) has a null
  /// cloud_body; with `with_clouds` those are read back from the store.
  const SurfelMap& map() const;
  std::vector<Keyframe> keyframes(uint32_t robot, bool with_clouds = false) const;

 private:
  struct Impl;
  explicit MapServerComponent(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slict::mapping
