// SensorSource over bags written with create_rosbag1 / create_mcap and over a synthetic KITTI folder:
// time order, reorder buffer, duplicates, late events, receive stamps, errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "kitti_fixture.hpp"
#include "slict/io/bag_formats.hpp"
#include "slict/io/msg_encoding.hpp"
#include "slict/io/sensor_source.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace slict::io {
namespace {

namespace fs = std::filesystem;

const Time kT0 = Time::from_sec_nsec(1600000000, 0);

PointCloud sweep(Time start, int points) {
  PointCloud c;
  c.stamp = start;
  c.frame_id = "os_lidar";
  for (int i = 0; i < points; ++i) {
    Point p;
    p.x = 5.0f + static_cast<float>(i);
    p.y = 1.0f;
    p.ring = static_cast<uint16_t>(i % 4);
    p.dt_ns = static_cast<int32_t>(int64_t{99000000} * i / (points - 1));
    c.points.push_back(p);
  }
  return c;
}

ImuSample imu_at(Time t) {
  ImuSample s;
  s.stamp = t;
  s.accel = Eigen::Vector3d(0, 0, 9.81);
  s.gyro = Eigen::Vector3d(0.01, 0, 0);
  return s;
}

struct BagSpec {
  bool duplicate_imu = false;     // the IMU message at 0.5 s written twice
  bool swapped_imu = false;       // the IMU messages at 0.30 and 0.31 s recorded in swapped order
  bool late_imu = false;          // one extra IMU sample recorded 2 s after its stamp
  bool corrupt_cloud = false;     // garbage bytes as one PointCloud2
};

/// 1 s of a 10 Hz Ouster-layout lidar (recorded 20 ms after each sweep ends) and a 100 Hz IMU
/// (recorded 1 ms after its stamp).
std::string write_bag(const std::string& name, const BagSpec& spec, bool mcap = false) {
  const std::string path = (fs::path(SLICT_TEST_TMP_DIR) / name).string();
  const Encoding enc = mcap ? Encoding::kCdr : Encoding::kRos1;
  Result<std::unique_ptr<BagWriter>> w = mcap ? create_mcap(path, Compression::kNone) : create_rosbag1(path, Compression::kNone);
  EXPECT_TRUE(w.ok()) << w.error().to_string();
  const std::string pc_type = mcap ? msgs::kPointCloud2Ros2 : msgs::kPointCloud2Ros1;
  const std::string imu_type = mcap ? msgs::kImuRos2 : msgs::kImuRos1;
  const int lidar = *(*w)->add_topic("/os_cloud", pc_type, mcap ? pointcloud2_definition_ros2() : pointcloud2_definition_ros1());
  const int imu = *(*w)->add_topic("/imu", imu_type, mcap ? imu_definition_ros2() : imu_definition_ros1());
  const int other = *(*w)->add_topic("/camera/imu", imu_type, mcap ? imu_definition_ros2() : imu_definition_ros1());
  for (int k = 0; k < 10; ++k) {
    const Time start = kT0 + Duration::milliseconds(100 * k);
    const Result<msgs::PointCloud2Msg> msg = msgs::make_pointcloud2(sweep(start, 40), msgs::CloudLayout());
    EXPECT_TRUE(msg.ok());
    std::vector<uint8_t> bytes = encode_pointcloud2(*msg, enc);
    if (spec.corrupt_cloud && k == 4) bytes.assign(7, 0xAB);
    EXPECT_TRUE((*w)->write(lidar, start + Duration::milliseconds(120), bytes).ok());
  }
  for (int i = 0; i < 100; ++i) {
    int j = i;
    if (spec.swapped_imu && (i == 30 || i == 31)) j = i == 30 ? 31 : 30;
    const Time t = kT0 + Duration::milliseconds(10 * j);
    const std::vector<uint8_t> bytes = encode_imu(msgs::make_imu_msg(imu_at(t), "imu"), enc);
    const Time log = kT0 + Duration::milliseconds(10 * i + 1);
    EXPECT_TRUE((*w)->write(imu, log, bytes).ok());
    if (spec.duplicate_imu && i == 50) {
      EXPECT_TRUE((*w)->write(imu, log + Duration::microseconds(10), bytes).ok());
    }
    EXPECT_TRUE((*w)->write(other, log, bytes).ok());
  }
  if (spec.late_imu) {
    const Time t = kT0 + Duration::milliseconds(105);
    EXPECT_TRUE((*w)->write(imu, t + Duration::seconds(0.8), encode_imu(msgs::make_imu_msg(imu_at(t), "imu"), enc)).ok());
  }
  EXPECT_TRUE((*w)->close().ok());
  return path;
}

SensorOptions bag_options() {
  SensorOptions o;
  o.lidars[0].topic = "/os_cloud";
  o.lidars[0].min_range = 0.5;
  o.imu.topic = "/imu";
  return o;
}

struct Collected {
  std::vector<SensorEvent> events;
  size_t scans = 0, imus = 0;
};

Collected collect(SensorSource& src) {
  Collected c;
  const Status st = src.read([&](SensorEvent& e) -> Result<bool> {
    if (!c.events.empty()) {
      EXPECT_GE(e.stamp, c.events.back().stamp);
    }
    (e.is_scan() ? c.scans : c.imus)++;
    c.events.push_back(e);
    return true;
  });
  EXPECT_TRUE(st.ok()) << st.error().to_string();
  return c;
}

TEST(SensorSourceBag, DeliversScansAfterTheirImuInTimeOrder) {
  for (bool mcap : {false, true}) {
    const std::string path = write_bag(mcap ? "source_plain.mcap" : "source_plain.bag", BagSpec{}, mcap);
    Result<std::unique_ptr<SensorSource>> src = open_sensor_source(path, bag_options());
    ASSERT_TRUE(src.ok()) << src.error().to_string();
    const SourceInfo& info = (*src)->info();
    ASSERT_EQ(info.streams.size(), 2u);
    EXPECT_EQ(info.streams[0].topic, "/os_cloud");
    EXPECT_EQ(info.streams[0].message_count, 10u);
    EXPECT_EQ(info.streams[1].message_count, 100u);
    ASSERT_EQ(info.other_topics, std::vector<std::string>{"/camera/imu"});
    const Collected c = collect(**src);
    EXPECT_EQ(c.scans, 10u);
    EXPECT_EQ(c.imus, 100u);
    for (size_t i = 0; i < c.events.size(); ++i) {
      if (!c.events[i].is_scan()) continue;
      const LidarScan& s = c.events[i].scan();
      EXPECT_EQ(s.cloud.size(), 40u);
      EXPECT_EQ(s.stats.time_field, "t");
      EXPECT_EQ(c.events[i].stamp, s.cloud.stamp + Duration::milliseconds(99));
      // Every IMU sample up to the scan's end came before it, none after it is older.
      const size_t expected_imu_before = static_cast<size_t>((c.events[i].stamp - kT0).ns() / 10000000 + 1);
      size_t imu_before = 0;
      for (size_t j = 0; j < i; ++j) imu_before += c.events[j].is_imu() ? 1u : 0u;
      EXPECT_EQ(imu_before, expected_imu_before) << i;
    }
    const SourceStats& st = (*src)->stats();
    EXPECT_EQ(st.delivered, 110u);
    EXPECT_EQ(st.streams[0].points.kept, 400u);
    EXPECT_EQ(st.streams[1].duplicates + st.streams[1].out_of_order + st.streams[1].dropped_late, 0u);
    EXPECT_NE((*src)->describe().find("/os_cloud"), std::string::npos);
  }
}

TEST(SensorSourceBag, CountsDuplicatesReorderingAndLateEvents) {
  BagSpec spec;
  spec.duplicate_imu = spec.swapped_imu = spec.late_imu = true;
  const std::string path = write_bag("source_messy.bag", spec);
  Result<std::unique_ptr<SensorSource>> src = open_sensor_source(path, bag_options());
  ASSERT_TRUE(src.ok()) << src.error().to_string();
  const Collected c = collect(**src);
  const StreamStats& imu = (*src)->stats().streams[1];
  EXPECT_EQ(imu.messages, 102u);
  EXPECT_EQ(imu.duplicates, 1u);
  EXPECT_EQ(imu.out_of_order, 2u);  // the swapped pair and the late sample
  EXPECT_EQ(imu.dropped_late, 1u);
  EXPECT_EQ(imu.delivered, 100u);
  EXPECT_EQ(c.imus, 100u);
  EXPECT_NE((*src)->stats().to_string((*src)->info()).find("1 duplicates, 1 late"), std::string::npos)
      << (*src)->stats().to_string((*src)->info());
  // A second read gives the same result.
  const Collected again = collect(**src);
  EXPECT_EQ(again.events.size(), c.events.size());
}

TEST(SensorSourceBag, ReceiveStampsUseTheRecordTime) {
  const std::string path = write_bag("source_receive.bag", BagSpec{});
  SensorOptions o = bag_options();
  o.stamp_source = StampSource::kReceive;
  o.lidars[0].stamp_position = StampPosition::kEnd;  // recorded after the sweep: take it as the end
  o.lidars[0].time_field = "none";
  o.lidars[0].missing_time = MissingPointTime::kAzimuth;
  Result<std::unique_ptr<SensorSource>> src = open_sensor_source(path, o);
  ASSERT_TRUE(src.ok());
  const Collected c = collect(**src);
  ASSERT_EQ(c.scans, 10u);
  for (const SensorEvent& e : c.events) {
    if (e.is_imu()) {
      EXPECT_EQ((e.imu().stamp - kT0).ns() % 10000000, 1000000);  // the 1 ms record delay
    } else {
      EXPECT_EQ((e.scan().cloud.stamp - kT0).ns() % 100000000, 20000000);  // 120 ms - 100 ms
    }
  }
}

TEST(SensorSourceBag, BadMessagesFailOrAreCounted) {
  BagSpec spec;
  spec.corrupt_cloud = true;
  const std::string path = write_bag("source_corrupt.bag", spec);
  Result<std::unique_ptr<SensorSource>> src = open_sensor_source(path, bag_options());
  ASSERT_TRUE(src.ok());
  const Status st = (*src)->read([](SensorEvent&) -> Result<bool> { return true; });
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("/os_cloud message recorded at 1600000000.520000000"), std::string::npos)
      << st.error().message;
  SourceOptions skip;
  skip.skip_bad_messages = true;
  src = open_sensor_source(path, bag_options(), skip);
  ASSERT_TRUE(src.ok());
  const Collected c = collect(**src);
  EXPECT_EQ(c.scans, 9u);
  EXPECT_EQ((*src)->stats().streams[0].bad_messages, 1u);
}

