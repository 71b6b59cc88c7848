// IMU propagation (imu_propagation.hpp) against the closed-form motion of analytic_motion.hpp.
#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "analytic_motion.hpp"
#include "slict/interfaces/lie.hpp"
#include "slict/odometry/imu_propagation.hpp"
#include "slict/odometry/preintegration.hpp"

namespace slict::odometry {
namespace {

using test::AnalyticMotion;
using test::rotation_error;

struct Errors {
  double rotation = 0;  // rad
  double position = 0;  // m
  double velocity = 0;  // m/s
};

Errors state_errors(const NavState& x, const AnalyticMotion& m) {
  return {rotation_error(x.q_world_body, m.q(x.stamp)), (x.p_world_body - m.p(x.stamp)).norm(),
          (x.v_world - m.v(x.stamp)).norm()};
}

Errors max_errors(const Propagation& prop, const AnalyticMotion& m) {
  Errors worst;
  for (const NavState& x : prop.states) {
    const Errors e = state_errors(x, m);
    worst.rotation = std::max(worst.rotation, e.rotation);
    worst.position = std::max(worst.position, e.position);
    worst.velocity = std::max(worst.velocity, e.velocity);
  }
  return worst;
}

// An interval whose ends fall between IMU samples.
struct Interval {
  AnalyticMotion motion;
  Time t0 = motion.t_origin + Duration::microseconds(12'345);
  Time t1 = motion.t_origin + Duration::microseconds(512'345);
  std::vector<ImuSample> samples(double rate_hz) const {
    const Duration period = Duration::seconds(1.0 / rate_hz);
    return motion.imu_samples(motion.t_origin, t1 + period * 2, period);
  }
};

PropagationOptions options_for(IntegrationScheme scheme) {
  PropagationOptions o;
  o.scheme = scheme;
  return o;
}

TEST(ImuPropagation, ForwardMatchesClosedFormAt400Hz) {
  const Interval s;
  const std::vector<ImuSample> imu = s.samples(400.0);
  const auto prop = propagate_forward(s.motion.state(s.t0), imu, s.t1, options_for(IntegrationScheme::kMidpoint));
  ASSERT_TRUE(prop.ok()) << prop.error().to_string();
  ASSERT_EQ(prop->states.front().stamp, s.t0);
  ASSERT_EQ(prop->states.back().stamp, s.t1);
  EXPECT_TRUE(prop->imu_covers_interval);
  // t0, the 200 samples strictly inside (t0, t1), t1.
  EXPECT_EQ(prop->states.size(), 202u);
  const Errors e = max_errors(*prop, s.motion);
  // Constant rate: the rotation is exact; the second-order scheme leaves micrometres over 0.5 s.
  EXPECT_LT(e.rotation, 1e-9);
  EXPECT_LT(e.position, 2e-5);
  EXPECT_LT(e.velocity, 1e-4);
  EXPECT_GT(e.position, 1e-9);  // the motion really exercises the discretisation
}

TEST(ImuPropagation, BackwardMatchesClosedFormAt400Hz) {
  const Interval s;
  const std::vector<ImuSample> imu = s.samples(400.0);
  const auto prop = propagate_backward(s.motion.state(s.t1), imu, s.t0, options_for(IntegrationScheme::kMidpoint));
  ASSERT_TRUE(prop.ok()) << prop.error().to_string();
  ASSERT_EQ(prop->states.front().stamp, s.t0);
  ASSERT_EQ(prop->states.back().stamp, s.t1);
  for (size_t i = 1; i < prop->states.size(); ++i) EXPECT_LT(prop->states[i - 1].stamp, prop->states[i].stamp);
  const Errors e = max_errors(*prop, s.motion);
  EXPECT_LT(e.rotation, 1e-9);
  EXPECT_LT(e.position, 2e-5);
  EXPECT_LT(e.velocity, 1e-4);
}

// Position error at t1 after forward propagation and at t0 after backward propagation.
std::pair<double, double> end_errors(const Interval& s, double rate, IntegrationScheme scheme) {
  const auto fwd = propagate_forward(s.motion.state(s.t0), s.samples(rate), s.t1, options_for(scheme));
  const auto bwd = propagate_backward(s.motion.state(s.t1), s.samples(rate), s.t0, options_for(scheme));
  if (!fwd.ok() || !bwd.ok()) return {1e9, 1e9};
  return {state_errors(fwd->states.back(), s.motion).position, state_errors(bwd->states.front(), s.motion).position};
}

TEST(ImuPropagation, ErrorDecreasesWithRateAtEachSchemesOrder) {
  const Interval s;
  struct Case {
    IntegrationScheme scheme;
    double ratio_lo, ratio_hi;  // error(2 rate) / error(rate)
  };
  // First order: halving the step halves the error; second order: quarters it.
  for (const Case c : {Case{IntegrationScheme::kEuler, 0.38, 0.62}, Case{IntegrationScheme::kMidpoint, 0.15, 0.35},
                       Case{IntegrationScheme::kTrapezoid, 0.15, 0.35}}) {
    double previous_fwd = 0, previous_bwd = 0;
    for (double rate : {25.0, 50.0, 100.0, 200.0, 400.0, 800.0}) {
      const auto [fwd, bwd] = end_errors(s, rate, c.scheme);
      if (previous_fwd > 0) {
        EXPECT_LT(fwd, c.ratio_hi * previous_fwd) << "scheme " << int(c.scheme) << " rate " << rate;
        EXPECT_GT(fwd, c.ratio_lo * previous_fwd) << "scheme " << int(c.scheme) << " rate " << rate;
        EXPECT_LT(bwd, c.ratio_hi * previous_bwd) << "scheme " << int(c.scheme) << " rate " << rate;
        EXPECT_GT(bwd, c.ratio_lo * previous_bwd) << "scheme " << int(c.scheme) << " rate " << rate;
      }
      previous_fwd = fwd;
      previous_bwd = bwd;
    }
  }
}

TEST(ImuPropagation, SecondOrderSchemesBeatEuler) {
  const Interval s;
  const double euler = end_errors(s, 100.0, IntegrationScheme::kEuler).first;
  EXPECT_LT(end_errors(s, 100.0, IntegrationScheme::kMidpoint).first, 0.05 * euler);
  EXPECT_LT(end_errors(s, 100.0, IntegrationScheme::kTrapezoid).first, 0.05 * euler);
}

TEST(ImuPropagation, BackwardIsTheExactInverseOfForward) {
  const Interval s;
  const std::vector<ImuSample> imu = s.samples(200.0);
  const NavState x0 = s.motion.state(s.t0);
  const auto fwd = propagate_forward(x0, imu, s.t1, PropagationOptions());
  ASSERT_TRUE(fwd.ok());
  const auto bwd = propagate_backward(fwd->states.back(), imu, s.t0, PropagationOptions());
  ASSERT_TRUE(bwd.ok());
  ASSERT_EQ(bwd->states.size(), fwd->states.size());
  for (size_t i = 0; i < fwd->states.size(); ++i) {
    const NavState& a = fwd->states[i];
    const NavState& b = bwd->states[i];
    ASSERT_EQ(a.stamp, b.stamp);
    EXPECT_LT(rotation_error(a.q_world_body, b.q_world_body), 1e-12);
    EXPECT_LT((a.p_world_body - b.p_world_body).norm(), 1e-9);
    EXPECT_LT((a.v_world - b.v_world).norm(), 1e-9);
  }
}

TEST(ImuPropagation, ExactForConstantWorldAccelerationWithoutRotation) {
  // R constant and a constant: the scheme integrates exactly, for any boundaries and a 10 Hz IMU.
  AnalyticMotion m;
  m.bias_gyro.setZero();
  m.a_body.setZero();
  m.w_body = Eigen::Vector3d(1e-12, 0, 0);  // keeps the closed form's 1/theta finite; rotation ~ 0
  const Time t0 = m.t_origin + Duration::milliseconds(37);
  const Time t1 = m.t_origin + Duration::milliseconds(1237);
  const std::vector<ImuSample> imu = m.imu_samples(m.t_origin, t1 + Duration::milliseconds(200), Duration::milliseconds(100));
  const auto prop = propagate_forward(m.state(t0), imu, t1, PropagationOptions());
  ASSERT_TRUE(prop.ok());
  EXPECT_EQ(prop->states.size(), 14u);  // t0, 12 samples at 0.1 .. 1.2 s, t1
  for (const NavState& x : prop->states) EXPECT_LT((x.p_world_body - m.p(x.stamp)).norm(), 1e-9);
  EXPECT_LT((prop->states.back().p_world_body - m.p(t1)).norm(), 1e-9);
  EXPECT_LT((prop->states.back().v_world - m.v(t1)).norm(), 1e-9);
  EXPECT_EQ(prop->longest_imu_step, Duration::milliseconds(100));
}

TEST(ImuPropagation, MatchesThePreintegrationPrediction) {
  const Interval s;
  const std::vector<ImuSample> imu = s.samples(200.0);
  const NavState x0 = s.motion.state(s.t0);
  // kMidpoint is the preintegration's discretisation: the two agree to rounding.
  const auto prop = propagate_forward(x0, imu, s.t1, options_for(IntegrationScheme::kMidpoint));
  ASSERT_TRUE(prop.ok());
  Preintegration pre(s.t0, x0.bias_gyro, x0.bias_accel, ImuNoise());
  ASSERT_TRUE(pre.integrate(imu, s.t1));
  const NavState predicted = pre.predict(x0, PropagationOptions().gravity_world());
  const NavState& x1 = prop->states.back();
  EXPECT_LT(rotation_error(predicted.q_world_body, x1.q_world_body), 1e-9);
  EXPECT_LT((predicted.p_world_body - x1.p_world_body).norm(), 1e-8);
  EXPECT_LT((predicted.v_world - x1.v_world).norm(), 1e-8);
}

TEST(ImuPropagation, PoseAtInterpolatesBetweenPropagatedPoses) {
  const Interval s;
  const auto prop = propagate_forward(s.motion.state(s.t0), s.samples(100.0), s.t1, PropagationOptions());
  ASSERT_TRUE(prop.ok());
  const PoseTrajectory& traj = prop->T_world_body;
  ASSERT_EQ(traj.size(), prop->states.size());
  for (size_t i = 0; i + 1 < prop->states.size(); ++i) {
    const NavState& a = prop->states[i];
    const NavState& b = prop->states[i + 1];
    const Pose at_a = traj.pose_at(a.stamp);
    EXPECT_LT(rotation_error(at_a.q, a.q_world_body), 1e-12);
    EXPECT_LT((at_a.p - a.p_world_body).norm(), 1e-12);
    const Time mid = a.stamp + (b.stamp - a.stamp) / 3;
    const double sfrac = static_cast<double>((mid - a.stamp).ns()) / static_cast<double>((b.stamp - a.stamp).ns());
    const Pose expected = lie::interpolate(a.T_world_body(), b.T_world_body(), sfrac);
    const Pose got = traj.pose_at(mid);
    EXPECT_LT(rotation_error(got.q, expected.q), 1e-12);
    EXPECT_LT((got.p - expected.p).norm(), 1e-12);
    // The interpolated pose is close to the true one (propagation error plus interpolation error).
    EXPECT_LT((got.p - s.motion.p(mid)).norm(), 2e-3);
  }
}

TEST(ImuPropagation, HoldsTheNearestSampleOutsideTheSamplesAndReportsIt) {
  const Interval s;
  // Samples from 0.1 s to 0.4 s only; the interval is [0.012, 0.512].
  const std::vector<ImuSample> imu = s.motion.imu_samples(s.motion.t_origin + Duration::milliseconds(100),
                                                          s.motion.t_origin + Duration::milliseconds(400),
                                                          Duration::milliseconds(5));
  const auto prop = propagate_forward(s.motion.state(s.t0), imu, s.t1, PropagationOptions());
  ASSERT_TRUE(prop.ok());
  EXPECT_FALSE(prop->imu_covers_interval);
  EXPECT_EQ(prop->longest_imu_step, s.t1 - (s.motion.t_origin + Duration::milliseconds(400)));
  EXPECT_EQ(prop->states.back().stamp, s.t1);
}

TEST(ImuPropagation, KnotsInterpolateAtTheIntervalEnds) {
  ImuSample a;
  a.stamp = Time::from_ns(1'000'000'000);
  a.gyro = {1, 2, 3};
  a.accel = {0, 0, 10};
  ImuSample b;
  b.stamp = Time::from_ns(1'010'000'000);
  b.gyro = {3, 2, 1};
  b.accel = {10, 0, 0};
  ImuSample c = b;
  c.stamp = Time::from_ns(1'020'000'000);
  const std::vector<ImuSample> imu{a, b, c};
  bool covers = false;
  const auto knots = imu_knots(imu, Time::from_ns(1'002'500'000), Time::from_ns(1'015'000'000), &covers);
  ASSERT_TRUE(knots.ok());
  EXPECT_TRUE(covers);
  ASSERT_EQ(knots->size(), 3u);
  EXPECT_EQ((*knots)[0].stamp, Time::from_ns(1'002'500'000));
  EXPECT_LT(((*knots)[0].gyro - Eigen::Vector3d(1.5, 2, 2.5)).norm(), 1e-12);
  EXPECT_LT(((*knots)[0].accel - Eigen::Vector3d(2.5, 0, 7.5)).norm(), 1e-12);
  EXPECT_EQ((*knots)[1].stamp, b.stamp);
  EXPECT_EQ((*knots)[2].stamp, Time::from_ns(1'015'000'000));
  EXPECT_LT(((*knots)[2].gyro - b.gyro).norm(), 1e-12);
  // A zero-length interval has one knot.
  const auto single = imu_knots(imu, b.stamp, b.stamp);
  ASSERT_TRUE(single.ok());
  EXPECT_EQ(single->size(), 1u);
}

TEST(ImuPropagation, RejectsBadInputWithAMessage) {
  const Interval s;
  std::vector<ImuSample> imu = s.samples(100.0);
  const NavState x0 = s.motion.state(s.t0);
  EXPECT_FALSE(propagate_forward(x0, {}, s.t1, PropagationOptions()).ok());
  EXPECT_FALSE(propagate_forward(x0, imu, s.t0 - Duration::milliseconds(1), PropagationOptions()).ok());
  EXPECT_FALSE(propagate_backward(s.motion.state(s.t1), imu, s.t1 + Duration::milliseconds(1), PropagationOptions()).ok());
  std::vector<ImuSample> unsorted = imu;
  std::swap(unsorted[3], unsorted[4]);
  const auto r = propagate_forward(x0, unsorted, s.t1, PropagationOptions());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("index 4"), std::string::npos) << r.error().message;
  std::vector<ImuSample> nan = imu;
  nan[5].accel.x() = std::nan("");
  EXPECT_FALSE(propagate_forward(x0, nan, s.t1, PropagationOptions()).ok());
  PropagationOptions bad;
  bad.gravity = -1.0;
  EXPECT_FALSE(bad.validate().ok());
}

}  // namespace
}  // namespace slict::odometry
