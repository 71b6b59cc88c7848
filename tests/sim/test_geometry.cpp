// Ray casting and distances of the analytic surfaces, against hand-computed answers and against a
// brute-force cast over every primitive.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "slict/sim/random.hpp"
#include "slict/sim/trajectory.hpp"
#include "slict/sim/world.hpp"
#include "slict/sim/worlds.hpp"

namespace slict::sim {
namespace {

Ray ray(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  Ray r;
  r.origin = o;
  r.direction = d.normalized();
  r.t_max = 1000.0;
  return r;
}

double cast_t(const Primitive& p, const Ray& r) {
  Hit h;
  h.t = r.t_max;
  return p.intersect(r, h) ? h.t : -1.0;
}

TEST(SimGeometry, BoxHitsAndMissesByHand) {
  // A box 2 x 4 x 6 centred at (10, 0, 0), turned 90 degrees about z: its x half extent is 2 now.
  const Primitive box(Shape::kBox, Pose(quaternion_from_ypr(0.5 * std::numbers::pi, 0, 0), Eigen::Vector3d(10, 0, 0)),
                      Eigen::Vector3d(1, 2, 3), 0.5F);
  EXPECT_NEAR(cast_t(box, ray({0, 0, 0}, {1, 0, 0})), 8.0, 1e-12);
  EXPECT_NEAR(cast_t(box, ray({0, 0, 0}, {1, 0, 0.25})), std::hypot(8.0, 2.0), 1e-12);
  EXPECT_LT(cast_t(box, ray({0, 1.5, 0}, {1, 0, 0})), 0.0);   // passes beside it (y half extent 1)
  EXPECT_NEAR(cast_t(box, ray({10, 0, 0}, {0, 0, 1})), 3.0, 1e-12);  // from inside: the exit face
  EXPECT_NEAR(box.distance({10, 0, 5}), 2.0, 1e-12);
  EXPECT_NEAR(box.distance({10, 0, 2}), 1.0, 1e-12);  // inside, 1 m under the top
  EXPECT_NEAR(box.distance({13, 2, 3}), std::hypot(1.0, 1.0), 1e-12);  // off a corner edge
  EXPECT_TRUE(box.contains({11.9, 0.9, 2.9}));
  EXPECT_FALSE(box.contains({10, 1.1, 0}));  // the turned box is 1 m wide along y
}

TEST(SimGeometry, CylinderSideAndCaps) {
  const Primitive pole(Shape::kCylinder, Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(5, 0, 2)),
                       Eigen::Vector3d(0.5, 0.5, 2.0), 0.5F);
  EXPECT_NEAR(cast_t(pole, ray({0, 0, 1}, {1, 0, 0})), 4.5, 1e-12);
  EXPECT_NEAR(cast_t(pole, ray({0, 0.3, 1}, {1, 0, 0})), 5.0 - std::sqrt(0.25 - 0.09), 1e-12);
  EXPECT_NEAR(cast_t(pole, ray({5, 0, 10}, {0, 0, -1})), 6.0, 1e-12);  // the top cap at z = 4
  EXPECT_LT(cast_t(pole, ray({0, 0, 4.5}, {1, 0, 0})), 0.0);           // over it
  EXPECT_NEAR(pole.distance({5, 2, 1}), 1.5, 1e-12);
  EXPECT_NEAR(pole.distance({5, 0, 5}), 1.0, 1e-12);
  EXPECT_TRUE(pole.contains({5.3, 0.3, 3.9}));
  EXPECT_FALSE(pole.contains({5.4, 0.4, 1}));  // outside the radius
}

TEST(SimGeometry, EllipsoidAndSphere) {
  const Primitive e(Shape::kEllipsoid, Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0)),
                    Eigen::Vector3d(3, 2, 1), 0.5F);
  EXPECT_NEAR(cast_t(e, ray({10, 0, 0}, {-1, 0, 0})), 7.0, 1e-12);
  EXPECT_NEAR(cast_t(e, ray({0, 10, 0}, {0, -1, 0})), 8.0, 1e-12);
  EXPECT_NEAR(cast_t(e, ray({0, 0, 10}, {0, 0, -1})), 9.0, 1e-12);
  // Distance is exact on the surface and along an axis (first order elsewhere).
  EXPECT_NEAR(e.distance({3, 0, 0}), 0.0, 1e-12);
  EXPECT_NEAR(e.distance({0, 0, 1.01}), 0.01, 1e-4);
  EXPECT_TRUE(e.contains({2.9, 0, 0}));
  EXPECT_FALSE(e.contains({0, 0, 1.01}));
  const Primitive sphere(Shape::kEllipsoid, Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 1, 1)),
                         Eigen::Vector3d(2, 2, 2), 0.5F);
  EXPECT_NEAR(sphere.distance({1, 1, 4}), 1.0, 1e-12);
  EXPECT_NEAR(cast_t(sphere, ray({1, 1, 1}, {0, 1, 0})), 2.0, 1e-12);  // from inside
}

