#include "slict/mapping/keyframe_store.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <utility>

#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <fstream>
#include <set>

namespace slict::mapping {
namespace {

namespace fs = std::filesystem;

static_assert(std::endian::native == std::endian::little, "the store's records are little-endian");

constexpr int64_t kApplicationId = 0x534C4B53;  // "SLKS"
constexpr size_t kPointBytes = 24;
constexpr size_t kPoseBytes = 7 * sizeof(double);

const char* const kSchema =
    "CREATE TABLE keyframes(robot INTEGER NOT NULL, id INTEGER NOT NULL, stamp_ns INTEGER NOT NULL,"
    " epoch INTEGER NOT NULL, first_epoch BLOB NOT NULL, pose BLOB NOT NULL, world BLOB NOT NULL,"
    " points INTEGER NOT NULL, cloud BLOB NOT NULL, crc INTEGER NOT NULL, world_crc INTEGER NOT NULL,"
    " arrival INTEGER NOT NULL,"
    " PRIMARY KEY(robot, id)) WITHOUT ROWID;"
    "CREATE TABLE corrections(robot INTEGER PRIMARY KEY, sequence INTEGER NOT NULL, data BLOB NOT NULL,"
    " crc INTEGER NOT NULL);"
    "CREATE TABLE meta(key TEXT PRIMARY KEY, value INTEGER NOT NULL);";
/// Version 1 had no `worlds` table (a correction rewrote keyframes.world, which made SQLite read the row's
/// whole cloud for each keyframe moved); read as it is, and given the table when opened for writing. A new
/// store gets it after kSchema.
constexpr int kOldestVersion = 1;
const char* const kWorldsTable =
    "CREATE TABLE IF NOT EXISTS worlds(robot INTEGER NOT NULL, id INTEGER NOT NULL, world BLOB NOT NULL,"
    " world_crc INTEGER NOT NULL, PRIMARY KEY(robot, id)) WITHOUT ROWID;";

// ---- little binary records --------------------------------------------------------------------------------

void put_bytes(std::string& out, const void* p, size_t n) { out.append(static_cast<const char*>(p), n); }
template <class T>
void put_value(std::string& out, T v) { put_bytes(out, &v, sizeof(T)); }

void put_pose(std::string& out, const Pose& T) {
  const double v[7] = {T.p.x(), T.p.y(), T.p.z(), T.q.x(), T.q.y(), T.q.z(), T.q.w()};
  put_bytes(out, v, sizeof(v));
}

/// Reads fixed-size values from a byte range; `ok` turns false at the first read past its end.
struct Cursor {
  const char* p;
  size_t left;
  bool ok = true;
  template <class T>
  T get() {
    T v{};
    if (left < sizeof(T)) {
      ok = false;
      return v;
    }
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
    left -= sizeof(T);
    return v;
  }
  Pose pose() {
    double v[7];
    for (double& x : v) x = get<double>();
    Pose T;
    T.p = {v[0], v[1], v[2]};
    T.q = Eigen::Quaterniond(v[6], v[3], v[4], v[5]);
    return T;
  }
};

std::string pose_bytes(const Pose& T) {
  std::string s;
  put_pose(s, T);
  return s;
}

std::string cloud_bytes(const PointCloud& cloud) {
  std::string out;
  out.reserve(cloud.size() * kPointBytes);
  for (const Point& p : cloud.points) {
    put_value(out, p.x);
    put_value(out, p.y);
    put_value(out, p.z);
    put_value(out, p.intensity);
    put_value(out, p.dt_ns);
    put_value(out, p.ring);
    put_value(out, p.lidar_id);
    put_value(out, uint8_t{0});
  }
  return out;
}

PointCloud decode_cloud(const char* data, size_t points, Time stamp) {
  PointCloud cloud;
  cloud.stamp = stamp;
  cloud.frame_id = "body";
  cloud.points.resize(points);
  Cursor c{data, points * kPointBytes};
  for (Point& p : cloud.points) {
    p.x = c.get<float>();
    p.y = c.get<float>();
    p.z = c.get<float>();
    p.intensity = c.get<float>();
    p.dt_ns = c.get<int32_t>();
    p.ring = c.get<uint16_t>();
    p.lidar_id = c.get<uint8_t>();
    (void)c.get<uint8_t>();
  }
  return cloud;
}

std::string correction_bytes(const Correction& c) {
  std::string out;
  put_value(out, c.robot_id);
  put_value(out, c.sequence);
  put_value(out, c.epoch);
  put_pose(out, c.T_first_epoch);
  put_pose(out, c.T_world_epoch);
  put_value(out, static_cast<uint64_t>(c.poses.size()));
  for (const KeyframePose& k : c.poses) {
    put_value(out, k.id);
    put_pose(out, k.T_world_body);
  }
  return out;
}

Result<Correction> decode_correction(const std::string& bytes) {
  Cursor in{bytes.data(), bytes.size()};
  Correction c;
  c.robot_id = in.get<uint32_t>();
  c.sequence = in.get<uint64_t>();
  c.epoch = in.get<uint32_t>();
  c.T_first_epoch = in.pose();
  c.T_world_epoch = in.pose();
  const auto n = in.get<uint64_t>();
  if (!in.ok || n > in.left / (sizeof(uint64_t) + kPoseBytes)) {
    return make_error(ErrorCode::kCorrupt, "correction record of " + std::to_string(bytes.size()) + " bytes is cut short");
  }
  c.poses.resize(n);
  for (KeyframePose& k : c.poses) {
    k.id = in.get<uint64_t>();
    k.T_world_body = in.pose();
  }
  if (!in.ok || in.left != 0) return make_error(ErrorCode::kCorrupt, "correction record has a wrong length");
  return c;
}

uint32_t crc_of(std::initializer_list<std::string_view> parts) {
  uLong crc = crc32(0L, Z_NULL, 0);
  for (std::string_view s : parts) crc = crc32(crc, reinterpret_cast<const Bytef*>(s.data()), static_cast<uInt>(s.size()));
  return static_cast<uint32_t>(crc);
}

uint32_t keyframe_crc(int64_t stamp_ns, int64_t epoch, const std::string& first, const std::string& pose,
                      const std::string& cloud) {
  std::string head;
  put_value(head, stamp_ns);
  put_value(head, epoch);
  return crc_of({head, first, pose, cloud});
}

// ---- SQLite -----------------------------------------------------------------------------------------------

struct DbCloser {
  void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
};
using Db = std::unique_ptr<sqlite3, DbCloser>;

struct StmtFinalizer {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Stmt = std::unique_ptr<sqlite3_stmt, StmtFinalizer>;

Error db_error(sqlite3* db, const std::string& path, const std::string& what) {
  const int code = sqlite3_errcode(db);
  ErrorCode ec = ErrorCode::kIo;
  if (code == SQLITE_CORRUPT || code == SQLITE_NOTADB) ec = ErrorCode::kCorrupt;
  std::string message = path + ": " + what + ": " + sqlite3_errmsg(db);
  if (code == SQLITE_BUSY || code == SQLITE_LOCKED) message += " (the store is in use by another process)";
  return make_error(ec, message);
}

Result<Stmt> prepare(sqlite3* db, const std::string& path, const char* sql) {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &s, nullptr) != SQLITE_OK) return db_error(db, path, std::string("cannot prepare '") + sql + "'");
  return Stmt(s);
}

Status exec(sqlite3* db, const std::string& path, const char* sql) {
  if (sqlite3_exec(db, sql, nullptr, nullptr, nullptr) != SQLITE_OK) return db_error(db, path, sql);
  return ok_status();
}

std::string blob(sqlite3_stmt* s, int column) {
  const void* p = sqlite3_column_blob(s, column);
  const int n = sqlite3_column_bytes(s, column);
  return p == nullptr ? std::string() : std::string(static_cast<const char*>(p), static_cast<size_t>(n));
}

void bind_blob(sqlite3_stmt* s, int index, const std::string& bytes) {
  sqlite3_bind_blob64(s, index, bytes.data(), bytes.size(), SQLITE_TRANSIENT);
}

Result<Db> open_db(const std::string& path, int flags) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  Db db(raw);
  if (rc != SQLITE_OK) {
    if (!db) return make_error(ErrorCode::kIo, path + ": cannot open (out of memory)");
    return db_error(db.get(), path, "cannot open");
  }
  sqlite3_extended_result_codes(db.get(), 0);
  sqlite3_busy_timeout(db.get(), 2000);
  return db;
}

