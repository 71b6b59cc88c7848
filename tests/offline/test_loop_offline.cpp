// Loop closure in the odometry and in slict_offline, on sequences made by slict_sim:
// - a correction applied to the estimator leaves its surfel map equal to a map built at the corrected poses;
// - after a rigid correction mid-way the estimator goes on estimating the same trajectory in the corrected
//   frame (the window and the prior moved consistently);
// - end to end on a short loop driven twice: loops are found and accepted, agree with the ground truth, and
//   the corrected trajectory's ATE is at most half of the odometry's without loop closure (issue 6);
// - on a corridor and a forest, with the candidate search opened up, no accepted loop disagrees with the
//   ground truth (no false loop);
// - corrections delivered late (after more keyframes were made) give nearly what lock step gives, and a map
//   server hearing keyframes and corrections in any order ends with the odometry's world poses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <deque>
#include <optional>
#include <random>
#include <sstream>
#include <variant>

#include "sim_sequence.hpp"
#include "slict/app/system_options.hpp"
#include "slict/eval/evaluation.hpp"
#include "slict/interfaces/lie.hpp"
#include "slict/interfaces/options_yaml.hpp"
#include "slict/interfaces/trajectory_io.hpp"
#include "slict/io/sensor_source.hpp"
#include "slict/loop/loop_corrector.hpp"
#include "slict/odometry/estimator.hpp"
#include "slict/odometry/odometry_epochs.hpp"
#include "slict/odometry/sync.hpp"
#include "slict/offline/pipeline.hpp"