TEST(SimGeometry, PlaneAndHeightfield) {
  const Plane ground{Eigen::Vector3d::UnitZ(), 0.0, 0.3F};
  Hit h;
  h.t = 1e9;
  ASSERT_TRUE(ground.intersect(ray({0, 0, 2}, {1, 0, -1}), h));
  EXPECT_NEAR(h.t, 2.0 * std::sqrt(2.0), 1e-12);
  const Heightfield hf(0.5, {{0.3, 0.2, 0.1, 0.4}, {0.1, -0.7, 0.9, 1.0}}, 0.2F);
  SequenceRng rng(7, Stream::kWorld);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d o(rng.uniform(-20, 20), rng.uniform(-20, 20), 2.0);
    const Eigen::Vector3d d(rng.uniform(-1, 1), rng.uniform(-1, 1), -rng.uniform(0.05, 1.0));
    Hit hit;
    hit.t = 1e9;
    const Ray r = ray(o, d);
    ASSERT_TRUE(hf.intersect(r, hit));
    const Eigen::Vector3d p = r.origin + hit.t * r.direction;
    EXPECT_NEAR(p.z(), hf.height(p.x(), p.y()), 1e-8);
    EXPECT_NEAR(hf.distance(p), 0.0, 1e-8);
    // No earlier crossing: the ray stays above the ground before the hit (checked every 1 cm).
    for (double t = 0.0; t < hit.t - 0.01; t += 0.01) {
      const Eigen::Vector3d q = r.origin + t * r.direction;
      ASSERT_GT(q.z(), hf.height(q.x(), q.y())) << "ray " << i << " t " << t;
    }
  }
  Hit up;
  up.t = 1e9;
  EXPECT_FALSE(hf.intersect(ray({0, 0, 2}, {0.1, 0, 1}), up));
}

TEST(SimWorld, GridCastEqualsBruteForceInEveryWorld) {
  for (const WorldKind kind : {WorldKind::kUrban, WorldKind::kForest, WorldKind::kCorridor}) {
    WorldOptions o;
    o.kind = kind;
    auto scene = make_scene(o, 100.0, 100.0, 3);
    ASSERT_TRUE(scene.ok());
    const World& grid = (*scene)->world;
    World brute;  // the same surfaces, never built: cast() tests every primitive
    for (const auto& p : grid.primitives()) brute.add(p);
    for (const auto& p : grid.planes()) brute.add(p);
    if (grid.ground()) brute.set_ground(*grid.ground());
    SequenceRng rng(11, Stream::kWorld);
    int hits = 0;
    for (int i = 0; i < 3000; ++i) {
      const Eigen::Vector3d o3(rng.uniform(-40, 150), rng.uniform(-40, 90), rng.uniform(0.5, 4.0));
      const Eigen::Vector3d d(rng.gaussian(), rng.gaussian(), 0.3 * rng.gaussian());
      const Ray r = ray(o3, d);
      const auto a = grid.cast(r), b = brute.cast(r);
      ASSERT_EQ(a.has_value(), b.has_value()) << "ray " << i;
      if (!a) continue;
      ++hits;
      EXPECT_NEAR(a->t, b->t, 1e-9) << "ray " << i;
      EXPECT_NEAR(grid.distance(r.origin + a->t * r.direction, 1.0), 0.0, 1e-6);
    }
    EXPECT_GT(hits, 1000);
  }
}

}  // namespace
}  // namespace slict::sim
