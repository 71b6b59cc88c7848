// TUM/KITTI trajectory files: exact stamps, round trips, and errors that name the file and line.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "slict/interfaces/trajectory_io.hpp"
#include "../eval/test_util.hpp"  // curve(), tmp_path()

namespace slict {
namespace {

using eval::test::curve;
using eval::test::tmp_path;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(TrajectoryIo, TimeTextIsExactToTheNanosecond) {
  EXPECT_EQ(parse_time_seconds("1317042272.349659964")->ns(), 1317042272349659964);
  EXPECT_EQ(parse_time_seconds("-0.5")->ns(), -500000000);
  EXPECT_EQ(parse_time_seconds("1.036e-01")->ns(), 103600000);
  EXPECT_EQ(parse_time_seconds("0.0000000015")->ns(), 2);    // half rounds away from zero
  EXPECT_EQ(parse_time_seconds("-0.0000000014")->ns(), -1);
  EXPECT_EQ(parse_time_seconds("12")->ns(), 12000000000);
  EXPECT_FALSE(parse_time_seconds("1e30").ok());             // overflows int64 ns
  EXPECT_FALSE(parse_time_seconds("1.2.3").ok());
  EXPECT_FALSE(parse_time_seconds("nan").ok());
  EXPECT_FALSE(parse_time_seconds("").ok());
  EXPECT_EQ(format_time_seconds(Time::from_ns(1317042272349659964)), "1317042272.349659964");
  EXPECT_EQ(format_time_seconds(Time::from_ns(-500000000)), "-0.500000000");
  EXPECT_EQ(format_time_seconds(Time::from_ns(-1500000001)), "-1.500000001");
  EXPECT_EQ(format_time_seconds(Time::from_ns(7)), "0.000000007");
}

TEST(TrajectoryIo, TumRoundTripKeepsStampsAndPoses) {
  auto poses = curve(50, 1317042272.0);
  for (size_t i = 0; i < poses.size(); ++i) poses[i].stamp += Duration::nanoseconds(static_cast<int64_t>(i) * 7 + 1);
  const std::string path = tmp_path("roundtrip.tum");
  ASSERT_TRUE(write_trajectory(path, poses, TrajectoryFormat::kTum).ok());
  const auto back = read_trajectory(path, TrajectoryFormat::kTum);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ((*back)[i].stamp, poses[i].stamp);
    EXPECT_EQ((*back)[i].pose.p, poses[i].pose.p);  // shortest round-trip text: bit-exact
    EXPECT_LT((*back)[i].pose.q.angularDistance(poses[i].pose.q), 1e-15);
  }
}

TEST(TrajectoryIo, KittiRoundTripWithTimes) {
  const auto poses = curve(30);
  std::vector<Time> times;
  for (const auto& sp : poses) times.push_back(sp.stamp);
  const std::string path = tmp_path("roundtrip.kitti");
  ASSERT_TRUE(write_trajectory(path, poses, TrajectoryFormat::kKitti).ok());
  EXPECT_EQ(*detect_trajectory_format(path), TrajectoryFormat::kKitti);
  const auto no_times = read_trajectory(path, TrajectoryFormat::kKitti);
  ASSERT_TRUE(no_times.ok()) << no_times.error().message;
  EXPECT_EQ((*no_times)[3].stamp.ns(), 3);  // index stamps 0, 1, 2, ... ns
  const auto back = read_trajectory(path, TrajectoryFormat::kKitti, &times);
  ASSERT_TRUE(back.ok()) << back.error().message;
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ((*back)[i].stamp, poses[i].stamp);
    EXPECT_LT(((*back)[i].pose.p - poses[i].pose.p).norm(), 1e-15 * 20);
    EXPECT_LT((*back)[i].pose.q.angularDistance(poses[i].pose.q), 1e-14);
  }
  const std::vector<Time> too_few(times.begin(), times.begin() + 5);
  const auto mismatch = read_trajectory(path, TrajectoryFormat::kKitti, &too_few);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.error().message.find("30 KITTI poses but 5 times"), std::string::npos);
}

