// dds::CdrSample / encode_cdr (the fuzzers' view of bytes from the network) and the findings of the DDS
// fuzzers: samples survive encoding and decoding field for field; what Cyclone would drop, or what slict
// refuses to hand to Cyclone's decoder, is an error, never a crash. A message whose counts claim more than
// its bytes can hold (a keyframe's points, a zstd frame's size, a cloud's width x height, an association
// request's points) is refused with a message naming the claim and the limit, before anything of the claimed
// size is allocated: operator new below records the largest allocation.
#include <gtest/gtest.h>

#include <zstd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <new>

#include "map_services.hpp"
#include "slict/dds/cdr_sample.hpp"
#include "slict/dds/convert.hpp"
#include "slict/dds/keyframe_codec.hpp"
#include "slict/mapping/surfel_map.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace {
std::atomic<size_t> largest_allocation{0};
}  // namespace

// The replacements below pair malloc with free; gcc 12 sees free() of memory from an operator new where they
// are inlined, and says they mismatch.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  size_t seen = largest_allocation.load(std::memory_order_relaxed);
  while (n > seen && !largest_allocation.compare_exchange_weak(seen, n, std::memory_order_relaxed)) {
  }
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace slict::dds {
namespace {

/// The largest allocation through operator new while `f` runs.
template <class F>
size_t largest_allocation_in(F&& f) {
  largest_allocation.store(0);
  f();
  return largest_allocation.load();
}
constexpr size_t kBig = size_t{1} << 20;  // no refusal may allocate 1 MiB

std::vector<uint8_t> corpus_file(const std::string& target, const std::string& name) {
  std::ifstream in(std::string(SLICT_SOURCE_DIR) + "/tools/fuzz/corpus/" + target + "/" + name, std::ios::binary);
  EXPECT_TRUE(in.good()) << target << "/" << name;
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!bytes.empty()) bytes.erase(bytes.begin());  // the fuzzers' selector byte
  return bytes;
}

TEST(CdrSample, AnImuSampleSurvivesEncodingAndDecoding) {
  ImuSample s;
  s.stamp = Time::from_ns(1'700'000'000'123'456'789);
  s.gyro = {0.25, -0.5, 3.0};
  s.accel = {-1.0, 0.125, 9.75};
  const msgs::ImuMsg msg = msgs::make_imu_msg(s, "imu_link");
  const ImuDds sample = to_dds(msg);
  const std::vector<uint8_t> cdr = encode_cdr(sample);
  ASSERT_GE(cdr.size(), 4u);
  EXPECT_EQ(cdr[1], 0x01);  // little-endian plain CDR
  EXPECT_EQ(cdr.size() % 4, 0u);
  CdrSample<ImuDds> back;
  ASSERT_TRUE(back.decode(cdr).ok());
  EXPECT_STREQ(back.get().header.frame_id, "imu_link");
  EXPECT_EQ(from_dds(back.get().header.stamp), s.stamp);
  EXPECT_EQ(back.get().angular_velocity.z, 3.0);
  EXPECT_EQ(back.get().linear_acceleration.y, 0.125);
}

TEST(CdrSample, AKeyframeInEitherCloudEncodingSurvivesEncodingAndDecoding) {
  auto cloud = std::make_shared<PointCloud>();
  cloud->stamp = Time::from_ns(5'000'000'000);
  for (int i = 0; i < 50; ++i) cloud->points.push_back(Point{float(i) * 0.1f, 2.0f, -1.0f, float(i), i * 1000, 3, 0});
  Keyframe kf;
  kf.id = 12;
  kf.robot_id = 3;
  kf.stamp = cloud->stamp;
  kf.cloud_body = cloud;
  for (auto encoding : {KeyframeCloudEncoding::kPlain, KeyframeCloudEncoding::kQuantizedZstd}) {
    auto view = KeyframeView::create(kf, "odom", encoding);
    ASSERT_TRUE(view.ok());
    CdrSample<KeyframeDds> back;
    ASSERT_TRUE(back.decode(encode_cdr((*view)->msg)).ok());
    auto decoded = from_dds(back.get());
    ASSERT_TRUE(decoded.ok()) << decoded.error().to_string();
    ASSERT_EQ(decoded->keyframe.cloud_body->size(), 50u);
    EXPECT_EQ(decoded->keyframe.id, 12u);
    EXPECT_EQ(decoded->keyframe.robot_id, 3u);
    EXPECT_NEAR(decoded->keyframe.cloud_body->points[49].x, 4.9f, 1e-3f);
  }
}

TEST(CdrSample, TruncatedAndForeignHeadersAreRefused) {
  CdrSample<ImuDds> s;
  EXPECT_FALSE(s.decode({}).ok());
  const std::vector<uint8_t> header_only = {0x00, 0x01, 0x00, 0x00};
  EXPECT_FALSE(s.decode(header_only).ok());  // an empty body (fuzz_dds_sensors: null arguments, UBSan)
  const std::vector<uint8_t> parameter_list = {0x00, 0x03, 0x00, 0x00, 0, 0, 0, 0};
  const Status st = s.decode(parameter_list);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("sensor_msgs::msg::dds_::Imu_"), std::string::npos) << st.error().message;
  // Every byte of a good sample removed from its end: refused, never read past the end.
  ImuDds imu{};
  imu.header.frame_id = const_cast<char*>("imu");
  const std::vector<uint8_t> good = encode_cdr(imu);
  for (size_t n = 4; n + 4 < good.size(); ++n) {
    std::vector<uint8_t> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    cut[3] = 0;  // no declared padding
    EXPECT_FALSE(s.decode(cut).ok()) << n << " bytes";
  }
}

// fuzz_dds_sensors' finding: an Imu sample with an XCDR2 big-endian header made Cyclone 0.10.2's
// dds_stream_normalize read (and, in the fuzzer's heap, write) past the end of the body. XCDR2 is refused
// before Cyclone sees it.
TEST(CdrSample, Xcdr2IsRefusedBeforeCycloneNormalisesIt) {
  const std::vector<uint8_t> finding = corpus_file("fuzz_dds_sensors", "imu_xcdr2_big_endian");
  ASSERT_GE(finding.size(), 4u);
  EXPECT_EQ(finding[0], 0x00);
  EXPECT_EQ(finding[1], 0x10);  // XCDR2, big-endian
  CdrSample<ImuDds> s;
  EXPECT_FALSE(s.decode(finding).ok());
  std::vector<uint8_t> little = finding;
  little[1] = 0x11;
  EXPECT_FALSE(s.decode(little).ok());
}

TEST(CdrSample, TheSeedsOfTheDdsFuzzersDecode) {
  CdrSample<KeyframeDds> kf;
  for (const char* name : {"keyframe_plain", "keyframe_zstd"}) {
    ASSERT_TRUE(kf.decode(corpus_file("fuzz_dds_keyframe", name)).ok()) << name;
    EXPECT_TRUE(from_dds(kf.get()).ok()) << name;
  }
  CdrSample<CorrectionDds> c;
  ASSERT_TRUE(c.decode(corpus_file("fuzz_dds_keyframe", "correction")).ok());
  EXPECT_TRUE(from_dds(c.get()).ok());
  CdrSample<PointCloud2Dds> cloud;
  ASSERT_TRUE(cloud.decode(corpus_file("fuzz_dds_sensors", "cloud_ouster")).ok());
  EXPECT_EQ(cloud.get().width, 96u);
}

TEST(CdrSample, TheWidthZeroCloudsTheFuzzersTimedOutOnDecodeToNothing) {
  // fuzz_dds_sensors and fuzz_dds_keyframe (session 9): clouds of width 0 and billions of rows of row_step 0,
  // a consistent empty layout, whose every empty row the decoder visited (28 s and 24 s under ASan), in the
  // points and, found after the first fix, in the time plan. They stay in the fuzzers' corpus, where a
  // libFuzzer timeout would show a relapse.
  // The second sample has a time field, whose rows the time plan scanned for the largest value.
  for (const char* name : {"cloud_width0_many_rows", "cloud_width0_many_rows_time_field"}) {
    CdrSample<PointCloud2Dds> cloud;
    ASSERT_TRUE(cloud.decode(corpus_file("fuzz_dds_sensors", name)).ok()) << name;
    EXPECT_EQ(cloud.get().width, 0u) << name;
    EXPECT_GT(cloud.get().height, 1000000u) << name;
    for (const bool auto_time : {false, true}) {
      LidarOptions o;  // auto: the time field's convention read from its values
      if (!auto_time) {
        o.time_field = "none";
        o.missing_time = MissingPointTime::kAzimuth;
      }
      auto d = msgs::decode_cloud(layout_of(cloud.get()), cloud_bytes(cloud.get()), o);
      if (d.ok()) {
        EXPECT_TRUE(d->cloud.empty()) << name;
      }
    }
  }
  for (const char* name : {"keyframe_width0_many_rows", "keyframe_width0_many_rows_2"}) {
    CdrSample<KeyframeDds> kf;
    ASSERT_TRUE(kf.decode(corpus_file("fuzz_dds_keyframe", name)).ok()) << name;
    EXPECT_EQ(kf.get().cloud.width, 0u) << name;
    EXPECT_GT(kf.get().cloud.height, 1000000u) << name;
    auto k = from_dds(kf.get());
    if (k.ok()) {
      EXPECT_TRUE(k->keyframe.cloud_body == nullptr || k->keyframe.cloud_body->empty()) << name;
    }
  }
}

/// A 50-point keyframe in `encoding` whose cloud then claims `width` points over `data` (width x 24 bytes of
/// row_step), through CDR as a reader gets it.
void claim(CdrSample<KeyframeDds>& out, KeyframeCloudEncoding encoding, uint32_t width, std::vector<uint8_t>& data) {
  auto cloud = std::make_shared<PointCloud>();
  for (int i = 0; i < 50; ++i) cloud->points.push_back(Point{float(i), 1.0f, 2.0f, 0.0f, i, 0, 0});
  Keyframe kf;
  kf.id = 7;
  kf.cloud_body = cloud;
  auto view = KeyframeView::create(kf, "odom", encoding);
  ASSERT_TRUE(view.ok());
  KeyframeDds m = (*view)->msg;
  m.cloud.width = width;
  m.cloud.row_step = width * 24u;
  m.cloud.data._buffer = data.data();
  m.cloud.data._length = m.cloud.data._maximum = static_cast<uint32_t>(data.size());
  ASSERT_TRUE(out.decode(encode_cdr(m)).ok());
}

/// A zstd frame header claiming `content` bytes (single segment, 8-byte content size) and one 128 KiB RLE
/// block: 17 bytes that ZSTD_getFrameContentSize reads as `content`.
std::vector<uint8_t> zstd_frame_claiming(uint64_t content) {
  std::vector<uint8_t> f = {0x28, 0xB5, 0x2F, 0xFD, 0xE0};
  for (int i = 0; i < 8; ++i) f.push_back(static_cast<uint8_t>(content >> (8 * i)));
  const uint32_t block = 1u | (1u << 1) | (131072u << 3);  // last, RLE, 128 KiB
  for (int i = 0; i < 3; ++i) f.push_back(static_cast<uint8_t>(block >> (8 * i)));
  f.push_back(0);
  EXPECT_EQ(ZSTD_getFrameContentSize(f.data(), f.size()), content);
  return f;
}

constexpr uint64_t quantised_bytes(uint64_t points) { return 8 + 18 * points; }

TEST(CdrSample, AKeyframeClaimingMorePointsThanAKeyframeMayHoldIsRefusedBeforeAllocating) {
  const uint32_t claimed = 1u << 26;  // the 3 GB of one message
  // Compressed: a frame whose header claims exactly the bytes 2^26 quantised points take.
  std::vector<uint8_t> frame = zstd_frame_claiming(quantised_bytes(claimed));
  std::vector<uint8_t> plain(64, 0);
  for (auto [encoding, data] : {std::pair{KeyframeCloudEncoding::kQuantizedZstd, &frame},
                                std::pair{KeyframeCloudEncoding::kPlain, &plain}}) {
    CdrSample<KeyframeDds> sample;
    claim(sample, encoding, claimed, *data);
    if (HasFatalFailure()) return;
    std::string message;
    const size_t largest = largest_allocation_in([&] {
      auto d = from_dds(sample.get());
      if (!d.ok()) message = d.error().message;
    });
    EXPECT_NE(message.find("claims 67108864 points"), std::string::npos) << message;
    EXPECT_NE(message.find("(2097152, dds::kMaxKeyframePoints)"), std::string::npos) << message;
    EXPECT_LT(largest, kBig) << message;
  }
}

TEST(CdrSample, ACompressedKeyframeBeyondZstdsLargestRatioIsRefusedBeforeAllocating) {
  const uint32_t claimed = 1u << 20;  // within kMaxKeyframePoints: 18.9 MB from a 17-byte frame
  std::vector<uint8_t> frame = zstd_frame_claiming(quantised_bytes(claimed));
  CdrSample<KeyframeDds> sample;
  claim(sample, KeyframeCloudEncoding::kQuantizedZstd, claimed, frame);
  if (HasFatalFailure()) return;
  std::string message;
  const size_t largest = largest_allocation_in([&] {
    auto d = from_dds(sample.get());
    if (!d.ok()) message = d.error().message;
  });
  EXPECT_NE(message.find("17 compressed bytes cannot hold 1048576 points (18874376 bytes): more than zstd's "
                         "largest ratio, 32768:1"),
            std::string::npos)
      << message;
  EXPECT_LT(largest, kBig);
}

// The bound is what zstd reaches, not a guess: the most compressible cloud a keyframe may carry (every point
// at the origin with zero intensity, time and ring: quantised, all zero bytes but the 8-byte head;
// kMaxKeyframePoints of them) compresses to within 10 % of kMaxZstdRatio, and decodes.
TEST(CdrSample, TheMostCompressibleKeyframeComesCloseToZstdsLargestRatioAndDecodes) {
  auto cloud = std::make_shared<PointCloud>();
  cloud->points.assign(kMaxKeyframePoints, Point{0.0f, 0.0f, 0.0f, 0.0f, 0, 0, 0});
  Keyframe kf;
  kf.cloud_body = cloud;
  auto view = KeyframeView::create(kf, "odom", KeyframeCloudEncoding::kQuantizedZstd);
  ASSERT_TRUE(view.ok());
  const double ratio = double(quantised_bytes(kMaxKeyframePoints)) / double((*view)->msg.cloud.data._length);
  std::printf("%llu equal points: %u compressed bytes, ratio %.0f:1 (bound %llu:1)\n",
              static_cast<unsigned long long>(kMaxKeyframePoints), (*view)->msg.cloud.data._length, ratio,
              static_cast<unsigned long long>(kMaxZstdRatio));
  EXPECT_LE(ratio, double(kMaxZstdRatio));
  EXPECT_GT(ratio, 0.9 * double(kMaxZstdRatio));
  auto decoded = from_dds((*view)->msg);
  ASSERT_TRUE(decoded.ok()) << decoded.error().to_string();
  EXPECT_EQ(decoded->stats.input_points, kMaxKeyframePoints);  // all read (a point at the origin is no return)
}

TEST(CdrSample, ACloudWhoseWidthAndHeightClaimMoreThanItsDataIsRefusedBeforeAllocating) {
  PointCloud2Dds m{};
  std::vector<uint8_t> data(1024, 0);
  std::vector<sensor_msgs_msg_dds__PointField_> fields(3);
  const char* names[3] = {"x", "y", "z"};
  for (uint32_t i = 0; i < 3; ++i) {
    fields[i].name = const_cast<char*>(names[i]);
    fields[i].offset = 4 * i;
    fields[i].datatype = 7;  // float32
    fields[i].count = 1;
  }
  m.header.frame_id = const_cast<char*>("lidar");
  m.header.stamp.sec = 1;
  m.fields._buffer = fields.data();
  m.fields._length = m.fields._maximum = 3;
  m.width = 1u << 16;
  m.height = 1u << 16;
  m.point_step = 16;
  m.row_step = 16u << 16;
  m.data._buffer = data.data();
  m.data._length = m.data._maximum = 1024;
  CdrSample<PointCloud2Dds> sample;
  ASSERT_TRUE(sample.decode(encode_cdr(m)).ok());
  LidarOptions o;
  o.missing_time = MissingPointTime::kInstantaneous;
  std::string message;
  const size_t largest = largest_allocation_in([&] {
    auto d = msgs::decode_cloud(layout_of(sample.get()), cloud_bytes(sample.get()), o);
    if (!d.ok()) message = d.error().message;
  });
  EXPECT_NE(message.find("data has 1024 bytes, but height 65536 x row_step 1048576"), std::string::npos) << message;
  EXPECT_LT(largest, kBig);
}

TEST(CdrSample, AnAssociationRequestOfMorePointsThanTheServerTakesIsRefusedBeforeItsPointsAreCopied) {
  auto map = mapping::SurfelMap::create(mapping::SurfelMapOptions{});
  ASSERT_TRUE(map.ok());
  const mapping::detail::MapState state{&*map, 3, 0};
  const size_t max_points = static_cast<size_t>(map->options().server.max_points);
  std::vector<geometry_msgs_msg_dds__Point_> points(10 * max_points);  // 24 MB, allocated before the count
  std::vector<double> ranges(3, 1.0);
  auto ask = [&](size_t n_points, size_t n_ranges) {
    AssociateRequestDds req{};
    req.points._buffer = points.data();
    req.points._length = req.points._maximum = static_cast<uint32_t>(n_points);
    req.ranges._buffer = ranges.data();
    req.ranges._length = req.ranges._maximum = static_cast<uint32_t>(n_ranges);
    std::string message;
    bool success = true;
    const size_t largest = largest_allocation_in([&] {
      mapping::detail::answer_associate(state, req, [&](AssociateResponseDds& r) {
        success = r.success;
        message = r.message;
      });
    });
    EXPECT_FALSE(success);
    EXPECT_LT(largest, kBig) << message;
    return message;
  };
  EXPECT_NE(ask(points.size(), 0).find(std::to_string(points.size()) + " points exceed map.server.max_points (" +
                                       std::to_string(max_points) + ")"),
            std::string::npos);
  EXPECT_NE(ask(10, 3).find("3 ranges for 10 points"), std::string::npos);
}

}  // namespace
}  // namespace slict::dds
