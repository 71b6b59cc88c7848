// slict_dds on loopback: typed endpoints, the executor, request/reply, and the conversions of every message
// slict sends, against the values put in. Each test has its own DDS domain id.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <thread>

#include "slict/dds/convert.hpp"
#include "slict/dds/endpoint.hpp"
#include "slict/dds/executor.hpp"
#include "slict/dds/keyframe_codec.hpp"
#include "slict/dds/publish_queue.hpp"
#include "slict/dds/service.hpp"
#include "domains.hpp"

namespace slict::dds {
namespace {

std::shared_ptr<Participant> participant(uint32_t domain) {
  ParticipantOptions o;
  o.domain = domain;
  auto p = Participant::create(o);
  EXPECT_TRUE(p.ok()) << p.error().to_string();
  return *p;
}

PointCloud random_cloud(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-60.f, 60.f);
  PointCloud c;
  c.stamp = Time::from_ns(1700000000123456789);
  c.frame_id = "body";
  for (size_t i = 0; i < n; ++i) {
    Point p;
    p.x = u(rng);
    p.y = u(rng);
    p.z = u(rng) / 10.f;
    p.intensity = static_cast<float>(i % 256);
    p.dt_ns = static_cast<int32_t>(i * 1000) - 50000000;
    p.ring = static_cast<uint16_t>(i % 16);
    c.points.push_back(p);
  }
  return c;
}

TEST(DdsParticipant, TheLoopbackFileEqualsTheBuiltInConfiguration) {
  std::ifstream in(std::string(SLICT_SOURCE_DIR) + "/config/dds/loopback.xml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string file;
  bool in_comment = false;
  const std::string text = ss.str();
  for (size_t i = 0; i < text.size(); ++i) {  // the file without comments, the XML declaration and whitespace
    if (text.compare(i, 4, "<!--") == 0) in_comment = true;
    if (!in_comment && !std::isspace(static_cast<unsigned char>(text[i]))) file += text[i];
    if (in_comment && text.compare(i, 3, "-->") == 0) {
      in_comment = false;
      i += 2;
    }
  }
  file = file.substr(file.find("<CycloneDDS"));
  std::string builtin;
  for (char ch : loopback_config()) {
    if (!std::isspace(static_cast<unsigned char>(ch))) builtin += ch;
  }
  EXPECT_EQ(file, builtin);
}

TEST(DdsParticipant, BadOptionsNameTheProblem) {
  ParticipantOptions o;
  o.domain = 233;
  auto p = Participant::create(o);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("233"), std::string::npos);
  o.domain = slict::test::test_domain(1);
  o.config_file = "/nonexistent/cyclone.xml";
  p = Participant::create(o);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("/nonexistent/cyclone.xml"), std::string::npos);
}

TEST(DdsEndpoints, APointCloud2ArrivesByteForByte) {
  auto p = participant(slict::test::test_domain(2));
  auto w = Writer<PointCloud2Dds>::create(*p, ros_topic("/lidar/points"), QosProfile::kPlayback);
  auto r = Reader<PointCloud2Dds>::create(*p, ros_topic("/lidar/points"), QosProfile::kPlayback);
  ASSERT_TRUE(w.ok() && r.ok());
  ASSERT_TRUE(w->wait_for_readers(1, Duration::seconds(5)));
  const msgs::PointCloud2Msg sent = keyframe_cloud_msg(random_cloud(50000, 1));  // 1.2 MB: fragmented
  const PointCloud2View view(sent);
  ASSERT_TRUE(w->write(view.msg()).ok());
  std::optional<msgs::PointCloud2Msg> got;
  for (int i = 0; i < 500 && !got; ++i) {
    r->take([&](const PointCloud2Dds& m) { got = from_dds(m); });
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(got);
  EXPECT_EQ(got->header.stamp.ns(), sent.header.stamp.ns());
  EXPECT_EQ(got->header.frame_id, sent.header.frame_id);
  EXPECT_EQ(got->width, sent.width);
  EXPECT_EQ(got->point_step, sent.point_step);
  ASSERT_EQ(got->fields.size(), sent.fields.size());
  for (size_t i = 0; i < sent.fields.size(); ++i) {
    EXPECT_EQ(got->fields[i].name, sent.fields[i].name);
    EXPECT_EQ(got->fields[i].offset, sent.fields[i].offset);
    EXPECT_EQ(got->fields[i].datatype, sent.fields[i].datatype);
  }
  EXPECT_TRUE(got->data == sent.data);
}

TEST(DdsConvert, TimesAndPosesRoundTrip) {
  for (int64_t ns : {int64_t{0}, int64_t{1}, int64_t{1700000000999999999}, int64_t{-1}, int64_t{-1500000000}}) {
    EXPECT_EQ(from_dds(to_dds(Time::from_ns(ns))).ns(), ns);
  }
  const auto t = to_dds(Time::from_ns(-1500000000));
  EXPECT_EQ(t.sec, -2);
  EXPECT_EQ(t.nanosec, 500000000u);
  const Pose T(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())), Eigen::Vector3d(1, -2, 3));
  auto back = from_dds(to_dds(T), "pose");
  ASSERT_TRUE(back.ok());
  EXPECT_LT((back->p - T.p).norm(), 1e-15);
  EXPECT_LT(back->q.angularDistance(T.q), 1e-12);
  auto bad = to_dds(T);
  bad.orientation.w = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(from_dds(bad, "pose").ok());
  bad = to_dds(T);
  bad.orientation.w *= 2;
  auto not_unit = from_dds(bad, "pose");
  ASSERT_FALSE(not_unit.ok());
  EXPECT_NE(not_unit.error().message.find("norm"), std::string::npos);
}

