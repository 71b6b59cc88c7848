// The keyframe store (SQLite): a write-then-read round trip of several robots (exact stamps, frames, poses,
// every point field), world-pose updates with their correction, duplicates refused, a second writer refused; and
// every damaged file: not SQLite, another SQLite database, another schema version, a truncated file, garbage
// pages, a flipped byte inside a cloud. Each is a clear error naming the file, the file is left byte for byte as
// it was, and read_keyframe_store() returns the rows that are intact.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>

#include "slict/mapping/keyframe_store.hpp"

namespace slict::mapping {
namespace {

namespace fs = std::filesystem;

std::string fresh(const std::string& name) {
  const std::string path = std::string(SLICT_TEST_TMP_DIR) + "/keyframe_store_" + name + ".db";
  for (const std::string& f : {path, path + "-wal", path + "-shm", path + ".lock"}) fs::remove(f);
  return path;
}

Keyframe make_keyframe(uint32_t robot, uint64_t id, size_t points) {
  auto cloud = std::make_shared<PointCloud>();
  for (size_t i = 0; i < points; ++i) {
    Point p;
    p.x = 0.25f * static_cast<float>(i);
    p.y = -1.5f + static_cast<float>(id);
    p.z = 3.0f + static_cast<float>(robot);
    p.intensity = static_cast<float>(i % 7);
    p.dt_ns = static_cast<int32_t>(i * 1000) - 50000;
    p.ring = static_cast<uint16_t>(i % 32);
    p.lidar_id = static_cast<uint8_t>(i % 2);
    cloud->points.push_back(p);
  }
  Keyframe kf;
  kf.id = id;
  kf.robot_id = robot;
  kf.stamp = Time::from_ns(1317042272349659964 + static_cast<int64_t>(id) * 100000001);
  kf.T_world_body = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * static_cast<double>(id), Eigen::Vector3d(0, 0.6, 0.8))),
                         Eigen::Vector3d(1.0 / 3.0 + static_cast<double>(id), -2.5, 1e-7));
  if (id % 2 == 1) {
    kf.frame.epoch = 2;
    kf.frame.T_first_epoch = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(0.5, 0, 0));
  }
  kf.cloud_body = cloud;
  return kf;
}

Pose shifted(const Pose& T, double dx) { return Pose(T.q, T.p + Eigen::Vector3d(dx, 0, 0)); }

void expect_same_pose(const Pose& a, const Pose& b) {
  EXPECT_EQ(a.p, b.p);
  EXPECT_EQ(a.q.coeffs(), b.q.coeffs());
}

void expect_same_keyframe(const Keyframe& a, const Keyframe& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.robot_id, b.robot_id);
  EXPECT_EQ(a.stamp, b.stamp);
  EXPECT_EQ(a.frame.epoch, b.frame.epoch);
  expect_same_pose(a.frame.T_first_epoch, b.frame.T_first_epoch);
  expect_same_pose(a.T_world_body, b.T_world_body);
  ASSERT_TRUE(a.cloud_body && b.cloud_body);
  ASSERT_EQ(a.cloud_body->size(), b.cloud_body->size());
  for (size_t i = 0; i < a.cloud_body->size(); ++i) {
    const Point &p = a.cloud_body->points[i], &q = b.cloud_body->points[i];
    EXPECT_TRUE(p.x == q.x && p.y == q.y && p.z == q.z && p.intensity == q.intensity && p.dt_ns == q.dt_ns &&
                p.ring == q.ring && p.lidar_id == q.lidar_id)
        << "point " << i;
  }
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes(static_cast<size_t>(fs::file_size(path)), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return bytes;
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

/// A closed store (its WAL checkpointed into the file) of `count` keyframes of robot 0 with 2000 points each.
std::string make_store(const std::string& name, uint64_t count) {
  const std::string path = fresh(name);
  auto store = KeyframeStore::open(path);
  EXPECT_TRUE(store.ok()) << store.error().message;
  for (uint64_t id = 0; id < count; ++id) {
    const Keyframe kf = make_keyframe(0, id, 2000);
    EXPECT_TRUE(store->put(kf, kf.T_world_body).ok());
  }
  return path;
}

void sql(const std::string& path, const char* statement) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(db, statement, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);
}

