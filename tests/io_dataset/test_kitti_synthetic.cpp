// KITTI raw reader on a synthetic drive folder with known contents, and on broken variants of it.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "kitti_fixture.hpp"
#include "slict/io/kitti_raw.hpp"

namespace slict::io {
namespace {

using testing::KittiFixture;
namespace fs = std::filesystem;

constexpr double kPi = std::numbers::pi;
const Time kFirst = Time::from_sec_nsec(1317042272, 349659964);  // 2011-09-26 13:04:32.349659964 UTC

std::string open_error(const fs::path& p) {
  const Result<KittiRawDataset> ds = KittiRawDataset::open(p.string());
  EXPECT_FALSE(ds.ok()) << p;
  return ds.ok() ? "" : ds.error().message;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(KittiTimestamp, ParsesUtcExactly) {
  EXPECT_EQ(*parse_kitti_timestamp("2011-09-26 13:04:32.349659964"), kFirst);
  EXPECT_EQ(*parse_kitti_timestamp("1970-01-01 00:00:00"), Time::from_ns(0));
  EXPECT_EQ(*parse_kitti_timestamp("1970-01-01 00:00:01.5"), Time::from_ns(1500000000));
  EXPECT_EQ(*parse_kitti_timestamp("2012-02-29 00:00:00.000000001\r"), Time::from_sec_nsec(1330473600, 1));
  EXPECT_EQ(*parse_kitti_timestamp("2000-03-01 00:00:00"), Time::from_sec_nsec(951868800, 0));
  EXPECT_FALSE(parse_kitti_timestamp("2011-02-29 00:00:00").ok());
  EXPECT_FALSE(parse_kitti_timestamp("2011-13-01 00:00:00").ok());
  EXPECT_FALSE(parse_kitti_timestamp("2011-09-26 24:00:00").ok());
  EXPECT_FALSE(parse_kitti_timestamp("2011-09-26 13:04:32.1234567890").ok());
  EXPECT_FALSE(parse_kitti_timestamp("2011-09-26 13:04:32.").ok());
  EXPECT_FALSE(parse_kitti_timestamp("2011-09-26T13:04:32").ok());
  EXPECT_FALSE(parse_kitti_timestamp("").ok());
}

TEST(KittiSynthetic, OpensFromRootDateOrDrive) {
  const KittiFixture f = KittiFixture::write("kitti_open");
  for (const fs::path& p : {f.root, f.date, f.drive}) {
    const Result<KittiRawDataset> ds = KittiRawDataset::open(p.string());
    ASSERT_TRUE(ds.ok()) << p << ": " << ds.error().to_string();
    EXPECT_EQ(fs::path(ds->drive_dir()), fs::weakly_canonical(f.drive));
    EXPECT_EQ(ds->drive_name(), "2011_09_26_drive_0001_sync");
    EXPECT_EQ(ds->scan_count(), 3u);
    EXPECT_EQ(ds->oxts_count(), 3u);
    EXPECT_TRUE(is_kitti_raw_path(p.string()));
  }
  EXPECT_FALSE(is_kitti_raw_path((f.drive / "oxts" / "data").string()));
}

TEST(KittiSynthetic, TimestampsAndCalibration) {
  const KittiFixture f = KittiFixture::write("kitti_calib");
  const Result<KittiRawDataset> ds = KittiRawDataset::open(f.root.string());
  ASSERT_TRUE(ds.ok());
  ASSERT_EQ(ds->scan_times().size(), 3u);
  EXPECT_EQ(ds->scan_times()[0], kFirst);
  EXPECT_EQ(ds->scan_times()[2], kFirst + Duration::milliseconds(200));
  EXPECT_EQ(ds->oxts_times()[1], kFirst + Duration::milliseconds(100));
  const KittiCalibration& c = ds->calibration();
  EXPECT_EQ(c.calib_time, "25-May-2012 16:47:16");
  EXPECT_EQ(c.R[1], -1.0);
  EXPECT_EQ(c.T[2], 1.0);
  // X_velo = R X_imu + T with R a +90 deg turn about z.
  const Eigen::Vector3d p_velo = c.T_velo_imu * Eigen::Vector3d(1, 0, 0);
  EXPECT_NEAR((p_velo - Eigen::Vector3d(0.5, 0.75, 1.0)).norm(), 0, 1e-12);
}

TEST(KittiSynthetic, ScansHaveRingsAndMidSweepTimes) {
  const KittiFixture f = KittiFixture::write("kitti_scan");
  const Result<KittiRawDataset> ds = KittiRawDataset::open(f.drive.string());
  ASSERT_TRUE(ds.ok());
  for (size_t k = 0; k < 3; ++k) {
    const size_t n = KittiFixture::points_per_ring(k);
    EXPECT_EQ(*ds->scan_point_count(k), 2 * n);
    const Result<KittiScan> scan = ds->read_scan(k);
    ASSERT_TRUE(scan.ok()) << scan.error().to_string();
    const PointCloud& c = scan->cloud;
    EXPECT_EQ(scan->file_points, 2 * n);
    ASSERT_EQ(c.size(), 2 * n);
    EXPECT_EQ(scan->stats.rings, 2u);
    EXPECT_EQ(scan->stats.time_source, msgs::PointTimeSource::kAzimuth);
    EXPECT_EQ(c.frame_id, "velo");
    // Default: ccw, the timestamp is the forward-facing instant in the middle of a 0.1 s sweep.
    const Time stamp = ds->scan_times()[k];
    EXPECT_EQ(c.stamp, stamp - Duration::milliseconds(50));
    for (size_t i = 0; i < c.size(); ++i) {
      const size_t j = i % n;
      EXPECT_EQ(c.points[i].ring, i / n) << i;
      EXPECT_FLOAT_EQ(c.points[i].intensity, static_cast<float>(0.01 * double(j)));
      const double a = KittiFixture::azimuth(j, n);  // in (0, 2 pi): ahead-left .. ahead-right
      const double from_cut = a < kPi ? a + kPi : a - kPi;
      EXPECT_NEAR(c.points[i].dt_ns, from_cut / (2 * kPi) * 1e8, 20.0) << i;
    }
    // The point just left of straight ahead is measured right at the timestamp.
    EXPECT_NEAR(static_cast<double>((c.point_time(0) - stamp).ns()), 0.01 / (2 * kPi) * 1e8, 20.0);
  }
}

TEST(KittiSynthetic, ScanOptions) {
  const KittiFixture f = KittiFixture::write("kitti_scan_options");
  const Result<KittiRawDataset> ds = KittiRawDataset::open(f.drive.string());
  ASSERT_TRUE(ds.ok());
  const size_t n = KittiFixture::points_per_ring(0);
  KittiScanOptions o;
  o.stamp_position = KittiStampPosition::kSweepStart;
  o.time_offset = Duration::milliseconds(7);
  Result<KittiScan> s = ds->read_scan(0, o);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->cloud.stamp, kFirst + Duration::milliseconds(7));
  EXPECT_NEAR(s->cloud.points[n - 1].dt_ns, KittiFixture::azimuth(n - 1, n) / (2 * kPi) * 1e8, 20.0);
  o.stamp_position = KittiStampPosition::kSweepEnd;
  o.direction = SpinDirection::kClockwise;  // cw from ahead: the last point (just right of ahead) comes first
  s = ds->read_scan(0, o);
  EXPECT_EQ(s->cloud.stamp, kFirst + Duration::milliseconds(7) - Duration::milliseconds(100));
  EXPECT_NEAR(s->cloud.points[n - 1].dt_ns, (2 * kPi - KittiFixture::azimuth(n - 1, n)) / (2 * kPi) * 1e8, 20.0);
  o.azimuth_times = false;
  s = ds->read_scan(0, o);
  EXPECT_EQ(s->cloud.stamp, kFirst + Duration::milliseconds(7));
  for (const Point& p : s->cloud.points) EXPECT_EQ(p.dt_ns, 0);
  EXPECT_EQ(s->stats.time_source, msgs::PointTimeSource::kInstantaneous);
  o.min_range = 11.0;
  s = ds->read_scan(0, o);
  EXPECT_EQ(s->stats.dropped_range, 2 * n);
  EXPECT_EQ(s->stats.kept, 0u);
  o.sweep_period = Duration();
  EXPECT_FALSE(ds->read_scan(0, o).ok());
  EXPECT_FALSE(ds->read_scan(3).ok());
}

TEST(KittiSynthetic, OxtsRecordsAndImuSamples) {
  const KittiFixture f = KittiFixture::write("kitti_oxts");
  const Result<KittiRawDataset> ds = KittiRawDataset::open(f.drive.string());
  ASSERT_TRUE(ds.ok());
  const Result<OxtsRecord> r = ds->read_oxts(2);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->stamp, kFirst + Duration::milliseconds(200));
  for (size_t i = 0; i < 30; ++i) EXPECT_EQ(r->values[i], KittiFixture::oxts_value(i, 2)) << oxts_field_names()[i];
  const ImuSample s = r->imu_sample(Duration::milliseconds(-1));
  EXPECT_EQ(s.stamp, kFirst + Duration::milliseconds(199));
  EXPECT_EQ(s.accel, Eigen::Vector3d(KittiFixture::oxts_value(11, 2), KittiFixture::oxts_value(12, 2),
                                     KittiFixture::oxts_value(13, 2)));
  EXPECT_EQ(s.gyro, Eigen::Vector3d(KittiFixture::oxts_value(17, 2), KittiFixture::oxts_value(18, 2),
                                    KittiFixture::oxts_value(19, 2)));
  EXPECT_STREQ(oxts_field_names()[OxtsRecord::kAz], "az");
  EXPECT_STREQ(oxts_field_names()[OxtsRecord::kWz], "wz");
  EXPECT_STREQ(oxts_field_names()[OxtsRecord::kOrimode], "orimode");
}

TEST(KittiSynthetic, MissingFilesAreNamed) {
  const KittiFixture f = KittiFixture::write("kitti_missing");
  fs::remove(f.date / "calib_imu_to_velo.txt");
  EXPECT_TRUE(contains(open_error(f.drive), "calib_imu_to_velo.txt: cannot open"));
  const KittiFixture g = KittiFixture::write("kitti_missing_stamps");
  fs::remove(g.drive / "oxts" / "timestamps.txt");
  EXPECT_TRUE(contains(open_error(g.drive), "oxts/timestamps.txt: cannot open"));
  EXPECT_TRUE(contains(open_error(g.root / "nothing_here"), "not a folder"));
  const fs::path empty = g.root / "empty";
  fs::create_directories(empty);
  EXPECT_TRUE(contains(open_error(empty), "no KITTI raw drive"));
}

TEST(KittiSynthetic, CountMismatchesAndGaps) {
  const KittiFixture a = KittiFixture::write("kitti_gap");
  fs::remove(a.scan_file(1));
  const std::string gap = open_error(a.drive);
  EXPECT_TRUE(contains(gap, "0000000001.bin: missing")) << gap;

  const KittiFixture b = KittiFixture::write("kitti_count");
  fs::remove(b.scan_file(2));
  const std::string count = open_error(b.drive);
  EXPECT_TRUE(contains(count, "has 3 timestamps but")) << count;
  EXPECT_TRUE(contains(count, "has 2 .bin files")) << count;

  const KittiFixture c = KittiFixture::write("kitti_pairs");
  fs::remove(c.oxts_file(2));
  KittiFixture::text(c.drive / "oxts" / "timestamps.txt", KittiFixture::timestamp_line(0) + "\n" +
                                                              KittiFixture::timestamp_line(1) + "\n");
  const std::string pairs = open_error(c.drive);
  EXPECT_TRUE(contains(pairs, "3 Velodyne scans but 2 OXTS records")) << pairs;

  const KittiFixture d = KittiFixture::write("kitti_two_drives");
  fs::create_directories(d.date / "2011_09_26_drive_0002_sync" / "oxts");
  const std::string two = open_error(d.date);
  EXPECT_TRUE(contains(two, "several KITTI raw drives")) << two;
  EXPECT_TRUE(contains(two, "drive_0002_sync")) << two;
}

TEST(KittiSynthetic, MalformedLinesNameFileAndLine) {
  const KittiFixture a = KittiFixture::write("kitti_bad_stamp");
  KittiFixture::text(a.drive / "velodyne_points" / "timestamps.txt",
                     KittiFixture::timestamp_line(0) + "\n2011-09-26 13:04:32,44\n" + KittiFixture::timestamp_line(2) + "\n");
  const std::string stamp = open_error(a.drive);
  EXPECT_TRUE(contains(stamp, "velodyne_points/timestamps.txt:2: '2011-09-26 13:04:32,44'")) << stamp;

  const KittiFixture b = KittiFixture::write("kitti_bad_calib");
  KittiFixture::text(b.date / "calib_imu_to_velo.txt", "calib_time: x\nR: 1 0 0 0 1 0 0 0\nT: 0 0 0\n");
  const std::string calib = open_error(b.drive);
  EXPECT_TRUE(contains(calib, "calib_imu_to_velo.txt:2: R: expected 9 numbers, found 8")) << calib;
  KittiFixture::text(b.date / "calib_imu_to_velo.txt", "R: 1 0 0 0 1 0 0 0 2\nT: 0 0 0\n");
  EXPECT_TRUE(contains(open_error(b.drive), "R is not a rotation"));
  KittiFixture::text(b.date / "calib_imu_to_velo.txt", "R: 1 0 0 0 1 0 0 0 1\nT: 0 zero 0\n");
  EXPECT_TRUE(contains(open_error(b.drive), "calib_imu_to_velo.txt:2: T: 'zero' is not a number"));
  KittiFixture::text(b.date / "calib_imu_to_velo.txt", "R: 1 0 0 0 1 0 0 0 1\n");
  EXPECT_TRUE(contains(open_error(b.drive), "missing the T line"));

  const KittiFixture c = KittiFixture::write("kitti_bad_oxts");
  const Result<KittiRawDataset> ds = KittiRawDataset::open(c.drive.string());
  ASSERT_TRUE(ds.ok());
  std::string line;
  for (int i = 0; i < 29; ++i) line += "1 ";
  KittiFixture::text(c.oxts_file(1), line + "\n");
  Result<OxtsRecord> r = ds->read_oxts(1);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.error().message, "0000000001.txt:1: expected 30 numbers, found 29")) << r.error().message;
  KittiFixture::text(c.oxts_file(1), line + "abc\n");
  r = ds->read_oxts(1);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(contains(r.error().message, "0000000001.txt:1: 'abc' is not a number")) << r.error().message;
  EXPECT_TRUE(ds->read_oxts(0).ok());

  KittiFixture::text(c.scan_file(2), std::string(17, 'x'));
  const Result<KittiScan> s = ds->read_scan(2);
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(contains(s.error().message, "0000000002.bin: size 17 bytes is not a multiple of 16")) << s.error().message;
  EXPECT_FALSE(ds->scan_point_count(2).ok());
}

TEST(KittiSynthetic, RingsFromStorageOrder) {
  std::vector<Point> pts;
  for (int ring = 0; ring < 4; ++ring) {
    for (int j = 0; j < 5; ++j) {
      Point p;
      const double a = 0.1 + 1.5 * j;  // up to 6.1 rad, then back to 0.1: a new run
      p.x = static_cast<float>(std::cos(a));
      p.y = static_cast<float>(std::sin(a));
      pts.push_back(p);
    }
  }
  EXPECT_EQ(assign_kitti_rings(pts), 4u);
  for (size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(pts[i].ring, i / 5);
  EXPECT_EQ(assign_kitti_rings(std::span<Point>()), 0u);
}

}  // namespace
}  // namespace slict::io
