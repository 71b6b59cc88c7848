// slict_fuzz_seeds OUT_DIR: writes the seed corpora of the DDS targets, each file the selector byte then
// the CDR a Cyclone writer sends (dds::encode_cdr): keyframes of a synthetic scan in both cloud encodings,
// a correction, every map service request (box, ball, associate with and without ranges, region, export,
// stats) and the map server's replies to them, answered by its own handlers on fuzz_small_map.hpp's map.
// fuzz_dds_sensors gets PointCloud2 messages of a synthetic scan in each driver layout make_pointcloud2
// writes (Ouster, Velodyne, Livox, Hesai, none; organised, big-endian) and an Imu message, as slict_play sends
// them.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fuzz_small_map.hpp"
#include "map_services.hpp"
#include "slict/dds/cdr_sample.hpp"
#include "slict/dds/convert.hpp"
#include "slict/dds/keyframe_codec.hpp"
#include "slict/msgs/cloud_decode.hpp"

namespace {

namespace fs = std::filesystem;
namespace sd = slict::dds;
namespace sm = slict::mapping;

fs::path g_out;

template <class T>
void seed(const std::string& target, const std::string& name, uint8_t selector, const T& sample) {
  std::vector<uint8_t> bytes = sd::encode_cdr(sample);
  if (bytes.empty()) {
    std::fprintf(stderr, "slict_fuzz_seeds: %s/%s did not serialise\n", target.c_str(), name.c_str());
    std::exit(1);
  }
  bytes.insert(bytes.begin(), selector);
  fs::create_directories(g_out / target);
  std::ofstream(g_out / target / name, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                                                 static_cast<std::streamsize>(bytes.size()));
}

slict::Keyframe scan_keyframe() {
  auto cloud = std::make_shared<slict::PointCloud>();
  cloud->stamp = slict::Time::from_ns(1'700'000'000'000'000'000);
  for (int i = 0; i < 96; ++i) {
    slict::Point p;
    const double a = 0.065 * i;
    p.x = static_cast<float>(8.0 * std::cos(a));
    p.y = static_cast<float>(8.0 * std::sin(a));
    p.z = static_cast<float>(-1.7 + 0.1 * (i % 4));
    p.intensity = static_cast<float>(i % 17);
    p.dt_ns = i * 1'000'000;
    p.ring = static_cast<uint16_t>(i % 16);
    cloud->points.push_back(p);
  }
  slict::Keyframe kf;
  kf.id = 41;
  kf.robot_id = 2;
  kf.stamp = cloud->stamp;
  kf.T_world_body = slict::Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())), {3, -1, 0.2});
  kf.frame.epoch = 1;
  kf.frame.T_first_epoch = slict::Pose(Eigen::Quaterniond::Identity(), {0.5, 0, 0});
  kf.cloud_body = cloud;
  return kf;
}

void keyframes() {
  const slict::Keyframe kf = scan_keyframe();
  for (auto [name, encoding] : {std::pair{"keyframe_plain", sd::KeyframeCloudEncoding::kPlain},
                                std::pair{"keyframe_zstd", sd::KeyframeCloudEncoding::kQuantizedZstd}}) {
    auto view = sd::KeyframeView::create(kf, "odom", encoding);
    if (!view.ok()) std::exit(1);
    seed("fuzz_dds_keyframe", name, 0, (*view)->msg);
  }
  slict::Correction c;
  c.robot_id = 2;
  c.sequence = 5;
  c.epoch = 1;
  c.T_first_epoch = kf.frame.T_first_epoch;
  c.T_world_epoch = slict::Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ())), {0.1, 0.2, 0});
  for (uint64_t id = 0; id < 4; ++id) c.poses.push_back({id, slict::Pose(Eigen::Quaterniond::Identity(), {double(id), 0, 0})});
  const sd::CorrectionView cv(c, kf.stamp, "map");
  seed("fuzz_dds_keyframe", "correction", 1, cv.msg);
}

void sensors() {
  const slict::Keyframe kf = scan_keyframe();
  using C = slict::msgs::CloudTimeConvention;
  struct Variant {
    const char* name;
    C time;
    uint8_t lidar_options;  // the target's selector bits 1-3
    bool big_endian;
    uint32_t height;
  };
  for (const Variant& v : {Variant{"cloud_ouster", C::kOusterT, 0, false, 1},
                           Variant{"cloud_velodyne_organised", C::kVelodyneTime, 0, false, 4},
                           Variant{"cloud_livox", C::kLivoxOffsetTime, 3, false, 1},
                           Variant{"cloud_hesai_big_endian", C::kHesaiTimestamp, 4, true, 1},
                           Variant{"cloud_no_time", C::kNone, 1, false, 1}}) {
    slict::msgs::CloudLayout layout;
    layout.time = v.time;
    layout.big_endian = v.big_endian;
    layout.height = v.height;
    auto msg = slict::msgs::make_pointcloud2(*kf.cloud_body, layout);
    if (!msg.ok()) std::exit(1);
    const sd::PointCloud2View view(*msg);
    seed("fuzz_dds_sensors", v.name, static_cast<uint8_t>(v.lidar_options << 1), view.msg());
  }
  slict::ImuSample imu;
  imu.stamp = kf.stamp;
  imu.gyro = {0.01, -0.02, 0.3};
  imu.accel = {0.2, 0.1, 9.81};
  const slict::msgs::ImuMsg m = slict::msgs::make_imu_msg(imu, "imu");
  seed("fuzz_dds_sensors", "imu", 1, sd::to_dds(m));
}