uint32_t big_endian_u32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

/// The checks of the header comment, from the file's 100-byte SQLite header (magic, user_version at offset 60,
/// application_id at 68), so that they hold for a file whose pages SQLite can no longer read.
Status check_identity(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kIo, path + ": cannot open");
  unsigned char header[100] = {};
  in.read(reinterpret_cast<char*>(header), sizeof(header));
  if (in.gcount() != static_cast<std::streamsize>(sizeof(header)) ||
      std::memcmp(header, "SQLite format 3", 16) != 0) {
    return make_error(ErrorCode::kCorrupt, path + ": not a slict keyframe store (not an SQLite database)");
  }
  const uint32_t version = big_endian_u32(header + 60), app = big_endian_u32(header + 68);
  if (app != kApplicationId) {
    return make_error(ErrorCode::kUnsupported, path + ": not a slict keyframe store (an SQLite database with application_id " +
                                                   std::to_string(app) + ")");
  }
  if (version < static_cast<uint32_t>(kOldestVersion) || version > static_cast<uint32_t>(kKeyframeStoreVersion)) {
    return make_error(ErrorCode::kUnsupported, path + ": keyframe store of schema version " + std::to_string(version) +
                                                   "; this slict reads versions " + std::to_string(kOldestVersion) +
                                                   " to " + std::to_string(kKeyframeStoreVersion));
  }
  return ok_status();
}