namespace slict {
namespace {

namespace fs = std::filesystem;
using test::Sequence;
using test::simulate;

constexpr double kDeg = M_PI / 180.0;

app::SystemOptions sim_options() {
  app::SystemOptions o;
  const Status s = load_options_from_file(std::string(SLICT_SOURCE_DIR) + "/config/sim.yaml", o);
  EXPECT_TRUE(s.ok()) << s.error().to_string();
  return o;
}

using AfterScan = std::function<void(size_t scan, odometry::Estimator&)>;

/// The bag through the synchroniser into a new estimator, as slict_offline does; `after` runs after
/// every processed scan. Keyframes go to `sink` when there is one.
std::unique_ptr<odometry::Estimator> run_estimator(const std::string& bag, const AfterScan& after,
                                                   odometry::KeyframeSink* sink = nullptr,
                                                   const app::SystemOptions& o = sim_options()) {
  auto source = io::open_sensor_source(bag, o.sensors);
  auto sync = odometry::Synchronizer::create(o.frontend.sync_options(o.sensors, false));
  auto estimator = odometry::Estimator::create(o.odometry, o.map, app::imu_noise(o.sensors.imu), o.sensors.imu.gravity);
  EXPECT_TRUE(source.ok() && sync.ok() && estimator.ok());
  if (!source.ok() || !sync.ok() || !estimator.ok()) return nullptr;
  (*estimator)->set_keyframe_sink(sink);
  size_t scans = 0;
  auto drain = [&]() -> Status {
    while (auto bundle = sync->next_bundle()) {
      // One call per scan the estimator completed (the scans buffered for initialisation complete together).
      SLICT_ASSIGN_OR_RETURN(auto reports, (*estimator)->process(*bundle));
      for (size_t k = 0; k < reports.size(); ++k) after(scans++, **estimator);
    }
    return ok_status();
  };
  const Status read = (*source)->read([&](io::SensorEvent& e) -> Result<bool> {
    if (e.is_scan()) {
      SLICT_RETURN_IF_ERROR(sync->add_lidar(static_cast<size_t>(e.scan().lidar_index), e.scan().cloud));
    } else {
      sync->add_imu(e.imu());  // the simulator's IMU frame is the body frame
    }
    SLICT_RETURN_IF_ERROR(drain());
    return true;
  });
  EXPECT_TRUE(read.ok()) << read.error().to_string();
  sync->finish();
  EXPECT_TRUE(drain().ok());
  return std::move(estimator).value();
}

double angle_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return lie::log_quat(a.conjugate() * b).norm() / kDeg;
}

/// Every keyframe its own correction (a pose graph moves each one differently).
std::vector<KeyframePose> each_its_own_correction(const std::vector<Keyframe>& keyframes) {
  std::vector<KeyframePose> poses;
  for (const Keyframe& kf : keyframes) {
    const double i = static_cast<double>(kf.id);
    const Pose C(lie::exp_quat(Eigen::Vector3d(0.001 * i, -0.002 * i, 0.01 * i)),
                 Eigen::Vector3d(0.02 * i, -0.01 * i, 0.004 * i));
    poses.push_back({kf.id, C * kf.T_world_body});
  }
  return poses;
}

/// `got` has exactly `want`'s nodes, with its moments (to rounding).
void expect_same_map(const mapping::SurfelMap& got, const mapping::SurfelMap& want) {
  size_t nodes = 0, want_nodes = 0;
  got.for_each_node([&](const mapping::NodeView&) { ++nodes; });
  want.for_each_node([&](const mapping::NodeView& a) {
    ++want_nodes;
    const auto b = got.find_node(a.key);
    ASSERT_TRUE(b.has_value()) << "depth " << a.key.depth;
    ASSERT_EQ(a.moments.n, b->moments.n);
    ASSERT_LT((a.centre - b->centre).norm(), 1e-12);
    ASSERT_LT((a.moments.s - b->moments.s).norm(), 1e-7 * (1.0 + a.moments.n));
    ASSERT_LT((a.moments.c - b->moments.c).norm(), 1e-7 * (1.0 + a.moments.c.norm()));
  });
  EXPECT_EQ(nodes, want_nodes);
  EXPECT_EQ(got.stats().points, want.stats().points);
}

TEST(EstimatorCorrection, MovedMapEqualsAMapBuiltAtTheCorrectedPoses) {
  const Sequence seq = simulate("urban_loop", 6.0, "correction_map");
  std::vector<Keyframe> corrected;
  odometry::CorrectionOutcome outcome;
  auto estimator = run_estimator(seq.bag, [&](size_t scan, odometry::Estimator& e) {
    if (scan != 45) return;
    const std::vector<KeyframePose> poses = each_its_own_correction(e.keyframes());
    auto applied = e.apply_keyframe_corrections(poses);
    ASSERT_TRUE(applied.ok()) << applied.error().to_string();
    outcome = *applied;
    corrected = e.keyframes();
    for (size_t k = 0; k < poses.size(); ++k) {
      EXPECT_LT((corrected[k].T_world_body.p - poses[k].T_world_body.p).norm(), 1e-12);
    }
  });
  ASSERT_NE(estimator, nullptr);
  ASSERT_GE(corrected.size(), 4u);
  EXPECT_EQ(outcome.keyframes_moved + outcome.keyframes_unchanged, corrected.size());
  EXPECT_GE(outcome.keyframes_moved + 1, corrected.size());  // keyframe 0's correction is the identity
  // Keyframes made after the correction are in the map too; the reference is the map of every keyframe
  // inserted afresh at the pose the estimator now has for it.
  const mapping::SurfelMap& moved = estimator->map();
  auto fresh = mapping::SurfelMap::create(moved.options());
  ASSERT_TRUE(fresh.ok());
  for (const Keyframe& kf : estimator->keyframes()) ASSERT_TRUE(fresh->insert_keyframe(kf).ok());
  EXPECT_GT(estimator->keyframes().size(), corrected.size());
  expect_same_map(moved, *fresh);
}

TEST(EstimatorCorrection, KeyframesBeyondTheBoundLeaveTheMapAndCorrectionsStillMoveThem) {
  const Sequence seq = simulate("urban_loop", 6.0, "correction_bounded");
  app::SystemOptions o = sim_options();
  constexpr size_t kInMap = 4;
  o.odometry.keyframes.max_in_map = static_cast<int>(kInMap);
  std::vector<KeyframePose> poses;
  size_t most_in_map = 0;
  auto estimator = run_estimator(seq.bag, [&](size_t scan, odometry::Estimator& e) {
    most_in_map = std::max(most_in_map, e.map().stats().keyframes);
    size_t with_cloud = 0;
    for (const Keyframe& kf : e.keyframes()) with_cloud += kf.cloud_body ? 1u : 0u;
    ASSERT_EQ(with_cloud, e.map().stats().keyframes) << "scan " << scan;
    if (scan != 45) return;
    poses = each_its_own_correction(e.keyframes());  // every keyframe, those that left the map too
    auto applied = e.apply_keyframe_corrections(poses);
    ASSERT_TRUE(applied.ok()) << applied.error().to_string();
    EXPECT_GE(applied->keyframes_moved + 1, poses.size());
    for (size_t k = 0; k < poses.size(); ++k) {
      EXPECT_LT((e.keyframes()[k].T_world_body.p - poses[k].T_world_body.p).norm(), 1e-12) << k;
    }
  }, nullptr, o);
  ASSERT_NE(estimator, nullptr);
  ASSERT_GT(poses.size(), kInMap + 3);  // some had left the map when the correction came
  EXPECT_EQ(most_in_map, kInMap);
  const auto& stats = estimator->statistics();
  EXPECT_EQ(stats.keyframes_evicted + kInMap, estimator->keyframes().size());
  // The map holds exactly the keyframes still in it, at the poses the estimator has for them.
  const mapping::SurfelMap& bounded = estimator->map();
  auto fresh = mapping::SurfelMap::create(bounded.options());
  ASSERT_TRUE(fresh.ok());
  for (const Keyframe& kf : estimator->keyframes()) {
    if (kf.cloud_body) {
      ASSERT_TRUE(fresh->insert_keyframe(kf).ok());
    }
  }
  expect_same_map(bounded, *fresh);  // the same nodes: those of the keyframes that left were freed
}

TEST(EstimatorCorrection, AfterARigidCorrectionTheEstimatesFollowInTheCorrectedFrame) {
  const Sequence seq = simulate("urban_loop", 9.0, "correction_shift");
  constexpr size_t kCorrectAt = 50;
  std::vector<odometry::NavState> plain, shifted;
  auto a = run_estimator(seq.bag, [&](size_t scan, odometry::Estimator& e) {
    if (scan > kCorrectAt) plain.push_back(e.latest_states().back());
  });
  // The whole world turned by 2 deg of yaw about a point 30 m away and lifted: every keyframe moves
  // with it, and so must the window, the velocities and the prior.
  const Pose G(Eigen::Quaterniond(Eigen::AngleAxisd(2.0 * kDeg, Eigen::Vector3d::UnitZ())), Eigen::Vector3d::Zero());
  const Pose about = Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(30.0, -10.0, 0.0));
  const Pose world_change = Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.2, -0.3, 0.1)) * about * G * about.inverse();
  odometry::CorrectionOutcome outcome;
  auto b = run_estimator(seq.bag, [&](size_t scan, odometry::Estimator& e) {
    if (scan == kCorrectAt) {
      std::vector<KeyframePose> poses;
      for (const Keyframe& kf : e.keyframes()) poses.push_back({kf.id, world_change * kf.T_world_body});
      auto applied = e.apply_keyframe_corrections(poses);
      ASSERT_TRUE(applied.ok()) << applied.error().to_string();
      outcome = *applied;
    }
    if (scan > kCorrectAt) shifted.push_back(e.latest_states().back());
  });
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  ASSERT_TRUE(outcome.reference_id.has_value());
  EXPECT_LT((outcome.T_new_old.p - world_change.p).norm(), 1e-9);  // the window took the world's change
  EXPECT_LT(outcome.T_new_old.q.angularDistance(world_change.q), 1e-12);
  ASSERT_EQ(plain.size(), shifted.size());
  ASSERT_GT(plain.size(), 30u);
  double max_dp = 0, max_dr = 0, max_dv = 0;
  for (size_t i = 0; i < plain.size(); ++i) {
    const odometry::NavState expected = odometry::shifted_state(plain[i], world_change);
    max_dp = std::max(max_dp, (shifted[i].p_world_body - expected.p_world_body).norm());
    max_dr = std::max(max_dr, angle_deg(shifted[i].q_world_body, expected.q_world_body));
    max_dv = std::max(max_dv, (shifted[i].v_world - expected.v_world).norm());
  }
  // The map's voxel grid does not turn with the world, so the surfels (and the estimates) differ a little:
  // 1.1 cm, 0.03 deg and 6 mm/s when this was written; without the prior's shift 0.77 m, 1.4 deg, 0.68 m/s.
  EXPECT_LT(max_dp, 0.03) << "rotation " << max_dr << " deg, velocity " << max_dv << " m/s";
  EXPECT_LT(max_dr, 0.1);
  EXPECT_LT(max_dv, 0.03);
}

