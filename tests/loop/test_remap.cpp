// slict_remap's library: a store written at drifted poses and re-mapped with the true ones gives the map
// a store written at the true poses gives (keyframe moves = fresh inserts); outputs and
// errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sim_scene.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "slict/mapping/keyframe_store.hpp"
#include "slict/mapping/map_file.hpp"
#include "slict/remap/remap.hpp"

namespace slict::remap {
namespace {

namespace fs = std::filesystem;

Pose truth(int i) { return loop::test::yaw_pose(0.2 * i, {1.5 * i, 0.3 * i, 1.5}); }
Pose drifted(int i) { return truth(i) * loop::test::yaw_pose(0.01 * i, {0.05 * i, -0.02 * i, 0.0}); }

std::shared_ptr<const PointCloud> cloud_at(int i) {
  loop::test::LidarModel lidar;
  lidar.azimuth_steps = 360;
  return loop::test::to_cloud(loop::test::scan(loop::test::courtyard(), truth(i), lidar, 3));
}

std::string write_store(const std::string& name, Pose (*pose)(int)) {
  const std::string dir = std::string(SLICT_TEST_TMP_DIR) + "/remap_" + name;
  fs::remove_all(dir);
  auto writer = mapping::KeyframeStoreWriter::open(dir);
  EXPECT_TRUE(writer.ok());
  for (int i = 0; i < 4; ++i) {
    Keyframe kf{static_cast<uint64_t>(10 + i), Time::from_ns(int64_t{500000000} * i + 7), pose(i), cloud_at(i)};
    EXPECT_TRUE(writer->append(kf).ok());
  }
  return dir;
}

std::string write_truth_poses(const std::string& name, int count) {
  const std::string path = std::string(SLICT_TEST_TMP_DIR) + "/remap_" + name + ".tum";
  std::vector<StampedPose> poses;
  for (int i = 0; i < count; ++i) poses.push_back({Time::from_ns(int64_t{500000000} * i + 7), truth(i)});
  EXPECT_TRUE(write_trajectory(path, poses, TrajectoryFormat::kTum).ok());
  return path;
}

size_t file_size(const std::string& path) { return static_cast<size_t>(fs::file_size(path)); }

TEST(Remap, MovingStoredKeyframesEqualsInsertingThemAtTheNewPoses) {
  const std::string poses = write_truth_poses("truth", 4);
  const std::string out_moved = std::string(SLICT_TEST_TMP_DIR) + "/remap_out_moved";
  const std::string out_fresh = std::string(SLICT_TEST_TMP_DIR) + "/remap_out_fresh";
  RemapRequest moved{write_store("drifted", drifted), poses, out_moved, {}};
  RemapRequest fresh{write_store("truth", truth), poses, out_fresh, {}};
  auto a = remap(moved);
  auto b = remap(fresh);
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ(a->keyframes, 4u);
  EXPECT_EQ(a->moved, 3u);  // keyframe 0 has no drift
  EXPECT_EQ(b->moved, 0u);
  EXPECT_EQ(a->points, b->points);
  EXPECT_GT(a->surfels, 100u);
  EXPECT_EQ(a->surfels, b->surfels);
  EXPECT_EQ(file_size(out_moved + "/points.ply"), file_size(out_fresh + "/points.ply"));
  EXPECT_EQ(file_size(out_moved + "/surfels.ply"), file_size(out_fresh + "/surfels.ply"));
  EXPECT_GT(file_size(out_moved + "/map.vdb"), 0u);
  // The native map file holds the re-mapped keyframes at their new poses.
  auto loaded = mapping::load_map(out_moved + "/map.slictmap");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->stats().points, a->points);
  ASSERT_NE(loaded->find_keyframe(13), nullptr);
  EXPECT_LT((loaded->find_keyframe(13)->T_world_body.p - truth(3).p).norm(), 1e-9);
  auto used = read_trajectory(out_moved + "/poses.tum", TrajectoryFormat::kTum);
  ASSERT_TRUE(used.ok());
  ASSERT_EQ(used->size(), 4u);
  EXPECT_LT(((*used)[3].pose.p - truth(3).p).norm(), 1e-9);
}

TEST(Remap, AKeyframeWithoutAPoseIsAnError) {
  RemapRequest r{write_store("short", truth), write_truth_poses("short", 3),
                 std::string(SLICT_TEST_TMP_DIR) + "/remap_out_short", {}};
  auto result = remap(r);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.error().message.find("keyframe 13"), std::string::npos) << result.error().message;
  r.keyframes += "_absent";
  EXPECT_FALSE(remap(r).ok());
}

}  // namespace
}  // namespace slict::remap