/// SQLite's quick_check: the problems it lists (empty when the pages are sound).
std::vector<std::string> quick_check(sqlite3* db, const std::string& path) {
  std::vector<std::string> problems;
  auto s = prepare(db, path, "PRAGMA quick_check");
  if (!s.ok()) return {s.error().message};
  int rc = 0;
  while ((rc = sqlite3_step(s->get())) == SQLITE_ROW) {
    const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(s->get(), 0));
    const std::string line = text ? text : "";
    if (line != "ok") problems.push_back(line);
  }
  if (rc != SQLITE_DONE) problems.push_back(sqlite3_errmsg(db));
  return problems;
}

bool is_empty_file(const std::string& path) {
  std::error_code ec;
  return !fs::exists(path, ec) || fs::file_size(path, ec) == 0;
}

/// `body` in one write transaction: committed when it succeeds, rolled back when it fails.
template <class F>
Status in_transaction(sqlite3* db, const std::string& path, F&& body) {
  SLICT_RETURN_IF_ERROR(exec(db, path, "BEGIN IMMEDIATE"));
  const Status s = body();
  if (!s.ok()) {
    (void)exec(db, path, "ROLLBACK");
    return s;
  }
  return exec(db, path, "COMMIT");
}

Status set_version(sqlite3* db, const std::string& path) {
  return exec(db, path, ("PRAGMA user_version = " + std::to_string(kKeyframeStoreVersion)).c_str());
}

/// A version-1 store gains the `worlds` table (nothing else changes: its rows stay as they are), in one
/// transaction, and a checkpoint puts the new version into the file's header.
Status upgrade_schema(sqlite3* db, const std::string& path) {
  const Status s = in_transaction(db, path, [&]() -> Status {
    SLICT_RETURN_IF_ERROR(exec(db, path, kWorldsTable));
    return set_version(db, path);
  });
  if (s.ok()) (void)exec(db, path, "PRAGMA wal_checkpoint(TRUNCATE)");
  return s;
}

Status create_schema(sqlite3* db, const std::string& path) {
  // 64 kB pages (before the first table: fixed from then on): a cloud of 360 kB spans 6 overflow pages instead
  // of 90, each of which SQLite reads with its own pread, so reading clouds back costs a ninth.
  SLICT_RETURN_IF_ERROR(exec(db, path, "PRAGMA page_size = 65536"));
  return in_transaction(db, path, [&]() -> Status {
    SLICT_RETURN_IF_ERROR(exec(db, path, kSchema));
    SLICT_RETURN_IF_ERROR(exec(db, path, kWorldsTable));
    SLICT_RETURN_IF_ERROR(exec(db, path, ("PRAGMA application_id = " + std::to_string(kApplicationId)).c_str()));
    return set_version(db, path);
  });
}

/// Runs `sql` and hands every row to `row`; a failure to prepare, or a scan cut short by a damaged page, is
/// listed in `problems` (the rows before it were handed on).
template <class F>
void scan(sqlite3* db, const std::string& path, const char* sql, const char* what, std::vector<std::string>& problems,
          F&& row) {
  auto s = prepare(db, path, sql);
  if (!s.ok()) {
    problems.push_back(s.error().message);
    return;
  }
  int rc = 0;
  while ((rc = sqlite3_step(s->get())) == SQLITE_ROW) row(s->get());
  if (rc != SQLITE_DONE) problems.push_back(path + ": reading " + what + " stopped: " + sqlite3_errmsg(db));
}