/// Each request as a seed of fuzz_map_requests, and the server's reply to it as a seed of fuzz_map_replies.
template <class Req, class Resp, class Answer>
void service(const std::string& name, uint8_t selector, const Req& req, Answer answer) {
  seed("fuzz_map_requests", name, selector, req);
  const sm::detail::MapState s{&slict::fuzz::small_map(), 7, 1};
  answer(s, req, [&](Resp& r) { seed("fuzz_map_replies", name, selector, r); });
}

void services() {
  sd::QuerySurfelsRequestDds box{};
  box.client_guid = 0x0123456789abcdefULL;
  box.sequence_number = 3;
  box.min = {-5, -5, -2};
  box.max = {5, 5, 1};
  box.depth = -1;
  service<sd::QuerySurfelsRequestDds, sd::QuerySurfelsResponseDds>("query_box", 0, box, sm::detail::answer_query);
  sd::QuerySurfelsRequestDds ball = box;
  ball.shape = 1;
  ball.centre = {3, 0, 0};
  ball.radius = 1.5;
  ball.depth = 1;
  ball.min_points = 4;
  service<sd::QuerySurfelsRequestDds, sd::QuerySurfelsResponseDds>("query_ball", 0, ball, sm::detail::answer_query);
  sd::QuerySurfelsRequestDds inverted = box;
  inverted.max = {-6, 5, 1};
  service<sd::QuerySurfelsRequestDds, sd::QuerySurfelsResponseDds>("query_inverted", 0, inverted, sm::detail::answer_query);

  std::vector<geometry_msgs_msg_dds__Point_> points = {{0, 0, -1.5}, {3, 1, 0}, {20, 20, 20}};
  std::vector<double> ranges = {5, 4, 30};
  sd::AssociateRequestDds assoc{};
  assoc.points = {static_cast<uint32_t>(points.size()), static_cast<uint32_t>(points.size()), points.data(), false};
  service<sd::AssociateRequestDds, sd::AssociateResponseDds>("associate", 1, assoc, sm::detail::answer_associate);
  assoc.ranges = {static_cast<uint32_t>(ranges.size()), static_cast<uint32_t>(ranges.size()), ranges.data(), false};
  service<sd::AssociateRequestDds, sd::AssociateResponseDds>("associate_ranges", 1, assoc, sm::detail::answer_associate);

  sd::GetRegionRequestDds region{};
  region.min = {-5, -5, -2};
  region.max = {5, 5, 1};
  region.depth = 1;
  service<sd::GetRegionRequestDds, sd::GetRegionResponseDds>("region", 2, region, sm::detail::answer_region);

  sd::ExportMapRequestDds exp{};
  exp.directory = const_cast<char*>("/tmp/map_export");
  exp.formats = const_cast<char*>("vdb,ply_surfels");
  seed("fuzz_map_requests", "export", 3, exp);
  sd::ExportMapResponseDds exported{};
  std::vector<char*> files = {const_cast<char*>("/tmp/map_export/map.vdb"),
                              const_cast<char*>("/tmp/map_export/map_surfels.ply")};
  exported.success = true;
  exported.message = const_cast<char*>("");
  exported.files = {2, 2, files.data(), false};
  seed("fuzz_map_replies", "export", 3, exported);

  sd::GetMapStatsRequestDds stats{};
  stats.robot_id = 0xFFFFFFFFu;
  seed("fuzz_map_requests", "stats", 4, stats);
  sd::GetMapStatsResponseDds st{};
  std::vector<uint64_t> nodes = {420, 130, 40, 12};
  st.success = true;
  st.message = const_cast<char*>("");
  st.keyframes = 1;
  st.points = 3200;
  st.robots = 1;
  st.nodes_per_depth = {4, 4, nodes.data(), false};
  st.memory_bytes = 123456;
  st.map_version = 7;
  seed("fuzz_map_replies", "stats", 4, st);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: slict_fuzz_seeds OUT_DIR\n");
    return 2;
  }
  g_out = argv[1];
  sensors();
  keyframes();
  services();
  return 0;
}