Keyframe make_keyframe(size_t n) {
  Keyframe kf;
  kf.id = 42;
  kf.robot_id = 3;
  kf.stamp = Time::from_ns(1700000000123456789);
  kf.frame.epoch = 2;
  kf.frame.T_first_epoch = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(4, 5, 0));
  kf.T_world_body = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(10, 20, 1));
  kf.cloud_body = std::make_shared<PointCloud>(random_cloud(n, 7));
  return kf;
}

TEST(DdsKeyframe, ThePlainEncodingIsExact) {
  const Keyframe kf = make_keyframe(20000);
  auto view = KeyframeView::create(kf, "odom");
  ASSERT_TRUE(view.ok()) << view.error().to_string();
  auto back = from_dds((*view)->msg);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  const Keyframe& k = back->keyframe;
  EXPECT_EQ(k.id, kf.id);
  EXPECT_EQ(k.robot_id, kf.robot_id);
  EXPECT_EQ(k.stamp.ns(), kf.stamp.ns());
  EXPECT_EQ(k.frame.epoch, kf.frame.epoch);
  EXPECT_LT((k.frame.T_first_epoch.p - kf.frame.T_first_epoch.p).norm(), 1e-12);
  EXPECT_LT((k.T_world_body.p - kf.T_world_body.p).norm(), 1e-12);
  ASSERT_EQ(k.cloud_body->size(), kf.cloud_body->size());
  for (size_t i = 0; i < k.cloud_body->size(); ++i) {
    const Point& a = kf.cloud_body->points[i];
    const Point& b = k.cloud_body->points[i];
    ASSERT_EQ(a.x, b.x);
    ASSERT_EQ(a.y, b.y);
    ASSERT_EQ(a.z, b.z);
    ASSERT_EQ(a.intensity, b.intensity);
    ASSERT_EQ(kf.cloud_body->point_time(i).ns(), k.cloud_body->point_time(i).ns());
    ASSERT_EQ(a.ring, b.ring);
  }
}

TEST(DdsKeyframe, TheCompressedEncodingIsWithinHalfAStepAndSmaller) {
  const Keyframe kf = make_keyframe(20000);
  auto plain = KeyframeView::create(kf, "odom");
  auto packed = KeyframeView::create(kf, "odom", KeyframeCloudEncoding::kQuantizedZstd);
  ASSERT_TRUE(plain.ok() && packed.ok());
  EXPECT_LT((*packed)->msg.cloud.data._length, (*plain)->msg.cloud.data._length / 2);
  auto back = from_dds((*packed)->msg);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  const PointCloud& c = *back->keyframe.cloud_body;
  ASSERT_EQ(c.size(), kf.cloud_body->size());
  const double q = 60.0 / 32767.0;  // max |coordinate| of the cloud is < 60 m
  const double ulp = 2 * 3.9e-6;    // float32 rounding of the dequantised value near 60 m (2 ulps)
  for (size_t i = 0; i < c.size(); ++i) {
    const Point& a = kf.cloud_body->points[i];
    ASSERT_LE(std::abs(a.x - c.points[i].x), 0.5 * q + ulp);
    ASSERT_LE(std::abs(a.y - c.points[i].y), 0.5 * q + ulp);
    ASSERT_LE(std::abs(a.z - c.points[i].z), 0.5 * q + ulp);
    ASSERT_EQ(kf.cloud_body->point_time(i).ns(), c.point_time(i).ns());
  }
}