/// The store has a `worlds` table (version 2 on; a version-1 store opened read-only has none).
bool has_worlds(sqlite3* db, const std::string& path) {
  auto s = prepare(db, path, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'worlds'");
  return s.ok() && sqlite3_step(s->get()) == SQLITE_ROW;
}

using Worlds = std::map<std::pair<uint32_t, uint64_t>, std::optional<Pose>>;  // nullopt: a damaged row

/// The world poses corrections gave keyframes since they were stored (the `worlds` table), checked.
Worlds read_worlds(sqlite3* db, const std::string& path, std::vector<std::string>& problems) {
  Worlds out;
  if (!has_worlds(db, path)) return out;
  scan(db, path, "SELECT robot, id, world, world_crc FROM worlds", "worlds", problems, [&](sqlite3_stmt* st) {
    const std::pair<uint32_t, uint64_t> key{static_cast<uint32_t>(sqlite3_column_int64(st, 0)),
                                            static_cast<uint64_t>(sqlite3_column_int64(st, 1))};
    const std::string world = blob(st, 2);
    if (world.size() != kPoseBytes || crc_of({world}) != static_cast<uint32_t>(sqlite3_column_int64(st, 3))) {
      out[key] = std::nullopt;
      return;
    }
    out[key] = Cursor{world.data(), world.size()}.pose();
  });
  return out;
}

/// One keyframe row; nothing (and a problem listed) when its checksum or layout is wrong. With `decode` false the
/// row is only checked (nothing is returned for an intact one either): what a check of a whole store needs.
/// Its world pose is its row in `worlds` when it has one (a damaged one skips the keyframe too).
std::optional<StoredKeyframe> keyframe_row(sqlite3_stmt* st, const Worlds& worlds, std::vector<std::string>& problems,
                                           bool decode = true) {
  const auto robot = static_cast<uint32_t>(sqlite3_column_int64(st, 0));
  const auto id = static_cast<uint64_t>(sqlite3_column_int64(st, 1));
  const int64_t stamp_ns = sqlite3_column_int64(st, 2), epoch = sqlite3_column_int64(st, 3);
  const std::string first = blob(st, 4), pose = blob(st, 5), world = blob(st, 6), cloud = blob(st, 8);
  const auto points = static_cast<uint64_t>(sqlite3_column_int64(st, 7));
  const auto crc = static_cast<uint32_t>(sqlite3_column_int64(st, 9));
  const auto world_crc = static_cast<uint32_t>(sqlite3_column_int64(st, 10));
  const std::string which = "keyframe " + std::to_string(id) + " of robot " + std::to_string(robot);
  if (first.size() != kPoseBytes || pose.size() != kPoseBytes || world.size() != kPoseBytes ||
      cloud.size() != points * kPointBytes) {
    problems.push_back(which + ": a field has the wrong length (skipped)");
    return std::nullopt;
  }
  if (keyframe_crc(stamp_ns, epoch, first, pose, cloud) != crc || crc_of({world}) != world_crc) {
    problems.push_back(which + ": checksum mismatch (skipped)");
    return std::nullopt;
  }
  const auto moved = worlds.find({robot, id});
  if (moved != worlds.end() && !moved->second) {
    problems.push_back(which + ": its corrected world pose has a checksum or length mismatch (skipped)");
    return std::nullopt;
  }
  if (!decode) return std::nullopt;
  StoredKeyframe k;
  k.keyframe.id = id;
  k.keyframe.robot_id = robot;
  k.keyframe.stamp = Time::from_ns(stamp_ns);
  k.keyframe.frame.epoch = static_cast<uint32_t>(epoch);
  k.keyframe.frame.T_first_epoch = Cursor{first.data(), first.size()}.pose();
  k.keyframe.T_world_body = Cursor{pose.data(), pose.size()}.pose();
  k.T_world_body = moved != worlds.end() ? *moved->second : Cursor{world.data(), world.size()}.pose();
  k.keyframe.cloud_body = std::make_shared<const PointCloud>(decode_cloud(cloud.data(), points, k.keyframe.stamp));
  return k;
}

/// Every keyframe row SQLite can read, in key order (no sort: a damaged page stops the scan, not the whole read),
/// then ordered by arrival. With `keep` false the rows are checked only (out.keyframes stays empty).
void read_keyframes(sqlite3* db, const std::string& path, StoreContents& out, bool keep) {
  std::vector<std::pair<int64_t, StoredKeyframe>> rows;  // arrival, keyframe
  const Worlds worlds = read_worlds(db, path, out.problems);
  scan(db, path,
       "SELECT robot, id, stamp_ns, epoch, first_epoch, pose, world, points, cloud, crc, world_crc, arrival FROM keyframes",
       "keyframes", out.problems, [&](sqlite3_stmt* st) {
         if (auto k = keyframe_row(st, worlds, out.problems, keep)) rows.emplace_back(sqlite3_column_int64(st, 11), std::move(*k));
       });
  std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [arrival, k] : rows) out.keyframes.push_back(std::move(k));
}