// ---------------------------------------------------------------------------------------------------
// slict_offline with loop closure

/// The ground truth at `t`, interpolated (eq. 7's geodesic) between its two samples around t.
Pose truth_at(const std::vector<StampedPose>& gt, Time t) {
  auto after = std::lower_bound(gt.begin(), gt.end(), t, [](const StampedPose& p, Time x) { return p.stamp < x; });
  if (after == gt.begin()) return gt.front().pose;
  if (after == gt.end()) return gt.back().pose;
  const StampedPose& a = *(after - 1);
  const double s = static_cast<double>((t - a.stamp).ns()) / static_cast<double>((after->stamp - a.stamp).ns());
  return lie::interpolate(a.pose, after->pose, s);
}

/// Every accepted loop's measured relative pose against the ground truth's: the largest errors.
void expect_loops_agree_with_truth(const offline::LoopSummary& loop, const std::string& gt_path, double max_m,
                                   double max_deg) {
  auto gt = read_trajectory(gt_path, TrajectoryFormat::kTum);
  ASSERT_TRUE(gt.ok()) << gt.error().to_string();
  for (const auto& l : loop.loops) {
    const Pose truth = truth_at(*gt, l.match_stamp).inverse() * truth_at(*gt, l.query_stamp);
    const Pose error = truth.inverse() * l.T_match_query;
    EXPECT_LT(error.p.norm(), max_m) << "loop " << l.match_id << " -> " << l.query_id;
    EXPECT_LT(lie::log_quat(error.q).norm() / kDeg, max_deg) << "loop " << l.match_id << " -> " << l.query_id;
  }
}