TEST(DdsKeyframe, DamagedMessagesAreErrorsNamingTheProblem) {
  const Keyframe kf = make_keyframe(1000);
  auto view = KeyframeView::create(kf, "odom", KeyframeCloudEncoding::kQuantizedZstd);
  ASSERT_TRUE(view.ok());
  KeyframeDds m = (*view)->msg;
  m.cloud_encoding = 7;
  auto r = from_dds(m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("cloud_encoding 7"), std::string::npos);
  m = (*view)->msg;
  std::vector<uint8_t> cut((*view)->cloud.data.begin(), (*view)->cloud.data.begin() + 40);
  m.cloud.data._buffer = cut.data();
  m.cloud.data._length = m.cloud.data._maximum = static_cast<uint32_t>(cut.size());
  EXPECT_FALSE(from_dds(m).ok());
  auto plain = KeyframeView::create(kf, "odom");
  m = (*plain)->msg;
  m.cloud.point_step = 8;  // the fields reach past point_step
  m.cloud.row_step = 8 * m.cloud.width;
  m.cloud.data._length = m.cloud.row_step;
  r = from_dds(m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("point_step"), std::string::npos) << r.error().message;
  m = (*plain)->msg;
  m.pose.position.x = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(from_dds(m).ok());
}

TEST(DdsConvert, CorrectionsRoundTripAndBadOnesAreRefused) {
  Correction c;
  c.robot_id = 1;
  c.sequence = 99;
  c.epoch = 3;
  c.T_first_epoch = Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(1, 0, 0));
  c.T_world_epoch = Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 1, 0));
  for (uint64_t id = 0; id < 5; ++id) c.poses.push_back(KeyframePose{id, Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(double(id), 0, 0))});
  const CorrectionView view(c, Time::from_ns(5), "map");
  auto back = from_dds(view.msg);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(back->robot_id, 1u);
  EXPECT_EQ(back->sequence, 99u);
  EXPECT_EQ(back->epoch, 3u);
  ASSERT_EQ(back->poses.size(), 5u);
  EXPECT_EQ(back->poses[4].T_world_body.p.x(), 4.0);
  CorrectionView dup(c, Time::from_ns(5), "map");
  dup.poses[1].keyframe_id = 0;  // a repeated id
  EXPECT_FALSE(from_dds(dup.msg).ok());
}

TEST(DdsExecutor, HandlersAndTimersRunOnItsThreadAndStopPromptly) {
  auto p = participant(slict::test::test_domain(3));
  auto e = Executor::create(p);
  ASSERT_TRUE(e.ok());
  auto w = Writer<ImuDds>::create(*p, ros_topic("/imu"), QosProfile::kPlayback);
  auto r = Reader<ImuDds>::create(*p, ros_topic("/imu"), QosProfile::kPlayback);
  ASSERT_TRUE(w.ok() && r.ok());
  std::atomic<int> samples{0}, ticks{0};
  std::thread::id handler_thread;
  ASSERT_TRUE((*e)->add_reader(r->handle(), [&] {
    handler_thread = std::this_thread::get_id();
    r->take([&](const ImuDds&) { ++samples; });
  }).ok());
  (*e)->add_timer(Duration::milliseconds(20), [&] { ++ticks; });
  ASSERT_TRUE((*e)->start().ok());
  ASSERT_TRUE(w->wait_for_readers(1, Duration::seconds(5)));
  msgs::ImuMsg imu;
  for (int i = 0; i < 100; ++i) {
    imu.header.stamp = Time::from_ns(i);
    ASSERT_TRUE(w->write(to_dds(imu)).ok());
  }
  for (int i = 0; i < 300 && samples < 100; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(samples.load(), 100);
  EXPECT_NE(handler_thread, std::this_thread::get_id());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_GE(ticks.load(), 3);
  const auto t0 = std::chrono::steady_clock::now();
  (*e)->stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(500));
}