void read_corrections(sqlite3* db, const std::string& path, StoreContents& out) {
  scan(db, path, "SELECT robot, data, crc FROM corrections ORDER BY robot", "corrections", out.problems,
       [&](sqlite3_stmt* st) {
         const auto robot = static_cast<uint32_t>(sqlite3_column_int64(st, 0));
         const std::string data = blob(st, 1);
         auto c = decode_correction(data);
         if (crc_of({data}) != static_cast<uint32_t>(sqlite3_column_int64(st, 2)) || !c.ok() || c->robot_id != robot) {
           out.problems.push_back("correction of robot " + std::to_string(robot) + ": checksum or layout wrong (skipped)");
           return;
         }
         out.corrections[robot] = std::move(*c);
       });
}

void read_meta(sqlite3* db, const std::string& path, StoreContents& out) {
  scan(db, path, "SELECT key, value FROM meta", "meta", out.problems, [&](sqlite3_stmt* st) {
    const auto* key = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    out.meta[key ? key : ""] = sqlite3_column_int64(st, 1);
  });
}

StoreContents read_all(sqlite3* db, const std::string& path, bool keyframes = true) {
  StoreContents out;
  read_keyframes(db, path, out, keyframes);
  read_corrections(db, path, out);
  read_meta(db, path, out);
  return out;
}

/// One writer per store: an advisory lock on FILE.lock (flock; the kernel drops it when the process dies, so
/// a killed writer never blocks its successor), so a second process gets a clear "in use" error.
class WriterLock {
 public:
  WriterLock() = default;
  static Result<WriterLock> take(const std::string& path) {
    const std::string name = path + ".lock";
    WriterLock l;
    l.fd_ = ::open(name.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (l.fd_ < 0) return make_error(ErrorCode::kIo, name + ": cannot open: " + std::strerror(errno));
    if (::flock(l.fd_, LOCK_EX | LOCK_NB) != 0) {
      return make_error(ErrorCode::kIo, path + ": the store is in use by another process (" + name + " is locked)");
    }
    return l;
  }
  WriterLock(WriterLock&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  WriterLock& operator=(WriterLock&& o) noexcept {
    std::swap(fd_, o.fd_);
    return *this;
  }
  ~WriterLock() {
    if (fd_ >= 0) ::close(fd_);
  }

 private:
  int fd_ = -1;
};

}  // namespace

struct KeyframeStore::Impl {
  std::string path;
  WriterLock lock;  // released after the database is closed (members go in reverse order)
  Db db;
  Stmt insert, update_world, put_correction, put_meta, select_cloud;
  std::set<std::pair<uint32_t, uint64_t>> ids;

