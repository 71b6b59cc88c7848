// The surfel map on real scans: BALM keyframes and the first KITTI frames with their ground truth.
// The fast query equals brute force on sampled points; most points of a scan in the map associate;
// removing every keyframe empties the map.
#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "map_test_util.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "slict/io/balm_poses.hpp"
#include "slict/io/kitti_raw.hpp"
#include "slict/mapping/pcd_ply.hpp"
#include "slict/mapping/surfel_map.hpp"

namespace slict::mapping {
namespace {

bool same(const SurfelMatch& a, const SurfelMatch& b) {
  return a.voxel == b.voxel && a.mean == b.mean && a.normal == b.normal && a.distance == b.distance;
}

/// Fast vs exhaustive on `samples` points of keyframe `id`; `share` = the associated share of its points.
void check_scan(const SurfelMap& map, uint64_t id, size_t samples, double& share) {
  const Keyframe& kf = *map.find_keyframe(id);
  std::vector<Eigen::Vector3d> f;
  std::vector<double> range;
  for (const Point& p : kf.cloud_body->points) {
    f.push_back(kf.T_world_body * p.xyz_d());
    range.push_back(p.xyz_d().norm());
  }
  AssociationOptions o = map.options().association;
  o.keep = AssociationKeep::kFinest;
  AssociationBatch batch;
  map.associate_batch(f, range, o, batch);
  share = double(batch.associated_points()) / double(f.size());
  std::mt19937 rng(50);
  std::uniform_int_distribution<size_t> pick(0, f.size() - 1);
  AssociationOptions all = o;
  all.keep = AssociationKeep::kAll;
  for (size_t s = 0; s < samples; ++s) {
    const size_t i = pick(rng);
    for (const AssociationOptions* opt : {&o, &all}) {
      std::vector<SurfelMatch> fast, brute;
      map.associate(f[i], range[i], *opt, fast);
      map.associate_exhaustive(f[i], range[i], *opt, brute);
      std::sort(fast.begin(), fast.end(), [](auto& a, auto& b) { return test::tuple_of(a.voxel) < test::tuple_of(b.voxel); });
      std::sort(brute.begin(), brute.end(), [](auto& a, auto& b) { return test::tuple_of(a.voxel) < test::tuple_of(b.voxel); });
      ASSERT_EQ(fast.size(), brute.size()) << "point " << i;
      for (size_t k = 0; k < fast.size(); ++k) EXPECT_TRUE(same(fast[k], brute[k]));
    }
  }
}

TEST(RealData, BalmKeyframes) {
  const std::string root = std::string(SLICT_UNPACKED_DATA_DIR) + "/balm_head";
  auto poses = io::read_balm_poses(root + "/alidarPose.csv");
  ASSERT_TRUE(poses.ok()) << poses.error().to_string();
  SurfelMap map = std::move(SurfelMap::create(SurfelMapOptions{})).value();
  for (size_t k = 0; k < poses->size(); ++k) {
    auto cloud = read_point_cloud(root + "/full" + std::to_string(k) + ".pcd");
    ASSERT_TRUE(cloud.ok()) << cloud.error().to_string();
    ASSERT_TRUE(map.insert_keyframe(test::keyframe(k, (*poses)[k].pose, std::make_shared<PointCloud>(std::move(*cloud)))).ok());
  }
  const MapStats s = map.stats();
  EXPECT_GT(s.points, 1000000u);
  EXPECT_GT(s.levels[0].planar, 1000u);
  double share = 0;
  check_scan(map, 8, 20, share);
  EXPECT_GT(share, 0.95);  // UFOMap with SLICT's predicates: 99 %
  for (uint64_t id : map.keyframe_ids()) ASSERT_TRUE(map.remove_keyframe(id).ok());
  EXPECT_TRUE(test::nodes_of(map).empty());
}

TEST(RealData, KittiFramesWithGroundTruth) {
  auto ds = io::KittiRawDataset::open(std::string(SLICT_UNPACKED_DATA_DIR) + "/kitti_0005_head");
  ASSERT_TRUE(ds.ok()) << ds.error().to_string();
  auto gt = read_trajectory(std::string(SLICT_DATA_DIR) + "/kitti_0005_head.gt_velo.kitti", TrajectoryFormat::kKitti);
  ASSERT_TRUE(gt.ok()) << gt.error().to_string();
  SurfelMap map = std::move(SurfelMap::create(SurfelMapOptions{})).value();
  io::KittiScanOptions so;
  so.azimuth_times = false;
  for (size_t i = 0; i < 10; ++i) {
    auto scan = ds->read_scan(i, so);
    ASSERT_TRUE(scan.ok());
    ASSERT_TRUE(map.insert_keyframe(test::keyframe(i, (*gt)[i].pose, std::make_shared<PointCloud>(std::move(scan->cloud)))).ok());
  }
  double share = 0;
  check_scan(map, 5, 20, share);
  EXPECT_GT(share, 0.85);  // UFOMap with SLICT's predicates: 90 % (154 frames)
  // Moving a keyframe by its ground-truth pose error and back restores the answers.
  std::vector<SurfelMatch> before, after;
  const Eigen::Vector3d p = (*gt)[5].pose * Eigen::Vector3d(10, 0, -1.5);
  map.associate(p, 10.0, before);
  const Pose original = map.find_keyframe(3)->T_world_body;
  ASSERT_TRUE(map.move_keyframe(3, Pose(original.q, original.p + Eigen::Vector3d(0.3, 0, 0))).ok());
  ASSERT_TRUE(map.move_keyframe(3, original).ok());
  map.associate(p, 10.0, after);
  ASSERT_EQ(before.size(), after.size());
  for (size_t k = 0; k < before.size(); ++k) {
    EXPECT_EQ(before[k].voxel, after[k].voxel);
    EXPECT_NEAR((before[k].mean - after[k].mean).norm(), 0, 1e-9);
  }
}

}  // namespace
}  // namespace slict::mapping
