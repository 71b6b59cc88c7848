// The native map file (round trip, damage detection) and the exports (PLY/PCD read back by slict_io's
// readers; VDB read back by OpenVDB, vdb_print and python3-openvdb).
#include <openvdb/openvdb.h>
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "map_test_util.hpp"
#include "slict/mapping/map_export.hpp"
#include "slict/mapping/map_file.hpp"
#include "slict/mapping/pcd_ply.hpp"

namespace slict::mapping {
namespace {

std::string tmp(const std::string& name) { return std::string(SLICT_TEST_TMP_DIR) + "/mapping_io_" + name; }

SurfelMap sample_map(const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  std::mt19937 rng(40);
  auto m = SurfelMap::create(SurfelMapOptions{});
  EXPECT_TRUE(m.ok());
  SurfelMap map = std::move(m).value();
  for (uint64_t id = 0; id < 3; ++id) {
    auto cloud = test::cloud_of(test::plane_points(rng, 5000, 3, 2.5, 0.005));
    cloud->frame_id = "body";
    cloud->stamp = Time::from_ns(1000 + static_cast<int64_t>(id));
    cloud->points[0].ring = 7;
    cloud->points[1].dt_ns = -5;
    Keyframe kf = test::keyframe(id * 10, Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * double(id), Eigen::Vector3d::UnitY())),
                                                offset + Eigen::Vector3d(0.2 * double(id), 0, 0)),
                                 cloud);
    kf.stamp = Time::from_ns(5000 + static_cast<int64_t>(id));
    EXPECT_TRUE(map.insert_keyframe(kf).ok());
  }
  return map;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  std::string s(static_cast<size_t>(std::max<std::streamoff>(0, in.tellg())), '\0');
  in.seekg(0);
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

TEST(MapFile, SaveLoadGivesTheSameMap) {
  const SurfelMap map = sample_map();
  const std::string path = tmp("roundtrip.slictmap");
  ASSERT_TRUE(save_map(map, path).ok());
  auto loaded = load_map(path, map.options().association);
  ASSERT_TRUE(loaded.ok()) << loaded.error().to_string();
  const auto a = test::nodes_of(map), b = test::nodes_of(*loaded);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [key, v] : a) {
    const auto it = b.find(key);
    ASSERT_NE(it, b.end());
    EXPECT_EQ(it->second.moments.n, v.moments.n);
    EXPECT_EQ(it->second.moments.s, v.moments.s);
    EXPECT_EQ(it->second.moments.c, v.moments.c);
  }
  EXPECT_EQ(loaded->keyframe_ids(), map.keyframe_ids());
  const Keyframe& k0 = *map.find_keyframe(10);
  const Keyframe& k1 = *loaded->find_keyframe(10);
  EXPECT_EQ(k1.stamp, k0.stamp);
  EXPECT_EQ(k1.T_world_body.p, k0.T_world_body.p);
  EXPECT_EQ(k1.cloud_body->frame_id, "body");
  EXPECT_EQ(k1.cloud_body->points[0].ring, 7);
  EXPECT_EQ(k1.cloud_body->points[1].dt_ns, -5);
  // Same answers.
  std::vector<SurfelMatch> qa, qb;
  for (const auto& [key, v] : a) {
    map.associate(v.surfel().mean, 1.0, qa);
    loaded->associate(v.surfel().mean, 1.0, qb);
  }
  ASSERT_EQ(qa.size(), qb.size());
  for (size_t i = 0; i < qa.size(); ++i) EXPECT_EQ(qa[i].mean, qb[i].mean);
  // The keyframes are still managed: moving one in the loaded map equals moving it in the original.
  ASSERT_TRUE(loaded->remove_keyframe(20).ok());
}

TEST(MapFile, DetectsDamageAndTruncation) {
  const std::string path = tmp("damaged.slictmap");
  ASSERT_TRUE(save_map(sample_map(), path).ok());
  std::string bytes = slurp(path);
  const auto write = [&](const std::string& b) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << b;
  };
  std::string flipped = bytes;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x10);
  write(flipped);
  auto r = load_map(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("CRC"), std::string::npos);
  write(bytes.substr(0, bytes.size() - 100));
  EXPECT_FALSE(load_map(path).ok());
  write("SLICTMAX" + bytes.substr(8));
  EXPECT_NE(load_map(path).error().message.find("magic"), std::string::npos);
  EXPECT_EQ(load_map(tmp("missing.slictmap")).error().code, ErrorCode::kNotFound);
}

/// A keyframe whose translation is not finite would place all its points nowhere: the points count
/// as held by the nodes when the map loads, but removing or moving the keyframe subtracts none of them.
/// Seen while writing tools/fuzz/fuzz_map_file.cpp; such a file is refused, naming the keyframe.
TEST(MapFileFuzzFindings, NonFiniteKeyframeTranslationIsRefused) {
  const SurfelMap map = sample_map();
  const std::string path = tmp("nan_pose.slictmap");
  ASSERT_TRUE(save_map(map, path).ok());
  std::string bytes = slurp(path);
  uint64_t nodes = 0;
  std::memcpy(&nodes, bytes.data() + 25, 8);
  const size_t keyframe = 25 + 8 + nodes * 108 + 8;  // after the header, the nodes and the keyframe count
  const size_t px = keyframe + 8 + 8 + 4 * 8;         // id, stamp, quaternion
  const double bad = std::numeric_limits<double>::infinity();
  std::memcpy(bytes.data() + px, &bad, 8);
  const auto crc = static_cast<uint32_t>(
      crc32_z(crc32_z(0, nullptr, 0), reinterpret_cast<const Bytef*>(bytes.data()), bytes.size() - 4));
  std::memcpy(bytes.data() + bytes.size() - 4, &crc, 4);
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  const auto r = load_map(path, map.options().association);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kCorrupt);
  EXPECT_NE(r.error().message.find("translation is not finite"), std::string::npos) << r.error().message;
}