  Status step(sqlite3_stmt* s, const std::string& what) {
    const int rc = sqlite3_step(s);
    sqlite3_reset(s);
    sqlite3_clear_bindings(s);
    if (rc != SQLITE_DONE) return db_error(db.get(), path, what);
    return ok_status();
  }
};

KeyframeStore::KeyframeStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
KeyframeStore::KeyframeStore(KeyframeStore&&) noexcept = default;
KeyframeStore& KeyframeStore::operator=(KeyframeStore&&) noexcept = default;
KeyframeStore::~KeyframeStore() = default;

Result<KeyframeStore> KeyframeStore::open(const std::string& path, StoreSyncPolicy sync) {
  const bool fresh = is_empty_file(path);
  if (!fresh) SLICT_RETURN_IF_ERROR(check_identity(path));  // before SQLite touches the file
  SLICT_ASSIGN_OR_RETURN(WriterLock lock, WriterLock::take(path));
  SLICT_ASSIGN_OR_RETURN(Db db, open_db(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE));
  sqlite3* d = db.get();
  if (fresh) {
    // In the rollback journal, before WAL: the header (application_id, version) is then in the file itself.
    SLICT_RETURN_IF_ERROR(create_schema(d, path));
  } else {
    const auto problems = quick_check(d, path);
    if (!problems.empty()) {
      return make_error(ErrorCode::kCorrupt, path + ": the keyframe store is damaged (" + problems.front() +
                                                 "); it is left as it is: slict_remap --keyframes FILE --salvage NEW copies its intact rows into a new store");
    }
    if (!has_worlds(d, path)) SLICT_RETURN_IF_ERROR(upgrade_schema(d, path));
  }
  {
    SLICT_ASSIGN_OR_RETURN(Stmt wal, prepare(d, path, "PRAGMA journal_mode = WAL"));
    if (sqlite3_step(wal.get()) != SQLITE_ROW) return db_error(d, path, "cannot switch to the WAL journal");
    const auto* mode = reinterpret_cast<const char*>(sqlite3_column_text(wal.get(), 0));
    if (mode == nullptr || std::string(mode) != "wal") return make_error(ErrorCode::kIo, path + ": the WAL journal is not available");
  }
  SLICT_RETURN_IF_ERROR(exec(d, path, sync == StoreSyncPolicy::kFull ? "PRAGMA synchronous = FULL" : "PRAGMA synchronous = NORMAL"));
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  SLICT_ASSIGN_OR_RETURN(impl->insert, prepare(d, path,
                                               "INSERT INTO keyframes(robot, id, stamp_ns, epoch, first_epoch, pose, world,"
                                               " points, cloud, crc, world_crc, arrival) VALUES(?,?,?,?,?,?,?,?,?,?,?,?)"));
  SLICT_ASSIGN_OR_RETURN(impl->update_world,
                         prepare(d, path, "INSERT OR REPLACE INTO worlds(robot, id, world, world_crc) VALUES(?,?,?,?)"));
  SLICT_ASSIGN_OR_RETURN(impl->put_correction,
                         prepare(d, path, "INSERT OR REPLACE INTO corrections(robot, sequence, data, crc) VALUES(?,?,?,?)"));
  SLICT_ASSIGN_OR_RETURN(impl->put_meta, prepare(d, path, "INSERT OR REPLACE INTO meta(key, value) VALUES(?,?)"));
  SLICT_ASSIGN_OR_RETURN(impl->select_cloud,
                         prepare(d, path, "SELECT stamp_ns, epoch, first_epoch, pose, points, cloud, crc FROM keyframes"
                                          " WHERE robot = ? AND id = ?"));
  SLICT_ASSIGN_OR_RETURN(Stmt ids, prepare(d, path, "SELECT robot, id FROM keyframes"));
  int rc = 0;
  while ((rc = sqlite3_step(ids.get())) == SQLITE_ROW) {
    impl->ids.emplace(static_cast<uint32_t>(sqlite3_column_int64(ids.get(), 0)),
                      static_cast<uint64_t>(sqlite3_column_int64(ids.get(), 1)));
  }
  if (rc != SQLITE_DONE) return db_error(d, path, "cannot list the stored keyframes");
  impl->db = std::move(db);
  impl->lock = std::move(lock);
  return KeyframeStore(std::move(impl));
}

Status KeyframeStore::put(const Keyframe& kf, const Pose& T_world_body) {
  Impl& m = *impl_;
  const std::string which = m.path + ": keyframe " + std::to_string(kf.id) + " of robot " + std::to_string(kf.robot_id);
  if (!kf.cloud_body) return make_error(ErrorCode::kInvalidArgument, which + ": no cloud");
  if (kf.id > static_cast<uint64_t>(INT64_MAX)) return make_error(ErrorCode::kInvalidArgument, which + ": id beyond 2^63");
  if (m.ids.count({kf.robot_id, kf.id}) != 0) return make_error(ErrorCode::kInvalidArgument, which + " is already stored");
  const int64_t epoch = kf.frame.epoch;
  const std::string first = pose_bytes(kf.frame.T_first_epoch), pose = pose_bytes(kf.T_world_body);
  const std::string world = pose_bytes(T_world_body), cloud = cloud_bytes(*kf.cloud_body);
  sqlite3_stmt* s = m.insert.get();
  sqlite3_bind_int64(s, 1, kf.robot_id);
  sqlite3_bind_int64(s, 2, static_cast<int64_t>(kf.id));
  sqlite3_bind_int64(s, 3, kf.stamp.ns());
  sqlite3_bind_int64(s, 4, epoch);
  bind_blob(s, 5, first);
  bind_blob(s, 6, pose);
  bind_blob(s, 7, world);
  sqlite3_bind_int64(s, 8, static_cast<int64_t>(kf.cloud_body->size()));
  bind_blob(s, 9, cloud);
  sqlite3_bind_int64(s, 10, keyframe_crc(kf.stamp.ns(), epoch, first, pose, cloud));
  sqlite3_bind_int64(s, 11, crc_of({world}));
  sqlite3_bind_int64(s, 12, static_cast<int64_t>(m.ids.size()));
  SLICT_RETURN_IF_ERROR(m.step(s, "cannot store keyframe " + std::to_string(kf.id)));
  m.ids.emplace(kf.robot_id, kf.id);
  return ok_status();
}

bool KeyframeStore::contains(uint32_t robot, uint64_t id) const { return impl_->ids.count({robot, id}) != 0; }
size_t KeyframeStore::size() const { return impl_->ids.size(); }
const std::string& KeyframeStore::path() const { return impl_->path; }

Status KeyframeStore::update(uint32_t robot, const std::vector<KeyframePose>& world_poses, const Correction* correction) {
  Impl& m = *impl_;
  for (const KeyframePose& k : world_poses) {
    if (!contains(robot, k.id)) {
      return make_error(ErrorCode::kNotFound, m.path + ": keyframe " + std::to_string(k.id) + " of robot " +
                                                  std::to_string(robot) + " is not stored");
    }
  }
  return in_transaction(m.db.get(), m.path, [&]() -> Status {
    for (const KeyframePose& k : world_poses) {
      const std::string world = pose_bytes(k.T_world_body);
      sqlite3_stmt* st = m.update_world.get();
      sqlite3_bind_int64(st, 1, robot);
      sqlite3_bind_int64(st, 2, static_cast<int64_t>(k.id));
      bind_blob(st, 3, world);
      sqlite3_bind_int64(st, 4, crc_of({world}));
      SLICT_RETURN_IF_ERROR(m.step(st, "cannot update keyframe " + std::to_string(k.id)));
    }
    if (correction == nullptr) return ok_status();
    const std::string data = correction_bytes(*correction);
    sqlite3_stmt* st = m.put_correction.get();
    sqlite3_bind_int64(st, 1, robot);
    sqlite3_bind_int64(st, 2, static_cast<int64_t>(correction->sequence));
    bind_blob(st, 3, data);
    sqlite3_bind_int64(st, 4, crc_of({data}));
    return m.step(st, "cannot store correction " + std::to_string(correction->sequence));
  });
}

Result<std::vector<std::shared_ptr<const PointCloud>>> KeyframeStore::clouds(uint32_t robot,
                                                                             std::span<const uint64_t> ids) const {
  Impl& m = *impl_;
  sqlite3* d = m.db.get();
  std::vector<std::shared_ptr<const PointCloud>> out;
  out.reserve(ids.size());
  SLICT_RETURN_IF_ERROR(exec(d, m.path, "BEGIN"));  // one read transaction: one snapshot, one lock
  sqlite3_stmt* st = m.select_cloud.get();
  Status s = ok_status();
  for (const uint64_t id : ids) {
    const std::string which = m.path + ": keyframe " + std::to_string(id) + " of robot " + std::to_string(robot);
    sqlite3_bind_int64(st, 1, robot);
    sqlite3_bind_int64(st, 2, static_cast<int64_t>(id));
    const int rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
      const int64_t stamp_ns = sqlite3_column_int64(st, 0), epoch = sqlite3_column_int64(st, 1);
      const std::string first = blob(st, 2), pose = blob(st, 3), cloud = blob(st, 5);
      const auto points = static_cast<uint64_t>(sqlite3_column_int64(st, 4));
      if (cloud.size() != points * kPointBytes ||
          keyframe_crc(stamp_ns, epoch, first, pose, cloud) != static_cast<uint32_t>(sqlite3_column_int64(st, 6))) {
        s = make_error(ErrorCode::kCorrupt, which + ": checksum or length mismatch");
      } else {
        out.push_back(std::make_shared<const PointCloud>(decode_cloud(cloud.data(), points, Time::from_ns(stamp_ns))));
      }
    } else if (rc == SQLITE_DONE) {
      s = make_error(ErrorCode::kNotFound, which + " is not stored");
    } else {
      s = db_error(d, m.path, "cannot read keyframe " + std::to_string(id));
    }
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    if (!s.ok()) break;
  }
  (void)exec(d, m.path, "COMMIT");
  if (!s.ok()) return s.error();
  return out;
}

