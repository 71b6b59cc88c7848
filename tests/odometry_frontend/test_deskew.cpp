// Deskew (eq. 6) of a synthetic scan of a plane taken during known motion: with poses propagated from the
// IMU, every point lands on the plane; without motion compensation it does not.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "analytic_motion.hpp"
#include "slict/odometry/deskew.hpp"
#include "slict/odometry/imu_propagation.hpp"

namespace slict::odometry {
namespace {

using test::AnalyticMotion;

constexpr double kPi = 3.14159265358979323846;

// The world plane n^T x = d (a tilted ground 3 m below the start).
struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  double d = -2.5;
  double distance(const Eigen::Vector3d& x) const { return n.dot(x) - d; }
};

// A fast motion: 8 m/s, 1.1 rad/s.
AnalyticMotion fast_motion() {
  AnalyticMotion m;
  m.v0 = Eigen::Vector3d(8.0, 1.0, 0.0);
  m.w_body = Eigen::Vector3d(0.2, -0.1, 1.1);
  return m;
}

struct Scan {
  PointCloud cloud_body;                 // raw: each point in the body frame at its own time
  std::vector<Eigen::Vector3d> world;    // the true world points
};

// One 100 ms sweep of `n` rays spinning about the body z axis, 5 to 35 degrees down, hitting the plane.
Scan scan_plane(const AnalyticMotion& m, const Plane& plane, Time stamp, size_t n) {
  Scan scan;
  scan.cloud_body.stamp = stamp;
  scan.cloud_body.frame_id = "body";
  for (size_t i = 0; i < n; ++i) {
    const double u = static_cast<double>(i) / static_cast<double>(n);
    const auto dt_ns = static_cast<int32_t>(u * 1e8);
    const Time t = stamp + Duration::nanoseconds(dt_ns);
    const double azimuth = 2.0 * kPi * u;
    const double elevation = -(5.0 + 30.0 * static_cast<double>(i % 16) / 15.0) * kPi / 180.0;
    const Eigen::Vector3d ray_body(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                                   std::sin(elevation));
    const Pose T = m.T_world_body(t);
    const Eigen::Vector3d ray_world = T.q * ray_body;
    const double range = -plane.distance(T.p) / plane.n.dot(ray_world);
    if (!(range > 0.0 && range < 100.0)) continue;
    const Eigen::Vector3d world = T.p + range * ray_world;
    const Eigen::Vector3d body = T.inverse() * world;
    Point p;
    p.x = static_cast<float>(body.x());
    p.y = static_cast<float>(body.y());
    p.z = static_cast<float>(body.z());
    p.dt_ns = dt_ns;
    p.ring = static_cast<uint16_t>(i % 16);
    scan.cloud_body.points.push_back(p);
    scan.world.push_back(world);
  }
  return scan;
}

struct Fixture {
  AnalyticMotion motion = fast_motion();
  Plane plane;
  Time t_start = motion.t_origin + Duration::milliseconds(200);
  Time t_end = t_start + Duration::milliseconds(100);
  Scan scan = scan_plane(motion, plane, t_start, 20000);
  std::vector<ImuSample> imu = motion.imu_samples(motion.t_origin, t_end + Duration::milliseconds(10),
                                                  Duration::microseconds(2500));  // 400 Hz

