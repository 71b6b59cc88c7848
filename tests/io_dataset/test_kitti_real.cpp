// KITTI raw reader on the real drive 0005 head (77 frames; shared/data/README.md §1). Registered only
// when SLICT_DATA_DIR is set.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <vector>

#include "data_commands.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "slict/io/kitti_raw.hpp"
#include "slict/io/sensor_source.hpp"

namespace slict::io {
namespace {

namespace fs = std::filesystem;

const fs::path kRoot = fs::path(SLICT_UNPACKED_DATA_DIR) / "kitti_0005_head";

KittiRawDataset open_real() {
  Result<KittiRawDataset> ds = KittiRawDataset::open(kRoot.string());
  EXPECT_TRUE(ds.ok()) << ds.error().to_string();
  return std::move(ds).value();
}

TEST(KittiReal, LayoutAndTimestamps) {
  const KittiRawDataset ds = open_real();
  EXPECT_EQ(ds.drive_name(), "2011_09_26_drive_0005_sync");
  ASSERT_EQ(ds.scan_count(), 77u);
  ASSERT_EQ(ds.oxts_count(), 77u);
  // Read as UTC, as the README's ground truth does.
  EXPECT_EQ(ds.scan_times().front(), Time::from_sec_nsec(1317042272, 349659964));
  EXPECT_EQ(ds.oxts_times().back(), Time::from_sec_nsec(1317042280, 200089714));
  EXPECT_EQ(ds.scan_times(), ds.oxts_times());  // the README: velodyne timestamps.txt is a copy
  for (size_t i = 1; i < 77; ++i) {
    const double dt = (ds.oxts_times()[i] - ds.oxts_times()[i - 1]).seconds();
    EXPECT_GE(dt, 0.0998);
    EXPECT_LE(dt, 0.1102);
  }
  // Independent: the ground-truth file's stamps were derived from the same timestamps.txt.
  const Result<std::vector<StampedPose>> gt =
      read_trajectory((fs::path(SLICT_DATA_DIR) / "kitti_0005_head.gt.tum").string(), TrajectoryFormat::kTum);
  ASSERT_TRUE(gt.ok()) << gt.error().to_string();
  ASSERT_EQ(gt->size(), 77u);
  for (size_t i = 0; i < 77; ++i) EXPECT_EQ((*gt)[i].stamp, ds.oxts_times()[i]) << i;
}

TEST(KittiReal, Calibration) {
  const KittiRawDataset ds = open_real();
  const KittiCalibration& c = ds.calibration();
  EXPECT_EQ(c.calib_time, "25-May-2012 16:47:16");
  const double R[9] = {9.999976e-01, 7.553071e-04, -2.035826e-03, -7.854027e-04, 9.998898e-01,
                       -1.482298e-02, 2.024406e-03, 1.482454e-02, 9.998881e-01};
  for (size_t i = 0; i < 9; ++i) EXPECT_EQ(c.R[i], R[i]) << i;
  EXPECT_EQ(c.T[0], -8.086759e-01);
  EXPECT_EQ(c.T[1], 3.195559e-01);
  EXPECT_EQ(c.T[2], -7.997231e-01);
  const Eigen::Matrix3d rot = c.T_velo_imu.R();
  EXPECT_LT((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(rot(r, k), R[3 * r + k], 2e-7);
  }
  EXPECT_EQ(c.T_velo_imu.p, Eigen::Vector3d(-8.086759e-01, 3.195559e-01, -7.997231e-01));
}

TEST(KittiReal, FirstOxtsRecord) {
  const KittiRawDataset ds = open_real();
  const Result<OxtsRecord> r = ds.read_oxts(0);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ((*r)[OxtsRecord::kLat], 49.011212804408);
  EXPECT_EQ((*r)[OxtsRecord::kLon], 8.4228850417969);
  EXPECT_EQ((*r)[OxtsRecord::kAlt], 112.83492279053);
  EXPECT_EQ((*r)[OxtsRecord::kYaw], -1.2219096732051);
  EXPECT_EQ((*r)[OxtsRecord::kVf], 3.5147680214713);
  EXPECT_EQ((*r)[OxtsRecord::kNumsats], 10.0);
  EXPECT_EQ((*r)[OxtsRecord::kOrimode], 0.0);
  const ImuSample s = r->imu_sample();
  EXPECT_EQ(s.stamp, Time::from_sec_nsec(1317042272, 349659964));
  EXPECT_EQ(s.accel, Eigen::Vector3d(-0.29437452763793, 0.037166856911681, 9.9957015129717));
  EXPECT_EQ(s.gyro, Eigen::Vector3d(-0.017332142869546, 0.024792163815438, 0.14511808479348));
  double mean_az = 0;  // specific force: +g on z on average for the (nearly level) car; it vibrates by +-1.4
  for (size_t i = 0; i < 77; ++i) {
    const Result<OxtsRecord> ri = ds.read_oxts(i);
    ASSERT_TRUE(ri.ok());
    mean_az += ri->imu_sample().accel.z() / 77.0;
  }
  EXPECT_NEAR(mean_az, 9.81, 0.2);
}

TEST(KittiReal, EveryScanHas64RingsAndMidSweepTimes) {
  const KittiRawDataset ds = open_real();
  uint64_t total = 0, smallest = ~uint64_t{0}, largest = 0;
  for (size_t i = 0; i < ds.scan_count(); ++i) {
    const uint64_t file_points = fs::file_size(ds.scan_path(i)) / 16;
    ASSERT_EQ(*ds.scan_point_count(i), file_points);
    const Result<KittiScan> s = ds.read_scan(i);
    ASSERT_TRUE(s.ok()) << s.error().to_string();
    EXPECT_EQ(s->file_points, file_points);
    EXPECT_EQ(s->cloud.size(), file_points);  // no zero or NaN points in KITTI, no range limit by default
    EXPECT_EQ(s->stats.rings, 64u) << "scan " << i;
    EXPECT_GE(s->stats.time_min.ns(), 0);
    EXPECT_LE(s->stats.time_max.ns(), 100000000);
    EXPECT_GT(s->stats.time_span().seconds(), 0.099);
    EXPECT_EQ(s->cloud.stamp, ds.scan_times()[i] - Duration::milliseconds(50));
    total += file_points;
    smallest = std::min(smallest, file_points);
    largest = std::max(largest, file_points);
  }
  EXPECT_EQ(total, 9467482u);
  EXPECT_EQ(smallest, 122084u);  // the README's range
  EXPECT_EQ(largest, 124122u);
}

TEST(KittiReal, RingOrderRunsFromTheHighestLaserDown) {
  const KittiRawDataset ds = open_real();
  const Result<KittiScan> s = ds.read_scan(0);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->file_points, 123397u);
  std::vector<std::vector<double>> elevation(64);
  for (const Point& p : s->cloud.points) {
    ASSERT_LT(p.ring, 64);
    elevation[p.ring].push_back(std::atan2(double{p.z}, std::hypot(double{p.x}, double{p.y})) * 180.0 / std::numbers::pi);
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  EXPECT_NEAR(median(elevation[0]), 2.4, 0.3);
  EXPECT_NEAR(median(elevation[63]), -23.6, 0.3);
  for (size_t r = 1; r < 64; ++r) EXPECT_LT(median(elevation[r]), median(elevation[r - 1]) + 0.05) << r;
  // Forward-facing points are measured at the timestamp (mid-sweep).
  for (const Point& p : s->cloud.points) {
    if (p.x > 5.0f && std::fabs(p.y) < 0.01f * p.x) {
      EXPECT_NEAR(static_cast<double>(p.dt_ns), 5e7, 2e5);
    }
  }
}

TEST(KittiReal, SensorSourceDeliversAllInTimeOrder) {
  SensorOptions options;
  options.lidars[0].min_range = 2.5;
  const Result<std::unique_ptr<SensorSource>> src = open_sensor_source(kRoot.string(), options);
  ASSERT_TRUE(src.ok()) << src.error().to_string();
  const SourceInfo& info = (*src)->info();
  EXPECT_EQ(info.format, "kitti raw");
  ASSERT_EQ(info.streams.size(), 2u);
  EXPECT_EQ(info.streams[0].message_count, 77u);
  ASSERT_TRUE(info.T_imu_lidar[0].has_value());
  size_t scans = 0, imus = 0;
  Time previous;
  const Status st = (*src)->read([&](SensorEvent& e) -> Result<bool> {
    EXPECT_GE(e.stamp, previous);
    previous = e.stamp;
    if (e.is_scan()) {
      ++scans;
      EXPECT_GT(e.scan().cloud.size(), 100000u);
      EXPECT_EQ(e.stamp, e.scan().cloud.stamp + e.scan().stats.time_max);
    } else {
      ++imus;
    }
    return true;
  });
  ASSERT_TRUE(st.ok()) << st.error().to_string();
  EXPECT_EQ(scans, 77u);
  EXPECT_EQ(imus, 77u);
  const SourceStats& stats = (*src)->stats();
  EXPECT_EQ(stats.streams[0].points.input_points, 9467482u);
  EXPECT_GT(stats.streams[0].points.dropped_range, 0u);  // the 2.5 m minimum range removes the car's roof
  EXPECT_EQ(stats.streams[0].points.kept + stats.streams[0].points.dropped_range, 9467482u);
}

TEST(KittiReal, SlictDataInfoCounts) {
  std::ostringstream out, err;
  ASSERT_EQ(data::run_slict_data({"info", kRoot.string(), "--json"}, out, err), 0) << err.str();
  const std::string j = out.str();
  EXPECT_NE(j.find("\"scans\":77,\"oxts_records\":77,\"points\":{\"total\":9467482,\"min\":122084,\"max\":124122}"),
            std::string::npos) << j;
  EXPECT_NE(j.find("\"start\":\"1317042272.349659964\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"T\":[-0.8086759,0.3195559,-0.7997231]"), std::string::npos) << j;
  std::ostringstream dump;
  ASSERT_EQ(data::run_slict_data({"dump", kRoot.string(), "--topic", "oxts", "--limit", "1"}, dump, err), 0);
  EXPECT_NE(dump.str().find("\"az\":9.9957015129717,"), std::string::npos) << dump.str();
}

}  // namespace
}  // namespace slict::io