/// open() refuses `path` with a message naming it and `what`, and leaves the file as it was.
void expect_refused(const std::string& path, const std::string& what) {
  const std::string before = bytes_of(path);
  auto store = KeyframeStore::open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.error().message.find(path), std::string::npos) << store.error().message;
  EXPECT_NE(store.error().message.find(what), std::string::npos) << store.error().message;
  EXPECT_EQ(bytes_of(path), before) << "the refused file was changed";
}

TEST(KeyframeStore, RoundTripOfSeveralRobotsWithCorrections) {
  const std::string path = fresh("roundtrip");
  std::vector<Keyframe> written;
  {
    auto store = KeyframeStore::open(path);
    ASSERT_TRUE(store.ok()) << store.error().message;
    for (uint32_t robot : {0u, 3u}) {
      for (uint64_t id : {7u, 8u, 9u}) {
        written.push_back(make_keyframe(robot, id, 100 + id));
        ASSERT_TRUE(store->put(written.back(), shifted(written.back().T_world_body, 1.0)).ok());
      }
    }
    auto again = store->put(written[1], written[1].T_world_body);
    ASSERT_FALSE(again.ok());
    EXPECT_NE(again.error().message.find("already stored"), std::string::npos);
    EXPECT_TRUE(store->contains(3, 8));
    EXPECT_FALSE(store->contains(1, 8));
    EXPECT_EQ(store->size(), 6u);
    // A second writer is refused while the first holds the store.
    auto second = KeyframeStore::open(path);
    ASSERT_FALSE(second.ok());
    EXPECT_NE(second.error().message.find("in use by another process"), std::string::npos) << second.error().message;
  }
  Correction c;
  c.robot_id = 3;
  c.sequence = 41;
  c.epoch = 2;
  c.T_first_epoch = written[4].frame.T_first_epoch;
  c.T_world_epoch = shifted(c.T_first_epoch, 0.25);
  c.poses = {{7, shifted(written[3].T_world_body, 2.0)}, {8, shifted(written[4].T_world_body, 2.0)}};
  {
    auto store = KeyframeStore::open(path, StoreSyncPolicy::kNormal);  // appending to an existing store
    ASSERT_TRUE(store.ok()) << store.error().message;
    EXPECT_EQ(store->size(), 6u);
    ASSERT_TRUE(store->update(3, c.poses, &c).ok());
    ASSERT_TRUE(store->set_meta("correction_id_base", int64_t{1} << 50).ok());
    // All or nothing: an unknown id changes nothing.
    EXPECT_FALSE(store->update(0, {{7, Pose()}, {99, Pose()}}, nullptr).ok());
  }
  auto read = read_keyframe_store(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_TRUE(read->problems.empty());
  ASSERT_EQ(read->keyframes.size(), 6u);
  for (size_t i = 0; i < 6; ++i) {
    expect_same_keyframe(read->keyframes[i].keyframe, written[i]);
    const bool moved = written[i].robot_id == 3 && written[i].id != 9;
    expect_same_pose(read->keyframes[i].T_world_body, shifted(written[i].T_world_body, moved ? 2.0 : 1.0));
  }
  ASSERT_EQ(read->corrections.size(), 1u);
  const Correction& back = read->corrections.at(3);
  EXPECT_EQ(back.sequence, 41u);
  EXPECT_EQ(back.epoch, 2u);
  expect_same_pose(back.T_world_epoch, c.T_world_epoch);
  ASSERT_EQ(back.poses.size(), 2u);
  EXPECT_EQ(back.poses[1].id, 8u);
  expect_same_pose(back.poses[1].T_world_body, c.poses[1].T_world_body);
  EXPECT_EQ(read->meta.at("correction_id_base"), int64_t{1} << 50);
  EXPECT_FALSE(read_keyframe_store(path + ".absent").ok());
}

TEST(KeyframeStore, NotAStoreIsRefusedAndLeftAlone) {
  const std::string text = fresh("text");
  write_bytes(text, "id t x y z\n1 0.5 0 0 0 0 0 0 1\n");
  expect_refused(text, "not an SQLite database");
  EXPECT_FALSE(read_keyframe_store(text).ok());

  const std::string other = fresh("other_sqlite");
  sql(other, "CREATE TABLE messages(id INTEGER, data BLOB); INSERT INTO messages VALUES(1, x'00');");
  expect_refused(other, "not a slict keyframe store");
  EXPECT_FALSE(check_keyframe_store(other).ok());
  EXPECT_FALSE(remove_keyframe_store(other).ok());
  EXPECT_TRUE(fs::exists(other));
}

/// remove_keyframe_store(path, mark) fails with an error naming the file and `what`, and the file stays as it was.
void expect_not_removed(const std::string& path, const std::string& mark, const std::string& what) {
  const std::string before = bytes_of(path);
  const Status removed = remove_keyframe_store(path, mark);
  ASSERT_FALSE(removed.ok());
  EXPECT_NE(removed.error().message.find(path), std::string::npos) << removed.error().message;
  EXPECT_NE(removed.error().message.find(what), std::string::npos) << removed.error().message;
  ASSERT_TRUE(fs::exists(path));
  EXPECT_EQ(bytes_of(path), before) << "the store was changed";
}

TEST(KeyframeStore, OnlyAnIntactUnusedStoreWithTheRequiredMarkIsRemoved) {
  // Open in another writer (a running server): refused, and still whole.
  const std::string busy = make_store("remove_busy", 3);
  {
    auto writer = KeyframeStore::open(busy);
    ASSERT_TRUE(writer.ok()) << writer.error().message;
    EXPECT_FALSE(remove_keyframe_store(busy).ok());
    ASSERT_TRUE(fs::exists(busy));
    EXPECT_EQ(writer->size(), 3u);
  }
  EXPECT_EQ(read_keyframe_store(busy)->keyframes.size(), 3u);
  // Damaged (half of it cut off): refused, so that what is intact can still be read.
  const std::string cut = make_store("remove_cut", 40);
  fs::resize_file(cut, fs::file_size(cut) / 2);
  expect_not_removed(cut, "", "damaged");
  // Intact and unused, but without the mark the caller asks for (another program wrote it): refused.
  const std::string unmarked = make_store("remove_unmarked", 2);
  expect_not_removed(unmarked, "written_by_test", "no 'written_by_test' mark");
  // With the mark, and without one asked for: removed with its side files.
  {
    auto store = KeyframeStore::open(unmarked);
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE(store->set_meta("written_by_test", 1).ok());
  }
  EXPECT_TRUE(remove_keyframe_store(unmarked, "written_by_test").ok());
  const std::string plain = make_store("remove_plain", 2);
  EXPECT_TRUE(remove_keyframe_store(plain).ok());
  for (const std::string& p : {unmarked, plain}) {
    for (const std::string& f : {p, p + "-wal", p + "-shm", p + ".lock"}) EXPECT_FALSE(fs::exists(f)) << f;
  }
  // Nothing there: nothing to remove.
  EXPECT_TRUE(remove_keyframe_store(fresh("remove_absent"), "written_by_test").ok());
}

TEST(KeyframeStore, ASalvageCopiesWhatIsIntactIntoANewStoreAServerCanStartOn) {
  // A store with a correction and a meta value, then half of it cut off.
  const std::string damaged = make_store("salvage_damaged", 40);
  Correction c;
  c.robot_id = 0;
  c.sequence = 5;
  c.poses = {{2, Pose()}};
  {
    auto store = KeyframeStore::open(damaged);
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE(store->update(0, c.poses, &c).ok());
    ASSERT_TRUE(store->set_meta("correction_id_base", 77).ok());
  }
  const auto intact = read_keyframe_store(damaged);
  ASSERT_TRUE(intact.ok() && intact->problems.empty());
  fs::resize_file(damaged, fs::file_size(damaged) / 2);
  const std::string before = bytes_of(damaged);
  const auto read = read_keyframe_store(damaged);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_FALSE(read->problems.empty());

  const std::string out = fresh("salvaged");
  auto saved = salvage_keyframe_store(damaged, out);
  ASSERT_TRUE(saved.ok()) << saved.error().message;
  EXPECT_EQ(saved->keyframes, read->keyframes.size());
  EXPECT_GT(saved->keyframes, 0u);
  EXPECT_LT(saved->keyframes, 40u);
  EXPECT_EQ(saved->corrections, read->corrections.size());
  EXPECT_EQ(saved->meta, read->meta.size());
  EXPECT_EQ(saved->problems, read->problems);
  EXPECT_EQ(bytes_of(damaged), before) << "the damaged store was written";
  // The new store is sound: a writer opens it and loads every salvaged row, the same as the damaged file's.
  auto store = KeyframeStore::open(out);
  ASSERT_TRUE(store.ok()) << store.error().message;
  auto loaded = store->load();
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_TRUE(loaded->problems.empty());
  ASSERT_EQ(loaded->keyframes.size(), read->keyframes.size());
  for (size_t i = 0; i < loaded->keyframes.size(); ++i) {
    expect_same_keyframe(loaded->keyframes[i].keyframe, read->keyframes[i].keyframe);
    expect_same_pose(loaded->keyframes[i].T_world_body, read->keyframes[i].T_world_body);
  }
  EXPECT_EQ(loaded->meta, read->meta);
  ASSERT_EQ(loaded->corrections.size(), read->corrections.size());
  for (const auto& [robot, corr] : read->corrections) EXPECT_EQ(loaded->corrections.at(robot).sequence, corr.sequence);

  // An intact store salvages whole: keyframes, the correction and the meta value.
  const std::string whole = make_store("salvage_whole", 3);
  {
    auto w = KeyframeStore::open(whole);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(w->update(0, c.poses, &c).ok());
    ASSERT_TRUE(w->set_meta("correction_id_base", 77).ok());
  }
  const std::string whole_out = fresh("salvaged_whole");
  auto all = salvage_keyframe_store(whole, whole_out);
  ASSERT_TRUE(all.ok()) << all.error().message;
  EXPECT_EQ(all->keyframes, 3u);
  EXPECT_EQ(all->corrections, 1u);
  EXPECT_EQ(all->meta, 1u);
  EXPECT_TRUE(all->problems.empty());
  auto back = read_keyframe_store(whole_out);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->corrections.at(0).sequence, 5u);
  EXPECT_EQ(back->meta.at("correction_id_base"), 77);

  // Never onto an existing file, nor onto the damaged one itself.
  const std::string taken = bytes_of(out);
  EXPECT_FALSE(salvage_keyframe_store(damaged, out).ok());
  EXPECT_EQ(bytes_of(out), taken);
  auto self = salvage_keyframe_store(damaged, damaged);
  ASSERT_FALSE(self.ok());
  EXPECT_EQ(bytes_of(damaged), before);
}

