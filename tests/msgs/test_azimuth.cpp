// assign_azimuth_times(): analytic sweeps in firing order, ring order and with a fixed cut.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "slict/msgs/cloud_decode.hpp"

namespace slict::msgs {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int64_t kPeriod = 100000000;  // 0.1 s

Point at_azimuth(double a, uint16_t ring = Point::kNoRing) {
  Point p;
  p.x = static_cast<float>(10.0 * std::cos(a));
  p.y = static_cast<float>(10.0 * std::sin(a));
  p.ring = ring;
  return p;
}

/// dt the azimuth should give for a point `fraction` of a turn into the sweep.
int32_t expected(double fraction) { return static_cast<int32_t>(std::llround(fraction * kPeriod)); }

TEST(AzimuthTimes, FixedCutBehindTheSensorCcw) {
  // KITTI-style: the sweep is cut at +-180 deg and turns ccw, so the forward direction is mid-sweep.
  std::vector<Point> pts = {at_azimuth(-kPi + 0.01), at_azimuth(-kPi / 2), at_azimuth(0.0), at_azimuth(kPi / 2),
                            at_azimuth(kPi - 0.01)};
  assign_azimuth_times(pts, AzimuthTiming{SpinDirection::kCounterClockwise, Duration::nanoseconds(kPeriod), false, kPi});
  EXPECT_NEAR(pts[0].dt_ns, expected(0.01 / (2 * kPi)), 1000);
  EXPECT_NEAR(pts[1].dt_ns, expected(0.25), 1000);
  EXPECT_NEAR(pts[2].dt_ns, expected(0.5), 1000);
  EXPECT_NEAR(pts[3].dt_ns, expected(0.75), 1000);
  EXPECT_NEAR(pts[4].dt_ns, expected(1.0 - 0.01 / (2 * kPi)), 1000);
}

TEST(AzimuthTimes, FixedCutClockwiseMirrors) {
  std::vector<Point> pts = {at_azimuth(kPi / 2), at_azimuth(-kPi / 2), Point()};
  assign_azimuth_times(pts, AzimuthTiming{SpinDirection::kClockwise, Duration::nanoseconds(kPeriod), false, 0.0});
  EXPECT_NEAR(pts[0].dt_ns, expected(0.75), 1000);  // cw from ahead: right (-90) first, left (+90) at 3/4
  EXPECT_NEAR(pts[1].dt_ns, expected(0.25), 1000);
  EXPECT_EQ(pts[2].dt_ns, 0);  // at the origin: no azimuth
}

/// A 4-ring lidar in firing order, each laser with its own azimuth offset (like a Velodyne's rotational
/// corrections), some before the first point's azimuth, and one step past a full turn at the end.
TEST(AzimuthTimes, FiringOrderWithRingsHandlesTheSeam) {
  const double offsets[4] = {0.0, -0.02, 0.03, -0.05};
  const double start = 0.3;  // the driver's cut azimuth
  std::vector<Point> pts;
  std::vector<double> truth;
  const int columns = 360;
  for (int c = 0; c <= columns; ++c) {  // c = columns: the overshoot past a full turn
    const double fraction = static_cast<double>(c) / columns;
    for (uint16_t r = 0; r < 4; ++r) {
      pts.push_back(at_azimuth(start + 2 * kPi * fraction + offsets[r], r));
      truth.push_back(std::clamp(fraction + offsets[r] / (2 * kPi), 0.0, 1.0));
    }
  }
  assign_azimuth_times(pts, AzimuthTiming{SpinDirection::kCounterClockwise, Duration::nanoseconds(kPeriod), true, 0.0});
  for (size_t i = 0; i < pts.size(); ++i) {
    ASSERT_NEAR(pts[i].dt_ns, expected(truth[i]), 2000) << "point " << i << " ring " << pts[i].ring;
  }
}

/// KITTI storage order without a ring field: ring after ring, each a ccw run from the cut.
TEST(AzimuthTimes, RingMajorOrderWithoutRings) {
  std::vector<Point> pts;
  std::vector<double> truth;
  for (int ring = 0; ring < 3; ++ring) {
    const double first = 0.001 * (ring + 1);
    for (int c = 0; c < 100; ++c) {
      const double a = first + (2 * kPi - 0.01) * c / 100.0;
      pts.push_back(at_azimuth(a));
      truth.push_back(a / (2 * kPi));
    }
  }
  assign_azimuth_times(pts, AzimuthTiming{SpinDirection::kCounterClockwise, Duration::nanoseconds(kPeriod), true, 0.0});
  const double first_azimuth = 0.001;
  for (size_t i = 0; i < pts.size(); ++i) {
    ASSERT_NEAR(pts[i].dt_ns, expected(truth[i] - first_azimuth / (2 * kPi)), 2000) << i;
  }
}

TEST(AzimuthTimes, ClockwiseFiringOrder) {
  std::vector<Point> pts;
  for (int c = 0; c < 8; ++c) pts.push_back(at_azimuth(1.0 - 2 * kPi * c / 8.0, 0));
  assign_azimuth_times(pts, AzimuthTiming{SpinDirection::kClockwise, Duration::nanoseconds(kPeriod), true, 0.0});
  for (int c = 0; c < 8; ++c) EXPECT_NEAR(pts[static_cast<size_t>(c)].dt_ns, expected(c / 8.0), 1000) << c;
}

}  // namespace
}  // namespace slict::msgs