TEST(SensorSourceBag, StopsEarlyAndReportsTopicErrors) {
  const std::string path = write_bag("source_errors.bag", BagSpec{});
  Result<std::unique_ptr<SensorSource>> src = open_sensor_source(path, bag_options());
  ASSERT_TRUE(src.ok());
  size_t n = 0;
  ASSERT_TRUE((*src)->read([&](SensorEvent&) -> Result<bool> { return ++n < 3; }).ok());
  EXPECT_EQ(n, 3u);
  const Status aborted = (*src)->read([](SensorEvent&) -> Result<bool> { return make_error(ErrorCode::kFailed, "mine"); });
  ASSERT_FALSE(aborted.ok());
  EXPECT_NE(aborted.error().message.find("mine"), std::string::npos) << aborted.error().message;

  SensorOptions o = bag_options();
  o.lidars[0].topic = "/velodyne_points";
  Result<std::unique_ptr<SensorSource>> missing = open_sensor_source(path, o);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("lidar topic /velodyne_points is not in the bag; topics:"), std::string::npos);
  EXPECT_NE(missing.error().message.find("/os_cloud [sensor_msgs/PointCloud2]"), std::string::npos) << missing.error().message;
  o = bag_options();
  o.imu.topic = "/os_cloud";
  Result<std::unique_ptr<SensorSource>> wrong = open_sensor_source(path, o);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.error().message.find("has type sensor_msgs/PointCloud2, not Imu"), std::string::npos)
      << wrong.error().message;
  o = bag_options();
  o.imu.topic = "";
  Result<std::unique_ptr<SensorSource>> no_imu = open_sensor_source(path, o);
  ASSERT_TRUE(no_imu.ok());
  EXPECT_EQ(collect(**no_imu).imus, 0u);
  o.lidars[0].topic = "os_cloud";  // without the leading slash
  EXPECT_TRUE(open_sensor_source(path, o).ok());
  EXPECT_FALSE(open_sensor_source((fs::path(SLICT_TEST_TMP_DIR) / "no_such.bag").string(), o).ok());
}