TEST(KeyframeStore, AnotherSchemaVersionIsRefused) {
  for (const int version : {0, kKeyframeStoreVersion + 1}) {
    const std::string path = make_store("version", 2);
    sql(path, ("PRAGMA user_version = " + std::to_string(version)).c_str());
    const std::string what = "schema version " + std::to_string(version) + ";";
    expect_refused(path, what);
    auto read = read_keyframe_store(path);
    ASSERT_FALSE(read.ok());
    EXPECT_NE(read.error().message.find(what), std::string::npos) << read.error().message;
  }
}

TEST(KeyframeStore, AVersionOneStoreIsReadAsItIsAndGainsTheWorldsTableWhenOpenedForWriting) {
  // Version 1 kept a keyframe's corrected world pose in its keyframes row (no worlds table).
  const std::string path = make_store("version1", 3);
  sql(path, "UPDATE keyframes SET world = (SELECT pose FROM keyframes WHERE id = 2), world_crc = (SELECT world_crc "
            "FROM keyframes WHERE id = 2) WHERE id = 0; DROP TABLE worlds; PRAGMA user_version = 1");
  const std::string before = bytes_of(path);
  auto read = read_keyframe_store(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_TRUE(read->problems.empty()) << read->problems.front();
  ASSERT_EQ(read->keyframes.size(), 3u);
  expect_same_pose(read->keyframes[0].T_world_body, make_keyframe(0, 2, 2000).T_world_body);
  EXPECT_TRUE(check_keyframe_store(path).ok());
  EXPECT_EQ(stored_keyframe_count(path).value(), 3u);
  EXPECT_EQ(bytes_of(path), before) << "reading a version-1 store changed it";
  {
    auto store = KeyframeStore::open(path);
    ASSERT_TRUE(store.ok()) << store.error().message;
    const Pose moved = shifted(make_keyframe(0, 1, 2000).T_world_body, 3.0);
    ASSERT_TRUE(store->update(0, {{1, moved}}, nullptr).ok());
    auto loaded = store->load();
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    expect_same_pose(loaded->keyframes[0].T_world_body, make_keyframe(0, 2, 2000).T_world_body);
    expect_same_pose(loaded->keyframes[1].T_world_body, moved);
  }
  // Now version 2 in the file's own header (what an older slict checks, and refuses).
  const std::string now = bytes_of(path);
  ASSERT_GE(now.size(), 64u);
  EXPECT_EQ(static_cast<unsigned char>(now[63]), static_cast<unsigned char>(kKeyframeStoreVersion));
}

/// The integer the query's first row has in its first column (-1 when there is none).
int64_t sql_int(const std::string& path, const char* query) {
  sqlite3* db = nullptr;
  int64_t v = -1;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, query, -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW) {
      v = sqlite3_column_int64(st, 0);
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return v;
}

TEST(KeyframeStore, ACorrectionWritesTheWorldPosesBesideTheKeyframeRowsAndLeavesThoseAsTheyWere) {
  // The keyframes rows (their clouds) stay as put() wrote them: a row rewritten for its world pose made SQLite
  // read its whole cloud, for every keyframe a correction moved.
  const std::string path = make_store("world_only", 40);
  const int64_t rows_before = sql_int(path, "SELECT sum(world_crc) + sum(crc) FROM keyframes");
  auto store = KeyframeStore::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  std::vector<KeyframePose> moved;
  for (uint64_t id = 0; id < 40; ++id) moved.push_back({id, shifted(make_keyframe(0, id, 2000).T_world_body, 0.5)});
  ASSERT_TRUE(store->update(0, moved, nullptr).ok());
  EXPECT_EQ(sql_int(path, "SELECT count(*) FROM worlds"), 40);
  EXPECT_EQ(sql_int(path, "SELECT sum(world_crc) + sum(crc) FROM keyframes"), rows_before);
  ASSERT_TRUE(store->update(0, {moved[3]}, nullptr).ok());  // again: replaced, not added
  EXPECT_EQ(sql_int(path, "SELECT count(*) FROM worlds"), 40);
  auto loaded = store->load();
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  for (uint64_t id = 0; id < 40; ++id) expect_same_pose(loaded->keyframes[id].T_world_body, moved[id].T_world_body);
}

TEST(KeyframeStore, ADamagedCorrectedWorldPoseSkipsThatKeyframeOnly) {
  const std::string path = make_store("damaged_world", 3);
  {
    auto store = KeyframeStore::open(path);
    ASSERT_TRUE(store.ok()) << store.error().message;
    ASSERT_TRUE(store->update(0, {{1, Pose()}, {2, Pose()}}, nullptr).ok());
  }
  sql(path, "UPDATE worlds SET world_crc = world_crc + 1 WHERE id = 1");
  auto read = read_keyframe_store(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->problems.size(), 1u);
  EXPECT_NE(read->problems[0].find("keyframe 1 of robot 0: its corrected world pose"), std::string::npos)
      << read->problems[0];
  ASSERT_EQ(read->keyframes.size(), 2u);
  EXPECT_EQ(read->keyframes[0].keyframe.id, 0u);
  EXPECT_EQ(read->keyframes[1].keyframe.id, 2u);
  expect_same_pose(read->keyframes[1].T_world_body, Pose());
}

TEST(KeyframeStore, TruncatedFileIsRefusedAndItsIntactRowsRecovered) {
  const std::string path = make_store("truncated", 40);  // 40 x 48 kB clouds
  const auto size = fs::file_size(path);
  fs::resize_file(path, size / 2);
  expect_refused(path, "damaged");
  auto read = read_keyframe_store(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_FALSE(read->problems.empty());
  EXPECT_GT(read->keyframes.size(), 5u);
  EXPECT_LT(read->keyframes.size(), 40u);
  for (const StoredKeyframe& k : read->keyframes) expect_same_keyframe(k.keyframe, make_keyframe(0, k.keyframe.id, 2000));
}

TEST(KeyframeStore, GarbagePagesAreRefusedAndTheRestRecovered) {
  const std::string path = make_store("garbage", 40);
  std::string bytes = bytes_of(path);
  const size_t page = 4096;
  for (size_t i = 0; i < 3 * page; ++i) bytes[bytes.size() / 2 + i] = static_cast<char>(0xA5 ^ (i * 31));
  write_bytes(path, bytes);
  expect_refused(path, "damaged");
  auto read = read_keyframe_store(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_FALSE(read->problems.empty());
  EXPECT_LT(read->keyframes.size(), 40u);
  for (const StoredKeyframe& k : read->keyframes) expect_same_keyframe(k.keyframe, make_keyframe(0, k.keyframe.id, 2000));
}

TEST(KeyframeStore, AFlippedCloudByteSkipsThatRowOnly) {
  const std::string path = make_store("flipped", 3);
  std::string bytes = bytes_of(path);
  // The float 0.25 * 1001 = 250.25 (0x437A4000) is point 1001's x in every cloud: flip a bit of the first one.
  const std::string needle("\x00\x40\x7a\x43", 4);
  const size_t at = bytes.find(needle);
  ASSERT_NE(at, std::string::npos);
  bytes[at + 1] = static_cast<char>(bytes[at + 1] ^ 0x01);
  write_bytes(path, bytes);
  auto read = read_keyframe_store(path);
  ASSERT_TRUE(read.ok()) << read.error().message;
  ASSERT_EQ(read->problems.size(), 1u);
  EXPECT_NE(read->problems[0].find("checksum mismatch"), std::string::npos) << read->problems[0];
  EXPECT_EQ(read->keyframes.size(), 2u);
  // The writer opens it (its pages are sound) but loading it names the bad row: a server does not start on it.
  auto store = KeyframeStore::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  auto loaded = store->load();
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.error().message.find("checksum mismatch"), std::string::npos);
  // A batch of clouds read back names the damaged keyframe too; one without it reads.
  const std::vector<uint64_t> damaged{0, 1, 2}, sound{1, 2};
  auto clouds = store->clouds(0, damaged);
  ASSERT_FALSE(clouds.ok());
  EXPECT_NE(clouds.error().message.find("keyframe 0 of robot 0: checksum or length mismatch"), std::string::npos)
      << clouds.error().message;
  EXPECT_TRUE(store->clouds(0, sound).ok());
}

TEST(KeyframeStore, CloudsAreReadBackInTheOrderAsked) {
  const std::string path = make_store("clouds", 4);
  auto store = KeyframeStore::open(path);
  ASSERT_TRUE(store.ok()) << store.error().message;
  const std::vector<uint64_t> ids{3, 0, 2};
  auto clouds = store->clouds(0, ids);
  ASSERT_TRUE(clouds.ok()) << clouds.error().message;
  ASSERT_EQ(clouds->size(), ids.size());
  for (size_t k = 0; k < ids.size(); ++k) {
    Keyframe got = make_keyframe(0, ids[k], 2000);
    got.cloud_body = (*clouds)[k];
    expect_same_keyframe(got, make_keyframe(0, ids[k], 2000));
    EXPECT_EQ((*clouds)[k]->stamp, got.stamp);
  }
  EXPECT_TRUE(store->clouds(0, std::vector<uint64_t>{}).ok());
  // An id (or a robot) not stored is an error naming it, and the batch gives nothing.
  const std::vector<uint64_t> unknown{1, 7};
  auto missing = store->clouds(0, unknown);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find("keyframe 7 of robot 0 is not stored"), std::string::npos)
      << missing.error().message;
  EXPECT_FALSE(store->clouds(5, std::vector<uint64_t>{0}).ok());
}

}  // namespace
}  // namespace slict::mapping