Status KeyframeStore::set_meta(const std::string& key, int64_t value) {
  sqlite3_stmt* s = impl_->put_meta.get();
  sqlite3_bind_text(s, 1, key.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(s, 2, value);
  return impl_->step(s, "cannot store " + key);
}

Result<StoreContents> KeyframeStore::load() const {
  StoreContents c = read_all(impl_->db.get(), impl_->path);
  if (!c.problems.empty()) return make_error(ErrorCode::kCorrupt, impl_->path + ": " + c.problems.front());
  return c;
}

namespace {

/// read_keyframe_store(); with `keyframes` false every row is checked but no keyframe is kept (a check of a
/// store of any size in little memory).
Result<StoreContents> read_store(const std::string& path, bool keyframes) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return make_error(ErrorCode::kNotFound, path + ": no keyframe store there");
  SLICT_RETURN_IF_ERROR(check_identity(path));
  SLICT_ASSIGN_OR_RETURN(Db db, open_db(path, SQLITE_OPEN_READONLY));
  // A file shorter than its header says is corrupt to SQLite unless the schema is writable (then it reads the
  // pages the file has); the connection is read-only, so nothing can be written either way.
  (void)exec(db.get(), path, "PRAGMA writable_schema = ON");
  std::vector<std::string> damage = quick_check(db.get(), path);
  StoreContents c = read_all(db.get(), path, keyframes);
  for (std::string& d : damage) c.problems.insert(c.problems.begin(), path + ": " + d);
  return c;
}

}  // namespace

