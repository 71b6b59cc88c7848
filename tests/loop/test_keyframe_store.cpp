// The keyframe store: write-then-read round trip (exact stamps, poses, every point field), appending
// to an existing store, a truncated last index line, a truncated or foreign cloud file, a missing cloud.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "slict/mapping/keyframe_store.hpp"

namespace slict::mapping {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) {
  const std::string dir = std::string(SLICT_TEST_TMP_DIR) + "/keyframe_store_" + name;
  fs::remove_all(dir);
  return dir;
}

Keyframe make_keyframe(uint64_t id, size_t points) {
  auto cloud = std::make_shared<PointCloud>();
  for (size_t i = 0; i < points; ++i) {
    Point p;
    p.x = 0.25f * static_cast<float>(i);
    p.y = -1.5f + static_cast<float>(id);
    p.z = 3.0f;
    p.intensity = static_cast<float>(i % 7);
    p.dt_ns = static_cast<int32_t>(i * 1000) - 50000;
    p.ring = static_cast<uint16_t>(i % 32);
    p.lidar_id = static_cast<uint8_t>(i % 2);
    cloud->points.push_back(p);
  }
  Keyframe kf;
  kf.id = id;
  kf.stamp = Time::from_ns(1317042272349659964 + static_cast<int64_t>(id) * 100000001);
  kf.T_world_body = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * static_cast<double>(id), Eigen::Vector3d(0, 0.6, 0.8))),
                         Eigen::Vector3d(1.0 / 3.0 + static_cast<double>(id), -2.5, 1e-7));
  kf.cloud_body = cloud;
  return kf;
}

TEST(KeyframeStore, RoundTripAndAppend) {
  const std::string dir = fresh_dir("round_trip");
  {
    auto writer = KeyframeStoreWriter::open(dir);
    ASSERT_TRUE(writer.ok()) << writer.error().message;
    for (uint64_t id : {3u, 7u}) ASSERT_TRUE(writer->append(make_keyframe(id, 50)).ok());
    EXPECT_FALSE(writer->append(make_keyframe(3, 5)).ok());  // duplicate id
    Keyframe no_cloud = make_keyframe(9, 1);
    no_cloud.cloud_body = nullptr;
    EXPECT_FALSE(writer->append(no_cloud).ok());
  }
  {
    auto writer = KeyframeStoreWriter::open(dir);  // reopen and append
    ASSERT_TRUE(writer.ok());
    EXPECT_FALSE(writer->append(make_keyframe(7, 5)).ok());  // already in the index on disk
    ASSERT_TRUE(writer->append(make_keyframe(11, 0)).ok());  // an empty cloud is fine
  }
  auto index = read_keyframe_store_index(dir);
  ASSERT_TRUE(index.ok()) << index.error().message;
  ASSERT_EQ(index->entries.size(), 3u);
  EXPECT_FALSE(index->truncated_tail);
  EXPECT_TRUE(index->missing_clouds.empty());
  for (const KeyframeStoreEntry& e : index->entries) {
    const Keyframe kf = make_keyframe(e.id, 0);
    EXPECT_EQ(e.stamp, kf.stamp);  // exact nanoseconds
    EXPECT_LT((e.T_world_body.p - kf.T_world_body.p).norm(), 1e-12);
    EXPECT_LT(e.T_world_body.q.angularDistance(kf.T_world_body.q), 1e-12);
  }
  auto cloud = read_keyframe_cloud(dir, 7);
  ASSERT_TRUE(cloud.ok()) << cloud.error().message;
  const Keyframe kf7 = make_keyframe(7, 50);
  ASSERT_EQ(cloud->size(), 50u);
  EXPECT_EQ(cloud->stamp, kf7.stamp);
  for (size_t i = 0; i < 50; ++i) {
    const Point& a = cloud->points[i];
    const Point& b = kf7.cloud_body->points[i];
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.z, b.z);
    EXPECT_EQ(a.intensity, b.intensity);
    EXPECT_EQ(a.dt_ns, b.dt_ns);
    EXPECT_EQ(a.ring, b.ring);
    EXPECT_EQ(a.lidar_id, b.lidar_id);
  }
  EXPECT_FALSE(read_keyframe_cloud(dir, 8).ok());
}

TEST(KeyframeStore, TruncationIsDetectedAndTolerated) {
  const std::string dir = fresh_dir("truncated");
  {
    auto writer = KeyframeStoreWriter::open(dir);
    ASSERT_TRUE(writer.ok());
    for (uint64_t id : {1u, 2u, 3u}) ASSERT_TRUE(writer->append(make_keyframe(id, 20)).ok());
  }
  // Cut the index in the middle of its last line (a crash while appending).
  const std::string index_file = dir + "/index.txt";
  const auto size = fs::file_size(index_file);
  fs::resize_file(index_file, size - 12);
  auto index = read_keyframe_store_index(dir);
  ASSERT_TRUE(index.ok()) << index.error().message;
  EXPECT_TRUE(index->truncated_tail);
  ASSERT_EQ(index->entries.size(), 2u);
  // Reopening drops the cut line (completed by a newline it could parse as a wrong pose); keyframe 3
  // counts as not stored and can be appended again.
  {
    auto writer = KeyframeStoreWriter::open(dir);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE(writer->append(make_keyframe(4, 3)).ok());
    ASSERT_TRUE(writer->append(make_keyframe(3, 20)).ok());
  }
  auto again = read_keyframe_store_index(dir);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_FALSE(again->truncated_tail);
  ASSERT_EQ(again->entries.size(), 4u);
  EXPECT_EQ(again->entries[2].id, 4u);
  EXPECT_EQ(again->entries[3].id, 3u);
  EXPECT_EQ(again->entries[3].T_world_body.p, make_keyframe(3, 0).T_world_body.p);
  // A broken line in the middle is corruption, named with its line.
  {
    std::ofstream out(index_file, std::ios::app);
    out << "12 not a pose\n5 1.0 0 0 0 0 0 0 1\n";
  }
  auto broken = read_keyframe_store_index(dir);
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.error().message.find("index.txt:6"), std::string::npos) << broken.error().message;
  fs::resize_file(index_file, again->valid_bytes);

  // A cloud file cut short: an error with the byte counts.
  const std::string cloud2 = keyframe_cloud_path(dir, 2);
  fs::resize_file(cloud2, fs::file_size(cloud2) - 10);
  auto cut = read_keyframe_cloud(dir, 2);
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.error().code, ErrorCode::kTruncated);
  EXPECT_NE(cut.error().message.find("bytes"), std::string::npos);
  fs::resize_file(cloud2, 8);
  EXPECT_EQ(read_keyframe_cloud(dir, 2).error().code, ErrorCode::kTruncated);
  // A cloud file of another keyframe under this id, and a missing one.
  fs::copy_file(keyframe_cloud_path(dir, 1), cloud2, fs::copy_options::overwrite_existing);
  EXPECT_EQ(read_keyframe_cloud(dir, 2).error().code, ErrorCode::kCorrupt);
  fs::remove(keyframe_cloud_path(dir, 1));
  auto tolerated = read_keyframe_store_index(dir);
  ASSERT_TRUE(tolerated.ok()) << tolerated.error().message;
  ASSERT_EQ(tolerated->missing_clouds.size(), 1u);
  EXPECT_EQ(tolerated->missing_clouds[0], 1u);
  EXPECT_FALSE(read_keyframe_store_index(dir + "_absent").ok());
}

}  // namespace
}  // namespace slict::mapping
