// The relocalizer on the analytic courtyard (sim_scene.hpp): the place descriptor's yaw, the covariance against
// the spread of the results under resampled range noise, a map moved by set_map_keyframe_poses, determinism,
// bad input and options.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "sim_scene.hpp"
#include "slict/interfaces/lie.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/loop/relocalizer.hpp"

namespace slict::loop {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Keyframe keyframe(uint64_t id, const Pose& T_world_body, const Points& points_body, uint32_t robot = 0) {
  Keyframe kf;
  kf.id = id;
  kf.robot_id = robot;
  kf.T_world_body = T_world_body;
  kf.cloud_body = test::to_cloud(points_body);
  return kf;
}

Pose tilted(double yaw, double roll, double pitch, const Eigen::Vector3d& p) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  return Pose(q, p);
}

/// Map keyframes of the courtyard, noise-free, every 2 m along x at 1.5 m height.
Relocalizer courtyard_map(const RelocalizationOptions& options = {}, const test::Scene& scene = test::courtyard()) {
  auto r = Relocalizer::create(options);
  EXPECT_TRUE(r.ok());
  test::LidarModel lidar;
  for (int i = 0; i < 7; ++i) {
    const Pose T = test::yaw_pose(0.2 * i, Eigen::Vector3d(-6.0 + 2.0 * i, -1.0, 1.5));
    EXPECT_TRUE(r->add_map_keyframe(keyframe(static_cast<uint64_t>(i), T, test::scan(scene, T, lidar))).ok());
  }
  return std::move(*r);
}

/// A query at T_true with the given noise seed; its odometry pose keeps the true roll and pitch only.
Keyframe courtyard_query(const Pose& T_true, uint32_t seed, double noise = 0.02) {
  test::LidarModel lidar;
  lidar.range_noise = noise;
  Keyframe q = keyframe(1000, Pose(Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitZ())) *
                                       tilt_of(T_true.q),
                                   Eigen::Vector3d(3, 4, 5)),
                        test::scan(test::courtyard(), T_true, lidar, seed));
  return q;
}

/// [phi; rho] with T_est = T_true (+) [phi; rho] (icp.hpp).
Vector6d tangent_error(const Pose& T_true, const Pose& T_est) {
  Vector6d e;
  e << lie::log_quat(T_true.q.conjugate() * T_est.q), T_true.q.conjugate() * (T_est.p - T_true.p);
  return e;
}

TEST(PlaceDescriptor, YawShiftsTheSectors) {
  const Points body = test::scan(test::courtyard(), test::yaw_pose(0.0, Eigen::Vector3d(1, 2, 1.5)), test::LidarModel{});
  PlaceDescriptorParams params;
  const PlaceDescriptor d0 = make_place_descriptor(body, params);
  EXPECT_GT((d0.cells.array() > 0).count(), params.rings * params.sectors / 4);
  for (int k : {0, 7, 31, 59}) {
    SCOPED_TRACE(k);
    // The body turned by +k sectors sees the world turned by -k: its cloud turns by -k sectors.
    const double yaw = k * 2 * std::numbers::pi / params.sectors;
    const Points turned = transform_points(body, test::yaw_pose(-yaw + 1e-4, Eigen::Vector3d::Zero()));
    const PlaceDescriptor dk = make_place_descriptor(turned, params);
    EXPECT_NEAR(ring_key_distance(d0, dk), 0.0, 0.05);
    // Query = the turned cloud, map = the original: query sector j lies over map sector j + k.
    const std::vector<DescriptorMatch> m = best_alignments(dk, d0, 3, 5);
    ASSERT_EQ(m.size(), 3u);
    EXPECT_EQ(m[0].shift, k);
    EXPECT_NEAR(m[0].yaw, yaw, 1e-12);
    EXPECT_LT(m[0].distance, 0.02);
    EXPECT_GT(m[1].distance, m[0].distance);
    for (size_t i = 1; i < m.size(); ++i) {
      const int d = std::abs(m[i].shift - m[0].shift);
      EXPECT_GE(std::min(d, params.sectors - d), 5);
    }
  }
}

TEST(PlaceDescriptor, YawAndTiltSplitARotation) {
  const Pose T = tilted(2.5, 0.03, -0.05, Eigen::Vector3d::Zero());
  EXPECT_NEAR(yaw_of(T.q), 2.5, 1e-12);
  const Eigen::Quaterniond tilt = tilt_of(T.q);
  EXPECT_NEAR(yaw_of(tilt), 0.0, 1e-12);
  EXPECT_NEAR(tilt.angularDistance(tilted(0.0, 0.03, -0.05, Eigen::Vector3d::Zero()).q), 0.0, 1e-12);
}

