// End to end: a short simulated sequence through slict_offline's pipeline, scored against the
// simulator's ground truth; and the pipeline's errors on bad input.
#include <cairo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "sim_sequence.hpp"
#include "slict/eval/plot.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/mapping/keyframe_store.hpp"
#include "slict/offline/pipeline.hpp"

namespace slict {
namespace {

namespace fs = std::filesystem;

using test::Sequence;
using test::simulate;

offline::OfflineRequest request(const Sequence& s, const std::string& tag) {
  offline::OfflineRequest r;
  r.config_path = std::string(SLICT_SOURCE_DIR) + "/config/sim.yaml";
  r.input = s.bag;
  r.ground_truth = s.gt;
  r.out_dir = (fs::path(SLICT_TEST_TMP_DIR) / "offline" / tag / "run").string();
  r.progress = false;
  return r;
}

/// map_top.png decodes (cairo) to the picture's size and shows the trajectory (with the loop edges of the
/// static start drawn over it) and height-coloured points.
void expect_map_picture(const fs::path& path) {
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> png(
      cairo_image_surface_create_from_png(path.c_str()), cairo_surface_destroy);
  ASSERT_EQ(cairo_surface_status(png.get()), CAIRO_STATUS_SUCCESS) << path;
  const eval::MapPicture defaults;
  const int w = cairo_image_surface_get_width(png.get()), h = cairo_image_surface_get_height(png.get());
  EXPECT_EQ(w, defaults.width);
  EXPECT_EQ(h, defaults.height);
  std::vector<eval::Rgb> heights;
  for (int k = 0; k <= 16; ++k) heights.push_back(eval::viridis(k / 16.0));
  size_t trajectory = 0, map = 0;
  for (int y = 0; y < h; ++y) {
    const auto* row = reinterpret_cast<const uint32_t*>(cairo_image_surface_get_data(png.get()) +
                                                        static_cast<ptrdiff_t>(y) * cairo_image_surface_get_stride(png.get()));
    for (int x = 0; x < w; ++x) {
      const int r = (row[x] >> 16) & 0xff, g = (row[x] >> 8) & 0xff, b = row[x] & 0xff;
      auto near = [&](const eval::Rgb& c) { return std::abs(r - c.r) + std::abs(g - c.g) + std::abs(b - c.b) < 30; };
      trajectory += near(eval::Rgb{214, 39, 40}) || near(eval::Rgb{255, 0, 255});  // loop edges lie on it here
      map += std::any_of(heights.begin(), heights.end(), near);
    }
  }
  EXPECT_GT(trajectory, 100u);  // about 25 m of path at about 4 px/m, 2 px wide: 151 px seen
  EXPECT_GT(map, 5000u);
}

TEST(Offline, UrbanLoopEndToEndMeetsTheAteBound) {
  const Sequence seq = simulate("urban_loop", 8.0, "urban8");
  const offline::OfflineRequest req = request(seq, "urban8");
  auto summary = offline::run_offline(req);
  ASSERT_TRUE(summary.ok()) << summary.error().to_string();
  EXPECT_EQ(summary->scans, 80u);
  ASSERT_TRUE(summary->evaluated);
  // The bound for urban_loop is 0.05 m; 8 s with a static start and a car pulling away.
  EXPECT_LT(summary->ate_rmse_m, 0.05);
  EXPECT_GT(summary->keyframes, 3u);
  for (const char* f : {"trajectory.tum", "trajectory.kitti", "odometry.tum", "keyframes.tum", "report.json",
                        "eval.json", "eval.png", "eval.svg", "config_effective.yaml", "keyframes.db",
                        "map_points.ply", "map_surfels.ply", "map.vdb", "map.slictmap", "map_top.png"}) {
    EXPECT_TRUE(fs::exists(fs::path(req.out_dir) / f)) << f;
  }
  expect_map_picture(fs::path(req.out_dir) / "map_top.png");
}

TEST(Offline, MovingStartWithATenHertzImu) {
  // No still phase (the car pulls away at t = 0) and one IMU sample per scan, as in KITTI's sync product:
  // velocity comes from the lidar, and the preintegration of a single-sample interval stays well posed.
  const Sequence seq = simulate("urban_loop", 6.0, "moving10", "--imu-rate 10 --set trajectory.still_time=0");
  offline::OfflineRequest r = request(seq, "moving10");
  r.write_map = false;
  r.overrides = {OptionOverride{"sensors.imu.rate_hz", "10"}, OptionOverride{"sensors.imu.max_gap", "0.25"}};
  auto summary = offline::run_offline(r);
  ASSERT_TRUE(summary.ok()) << summary.error().to_string();
  ASSERT_TRUE(summary->evaluated);
  EXPECT_LT(summary->ate_rmse_m, 0.05);
  EXPECT_LT(summary->rpe_frame_m, 0.02);
}

/// A number written as "key": value in a report.json.
double json_number(const fs::path& file, const std::string& key) {
  std::ifstream in(file);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  const size_t at = text.find("\"" + key + "\":");
  EXPECT_NE(at, std::string::npos) << key << " in " << file;
  return at == std::string::npos ? -1.0 : std::strtod(text.c_str() + at + key.size() + 3, nullptr);
}

size_t line_count(const fs::path& file) {
  std::ifstream in(file);
  size_t n = 0;
  for (std::string line; std::getline(in, line);) n += line.empty() ? 0u : 1u;
  return n;
}

TEST(Offline, AStaticStartAveragesItsWholeStillSpan) {
  // The simulator holds still for 2 s: the initialisation averages until the interval in which the car
  // pulls away (the first 0.1 s scan starts at 0.1 s), and every buffered scan is reported.
  const Sequence seq = simulate("urban_loop", 4.0, "still4");
  offline::OfflineRequest r = request(seq, "still4");
  r.write_map = false;
  auto summary = offline::run_offline(r);
  ASSERT_TRUE(summary.ok()) << summary.error().to_string();
  EXPECT_EQ(summary->scans, 40u);
  const double span = json_number(fs::path(r.out_dir) / "report.json", "init_span_s");
  EXPECT_GE(span, 1.75);
  EXPECT_LE(span, 1.9 + 1e-6);
  EXPECT_EQ(line_count(fs::path(r.out_dir) / "scans.csv"), 40u + 1u);  // header
  ASSERT_TRUE(summary->evaluated);
  EXPECT_LT(summary->ate_rmse_m, 0.02);
}

TEST(Offline, DataThatEndsWhileStillIsProcessedAtTheEnd) {
  // 1.5 s, all of it still: the estimator is still averaging when the data end; finish() initialises
  // from what there is and processes every buffered scan (nothing is dropped).
  const Sequence seq = simulate("urban_loop", 1.5, "still1");
  offline::OfflineRequest r = request(seq, "still1");
  r.write_map = false;
  auto summary = offline::run_offline(r);
  ASSERT_TRUE(summary.ok()) << summary.error().to_string();
  EXPECT_EQ(summary->scans, 15u);
  EXPECT_EQ(line_count(fs::path(r.out_dir) / "odometry.tum"), 15u);
  EXPECT_EQ(line_count(fs::path(r.out_dir) / "scans.csv"), 15u + 1u);
  EXPECT_GT(json_number(fs::path(r.out_dir) / "report.json", "init_span_s"), 1.2);
  // Their keyframes reach the loop stage (sim.yaml runs it) and the keyframe outputs.
  EXPECT_GE(summary->keyframes, 1u);
  EXPECT_EQ(line_count(fs::path(r.out_dir) / "keyframes.tum"), summary->keyframes);
  ASSERT_TRUE(summary->evaluated);
  EXPECT_LT(summary->ate_rmse_m, 0.01);
}

TEST(Offline, ARunIntoTheFolderOfAnEarlierRunReplacesItsOutputs) {
  const Sequence seq = simulate("urban_loop", 3.0, "rerun");
  offline::OfflineRequest r = request(seq, "rerun");
  r.write_map = false;
  ASSERT_TRUE(offline::run_offline(r).ok());
  auto again = offline::run_offline(r);
  ASSERT_TRUE(again.ok()) << again.error().to_string();
  EXPECT_EQ(again->scans, 30u);
  // A "keyframes.db" that is not a keyframe store is not deleted: the run stops before processing.
  offline::OfflineRequest other = r;
  other.out_dir = (fs::path(SLICT_TEST_TMP_DIR) / "offline" / "rerun" / "foreign").string();
  fs::create_directories(other.out_dir);
  std::ofstream(fs::path(other.out_dir) / "keyframes.db") << "mine\n";
  auto refused = offline::run_offline(other);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().to_string().find("not a slict keyframe store"), std::string::npos) << refused.error().to_string();
  EXPECT_TRUE(fs::exists(fs::path(other.out_dir) / "keyframes.db"));
  // Nor is a keyframe store slict_offline did not write (a map server's --out folder holds one of that name).
  const fs::path server_store = fs::path(other.out_dir) / "keyframes.db";
  fs::remove(server_store);
  {
    auto store = mapping::KeyframeStore::open(server_store.string());
    ASSERT_TRUE(store.ok()) << store.error().message;
    auto cloud = std::make_shared<PointCloud>();
    Point p;
    p.x = 1;
    p.y = 2;
    p.z = 3;
    cloud->points.push_back(p);
    Keyframe kf;
    kf.id = 4;
    kf.cloud_body = cloud;
    ASSERT_TRUE(store->put(kf, kf.T_world_body).ok());
  }
  auto kept = offline::run_offline(other);
  ASSERT_FALSE(kept.ok());
  EXPECT_NE(kept.error().to_string().find("another program wrote it"), std::string::npos) << kept.error().to_string();
  auto contents = mapping::read_keyframe_store(server_store.string());
  ASSERT_TRUE(contents.ok()) << contents.error().message;
  EXPECT_EQ(contents->keyframes.size(), 1u);
}

TEST(Offline, BadInputsGiveErrorsNamingTheProblem) {
  offline::OfflineRequest r;
  r.config_path = std::string(SLICT_SOURCE_DIR) + "/config/sim.yaml";
  r.out_dir = (fs::path(SLICT_TEST_TMP_DIR) / "offline" / "bad").string();
  r.progress = false;
  r.input = "/nonexistent/dataset.bag";
  auto missing = offline::run_offline(r);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent/dataset.bag"), std::string::npos) << missing.error().message;

  const fs::path garbage = fs::path(SLICT_TEST_TMP_DIR) / "offline" / "garbage.bag";
  fs::create_directories(garbage.parent_path());
  std::ofstream(garbage) << "#ROSBAG V2.0\nthis is not a bag";
  r.input = garbage.string();
  EXPECT_FALSE(offline::run_offline(r).ok());

  r.overrides = {*OptionOverride::parse("odometry.states_per_scan=0")};
  auto bad_key = offline::run_offline(r);
  ASSERT_FALSE(bad_key.ok());
  EXPECT_NE(bad_key.error().message.find("odometry.states_per_scan"), std::string::npos) << bad_key.error().message;
}

}  // namespace
}  // namespace slict