offline::OfflineRequest request(const Sequence& s, const std::string& tag, const std::vector<std::string>& sets) {
  offline::OfflineRequest r;
  r.config_path = std::string(SLICT_SOURCE_DIR) + "/config/sim.yaml";
  r.input = s.bag;
  r.ground_truth = s.gt;
  r.out_dir = (fs::path(SLICT_TEST_TMP_DIR) / "offline" / tag).string();
  r.progress = false;
  r.write_map = false;
  for (const std::string& set : sets) r.overrides.push_back(*OptionOverride::parse(set));
  return r;
}

/// One 30 m block of the urban world driven around at 10 m/s: a lap of ~176 m takes ~18 s, so 40 s (2 s
/// still) is two laps and a little more, the later laps over the first lap's map.
std::string block_loop_scenario() {
  const fs::path path = fs::path(SLICT_TEST_TMP_DIR) / "offline" / "block_loop.yaml";
  fs::create_directories(path.parent_path());
  std::ofstream(path) << "name: block_loop\n"
                         "world: {kind: urban, urban: {blocks_x: 1, blocks_y: 1, block_size: 30}}\n"
                         "trajectory: {platform: car, lane_offset: 2, speed: 10}\n";
  return path.string();
}

TEST(LoopOffline, ALoopDrivenTwiceIsClosedAndTheAteIsAtMostHalfOfTheOdometrys) {
  const Sequence seq = simulate(block_loop_scenario(), 40.0, "block_loop");
  // config/sim.yaml as shipped (revisits and local constraints), against the same run without loop closure:
  // the property, ATE with loop closure at most half of the ATE without. Both with gravity's direction
  // held along the map's -z (odometry.gravity_tilt_sigma: 0, the estimator before it was estimated), whose
  // odometry drifts on this loop (the static start's tilt): with gravity's direction estimated the odometry
  // alone gives 0.0040 m here and loop closure 0.0038 m, so no drift is left to halve.
  auto with = offline::run_offline(request(seq, "block_loop/with", {"odometry.gravity_tilt_sigma=0"}));
  auto without = offline::run_offline(
      request(seq, "block_loop/without", {"loop.enabled=false", "odometry.gravity_tilt_sigma=0"}));
  ASSERT_TRUE(with.ok()) << with.error().to_string();
  ASSERT_TRUE(without.ok()) << without.error().to_string();
  ASSERT_TRUE(with->evaluated && without->evaluated);
  const offline::LoopSummary& loop = with->loop;
  EXPECT_TRUE(loop.enabled);
  EXPECT_FALSE(without->loop.enabled);
  EXPECT_GE(loop.found, 1u);
  ASSERT_GE(loop.accepted, 1u);
  EXPECT_EQ(loop.loops.size(), loop.accepted);
  EXPECT_GE(loop.corrections, 1u);
  EXPECT_GT(loop.keyframes_moved, 0u);
  EXPECT_GT(loop.max_correction_m, 0.0);
  EXPECT_EQ(loop.keyframes, with->keyframes);
  expect_loops_agree_with_truth(loop, seq.gt, 0.05, 0.3);
  // Revisits: the second lap registered against the first (a lap takes ~18 s; local constraints are < 2 s apart).
  size_t revisits = 0;
  for (const auto& l : loop.loops) revisits += (l.query_stamp - l.match_stamp).seconds() > 10.0 ? 1u : 0u;
  EXPECT_GE(revisits, 2u);
  std::printf("block loop, 40 s: ATE %.4f m with loop closure, %.4f m without (ratio %.2f); %zu loops, %zu revisits\n",
              with->ate_rmse_m, without->ate_rmse_m, with->ate_rmse_m / without->ate_rmse_m, loop.accepted, revisits);
  EXPECT_LE(with->ate_rmse_m, 0.5 * without->ate_rmse_m);
  EXPECT_LT(with->ate_rmse_m, 0.05);
  const fs::path dir = request(seq, "block_loop/with", {}).out_dir;
  for (const char* f : {"trajectory.tum", "trajectory_uncorrected.tum", "keyframes.tum", "keyframes.db"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  std::stringstream report;
  report << std::ifstream(dir / "report.json").rdbuf();
  EXPECT_NE(report.str().find("\"loop_closure\":{"), std::string::npos);
  EXPECT_FALSE(fs::exists(fs::path(request(seq, "block_loop/without", {}).out_dir) / "trajectory_uncorrected.tum"));
}

/// Candidates from 4 m of path and 2 s back, every keyframe searched: each is registered against the place
/// it just left.
const std::vector<std::string> kOpenSearch = {"loop.candidates.min_time_separation=2",
                                              "loop.candidates.min_path_separation=4",
                                              "loop.candidates.search_spacing=0"};

TEST(LoopOffline, NoFalseLoopWhereTheGroundIsSparse) {
  // Pulling away from the start: the only keyframe 4 m back is one 16-ring scan, whose ground rings are
  // too sparse for normals; ICP against it slid 16 cm in z (translation observability 0.026) and was
  // accepted before the observability bound was raised to 0.1.
  const Sequence seq = simulate("urban_loop", 6.0, "loop_street");
  auto run = offline::run_offline(request(seq, "loop_street/run", kOpenSearch));
  ASSERT_TRUE(run.ok()) << run.error().to_string();
  EXPECT_GT(run->loop.registrations, 0u);
  expect_loops_agree_with_truth(run->loop, seq.gt, 0.05, 0.3);
}

TEST(LoopOffline, NoFalseLoopInACorridor) {
  const Sequence seq = simulate("corridor", 12.0, "loop_corridor");
  auto run = offline::run_offline(request(seq, "loop_corridor/run", kOpenSearch));
  ASSERT_TRUE(run.ok()) << run.error().to_string();
  EXPECT_GT(run->loop.registrations, 5u);  // the acceptance was exercised
  expect_loops_agree_with_truth(run->loop, seq.gt, 0.1, 0.5);
}

TEST(LoopOffline, NoFalseLoopInAForest) {
  const Sequence seq = simulate("forest", 12.0, "loop_forest");
  auto run = offline::run_offline(request(seq, "loop_forest/run", kOpenSearch));
  ASSERT_TRUE(run.ok()) << run.error().to_string();
  EXPECT_GT(run->loop.registrations, 5u);
  expect_loops_agree_with_truth(run->loop, seq.gt, 0.1, 0.5);
}

// ---------------------------------------------------------------------------------------------------
// Corrections delivered late, as over DDS

/// What a map server hears: keyframes as the odometry emits them, corrections as the loop closer makes them.
using Event = std::variant<Keyframe, Correction>;

struct AsyncRun {
  std::vector<StampedPose> trajectory;  // corrected
  std::vector<Keyframe> keyframes;      // corrected
  std::vector<Event> events;
  size_t corrections_made = 0, corrections_applied = 0;
  CorrectionTracker odometry_view;      // the odometry's tracker at the end
};

class KeyframeQueue final : public odometry::KeyframeSink {
 public:
  void on_keyframe(const Keyframe& keyframe) override { queue.push_back(keyframe); }
  std::deque<Keyframe> queue;
};

/// The odometry, the loop closer and the map server's input in one process, the loop closer's corrections
/// reaching the odometry only after `delay` more keyframes were made (0: lock step, as slict_offline runs).
/// Of the corrections due at once only the newest is applied (it carries every pose).
AsyncRun run_delayed(const Sequence& seq, size_t delay) {
  const app::SystemOptions o = sim_options();
  odometry::CorrectionOptions apply;
  apply.shift = o.loop.apply.window_yaw_only ? odometry::WindowShift::kYawTranslation : odometry::WindowShift::kFull;
  apply.min_translation = o.loop.apply.min_translation;
  apply.min_rotation_deg = o.loop.apply.min_rotation_deg;
  odometry::OdometryEpochs epochs(0, apply);
  KeyframeQueue made;
  epochs.set_downstream(&made);
  auto corrector = loop::LoopCorrector::create(o.loop);
  EXPECT_TRUE(corrector.ok());
  AsyncRun run;
  std::deque<std::pair<size_t, Correction>> in_flight;  // (due after this many keyframes, correction)
  size_t keyframes = 0;
  auto step = [&](odometry::Estimator& e, bool flush) {
    for (; !made.queue.empty(); made.queue.pop_front()) {
      run.events.emplace_back(made.queue.front());
      auto update = corrector->add_keyframe(made.queue.front());
      ASSERT_TRUE(update.ok()) << update.error().to_string();
      ++keyframes;
      if (!update->correction) continue;
      ++run.corrections_made;
      run.events.emplace_back(*update->correction);
      in_flight.emplace_back(keyframes + delay, *update->correction);
    }
    std::optional<Correction> due;
    for (; !in_flight.empty() && (flush || in_flight.front().first <= keyframes); in_flight.pop_front()) {
      due = in_flight.front().second;
    }
    if (!due) return;
    auto applied = epochs.apply(*due, e);
    ASSERT_TRUE(applied.ok()) << applied.error().to_string();
    if (*applied) ++run.corrections_applied;
  };
  auto estimator = run_estimator(seq.bag, [&](size_t, odometry::Estimator& e) { step(e, false); }, &epochs);
  EXPECT_NE(estimator, nullptr);
  if (estimator == nullptr) return run;
  EXPECT_TRUE(estimator->finish().ok());
  step(*estimator, true);
  run.trajectory = epochs.corrected_trajectory(estimator->final_states());
  run.keyframes = epochs.corrected_keyframes(estimator->keyframes());
  run.odometry_view = epochs.tracker();
  return run;
}

double ate_m(const std::vector<StampedPose>& est, const std::string& gt_path) {
  auto gt = read_trajectory(gt_path, TrajectoryFormat::kTum);
  EXPECT_TRUE(gt.ok());
  eval::EvalOptions se3;
  se3.align = eval::AlignMode::kSe3;
  se3.tolerance = Duration::milliseconds(20);
  auto ev = eval::evaluate(est, *gt, se3);
  EXPECT_TRUE(ev.ok()) << ev.error().to_string();
  return ev.ok() ? ev->ate.translation_m.rmse : 1e9;
}

/// A receiver fed `events` in that order.
CorrectionTracker replay(const std::vector<Event>& events) {
  CorrectionTracker t;
  for (const Event& e : events) {
    if (const Keyframe* k = std::get_if<Keyframe>(&e)) {
      EXPECT_TRUE(t.add_keyframe(k->id, k->frame, k->T_world_body).ok());
    } else {
      EXPECT_TRUE(t.accept(std::get<Correction>(e)).ok());
    }
  }
  return t;
}

TEST(LoopAsync, ALateCorrectionGivesNearlyTheLockStepResultAndAnyOrderTheSameMap) {
  const Sequence seq = simulate(block_loop_scenario(), 40.0, "block_loop_async");
  constexpr size_t kDelay = 3;  // keyframes (about 3 s at 10 m/s)
  const AsyncRun lock = run_delayed(seq, 0);
  const AsyncRun late = run_delayed(seq, kDelay);
  ASSERT_GE(lock.corrections_applied, 1u);
  ASSERT_GE(late.corrections_applied, 1u);
  // The same drive at nearly the same corrected poses: the final states compared at equal stamps (the
  // keyframes are not compared one by one: the estimator makes them by distance to the nearest ones in its
  // map, which moved at other times, so the two runs make a few different ones).
  double max_dp = 0, max_dr = 0;
  size_t compared = 0;
  for (size_t i = 0, j = 0; i < lock.trajectory.size() && j < late.trajectory.size();) {
    if (lock.trajectory[i].stamp < late.trajectory[j].stamp) {
      ++i;
    } else if (late.trajectory[j].stamp < lock.trajectory[i].stamp) {
      ++j;
    } else {
      const Pose& a = lock.trajectory[i++].pose;
      const Pose& b = late.trajectory[j++].pose;
      max_dp = std::max(max_dp, (a.p - b.p).norm());
      max_dr = std::max(max_dr, angle_deg(a.q, b.q));
      ++compared;
    }
  }
  EXPECT_GT(compared, lock.trajectory.size() * 9 / 10);
  const double ate_lock = ate_m(lock.trajectory, seq.gt), ate_late = ate_m(late.trajectory, seq.gt);
  std::printf("late corrections (%zu keyframes): %zu of %zu applied (lock step %zu of %zu); trajectories differ by up to "
              "%.4f m, %.4f deg; ATE %.4f m late, %.4f m lock step\n",
              kDelay, late.corrections_applied, late.corrections_made, lock.corrections_applied, lock.corrections_made,
              max_dp, max_dr, ate_late, ate_lock);
  // The approximation (odometry_epochs.hpp): the keyframes made while a correction was on its way move
  // rigidly with their frame, and the odometry ran those seconds in the uncorrected map.
  EXPECT_LT(max_dp, 0.05);
  EXPECT_LT(max_dr, 0.3);
  EXPECT_LT(ate_late, 0.05);
  EXPECT_LT(ate_late, ate_lock + 0.01);

  // The map server: keyframes and corrections in order, and shuffled, end with the odometry's world poses.
  const CorrectionTracker in_order = replay(late.events);
  std::mt19937 rng(11);
  for (int round = 0; round < 3; ++round) {
    std::vector<Event> shuffled = late.events;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    const CorrectionTracker any_order = replay(shuffled);
    for (const Keyframe& kf : late.keyframes) {
      const auto a = in_order.world_pose(kf.id), b = any_order.world_pose(kf.id), c = late.odometry_view.world_pose(kf.id);
      ASSERT_TRUE(a && b && c) << kf.id;
      EXPECT_EQ(a->p, b->p) << kf.id;
      EXPECT_EQ(a->q.coeffs(), b->q.coeffs()) << kf.id;
      EXPECT_EQ(a->p, c->p) << kf.id;
      EXPECT_EQ(a->q.coeffs(), c->q.coeffs()) << kf.id;
      EXPECT_EQ(a->p, kf.T_world_body.p) << kf.id;
    }
  }
}

}  // namespace
}  // namespace slict
