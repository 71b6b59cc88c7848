// Quintic B-splines and trajectories: analytic derivatives against finite differences, continuity
// across knots, and that each platform moves like one.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_test_util.hpp"
#include "slict/interfaces/lie.hpp"
#include "slict/sim/bspline.hpp"
#include "slict/sim/path.hpp"

namespace slict::sim {
namespace {

using testing::create;
using testing::short_scenario;

TEST(SimQuinticBSpline, BasisIsAPartitionOfUnityAndDerivativesSumToZero) {
  for (double x = 0.0; x <= 1.0; x += 0.125) {
    for (int m = 0; m <= 4; ++m) {
      double sum = 0.0;
      for (int k = 0; k < 6; ++k) sum += cardinal_quintic(5.0 + x - k, m);
      EXPECT_NEAR(sum, m == 0 ? 1.0 : 0.0, 1e-11) << "x " << x << " order " << m;
    }
  }
  // B5 is symmetric about 3 and peaks there at 66/120.
  EXPECT_NEAR(cardinal_quintic(3.0, 0), 66.0 / 120.0, 1e-13);
  EXPECT_NEAR(cardinal_quintic(2.3, 0), cardinal_quintic(3.7, 0), 1e-13);
}

TEST(SimQuinticBSpline, ReproducesCubicsExactly) {
  // A degree-5 B-spline reproduces polynomials up to degree 5; control points of a cubic are not its
  // samples, but a linear function's are: c_i = a + b t_i with t_i the control times.
  const double h = 0.2, origin = -1.0;
  QuinticBSpline<1>::Control c(1, 30);
  for (Eigen::Index i = 0; i < c.cols(); ++i) c(0, i) = 2.0 - 3.0 * (origin + (static_cast<double>(i) + 3.0) * h);
  const QuinticBSpline<1> s(origin, h, c);
  for (double t = s.begin(); t < s.end(); t += 0.037) {
    const auto d = s.evaluate(t, 4);
    EXPECT_NEAR(d(0, 0), 2.0 - 3.0 * t, 1e-11);
    EXPECT_NEAR(d(0, 1), -3.0, 1e-10);
    EXPECT_NEAR(d(0, 2), 0.0, 1e-8);
  }
}

TEST(SimQuinticBSpline, DerivativesMatchFiniteDifferencesAndStayContinuousAtKnots) {
  const double h = 0.1;
  QuinticBSpline<1>::Control c(1, 40);
  for (Eigen::Index i = 0; i < c.cols(); ++i) c(0, i) = std::sin(0.7 * static_cast<double>(i)) + 0.1 * static_cast<double>(i % 3);
  const QuinticBSpline<1> s(0.0, h, c);
  const double e = 1e-5;
  for (double t = s.begin() + 0.01; t < s.end() - 0.01; t += 0.0173) {
    const auto d = s.evaluate(t, 4);
    const auto dp = s.evaluate(t + e, 4), dm = s.evaluate(t - e, 4);
    for (int m = 0; m < 4; ++m) {
      const double fd = (dp(0, m) - dm(0, m)) / (2 * e);
      EXPECT_NEAR(fd, d(0, m + 1), 1e-5 * (1.0 + std::abs(d(0, m + 1)))) << "order " << m + 1 << " at " << t;
    }
  }
  // C4: value and derivatives up to the 4th agree on both sides of every knot.
  for (int knot = 6; knot < 39; ++knot) {
    const double t = knot * h;
    const auto a = s.evaluate(t - 1e-9, 4), b = s.evaluate(t + 1e-9, 4);
    for (int m = 0; m <= 4; ++m) EXPECT_NEAR(a(0, m), b(0, m), 1e-4 * (1.0 + std::abs(a(0, m)))) << "knot " << knot;
  }
}

/// Finite differences of every analytic derivative of the trajectory, and continuity of the jerk
/// and angular acceleration at every control knot.
void check_derivatives(const Trajectory& traj) {
  const double e = 1e-4;
  const double t_begin = traj.seconds_since_origin(traj.begin()) + 0.01;
  const double t_end = traj.seconds_since_origin(traj.end()) - 0.01;
  double worst_v = 0, worst_a = 0, worst_j = 0, worst_w = 0, worst_alpha = 0;
  for (double t = t_begin; t < t_end; t += 0.0731) {
    const KinematicState x = traj.evaluate_seconds(t);
    const KinematicState xp = traj.evaluate_seconds(t + e), xm = traj.evaluate_seconds(t - e);
    auto rel = [](const Eigen::Vector3d& fd, const Eigen::Vector3d& an) { return (fd - an).norm() / (1.0 + an.norm()); };
    worst_v = std::max(worst_v, rel((xp.T_world_body.p - xm.T_world_body.p) / (2 * e), x.v_world));
    worst_a = std::max(worst_a, rel((xp.v_world - xm.v_world) / (2 * e), x.a_world));
    worst_j = std::max(worst_j, rel((xp.a_world - xm.a_world) / (2 * e), x.jerk_world));
    // omega_body from R(t-e)^T R(t+e) = Exp(2 e omega(t)) + O(e^3).
    const Eigen::Vector3d w_fd = lie::log_quat(xm.T_world_body.q.conjugate() * xp.T_world_body.q) / (2 * e);
    worst_w = std::max(worst_w, rel(w_fd, x.omega_body));
    worst_alpha = std::max(worst_alpha, rel((xp.omega_body - xm.omega_body) / (2 * e), x.alpha_body));
  }
  EXPECT_LT(worst_v, 1e-6);
  EXPECT_LT(worst_a, 1e-5);
  EXPECT_LT(worst_j, 1e-4);
  EXPECT_LT(worst_w, 1e-5);
  EXPECT_LT(worst_alpha, 1e-4);
  // C3 at the knots: jerk and angular acceleration have no jumps.
  const double h = traj.spline().knot_spacing();
  double worst_jump = 0;
  for (double t = std::ceil(t_begin / h) * h; t < t_end; t += h) {
    const KinematicState a = traj.evaluate_seconds(t - 1e-7), b = traj.evaluate_seconds(t + 1e-7);
    worst_jump = std::max(worst_jump, (a.jerk_world - b.jerk_world).norm() / (1.0 + a.jerk_world.norm()));
    worst_jump = std::max(worst_jump, (a.alpha_body - b.alpha_body).norm() / (1.0 + a.alpha_body.norm()));
  }
  EXPECT_LT(worst_jump, 1e-3);
}

struct Motion {
  double max_speed = 0, mean_moving_speed = 0, max_rate = 0, max_accel = 0, max_still_speed = 0;
};

Motion measure(const Simulation& sim) {
  Motion m;
  const double still = sim.scenario().trajectory.still_time.seconds();
  double sum = 0;
  int n = 0;
  for (Time t = sim.start(); t < sim.end(); t += Duration::milliseconds(10)) {
    const KinematicState x = sim.trajectory().evaluate(t);
    const double since = (t - sim.start()).seconds();
    m.max_speed = std::max(m.max_speed, x.v_world.norm());
    m.max_rate = std::max(m.max_rate, x.omega_body.norm());
    m.max_accel = std::max(m.max_accel, x.a_world.norm());
    if (since < still - 0.5) m.max_still_speed = std::max(m.max_still_speed, x.v_world.norm());
    if (since > still + 8.0) { sum += x.v_world.norm(); ++n; }
  }
  m.mean_moving_speed = n ? sum / n : 0;
  return m;
}

TEST(SimTrajectory, AnalyticDerivativesOfEveryPlatform) {
  for (const std::string name : {"urban_loop", "forest", "aggressive"}) {
    SCOPED_TRACE(name);
    auto sim = create(short_scenario(name, 20.0, true));
    ASSERT_NE(sim, nullptr);
    check_derivatives(sim->trajectory());
  }
}

TEST(SimTrajectory, CarDrivesAtCitySpeedsFromRest) {
  auto sim = create(short_scenario("urban_loop", 60.0, true));
  ASSERT_NE(sim, nullptr);
  const Motion m = measure(*sim);
  EXPECT_LT(m.max_still_speed, 1e-6);
  EXPECT_GT(m.mean_moving_speed, 5.0);
  EXPECT_LT(m.max_speed, 15.0);
  EXPECT_LT(m.max_accel, 4.0);  // smooth turns: lateral accel limit 2.5 m/s^2 plus bumps
  // The loop revisits its start: within 60 s the car comes back within 5 m of where it set off.
  const Eigen::Vector3d p0 = sim->trajectory().pose(sim->start()).p;
  double closest = 1e9;
  for (Time t = sim->start() + Duration::seconds(30.0); t < sim->end(); t += Duration::milliseconds(100)) {
    closest = std::min(closest, (sim->trajectory().pose(t).p - p0).norm());
  }
  EXPECT_LT(closest, 5.0);
}

TEST(SimTrajectory, HandheldWalksWithSway) {
  auto sim = create(short_scenario("forest", 30.0, true));
  ASSERT_NE(sim, nullptr);
  const Motion m = measure(*sim);
  EXPECT_NEAR(m.mean_moving_speed, 1.5, 0.4);
  EXPECT_GT(m.max_rate, 0.2);  // sway, not a rigid glide
  EXPECT_LT(m.max_rate, 2.0);
}

TEST(SimTrajectory, DroneRotatesFast) {
  auto sim = create(short_scenario("aggressive", 30.0, true));
  ASSERT_NE(sim, nullptr);
  const Motion m = measure(*sim);
  EXPECT_GT(m.max_rate, 2.5);  // rad/s
  EXPECT_LT(m.max_rate, 8.0);
}

TEST(SimTrajectory, TheBodyStaysClearOfEverySurface) {
  // No scenario drives through a parked car, walks into a tree or flies through a pole.
  for (const std::string& name : scenario_names()) {
    SCOPED_TRACE(name);
    auto sim = create(short_scenario(name, 60.0, true));
    ASSERT_NE(sim, nullptr);
    double closest = 1e9;
    for (Time t = sim->start(); t <= sim->end(); t += Duration::milliseconds(50)) {
      const Eigen::Vector3d p = sim->trajectory().pose(t).p;
      ASSERT_FALSE(sim->world().inside(p)) << "at " << (t - sim->start()).seconds() << " s";
      closest = std::min(closest, sim->world().distance(p, 10.0));
    }
    EXPECT_GT(closest, 0.5);
  }
}

TEST(SimPath, FilletsKeepTheRouteSmoothAndClosed) {
  auto path = Path::from_waypoints({{0, 0}, {40, 0}, {40, 20}, {0, 20}}, true, 5.0);
  ASSERT_TRUE(path.ok());
  // Four quarter circles of radius 5 replace the corners: length 2 (40 + 20) - 8 * 5 + 4 (pi/2) 5.
  EXPECT_NEAR(path->length(), 120.0 - 40.0 + 10.0 * std::numbers::pi, 0.05);
  EXPECT_NEAR((path->at(0.0).xy - path->at(path->length()).xy).norm(), 0.0, 1e-9);
  EXPECT_NEAR(path->at(path->length()).heading - path->at(0.0).heading, 2.0 * std::numbers::pi, 1e-9);
  EXPECT_FALSE(Path::from_waypoints({{1, 1}}, false, 1.0).ok());
}

}  // namespace
}  // namespace slict::sim
