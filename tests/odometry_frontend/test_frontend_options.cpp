// The front-end options load from YAML through their describe() (the test only uses the interfaces'
// YAML front-end; the odometry library itself has no YAML in it), round-trip, and reject bad values.
#include <string>

#include <gtest/gtest.h>

#include "slict/interfaces/options_yaml.hpp"
#include "slict/odometry/deskew.hpp"
#include "slict/odometry/front_end_options.hpp"
#include "slict/odometry/imu_propagation.hpp"
#include "slict/odometry/sync.hpp"

namespace slict::odometry {
namespace {

TEST(FrontEndOptions, SyncOptionsLoadFromYaml) {
  SyncOptions o;
  const std::string yaml = R"(
lidars:
  - T_body_lidar: {translation: [0.1, 0.2, 0.3], rotation: [0, 0, 0, 1]}
    time_offset: 0.003
  - T_body_lidar: {translation: [-1, 0, 0], rotation: [0, 0, 0.7071067811865476, 0.7071067811865476]}
    sweep_period: 0.05
primary_lidar: 1
window_period: 0.05
max_latency: 0.1
scan_gap_tolerance: 0.002
imu_max_gap: 0.02
)";
  const Status s = load_options_from_string(yaml, o, "test");
  ASSERT_TRUE(s.ok()) << s.error().to_string();
  ASSERT_EQ(o.lidars.size(), 2u);
  EXPECT_EQ(o.lidars[0].time_offset, Duration::milliseconds(3));
  EXPECT_EQ(o.lidars[1].sweep_period, Duration::milliseconds(50));
  EXPECT_LT((o.lidars[1].T_body_lidar.p - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-12);
  EXPECT_EQ(o.primary_lidar, 1);
  EXPECT_EQ(o.window_period, Duration::milliseconds(50));
  EXPECT_EQ(o.max_latency, Duration::milliseconds(100));
  EXPECT_EQ(o.scan_gap_tolerance, Duration::milliseconds(2));
  EXPECT_EQ(o.imu_max_gap, Duration::milliseconds(20));

  SyncOptions again;
  ASSERT_TRUE(load_options_from_string(options_to_yaml(o), again, "round trip").ok());
  EXPECT_EQ(options_to_yaml(again), options_to_yaml(o));
}

TEST(FrontEndOptions, BadValuesNameTheKey) {
  SyncOptions sync;
  const Status unknown = load_options_from_string("window_periodd: 0.1\n", sync, "test");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("window_periodd"), std::string::npos);
  const Status primary = load_options_from_string("primary_lidar: 3\n", sync, "test");
  ASSERT_FALSE(primary.ok());
  EXPECT_NE(primary.error().message.find("primary_lidar"), std::string::npos);
  PropagationOptions prop;
  const Status scheme = load_options_from_string("scheme: rk4\n", prop, "test");
  ASSERT_FALSE(scheme.ok());
  EXPECT_NE(scheme.error().message.find("scheme"), std::string::npos);
  ASSERT_TRUE(load_options_from_string("scheme: trapezoid\n", prop, "test").ok());
  EXPECT_EQ(prop.scheme, IntegrationScheme::kTrapezoid);
  DeskewOptions deskew;
  ASSERT_TRUE(load_options_from_string("max_extrapolation: 0.02\n", deskew, "test").ok());
  EXPECT_EQ(deskew.max_extrapolation, Duration::milliseconds(20));
  EXPECT_FALSE(load_options_from_string("max_extrapolation: -1\n", deskew, "test").ok());
}

TEST(FrontEndOptions, CombineWithTheSensors) {
  FrontEndOptions fe;
  const Status s = load_options_from_string(
      "max_latency: 0.3\nscan_gap_tolerance: 0.001\n", fe, "test");
  ASSERT_TRUE(s.ok()) << s.error().to_string();
  // The estimator neither propagates nor deskews with the stand-alone functions' options: they are no
  // keys of the front end (a configuration naming them is told so).
  const Status dead = load_options_from_string("propagation: {scheme: euler}\n", fe, "test");
  ASSERT_FALSE(dead.ok());
  EXPECT_NE(dead.error().message.find("propagation"), std::string::npos) << dead.error().message;
  SensorOptions sensors;
  sensors.lidars[0].sweep_period = Duration::milliseconds(50);
  sensors.lidars[0].time_offset = Duration::milliseconds(2);
  const SyncOptions sync = fe.sync_options(sensors, false);
  EXPECT_TRUE(sync.validate().ok());
  EXPECT_EQ(sync.max_latency, Duration::milliseconds(300));
  EXPECT_EQ(sync.scan_gap_tolerance, Duration::milliseconds(1));
  EXPECT_EQ(sync.window_period, Duration::milliseconds(50));
  EXPECT_EQ(sync.lidars[0].time_offset, Duration());
  // A buffer too short for the latency is rejected, naming the key.
  FrontEndOptions bad;
  bad.buffer_duration = Duration::milliseconds(100);
  ASSERT_FALSE(bad.validate().ok());
  EXPECT_NE(bad.validate().error().message.find("buffer_duration"), std::string::npos);
}

}  // namespace
}  // namespace slict::odometry