TEST(TrajectoryIo, KittiRowIsReadRowMajor) {
  // R = Rz(90 deg), t = (1, 2, 3).
  const auto poses = parse_trajectory("0 -1 0 1  1 0 0 2  0 0 1 3\n", TrajectoryFormat::kKitti, "k.txt");
  ASSERT_TRUE(poses.ok()) << poses.error().message;
  EXPECT_EQ((*poses)[0].pose.p, Eigen::Vector3d(1, 2, 3));
  EXPECT_LT(((*poses)[0].pose.R() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
}

TEST(TrajectoryIo, CommentsBlankLinesAndQuaternionNormalisation) {
  const auto poses = parse_trajectory("# t x y z qx qy qz qw\n\n  \n1.0 1 2 3 0 0 0 2\r\n2.0\t1 2 3 0 0 2 0\n",
                                      TrajectoryFormat::kTum, "a.tum");
  ASSERT_TRUE(poses.ok()) << poses.error().message;
  ASSERT_EQ(poses->size(), 2u);
  EXPECT_NEAR((*poses)[0].pose.q.w(), 1.0, 1e-15);
  EXPECT_NEAR((*poses)[1].pose.q.z(), 1.0, 1e-15);
  EXPECT_EQ((*poses)[1].stamp.ns(), 2000000000);
}

void expect_error(const std::string& text, TrajectoryFormat format, const std::string& where, const std::string& what) {
  const auto r = parse_trajectory(text, format, "bad.txt");
  ASSERT_FALSE(r.ok()) << text;
  EXPECT_NE(r.error().message.find(where), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().message;
}

TEST(TrajectoryIo, MalformedLinesNameFileAndLine) {
  const std::string good = "1 0 0 0 0 0 0 1\n";
  expect_error(good + "# c\n2 0 0 0 0 0 1\n", TrajectoryFormat::kTum, "bad.txt:3:", "7 fields, expected 8");
  expect_error(good + "2 0 0 x 0 0 0 1\n", TrajectoryFormat::kTum, "bad.txt:2:", "'x' is not a number");
  expect_error(good + good + "3 0 inf 0 0 0 0 1\n", TrajectoryFormat::kTum, "bad.txt:3:", "not finite");
  expect_error("1 0 0 0 nan 0 0 1\n", TrajectoryFormat::kTum, "bad.txt:1:", "not finite");
  expect_error("1 0 0 0 0 0 0 1e-9\n", TrajectoryFormat::kTum, "bad.txt:1:", "quaternion norm");
  expect_error("1s 0 0 0 0 0 0 1\n", TrajectoryFormat::kTum, "bad.txt:1:", "not a decimal time");
  expect_error("1 0 0 0 0 1 0 0 0 0 1 0\n1 0.1 0 0 0 1 0 0 0 0 1 0\n", TrajectoryFormat::kKitti, "bad.txt:2:",
               "not a rotation");
  expect_error("2 0 0 0 0 2 0 0 0 0 2 0\n", TrajectoryFormat::kKitti, "bad.txt:1:", "not a rotation");
  expect_error("-1 0 0 0 0 1 0 0 0 0 1 0\n", TrajectoryFormat::kKitti, "bad.txt:1:", "det = -1");
  expect_error("1 0 0 0 0 1 0 0 0 0 1\n", TrajectoryFormat::kKitti, "bad.txt:1:", "11 fields, expected 12");
}

TEST(TrajectoryIo, FileErrorsAndFormatNames) {
  const auto missing = read_trajectory(tmp_path("does_not_exist.tum"), TrajectoryFormat::kTum);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  const std::string path = tmp_path("five_fields.txt");
  write_text(path, "# header\n1 2 3 4 5\n");
  const auto detected = detect_trajectory_format(path);
  ASSERT_FALSE(detected.ok());
  EXPECT_NE(detected.error().message.find("five_fields.txt:2:"), std::string::npos) << detected.error().message;
  EXPECT_EQ(*parse_trajectory_format("tum"), TrajectoryFormat::kTum);
  EXPECT_FALSE(parse_trajectory_format("euroc").ok());
  std::vector<StampedPose> bad = curve(3);
  bad[1].pose.p.x() = std::nan("");
  const auto written = write_trajectory(tmp_path("nan.tum"), bad, TrajectoryFormat::kTum);
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.error().message.find("pose 1"), std::string::npos);
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(TrajectoryIo, AStreamWritesWhatWriteTrajectoryWritesAndIsWholeAfterEveryPose) {
  std::vector<StampedPose> poses = curve(20, 1317042272.0);
  const std::string path = tmp_path("stream.tum"), whole = tmp_path("whole.tum");
  std::vector<StampedPose> good;
  {
    auto stream = TrajectoryStream::open(path, TrajectoryFormat::kTum);
    ASSERT_TRUE(stream.ok()) << stream.error().message;
    for (size_t i = 0; i < poses.size(); ++i) {
      StampedPose p = poses[i];
      if (i == 7) p.pose.q.w() = std::nan("");
      const Status s = stream->append(p);
      if (i == 7) {  // left out, named, and the stream goes on
        ASSERT_FALSE(s.ok());
        EXPECT_NE(s.error().message.find("stream.tum: the pose stamped " + p.stamp.to_string()), std::string::npos)
            << s.error().message;
        continue;
      }
      ASSERT_TRUE(s.ok()) << s.error().message;
      good.push_back(p);
      // Before any close: the file holds every pose appended so far (what a killed process leaves).
      const auto back = read_trajectory(path, TrajectoryFormat::kTum);
      ASSERT_TRUE(back.ok()) << back.error().message;
      ASSERT_EQ(back->size(), good.size());
    }
    EXPECT_EQ(stream->written(), poses.size() - 1);
  }
  ASSERT_TRUE(write_trajectory(whole, good, TrajectoryFormat::kTum).ok());
  EXPECT_EQ(file_text(path), file_text(whole));
  // KITTI too; a file that cannot be made is an error naming it.
  auto kitti = TrajectoryStream::open(tmp_path("stream.kitti"), TrajectoryFormat::kKitti);
  ASSERT_TRUE(kitti.ok());
  for (const StampedPose& p : good) ASSERT_TRUE(kitti->append(p).ok());
  ASSERT_TRUE(write_trajectory(whole, good, TrajectoryFormat::kKitti).ok());
  EXPECT_EQ(file_text(tmp_path("stream.kitti")), file_text(whole));
  const auto nowhere = TrajectoryStream::open(tmp_path("no_such_folder/x.tum"), TrajectoryFormat::kTum);
  ASSERT_FALSE(nowhere.ok());
  EXPECT_NE(nowhere.error().message.find("no_such_folder/x.tum: cannot open"), std::string::npos);
}

TEST(TrajectoryIo, TimeListAcceptsScientificNotation) {
  const std::string path = tmp_path("times.txt");
  write_text(path, "0.000000e+00\n1.036000e-01\n# c\n2.0\n");
  const auto times = read_time_list(path);
  ASSERT_TRUE(times.ok()) << times.error().message;
  ASSERT_EQ(times->size(), 3u);
  EXPECT_EQ((*times)[1].ns(), 103600000);
  write_text(path, "0.1\n0.2 0.3\n");
  const auto bad = read_time_list(path);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("times.txt:2:"), std::string::npos);
}

}  // namespace
}  // namespace slict