  PoseTrajectory forward() const {
    auto prop = propagate_forward(motion.state(t_start), imu, t_end, PropagationOptions());
    return prop.ok() ? prop->T_world_body : PoseTrajectory();
  }
};

double max_plane_distance(const PointCloud& cloud_world, const Plane& plane) {
  double worst = 0;
  for (const Point& p : cloud_world.points) worst = std::max(worst, std::abs(plane.distance(p.xyz_d())));
  return worst;
}

TEST(Deskew, PropagatedPosesPutEveryPointOnThePlane) {
  const Fixture f;
  ASSERT_GT(f.scan.cloud_body.size(), 18000u);
  const PoseTrajectory traj = f.forward();
  ASSERT_EQ(traj.size(), 41u);  // t_start, the 39 samples strictly inside, t_end
  const auto out = deskew_to_world(f.scan.cloud_body, traj, DeskewOptions());
  ASSERT_TRUE(out.ok()) << out.error().to_string();
  EXPECT_EQ(out->stats.output_points, f.scan.cloud_body.size());
  EXPECT_EQ(out->stats.dropped_points, 0u);
  EXPECT_EQ(out->cloud.frame_id, "world");
  EXPECT_EQ(out->cloud.stamp, f.scan.cloud_body.stamp);
  EXPECT_LT(max_plane_distance(out->cloud, f.plane), 1e-4);
  double worst = 0;
  for (size_t i = 0; i < out->cloud.size(); ++i) {
    worst = std::max(worst, (out->cloud.points[i].xyz_d() - f.scan.world[i]).norm());
    EXPECT_EQ(out->cloud.points[i].dt_ns, f.scan.cloud_body.points[i].dt_ns);
    EXPECT_EQ(out->cloud.points[i].ring, f.scan.cloud_body.points[i].ring);
  }
  EXPECT_LT(worst, 2e-4);
}

TEST(Deskew, WithoutMotionCompensationThePlaneIsSmeared) {
  const Fixture f;
  // Every point at the start pose: the 0.8 m and 6 degrees of motion during the sweep distort the plane.
  auto start_only = PoseTrajectory::create({StampedPose{f.t_start, f.motion.T_world_body(f.t_start)}});
  ASSERT_TRUE(start_only.ok());
  DeskewOptions options;
  options.max_extrapolation = Duration::seconds(1.0);
  const auto out = deskew_to_world(f.scan.cloud_body, *start_only, options);
  ASSERT_TRUE(out.ok());
  EXPECT_GT(max_plane_distance(out->cloud, f.plane), 0.1);
}

TEST(Deskew, BackwardPropagatedPosesWorkToo) {
  const Fixture f;
  const auto prop = propagate_backward(f.motion.state(f.t_end), f.imu, f.t_start, PropagationOptions());
  ASSERT_TRUE(prop.ok());
  const auto out = deskew_to_world(f.scan.cloud_body, prop->T_world_body, DeskewOptions());
  ASSERT_TRUE(out.ok());
  EXPECT_LT(max_plane_distance(out->cloud, f.plane), 1e-4);
}

TEST(Deskew, ToReferenceGivesTheBodyFrameAtTheReferenceTime) {
  const Fixture f;
  const PoseTrajectory traj = f.forward();
  const auto out = deskew_to_reference(f.scan.cloud_body, traj, f.t_end, DeskewOptions());
  ASSERT_TRUE(out.ok()) << out.error().to_string();
  EXPECT_EQ(out->cloud.stamp, f.t_end);
  EXPECT_EQ(out->cloud.frame_id, "body");
  const Pose T_ref_world = f.motion.T_world_body(f.t_end).inverse();
  double worst = 0;
  for (size_t i = 0; i < out->cloud.size(); ++i) {
    worst = std::max(worst, (out->cloud.points[i].xyz_d() - T_ref_world * f.scan.world[i]).norm());
    // The measurement time is kept: dt relative to the new stamp.
    EXPECT_EQ(out->cloud.point_time(i), f.scan.cloud_body.point_time(i));
  }
  EXPECT_LT(worst, 2e-4);
}

TEST(Deskew, ParallelAndSerialAgreeExactly) {
  const Fixture f;
  const PoseTrajectory traj = f.forward();
  DeskewOptions serial;
  serial.parallel_min_points = 1'000'000'000;
  DeskewOptions parallel;
  parallel.parallel_min_points = 1;
  const auto a = deskew_to_world(f.scan.cloud_body, traj, serial);
  const auto b = deskew_to_world(f.scan.cloud_body, traj, parallel);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->cloud.size(), b->cloud.size());
  for (size_t i = 0; i < a->cloud.size(); ++i) {
    ASSERT_EQ(a->cloud.points[i].x, b->cloud.points[i].x);
    ASSERT_EQ(a->cloud.points[i].y, b->cloud.points[i].y);
    ASSERT_EQ(a->cloud.points[i].z, b->cloud.points[i].z);
  }
}

TEST(Deskew, PointsOutsideThePosesAreExtrapolatedOrDroppedAndCounted) {
  const Fixture f;
  // Poses over the first 50 ms only; points up to 60 ms are extrapolated, later ones dropped.
  const auto prop = propagate_forward(f.motion.state(f.t_start), f.imu, f.t_start + Duration::milliseconds(50),
                                      PropagationOptions());
  ASSERT_TRUE(prop.ok());
  DeskewOptions options;
  options.max_extrapolation = Duration::milliseconds(10);
  const auto out = deskew_to_world(f.scan.cloud_body, prop->T_world_body, options);
  ASSERT_TRUE(out.ok());
  size_t inside = 0, extrapolated = 0, dropped = 0;
  for (const Point& p : f.scan.cloud_body.points) {
    if (p.dt_ns <= 50'000'000) {
      ++inside;
    } else if (p.dt_ns <= 60'000'000) {
      ++extrapolated;
    } else {
      ++dropped;
    }
  }
  ASSERT_GT(extrapolated, 0u);
  EXPECT_EQ(out->stats.input_points, f.scan.cloud_body.size());
  EXPECT_EQ(out->stats.extrapolated_points, extrapolated);
  EXPECT_EQ(out->stats.dropped_points, dropped);
  EXPECT_EQ(out->stats.output_points, inside + extrapolated);
  for (const Point& p : out->cloud.points) EXPECT_LE(p.dt_ns, 60'000'000);
  // 10 ms of constant-velocity extrapolation at 8 m/s and 1.1 rad/s: within a centimetre of the plane.
  EXPECT_LT(max_plane_distance(out->cloud, f.plane), 1e-2);
}

TEST(Deskew, RejectsAnEmptyTrajectoryAndFarReferenceTimes) {
  const Fixture f;
  EXPECT_FALSE(deskew_to_world(f.scan.cloud_body, PoseTrajectory(), DeskewOptions()).ok());
  const auto far = deskew_to_reference(f.scan.cloud_body, f.forward(), f.t_start + Duration::seconds(3.0), DeskewOptions());
  ASSERT_FALSE(far.ok());
  EXPECT_NE(far.error().message.find("2.1 s"), std::string::npos);
  DeskewOptions bad;
  bad.parallel_min_points = 0;
  EXPECT_FALSE(bad.validate().ok());
}

}  // namespace
}  // namespace slict::odometry