TEST(SensorSourceKitti, SyntheticDriveInTimeOrder) {
  const testing::KittiFixture f = testing::KittiFixture::write("source_kitti");
  Result<std::unique_ptr<SensorSource>> src = open_sensor_source(f.root.string(), SensorOptions());
  ASSERT_TRUE(src.ok()) << src.error().to_string();
  const SourceInfo& info = (*src)->info();
  EXPECT_EQ(info.format, "kitti raw");
  ASSERT_TRUE(info.T_imu_lidar[0].has_value());
  EXPECT_NEAR((*info.T_imu_lidar[0] * Eigen::Vector3d(0.5, 0.75, 1.0) - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
  ASSERT_FALSE(info.warnings.empty());  // the default lidar options say "stamp at sweep start"
  EXPECT_NE(info.warnings[0].find("stamp_position is not used for KITTI raw"), std::string::npos);
  const Collected c = collect(**src);
  ASSERT_EQ(c.events.size(), 6u);
  const Time t0 = Time::from_sec_nsec(1317042272, 349659964);
  for (size_t k = 0; k < 3; ++k) {
    const SensorEvent& imu = c.events[2 * k];
    const SensorEvent& scan = c.events[2 * k + 1];
    ASSERT_TRUE(imu.is_imu());
    ASSERT_TRUE(scan.is_scan());
    EXPECT_EQ(imu.imu().stamp, t0 + Duration::milliseconds(100 * static_cast<int64_t>(k)));
    EXPECT_EQ(scan.scan().cloud.stamp, imu.imu().stamp - Duration::milliseconds(50));
    EXPECT_EQ(scan.scan().stats.rings, 2u);
  }
  SourceOptions instant;
  instant.kitti.azimuth_times = false;
  SensorOptions lidar_offset;
  lidar_offset.lidars[0].time_offset = Duration::milliseconds(3);
  src = open_sensor_source(f.drive.string(), lidar_offset, instant);
  ASSERT_TRUE(src.ok());
  const Collected d = collect(**src);
  EXPECT_EQ(d.events[1].scan().cloud.stamp, t0 + Duration::milliseconds(3));
}

TEST(SensorSourceKitti, MissingTimeSaysWhatTheScansGet) {
  const testing::KittiFixture f = testing::KittiFixture::write("source_kitti_times");
  const auto scan_dts = [&](MissingPointTime m, std::vector<std::string>* warnings) {
    SensorOptions o;
    o.lidars[0].missing_time = m;
    Result<std::unique_ptr<SensorSource>> src = open_sensor_source(f.root.string(), o);
    EXPECT_TRUE(src.ok());
    *warnings = (*src)->info().warnings;
    std::vector<int32_t> dts;
    for (const SensorEvent& e : collect(**src).events) {
      if (!e.is_scan()) continue;
      for (const Point& p : e.scan().cloud.points) dts.push_back(p.dt_ns);
    }
    return dts;
  };
  std::vector<std::string> w;
  const auto has = [&](const std::string& part) {
    return std::any_of(w.begin(), w.end(), [&](const std::string& s) { return s.find(part) != std::string::npos; });
  };
  const auto instant = scan_dts(MissingPointTime::kInstantaneous, &w);
  ASSERT_FALSE(instant.empty());
  EXPECT_TRUE(std::all_of(instant.begin(), instant.end(), [](int32_t d) { return d == 0; }));
  EXPECT_FALSE(has("missing_time"));
  const auto azimuth = scan_dts(MissingPointTime::kAzimuth, &w);
  EXPECT_GT(*std::max_element(azimuth.begin(), azimuth.end()), 90000000);  // across the 0.1 s sweep
  EXPECT_FALSE(has("missing_time"));
  EXPECT_EQ(scan_dts(MissingPointTime::kError, &w), azimuth);  // read from the azimuth, and said so
  EXPECT_TRUE(has("missing_time is error, but KITTI raw scans carry no per-point time"));
}

}  // namespace
}  // namespace slict::io