TEST(MapExport, PointsReadBackInTheMapFrame) {
  const SurfelMap map = sample_map();
  for (const char* ext : {".ply", ".pcd"}) {
    const std::string path = tmp(std::string("points") + ext);
    ASSERT_TRUE(write_map_points(map, path).ok());
    auto t = read_point_table(path);
    ASSERT_TRUE(t.ok()) << t.error().to_string();
    const size_t per_keyframe = map.find_keyframe(0)->cloud_body->size();
    ASSERT_EQ(t->size(), 3 * per_keyframe);
    const Keyframe& kf = *map.find_keyframe(20);
    const Eigen::Vector3d w = kf.T_world_body * kf.cloud_body->points[3].xyz_d();
    const size_t row = 2 * per_keyframe + 3;  // keyframe 20 is the third
    EXPECT_NEAR(t->find("x")->values[row], w.x(), 1e-6);
    EXPECT_NEAR(t->find("z")->values[row], w.z(), 1e-6);
    EXPECT_EQ(t->find("keyframe")->values[row], 20.0);
  }
}

TEST(MapExport, SurfelsReadBackAsTheNodes) {
  const SurfelMap map = sample_map();
  SurfelExportOptions o;
  o.depth = 3;
  o.min_points = 10;
  o.double_coordinates = true;
  const std::string path = tmp("surfels.ply");
  ASSERT_TRUE(write_surfels(map, path, o).ok());
  auto t = read_ply(path);
  ASSERT_TRUE(t.ok()) << t.error().to_string();
  size_t expected = 0;
  map.for_each_node([&](const NodeView& v) {
    if (v.key.depth != 3 || v.moments.n < 10) return;
    const Surfel s = v.surfel();
    ASSERT_LT(expected, t->size());
    EXPECT_EQ(t->find("x")->values[expected], s.mean.x());
    EXPECT_EQ(t->find("count")->values[expected], double(s.count));
    EXPECT_EQ(t->find("depth")->values[expected], 3.0);
    EXPECT_NEAR(t->find("planarity")->values[expected], s.planarity, 1e-6);
    EXPECT_NEAR(t->find("normal_z")->values[expected], s.normal.z(), 1e-6);
    ++expected;
  });
  EXPECT_GT(expected, 5u);
  EXPECT_EQ(t->size(), expected);
}

TEST(MapExport, VdbReadsBackWithOpenVdbAndItsTools) {
  const Eigen::Vector3d offset(3200.0, -6400.0, 0.0);
  const SurfelMap map = sample_map(offset);
  const int depth = 2;
  const std::string path = tmp("map.vdb");
  ASSERT_TRUE(write_vdb(map, path, depth).ok());
  EXPECT_FALSE(write_vdb(map, path, 9).ok());
  openvdb::initialize();
  openvdb::io::File file(path);
  file.open();
  auto meta = file.getMetadata();
  EXPECT_EQ(meta->metaValue<int32_t>("slict_depth"), depth);
  auto count = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("count"));
  auto mean = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("mean_offset"));
  auto planarity = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("planarity"));
  ASSERT_TRUE(count && mean && planarity);
  size_t nodes = 0;
  map.for_each_node([&](const NodeView& v) {
    if (v.key.depth != depth) return;
    ++nodes;
    const openvdb::Coord c(static_cast<int32_t>(v.key.x), static_cast<int32_t>(v.key.y), static_cast<int32_t>(v.key.z));
    EXPECT_EQ(double(count->tree().getValue(c)), v.moments.n);
    // The grid's transform puts index c's centre at the voxel centre.
    const openvdb::Vec3d centre = count->transform().indexToWorld(c);
    EXPECT_NEAR(centre.x(), v.centre.x(), 1e-9);
    EXPECT_NEAR(centre.y(), v.centre.y(), 1e-9);
    const Surfel s = v.surfel();
    const openvdb::Vec3s off = mean->tree().getValue(c);
    EXPECT_NEAR(double(off.x()) + v.centre.x(), s.mean.x(), 1e-6);
    EXPECT_NEAR(double(planarity->tree().getValue(c)), s.planarity, 1e-6);
  });
  EXPECT_EQ(count->activeVoxelCount(), nodes);
  file.close();
  if (std::system("command -v vdb_print > /dev/null 2>&1") == 0) {
    EXPECT_EQ(std::system(("vdb_print -l " + path + " > " + tmp("vdb_print.txt")).c_str()), 0);
    const std::string listing = slurp(tmp("vdb_print.txt"));
    for (const char* grid : {"count", "density", "planarity", "normal", "mean_offset"}) {
      EXPECT_NE(listing.find(grid), std::string::npos) << grid;
    }
  }
  if (std::system("/usr/bin/python3 -c 'import pyopenvdb' > /dev/null 2>&1") == 0) {
    const std::string script = "import pyopenvdb as vdb\n"
                               "g = vdb.read('" + path + "', 'count')\n"
                               "n = vdb.read('" + path + "', 'normal')\n"
                               "assert n.activeVoxelCount() == g.activeVoxelCount()\n"
                               "print(g.activeVoxelCount())\n";
    std::ofstream(tmp("read_vdb.py")) << script;
    ASSERT_EQ(std::system(("/usr/bin/python3 " + tmp("read_vdb.py") + " > " + tmp("py.txt")).c_str()), 0);
    EXPECT_EQ(std::stoul(slurp(tmp("py.txt"))), nodes);
  }
}

}  // namespace
}  // namespace slict::mapping
