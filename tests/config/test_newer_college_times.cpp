// newer_college.yaml's time conventions against three real Newer College OS1-64 sweeps (gtsam_points test
// data, ../shared/data/gtsam_points/newer_06: raw points and one float32 time per point, seconds from the
// sweep start). The sweeps go through PointCloud2 as the Ouster driver writes them (t, uint32 ns) and are
// decoded with the shipped configuration; the spin direction is checked by deriving the times from the
// azimuth alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "slict/app/system_options.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace slict {
namespace {

namespace fs = std::filesystem;

std::vector<float> read_floats(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<float> v(bytes.size() / sizeof(float));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(float));
  return v;
}

struct Sweep {
  PointCloud cloud;              // lidar frame, stamp = sweep start, dt_ns from the recorded times
  std::vector<int64_t> true_ns;  // the recorded time of each point, ns from the sweep start
};

Sweep load_sweep(int k) {
  const fs::path dir = fs::path(SLICT_DATA_DIR) / "gtsam_points" / "newer_06";
  const std::vector<float> xyz = read_floats(dir / ("raw_0" + std::to_string(k) + ".bin"));
  const std::vector<float> t = read_floats(dir / ("times_0" + std::to_string(k) + ".bin"));
  Sweep s;
  EXPECT_EQ(xyz.size(), 3 * t.size());
  s.cloud.stamp = Time::from_sec_nsec(1583840000, 0);
  s.cloud.frame_id = "os1_lidar";
  for (size_t i = 0; i < t.size(); ++i) {
    Point p;
    p.x = xyz[3 * i];
    p.y = xyz[3 * i + 1];
    p.z = xyz[3 * i + 2];
    p.dt_ns = static_cast<int32_t>(std::llround(double{t[i]} * 1e9));
    s.true_ns.push_back(p.dt_ns);
    s.cloud.points.push_back(p);
  }
  return s;
}

LidarOptions newer_college_lidar() {
  app::SystemOptions o;
  const Status s = load_options_from_file(std::string(SLICT_SOURCE_DIR) + "/config/newer_college.yaml", o);
  EXPECT_TRUE(s.ok()) << s.error().to_string();
  return o.sensors.lidars.at(0);
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

/// |azimuth-derived time - recorded time| of every point, in ms, for `direction`.
std::vector<double> azimuth_time_errors_ms(const msgs::PointCloud2Msg& msg, LidarOptions options, SpinDirection direction,
                                           const Sweep& sweep) {
  options.time_field = "none";
  options.missing_time = MissingPointTime::kAzimuth;
  options.spin_direction = direction;
  options.min_range = 0.0;  // keep every point so that point i is point i
  const Result<msgs::DecodedCloud> d = msgs::decode_cloud(msg, options);
  EXPECT_TRUE(d.ok()) << d.error().to_string();
  std::vector<double> err;
  if (!d.ok() || d->cloud.size() != sweep.true_ns.size()) return err;
  for (size_t i = 0; i < sweep.true_ns.size(); ++i) {
    err.push_back(std::abs(static_cast<double>(d->cloud.points[i].dt_ns - sweep.true_ns[i])) * 1e-6);
  }
  return err;
}

TEST(NewerCollegeTimes, ShippedConventionsFitRealOusterSweeps) {
  const LidarOptions lidar = newer_college_lidar();
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE("sweep " + std::to_string(k));
    const Sweep sweep = load_sweep(k);
    ASSERT_GT(sweep.cloud.size(), 20000u);
    msgs::CloudLayout layout;  // the os1 driver's t: uint32 ns after the (start) header stamp
    layout.time = msgs::CloudTimeConvention::kOusterT;
    layout.ring = false;
    auto msg = msgs::make_pointcloud2(sweep.cloud, layout);
    ASSERT_TRUE(msg.ok()) << msg.error().to_string();

    const Result<msgs::DecodedCloud> d = msgs::decode_cloud(*msg, lidar);
    ASSERT_TRUE(d.ok()) << d.error().to_string();
    EXPECT_EQ(d->stats.time_convention, "uint32 ns relative");
    EXPECT_EQ(d->cloud.stamp, sweep.cloud.stamp + lidar.time_offset);
    // The recorded times start at the header and span one sweep_period: start-stamped, relative.
    EXPECT_GE(d->stats.time_min.ns(), 0);
    EXPECT_LT(d->stats.time_min, Duration::milliseconds(1));
    EXPECT_NEAR(d->stats.time_span().seconds(), lidar.sweep_period.seconds(), 0.002);
    // Every kept point has its recorded time; only returns closer than min_range are dropped.
    size_t near = 0;
    for (const Point& p : sweep.cloud.points) near += p.xyz_d().norm() < lidar.min_range ? 1u : 0u;
    EXPECT_EQ(d->stats.kept + near, sweep.cloud.size());
    EXPECT_EQ(d->stats.dropped_range, near);

    // The azimuth alone, turning the configured way, gives the recorded times; the other way does not.
    const SpinDirection other = lidar.spin_direction == SpinDirection::kClockwise ? SpinDirection::kCounterClockwise
                                                                                   : SpinDirection::kClockwise;
    const std::vector<double> right = azimuth_time_errors_ms(*msg, lidar, lidar.spin_direction, sweep);
    const std::vector<double> wrong = azimuth_time_errors_ms(*msg, lidar, other, sweep);
    ASSERT_EQ(right.size(), sweep.cloud.size());
    ASSERT_EQ(wrong.size(), sweep.cloud.size());
    EXPECT_LT(percentile(right, 0.5), 1.0);
    EXPECT_LT(percentile(right, 0.95), 3.0);
    EXPECT_GT(percentile(wrong, 0.5), 10.0);
  }
}

}  // namespace
}  // namespace slict
