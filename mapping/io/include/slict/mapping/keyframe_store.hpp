#pragma once
// The keyframe store: one SQLite database (WAL journal) that holds every robot's keyframes, what the map server
// persists, what slict_offline writes, what slict_remap and a restarted server rebuild a map from.
//
// Schema version 2 (PRAGMA application_id = 0x534C4B53 "SLKS", PRAGMA user_version = 2):
//   keyframes(robot, id, stamp_ns, epoch, first_epoch, pose, world, points, cloud, crc, world_crc, arrival),
//             primary key (robot, id); arrival: 0, 1, 2, ... in the order put() stored them
//     first_epoch, pose, world: 7 little-endian doubles (x y z qx qy qz qw): the keyframe's odometry frame in
//     frame 0 (T_first_epoch), its pose in that frame as the odometry made it (T_epoch_body) and its pose in the
//     store owner's world when it was stored (T_world_body);
//     cloud: `points` records of 24 bytes (f32 x y z intensity, i32 dt_ns, u16 ring, u8 lidar_id, u8 0), body
//     frame; crc: CRC-32 of stamp, epoch, first_epoch, pose and cloud; world_crc: CRC-32 of world
//   worlds(robot, id, world, world_crc), primary key (robot, id): the current world pose of each keyframe a
//     correction moved since it was stored (its row in keyframes, with the cloud, is never rewritten)
//   corrections(robot primary key, sequence, data, crc): the newest correction of each robot the owner applied
//   meta(key primary key, value): integers the owner keeps (the loop server's correction id base)
//
// Pages of 64 kB in a store open() creates (a store made before keeps its page size).
//
// Durability. Every put() and update() is one transaction. synchronous = full (the default): a committed
// transaction is on disk (fsync of the WAL) before the call returns, so it survives a process kill and a power
// loss. synchronous = normal: it survives a process kill (the WAL is in the operating system's cache), but the
// last transactions before a power loss may be rolled back (the database stays consistent). The WAL file beside
// the database (FILE-wal) holds committed transactions until a checkpoint: copy both, or neither. One process
// writes a store at a time (an advisory lock on FILE.lock, dropped by the kernel when the process dies); readers
// may read it meanwhile.
//
// Versions. Version 1 had no worlds table (update() rewrote keyframes.world, which made SQLite read each moved
// row's whole cloud). A version-1 store is read as it is; open() gives it the worlds table and version 2 (one
// transaction; no row changes), after which a slict that reads only version 1 refuses it.
//
// Opening. A file that is not an SQLite database, an SQLite database that is not a slict keyframe store, one of
// another schema version (not 1 or 2), or one whose pages fail SQLite's quick_check is an error naming the file and the
// problem, and the file is never written. read_keyframe_store() salvages what it can from such a file (see there).
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "slict/interfaces/correction.hpp"
#include "slict/interfaces/delivery_options.hpp"
#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"

namespace slict::mapping {

inline constexpr int kKeyframeStoreVersion = 2;

/// One stored keyframe: as the odometry made it (id, stamp, frame, T_world_body = its pose in that frame, cloud,
/// robot) and where the store's owner has it now.
struct StoredKeyframe {
  Keyframe keyframe;
  Pose T_world_body;  // current world pose (the owner's corrections applied)
};

/// What a read found: every intact keyframe (in the order they were stored), each robot's correction, the meta
/// values, and what could not be read.
struct StoreContents {
  std::vector<StoredKeyframe> keyframes;
  std::map<uint32_t, Correction> corrections;
  std::map<std::string, int64_t> meta;
  std::vector<std::string> problems;  // rows skipped (checksum, decoding) or a scan cut short by corruption
};

class KeyframeStore {
 public:
  /// Opens FILE for writing, creating it (and a store in it) when absent or empty. Errors as the header says.
  static Result<KeyframeStore> open(const std::string& path, StoreSyncPolicy sync = StoreSyncPolicy::kFull);
  KeyframeStore(KeyframeStore&&) noexcept;
  KeyframeStore& operator=(KeyframeStore&&) noexcept;
  ~KeyframeStore();

  /// Stores a keyframe (its cloud must not be null) with its current world pose, in one transaction. A (robot, id)
  /// stored before is an error and changes nothing.
  Status put(const Keyframe& keyframe, const Pose& T_world_body);
  bool contains(uint32_t robot, uint64_t id) const;
  size_t size() const;
  /// New world poses of keyframes of `robot` and (when given) the correction that moved them, in one transaction:
  /// a crash leaves either all of it or none. An id not stored is an error and changes nothing.
  Status update(uint32_t robot, const std::vector<KeyframePose>& world_poses, const Correction* correction);
  /// The clouds of keyframes `ids` of `robot` as put() stored them (body frame, frame_id "body"), in the order
  /// of `ids`, read in one transaction (one batch for the many keyframes a correction moves); each row's
  /// checksum is checked. An id not stored, or a damaged row, is an error naming it.
  Result<std::vector<std::shared_ptr<const PointCloud>>> clouds(uint32_t robot, std::span<const uint64_t> ids) const;
  Status set_meta(const std::string& key, int64_t value);
  /// Everything stored (as read_keyframe_store()).
  Result<StoreContents> load() const;
  const std::string& path() const;

 private:
  struct Impl;
  explicit KeyframeStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Reads FILE without writing to it. A file that is not a slict store of version 1 or 2 is an error (as open()).
/// A damaged one (quick_check fails, a row's checksum does not match, a scan stops at a corrupt page) is read as
/// far as SQLite can: the intact rows are returned and every problem is listed in `problems`.
Result<StoreContents> read_keyframe_store(const std::string& path);

/// What salvage_keyframe_store() copied, and what it could not.
struct SalvageSummary {
  size_t keyframes = 0, corrections = 0, meta = 0;
  std::vector<std::string> problems;  // read_keyframe_store()'s: the rows lost
};

/// Copies what read_keyframe_store(damaged) reads (every intact keyframe at its stored world pose, in the order
/// stored; each robot's correction; the meta values) into a new store `out` (absent or empty; an existing store
/// or any other file is an error and is not touched). `damaged` is only read. A server or slict_remap can then
/// start on `out`; `problems` says what is missing from it.
Result<SalvageSummary> salvage_keyframe_store(const std::string& damaged, const std::string& out);

/// How many keyframes FILE holds (read-only; works while a writer has it open).
Result<uint64_t> stored_keyframe_count(const std::string& path);

/// Ok when FILE is a slict keyframe store of version 1 or 2 (or does not exist); the error names what it is not.
Status check_keyframe_store(const std::string& path);

/// Removes a store (FILE, FILE-wal, FILE-shm, FILE.lock) when check_keyframe_store() says it is one, no process
/// has it open for writing (its lock), read_keyframe_store() finds no damage and, with `required_meta`, its meta
/// table has that key (the mark of the program that may replace it). Otherwise the error says which and nothing
/// is removed: a store is never deleted unseen.
Status remove_keyframe_store(const std::string& path, const std::string& required_meta = "");

}  // namespace slict::mapping
