#pragma once
// A keyframe store on disk: what the map server persists and what slict_remap rebuilds a map from.
//
//   STORE/index.txt            one line per keyframe: "<id> <t> <x> <y> <z> <qx> <qy> <qz> <qw>"
//                              (the id, then a TUM line: stamp in seconds with nine decimals, T_world_body);
//                              '#' comments; appended and flushed after each keyframe's cloud is in place
//   STORE/clouds/<id>.kf       the keyframe's deskewed cloud in the body frame (format below)
//
// Cloud file (little-endian): magic "SLKF", u32 version = 1, u64 id, i64 stamp ns, u64 point count, then
// per point 24 bytes: f32 x, y, z, intensity, i32 dt_ns, u16 ring, u8 lidar_id, u8 zero. A cloud is
// written to a temporary name and renamed, so a crash never leaves a half cloud under its final name.
//
// Robust to truncation: a last index line cut short (no newline, or unparsable) is dropped and
// reported (`truncated_tail`); an index line whose cloud file is missing is reported too; a cloud file
// shorter than its header says is an error naming the file and the byte offsets.
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "slict/interfaces/status.hpp"
#include "slict/interfaces/types.hpp"

namespace slict::mapping {

struct KeyframeStoreEntry {
  uint64_t id = 0;
  Time stamp;
  Pose T_world_body;
};

struct KeyframeStoreIndex {
  std::vector<KeyframeStoreEntry> entries;  // in the order written
  bool truncated_tail = false;              // the last line was cut short and was dropped
  uint64_t valid_bytes = 0;                 // length of the index up to the end of its last whole line
  std::vector<uint64_t> missing_clouds;     // entries without a cloud file (kept in `entries`)
};

class KeyframeStoreWriter {
 public:
  /// Opens STORE for appending (creating it and clouds/ when absent). Ids already in its index are
  /// remembered, so appending one again is an error. A cut-short last index line is removed first (its
  /// keyframe counts as not stored).
  static Result<KeyframeStoreWriter> open(const std::string& dir);
  KeyframeStoreWriter(KeyframeStoreWriter&&) noexcept;
  KeyframeStoreWriter& operator=(KeyframeStoreWriter&&) noexcept;
  ~KeyframeStoreWriter();

  /// Writes the cloud file, then appends and flushes the index line. The cloud must not be null.
  Status append(const Keyframe& keyframe);

 private:
  struct Impl;
  explicit KeyframeStoreWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Reads STORE/index.txt (see above for what is tolerated). Duplicate ids are an error.
Result<KeyframeStoreIndex> read_keyframe_store_index(const std::string& dir);
/// Reads STORE/clouds/<id>.kf; checks the magic, version, id and size.
Result<PointCloud> read_keyframe_cloud(const std::string& dir, uint64_t id);
/// Path of a keyframe's cloud file in STORE.
std::string keyframe_cloud_path(const std::string& dir, uint64_t id);

}  // namespace slict::mapping