Result<StoreContents> read_keyframe_store(const std::string& path) { return read_store(path, true); }

Result<uint64_t> stored_keyframe_count(const std::string& path) {
  SLICT_RETURN_IF_ERROR(check_identity(path));
  SLICT_ASSIGN_OR_RETURN(Db db, open_db(path, SQLITE_OPEN_READONLY));
  SLICT_ASSIGN_OR_RETURN(Stmt s, prepare(db.get(), path, "SELECT count(*) FROM keyframes"));
  if (sqlite3_step(s.get()) != SQLITE_ROW) return db_error(db.get(), path, "cannot count the keyframes");
  return static_cast<uint64_t>(sqlite3_column_int64(s.get(), 0));
}

Result<SalvageSummary> salvage_keyframe_store(const std::string& damaged, const std::string& out) {
  if (!is_empty_file(out)) {  // the damaged file itself too
    return make_error(ErrorCode::kInvalidArgument, out + ": exists and is not empty: not overwritten (give a new file)");
  }
  SLICT_ASSIGN_OR_RETURN(StoreContents contents, read_keyframe_store(damaged));
  SLICT_ASSIGN_OR_RETURN(KeyframeStore store, KeyframeStore::open(out));
  SalvageSummary summary;
  for (const StoredKeyframe& k : contents.keyframes) {
    SLICT_RETURN_IF_ERROR(store.put(k.keyframe, k.T_world_body));
    ++summary.keyframes;
  }
  for (const auto& [robot, correction] : contents.corrections) {
    SLICT_RETURN_IF_ERROR(store.update(robot, {}, &correction));
    ++summary.corrections;
  }
  for (const auto& [key, value] : contents.meta) {
    SLICT_RETURN_IF_ERROR(store.set_meta(key, value));
    ++summary.meta;
  }
  summary.problems = std::move(contents.problems);
  return summary;
}

Status check_keyframe_store(const std::string& path) {
  if (is_empty_file(path)) return ok_status();
  return check_identity(path);
}

Status remove_keyframe_store(const std::string& path, const std::string& required_meta) {
  SLICT_RETURN_IF_ERROR(check_keyframe_store(path));
  WriterLock lock;  // held while the files go: no writer can open the store in between
  if (!is_empty_file(path)) {
    SLICT_ASSIGN_OR_RETURN(lock, WriterLock::take(path));
    SLICT_ASSIGN_OR_RETURN(StoreContents contents, read_store(path, /*keyframes=*/false));
    if (!contents.problems.empty()) {
      return make_error(ErrorCode::kCorrupt, path + ": the store is damaged (" + contents.problems.front() +
                                                 "): not removed; slict_remap --keyframes FILE --salvage NEW copies its intact rows into a new store");
    }
    if (!required_meta.empty() && contents.meta.count(required_meta) == 0) {
      return make_error(ErrorCode::kUnsupported,
                        path + ": the store has no '" + required_meta + "' mark, so another program wrote it: not removed");
    }
  }
  std::error_code ec;
  for (const std::string& f : {path, path + "-wal", path + "-shm", path + ".lock"}) {
    fs::remove(f, ec);
    if (ec) return make_error(ErrorCode::kIo, "cannot remove " + f + ": " + ec.message());
  }
  return ok_status();
}

}  // namespace slict::mapping