TEST(Relocalizer, FindsACourtyardStartAndMovesWithTheMap) {
  Relocalizer reloc = courtyard_map();
  const Pose T_true = tilted(40 * kDeg, 1.0 * kDeg, -1.5 * kDeg, Eigen::Vector3d(0.7, 0.4, 1.6));
  const Keyframe q = courtyard_query(T_true, 7);
  auto r = reloc.relocalize(q);
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE(r->success) << r->reason;
  EXPECT_LT(test::translation_error(T_true, r->T_map_body), 0.05);
  EXPECT_LT(test::rotation_error_deg(T_true, r->T_map_body), 0.3);
  EXPECT_GT(r->inlier_ratio, 0.8);
  EXPECT_GT(r->candidates, 0u);
  EXPECT_NE(r->reason.find("matched keyframe"), std::string::npos) << r->reason;

  // The same inputs give the same answer, bit for bit.
  auto again = reloc.relocalize(q);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->T_map_body.p, r->T_map_body.p);
  EXPECT_EQ(again->T_map_body.q.coeffs(), r->T_map_body.q.coeffs());
  EXPECT_EQ(again->covariance, r->covariance);
  EXPECT_EQ(again->reason, r->reason);

  // The whole map moved (a yaw and a translation, as a correction of the map frame): the answer moves with it.
  const Pose G = test::yaw_pose(30 * kDeg, Eigen::Vector3d(10, -5, 2));
  std::vector<std::pair<uint64_t, Pose>> moved;
  for (int i = 0; i < 7; ++i) {
    moved.emplace_back(i, G * test::yaw_pose(0.2 * i, Eigen::Vector3d(-6.0 + 2.0 * i, -1.0, 1.5)));
  }
  ASSERT_TRUE(reloc.set_map_keyframe_poses(0, moved).ok());
  auto shifted = reloc.relocalize(q);
  ASSERT_TRUE(shifted.ok());
  ASSERT_TRUE(shifted->success) << shifted->reason;
  EXPECT_LT(test::translation_error(G * r->T_map_body, shifted->T_map_body), 1e-3);
  EXPECT_LT(test::rotation_error_deg(G * r->T_map_body, shifted->T_map_body), 1e-2);
}

/// Gaussian noise of standard deviation sigma (m) along each point's ray from the origin.
Points with_range_noise(const Points& points, double sigma, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  Points out;
  for (const Eigen::Vector3d& p : points) out.push_back(p + noise(rng) * p.normalized());
  return out;
}

// Where the covariance's assumptions hold: the courtyard's planes and boxes only (point-to-plane is exact on
// them), a noise-free map kept whole, every query point kept (no downsampling), so the residuals are the range
// noise, independent between points. The spread of 20 results under resampled noise (about the truth) then
// matches the predicted sigma within a factor of 3 on every axis (measured: 0.43 to 1.79; one residual sigma
// for all points over-states the axes the ground fixes, where the noise meets the surface at a grazing angle).
TEST(Relocalizer, CovarianceMatchesTheSpreadUnderResampledNoise) {
  RelocalizationOptions options;
  options.keyframe_voxel_size = 0.0;
  options.submap_voxel_size = 0.0;
  options.icp.source_voxel_size = 0.0;
  options.icp.residual_sigma_floor = 1e-4;
  test::Scene scene = test::courtyard();
  scene.cylinders.clear();
  const Relocalizer reloc = courtyard_map(options, scene);
  const Pose T_true = tilted(-25 * kDeg, 0.5 * kDeg, 1.0 * kDeg, Eigen::Vector3d(1.3, -0.6, 1.5));
  test::LidarModel lidar;
  lidar.rings = 16;
  lidar.azimuth_steps = 450;
  const Points clean = test::scan(scene, T_true, lidar);
  constexpr int kRuns = 20;
  std::vector<Vector6d> errors;
  Matrix6d predicted = Matrix6d::Zero();
  for (int k = 0; k < kRuns; ++k) {
    Keyframe q = courtyard_query(T_true, 1);
    q.cloud_body = test::to_cloud(with_range_noise(clean, 0.02, static_cast<uint32_t>(100 + k)));
    auto r = reloc.relocalize(q);
    ASSERT_TRUE(r.ok());
    ASSERT_TRUE(r->success) << r->reason;
    errors.push_back(tangent_error(T_true, r->T_map_body));
    predicted += r->covariance / kRuns;
  }
  Vector6d mean = Vector6d::Zero();
  for (const Vector6d& e : errors) mean += e / kRuns;
  Matrix6d spread = Matrix6d::Zero();
  for (const Vector6d& e : errors) spread += e * e.transpose() / kRuns;  // about the truth: bias counts
  for (int i = 0; i < 6; ++i) {
    const double ratio = std::sqrt(spread(i, i) / predicted(i, i));
    std::printf("axis %d: mean %.3g, spread %.3g, predicted %.3g (sigma ratio %.2f)\n", i, mean[i],
                std::sqrt(spread(i, i)), std::sqrt(predicted(i, i)), ratio);
    EXPECT_GT(ratio, 1.0 / 3.0) << i;
    EXPECT_LT(ratio, 3.0) << i;
  }
}

