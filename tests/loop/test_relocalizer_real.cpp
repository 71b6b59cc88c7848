// Relocalisation on the real Velodyne HDL-32E pair of ../shared/data/registration: the target scan is the map (one
// keyframe, turned by a yaw the search must find), the source scan the query, with the reference's roll and pitch
// as its gravity. Every success must be the reference (small_gicp's) within 5 cm and 1 deg, and at least 2 of the
// 3 map yaws must succeed: with the map turned by -75 deg the ICP's final stage does not converge (its steps cycle
// above convergence_rotation, 100 iterations do not end it), and the search fails cleanly. Registered only when
// SLICT_DATA_DIR is set.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <numbers>
#include <string>

#include "registration_data.hpp"
#include "sim_scene.hpp"
#include "slict/loop/relocalizer.hpp"
#include "slict/mapping/pcd_ply.hpp"

namespace slict::loop {
namespace {

const std::string kDir = std::string(SLICT_DATA_DIR) + "/registration/small_gicp/";

TEST(RelocalizerReal, FindsTheRegistrationPairsReferencePose) {
  auto source = mapping::read_point_cloud(kDir + "source.ply");
  auto target = mapping::read_point_cloud(kDir + "target.ply");
  auto ref = test::read_matrix4(kDir + "T_target_source.txt");
  ASSERT_TRUE(source.ok() && target.ok() && ref.ok());
  int succeeded = 0;
  for (double yaw_deg : {0.0, 120.0, -75.0}) {
    SCOPED_TRACE(yaw_deg);
    // A map of one scan covers less of the query than one of many keyframes (its far rings are sparse: at the
    // final 0.3 m correspondence distance 62 % of the query points have a partner): min_inlier_ratio 0.5 here.
    RelocalizationOptions options;
    options.min_inlier_ratio = 0.5;
    auto reloc = Relocalizer::create(options);
    ASSERT_TRUE(reloc.ok());
    const Pose T_map_target = test::yaw_pose(yaw_deg * std::numbers::pi / 180.0, Eigen::Vector3d(4, -2, 0));
    Keyframe map_kf;
    map_kf.id = 1;
    map_kf.T_world_body = T_map_target;
    map_kf.cloud_body = std::make_shared<const PointCloud>(*target);
    ASSERT_TRUE(reloc->add_map_keyframe(map_kf).ok());
    Keyframe query;
    query.id = 2;
    query.T_world_body = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitZ())) * tilt_of(ref->q),
                              Eigen::Vector3d(10, 10, 0));
    query.cloud_body = std::make_shared<const PointCloud>(*source);
    auto r = reloc->relocalize(query);
    ASSERT_TRUE(r.ok()) << r.error().message;
    const Pose expected = T_map_target * *ref;
    const double dt = test::translation_error(expected, r->T_map_body);
    const double dr = test::rotation_error_deg(expected, r->T_map_body);
    std::printf("map turned by %.0f deg: %s, %.4f m, %.4f deg from the reference; %s\n", yaw_deg,
                r->success ? "success" : "failure", dt, dr, r->reason.c_str());
    for (const RelocalizationHypothesis& h : r->hypotheses) {
      const Pose seed_error = expected.inverse() * h.T_map_body_seed;
      std::printf("  seed yaw %.1f deg (%.2f m, %.1f deg from the reference), descriptor %.3f: inlier ratio %.3f, %s\n",
                  h.seed_yaw * 180.0 / std::numbers::pi, seed_error.p.norm(),
                  test::rotation_error_deg(expected, h.T_map_body_seed), h.descriptor_distance, h.icp.inlier_ratio,
                  h.rejection.c_str());
    }
    EXPECT_FALSE(r->reason.empty());
    if (!r->success) continue;
    ++succeeded;
    EXPECT_LT(dt, 0.05);
    EXPECT_LT(dr, 1.0);
  }
  EXPECT_GE(succeeded, 2);
}

}  // namespace
}  // namespace slict::loop