TEST(DdsService, RepliesReachOnlyTheClientThatAsked) {
  auto p = participant(slict::test::test_domain(4));
  auto e = Executor::create(p);
  ASSERT_TRUE(e.ok());
  using Server = ServiceServer<GetMapStatsRequestDds, GetMapStatsResponseDds>;
  using Client = ServiceClient<GetMapStatsRequestDds, GetMapStatsResponseDds>;
  auto server = Server::create(*p, **e, "/test/get_map_stats", [](const auto& req, const auto& reply) {
    GetMapStatsResponseDds r{};
    r.success = true;
    r.keyframes = req.robot_id * 10;  // echo something of the request
    std::string empty;
    r.message = empty.data();
    reply(r);
  });
  ASSERT_TRUE(server.ok()) << server.error().to_string();
  ASSERT_TRUE((*e)->start().ok());
  auto a = Client::create(*p, "/test/get_map_stats");
  auto b = Client::create(*p, "/test/get_map_stats");
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE((*a)->wait_for_service(Duration::seconds(5)));
  ASSERT_TRUE((*b)->wait_for_service(Duration::seconds(5)));
  for (uint32_t i = 1; i <= 5; ++i) {
    GetMapStatsRequestDds req{};
    req.robot_id = i;
    uint64_t got_a = 0, got_b = 0;
    ASSERT_TRUE((*a)->call(req, [&](const GetMapStatsResponseDds& r) { got_a = r.keyframes; }, Duration::seconds(5)).ok());
    req.robot_id = i + 100;
    ASSERT_TRUE((*b)->call(req, [&](const GetMapStatsResponseDds& r) { got_b = r.keyframes; }, Duration::seconds(5)).ok());
    EXPECT_EQ(got_a, i * 10);
    EXPECT_EQ(got_b, (i + 100) * 10);
  }
  EXPECT_EQ((*server)->served(), 10u);
  (*e)->stop();
  GetMapStatsRequestDds req{};
  auto late = (*a)->call(req, [](const GetMapStatsResponseDds&) {}, Duration::milliseconds(300));
  ASSERT_FALSE(late.ok());  // the server's executor stopped: a bounded wait, then an error naming the service
  EXPECT_NE(late.error().message.find("/test/get_map_stats"), std::string::npos);
}

TEST(DdsService, ARequestSentBeforeTheServerKnowsTheClientsReplyReaderIsStillAnswered) {
  auto p = participant(slict::test::test_domain(49));
  auto e = Executor::create(p);
  ASSERT_TRUE(e.ok());
  using Server = ServiceServer<GetMapStatsRequestDds, GetMapStatsResponseDds>;
  auto server = Server::create(*p, **e, "/test/early", [](const auto& req, const auto& reply) {
    GetMapStatsResponseDds r{};
    r.success = true;
    r.keyframes = req.robot_id;
    std::string empty;
    r.message = empty.data();
    reply(r);
  });
  ASSERT_TRUE(server.ok()) << server.error().to_string();
  ASSERT_TRUE((*e)->start().ok());
  // A client whose reply reader comes 200 ms after its request (what a discovery that matched the request
  // path first looks like to the server).
  auto requests = Writer<GetMapStatsRequestDds>::create(*p, request_topic("/test/early"), QosProfile::kServices);
  ASSERT_TRUE(requests.ok());
  ASSERT_TRUE(requests->wait_for_readers(1, Duration::seconds(5)));
  GetMapStatsRequestDds req{};
  req.client_guid = 42;
  req.sequence_number = 7;
  req.robot_id = 1234;
  ASSERT_TRUE(requests->write(req).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto replies = Reader<GetMapStatsResponseDds>::create(*p, reply_topic("/test/early"), QosProfile::kServices);
  ASSERT_TRUE(replies.ok());
  uint64_t got = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (got == 0 && std::chrono::steady_clock::now() < deadline) {
    replies->take([&](const GetMapStatsResponseDds& r) {
      if (r.client_guid == 42 && r.sequence_number == 7) got = r.keyframes;
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(got, 1234u);
  // A requester that never reads replies is answered all the same (after a bounded wait, once): the server goes on.
  replies = Reader<GetMapStatsResponseDds>();
  auto other = participant(slict::test::test_domain(49));
  auto deaf = Writer<GetMapStatsRequestDds>::create(*other, request_topic("/test/early"), QosProfile::kServices);
  ASSERT_TRUE(deaf.ok());
  ASSERT_TRUE(deaf->wait_for_readers(1, Duration::seconds(5)));
  ASSERT_TRUE(deaf->write(req).ok());
  ASSERT_TRUE(deaf->write(req).ok());
  const auto bound = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while ((*server)->served() < 3 && std::chrono::steady_clock::now() < bound) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ((*server)->served(), 3u);
  (*e)->stop();
}

TEST(DdsPublishQueue, AWriteThatFailsIsRetriedUntilItSucceeds) {
  PublishQueue q("test", Duration::milliseconds(5));
  std::atomic<int> attempts{0};
  q.push([&]() -> Status {
    return ++attempts < 4 ? Status(make_error(ErrorCode::kIo, "full")) : ok_status();
  });
  EXPECT_EQ(q.stop(Duration::seconds(5)), 0u);
  EXPECT_EQ(attempts.load(), 4);
  EXPECT_EQ(q.stats().written, 1u);
  EXPECT_EQ(q.stats().retries, 3u);
}

}  // namespace
}  // namespace slict::dds