TEST(Relocalizer, AnEmptyMapFailsWithAReason) {
  auto reloc = Relocalizer::create(RelocalizationOptions{});
  ASSERT_TRUE(reloc.ok());
  auto r = reloc->relocalize(courtyard_query(test::yaw_pose(0, Eigen::Vector3d(0, 0, 1.5)), 1));
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->success);
  EXPECT_EQ(r->reason, "the map has no keyframes");
}

TEST(Relocalizer, BadInputIsAnErrorNamingIt) {
  Relocalizer reloc = courtyard_map();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Keyframe q = courtyard_query(test::yaw_pose(0, Eigen::Vector3d(0, 0, 1.5)), 1);
  Keyframe bad = q;
  bad.T_world_body.p.x() = nan;
  auto r = reloc.relocalize(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("non-finite pose"), std::string::npos);
  bad = q;
  bad.cloud_body = nullptr;
  ASSERT_FALSE(reloc.relocalize(bad).ok());
  EXPECT_NE(reloc.relocalize(bad).error().message.find("no cloud"), std::string::npos);
  bad.cloud_body = std::make_shared<const PointCloud>();
  ASSERT_FALSE(reloc.relocalize(bad).ok());
  EXPECT_NE(reloc.relocalize(bad).error().message.find("no finite point"), std::string::npos);
  bad.cloud_body = test::to_cloud({Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(1, std::numeric_limits<double>::infinity(), 0)});
  ASSERT_FALSE(reloc.relocalize(bad).ok());

  // Map keyframes: duplicates, bad poses, no cloud; the map is unchanged by a refused one.
  const size_t before = reloc.size();
  Keyframe dup = keyframe(3, Pose(), {Eigen::Vector3d(1, 0, 0)});
  EXPECT_NE(reloc.add_map_keyframe(dup).error().message.find("already in the map"), std::string::npos);
  dup.robot_id = 2;  // the same id from another robot is another keyframe
  EXPECT_TRUE(reloc.add_map_keyframe(dup).ok());
  Keyframe nan_pose = keyframe(50, Pose(), {Eigen::Vector3d(1, 0, 0)});
  nan_pose.T_world_body.q.w() = nan;
  EXPECT_FALSE(reloc.add_map_keyframe(nan_pose).ok());
  Keyframe no_cloud = keyframe(51, Pose(), {});
  no_cloud.cloud_body = nullptr;
  EXPECT_FALSE(reloc.add_map_keyframe(no_cloud).ok());
  EXPECT_FALSE(reloc.add_map_keyframe(keyframe(52, Pose(), {})).ok());
  EXPECT_EQ(reloc.size(), before + 1);

  const Status unknown = reloc.set_map_keyframe_pose(0, 99, Pose());
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().code, ErrorCode::kNotFound);
  EXPECT_FALSE(reloc.set_map_keyframe_pose(7, 0, Pose()).ok());  // no such robot
  Pose nan_move;
  nan_move.p.z() = nan;
  // All or nothing: the good entry before the bad one is not applied either.
  EXPECT_FALSE(reloc.set_map_keyframe_poses(0, {{0, Pose()}, {1, nan_move}}).ok());
  auto still = reloc.relocalize(courtyard_query(test::yaw_pose(0.3, Eigen::Vector3d(0.5, 0, 1.5)), 3));
  ASSERT_TRUE(still.ok());
  EXPECT_TRUE(still->success) << still->reason;
}

TEST(RelocalizationOptions, RejectBadValuesNamingTheKey) {
  RelocalizationOptions o;
  o.descriptor_sectors = 2;
  auto r = Relocalizer::create(o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("descriptor_sectors"), std::string::npos) << r.error().message;
  o = RelocalizationOptions{};
  o.yaw_seeds = 20;
  o.descriptor_sectors = 12;
  EXPECT_NE(o.validate().error().message.find("yaw_seeds"), std::string::npos);
  o = RelocalizationOptions{};
  o.icp.correspondence_distances = {0.3, 1.0};
  EXPECT_FALSE(o.validate().ok());

  LoopOptions loop;
  ASSERT_TRUE(load_options_from_string("relocalization: {max_candidates: 3, icp: {max_iterations: 10}}\n", loop,
                                       "loop.yaml")
                  .ok());
  EXPECT_EQ(loop.relocalization.max_candidates, 3);
  EXPECT_EQ(loop.relocalization.icp.max_iterations, 10);
  LoopOptions typo;
  const Status bad = load_options_from_string("relocalization: {max_candidate: 3}\n", typo, "loop.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("relocalization.max_candidate"), std::string::npos) << bad.error().message;
  LoopOptions range;
  const Status out = load_options_from_string("relocalization: {min_inlier_ratio: 1.5}\n", range, "loop.yaml");
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.error().message.find("relocalization.min_inlier_ratio"), std::string::npos) << out.error().message;
}

}  // namespace
}  // namespace slict::loop
