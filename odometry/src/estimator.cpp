// The sliding-window estimator (estimator.hpp). One file per idea: window bookkeeping and the solve
// loop live here; factors, preintegration, marginalisation and initialisation have their own files.
#include "slict/odometry/estimator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <optional>

#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include "degeneracy.hpp"
#include "initialization.hpp"
#include "point_selection.hpp"
#include "thread_arena.hpp"
#include "slict/interfaces/lie.hpp"
#include "slict/odometry/factors.hpp"
#include "slict/odometry/marginalization.hpp"

namespace slict::odometry {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Wall-clock and process CPU time since construction, added to one stage of a report.
struct Lap {
  Clock::time_point wall0 = Clock::now();
  double cpu0 = process_cpu_seconds();
  void add(double StageTimes::*stage, ScanReport& r) const {
    r.times.*stage += since(wall0);
    r.cpu_times.*stage += process_cpu_seconds() - cpu0;
  }
};

void accumulate(StageTimes& total, const StageTimes& t) {
  total.propagate += t.propagate;
  total.deskew += t.deskew;
  total.associate += t.associate;
  total.solve += t.solve;
  total.marginalize += t.marginalize;
  total.map_update += t.map_update;
  total.total += t.total;
}

/// A state with its Ceres parameter blocks at a stable address.
struct StateSlot {
  NavState x;
  double pose[7];
  double sb[9];
  void to_blocks_() { to_blocks(x, pose, sb); }
  void from_blocks_() {
    const Time t = x.stamp;
    from_blocks(pose, sb, x);
    x.stamp = t;
  }
};

/// One lidar factor as built in the last round (kept for marginalisation).
struct LidarFactorData {
  size_t point;  // index into WindowScan::points
  Eigen::Vector3d normal, mean;
  double weight;
  int depth;
  Eigen::Vector3d point_world;  // the point where it was associated (the degeneracy analysis's lever arm)
};

struct WindowScan {
  uint64_t index = 0;
  Time t_start, t_end;
  uint64_t first_state = 0;            // absolute id of the state at t_start
  std::shared_ptr<const PointCloud> cloud_body;  // all points, for the keyframe
  std::vector<FactorPoint> points;     // selected for factors
  std::vector<LidarFactorData> factors;
  bool keyframe_done = false;          // already inserted (the first scan)
};

double quat_angle_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return lie::log_quat(a.conjugate() * b).norm() * 180.0 / M_PI;
}

}  // namespace

struct Estimator::Impl {
  EstimatorOptions opt;
  ImuNoise noise;
  Eigen::Vector3d g_world;  // gravity along the map's -z (its norm is the configured gravity)
  // Gravity's direction in the map frame (factors.hpp gravity_from_tilt), estimated when
  // EstimatorOptions::gravity_tilt_sigma > 0: the map is built in the frame of the first pose, whose tilt
  // a static start takes from the mean specific force, accelerometer bias included.
  double tilt[2] = {0.0, 0.0};
  bool estimate_tilt() const { return opt.gravity_tilt_sigma > 0.0; }
  Eigen::Vector3d gravity() const { return estimate_tilt() ? gravity_from_tilt(tilt, g_world.norm()) : g_world; }
  ceres::CostFunction* imu_factor(size_t i) const {
    if (estimate_tilt()) return new ImuGravityFactor(preints[i], g_world.norm());
    return new ImuFactor(preints[i], g_world);
  }
  std::vector<double*> imu_blocks(size_t i) {
    std::vector<double*> b{states[i]->pose, states[i]->sb, states[i + 1]->pose, states[i + 1]->sb};
    if (estimate_tilt()) b.push_back(tilt);
    return b;
  }
  mapping::SurfelMap map;
  PoseManifold pose_manifold;

  std::deque<std::unique_ptr<StateSlot>> states;  // states[0] has absolute id base_id
  uint64_t base_id = 0;
  std::deque<std::shared_ptr<Preintegration>> preints;  // preints[i] between states[i] and states[i+1]
  std::deque<WindowScan> scans;
  std::shared_ptr<Prior> prior;
  DegeneracyAnalysis degeneracy;  // of the window's lidar factors in the last round (degeneracy.hpp)
  Eigen::Vector3d accel_bias_hold = Eigen::Vector3d::Zero();  // from the last non-degenerate window
  std::vector<ImuSample> imu;  // merged IMU samples, time-ordered, unique stamps

  bool initialized = false;
  std::vector<ScanBundle> pending;  // bundles buffered until initialisation
  std::vector<NavState> final_states, latest_states;
  size_t final_states_forgotten = 0;   // forget_states()
  std::optional<Time> latest_end;      // the newest latest state's stamp (kept when the states are forgotten)
  std::vector<Keyframe> keyframes;   // every keyframe made; those that left the map have no cloud
  size_t keyframes_in_map = 0;
  std::deque<uint64_t> superseded;   // ids of in-map keyframes a newer one made close to them, oldest first
  std::vector<bool> is_superseded;   // by keyframe id (an index into keyframes)
  KeyframeSink* sink = nullptr;
  EstimatorStatistics stats;
  Time last_keyframe_time;

  ThreadArena arena;  // association and map updates (EstimatorOptions::threads)

  Impl(mapping::SurfelMap m, int threads) : map(std::move(m)), arena(threads) {}

  StateSlot& state(uint64_t id) { return *states[static_cast<size_t>(id - base_id)]; }
  uint64_t last_id() const { return base_id + states.size() - 1; }

  void merge_imu(const std::vector<ImuSample>& samples) {
    for (const ImuSample& s : samples) {
      if (!imu.empty() && s.stamp <= imu.back().stamp) {
        // Already held (bundles overlap by the samples around their ends); a true out-of-order sample
        // cannot come from the synchroniser.
        continue;
      }
      imu.push_back(s);
    }
    // Keep what the window's preintegrations may need again (re-integration keeps its own copy).
    // Before initialisation: everything since the first buffered scan began (the still span).
    Time keep_from = imu.back().stamp - Duration::seconds(2.0);
    if (!states.empty()) {
      keep_from = states.front()->x.stamp;
    } else if (!pending.empty()) {
      keep_from = std::min(keep_from, pending.front().t_start);
    }
    size_t drop = 0;
    while (drop + 2 < imu.size() && imu[drop + 1].stamp < keep_from) ++drop;
    imu.erase(imu.begin(), imu.begin() + static_cast<std::ptrdiff_t>(drop));
  }

  Result<std::vector<ScanReport>> process(const ScanBundle& b);
  /// The end of the IMU span the initialisation averages once the buffered scans hold enough of it (a
  /// static start's still span ended, or the wait's bound passed), else nothing; at the end of the data,
  /// the span there is.
  std::optional<Time> init_span_end(bool end_of_data) const;
  /// The first state from the IMU in [first buffered scan, span_end], then every buffered scan processed.
  Result<std::vector<ScanReport>> initialize_and_replay(Time span_end);
  Result<ScanReport> process_initialized(const ScanBundle& b);
  bool add_states(const ScanBundle& b, ScanReport& report);
  void solve_window(ScanReport& report);
  void associate(ScanReport& report, bool all_scans);
  void add_lidar_factors(ceres::Problem& problem);
  std::vector<LidarConstraint> lidar_constraints();
  void hold_degenerate_accel_bias(ceres::Problem& problem);
  void report_degeneracy(ScanReport& report) const;
  void slide(ScanReport& report);
  void make_keyframe_if_needed(const WindowScan& scan, ScanReport& report, bool force);
  /// `kf` lies within keyframes.min_distance and min_angle_deg of pose `T` (no new keyframe is needed there).
  bool near_keyframe(const Keyframe& kf, const Pose& T) const {
    return (kf.T_world_body.p - T.p).norm() < opt.keyframes.min_distance &&
           quat_angle_deg(kf.T_world_body.q, T.q) < opt.keyframes.min_angle_deg;
  }
  /// Keyframes leave the map until at most keyframes.max_in_map are in it: superseded ones first, then the
  /// farthest from `p_robot`.
  void bound_map_keyframes(const Eigen::Vector3d& p_robot);
  std::shared_ptr<PointCloud> deskew_to_end(const WindowScan& scan);
};

// ---------------------------------------------------------------------------------------------------

Result<std::vector<ScanReport>> Estimator::Impl::process(const ScanBundle& b) {
  const Time* previous_end = latest_end          ? &*latest_end
                             : !pending.empty() ? &pending.back().t_end
                                                : nullptr;
  if (previous_end != nullptr && b.t_start < *previous_end - Duration::nanoseconds(1)) {
    return make_error(ErrorCode::kInvalidArgument, "estimator: bundle " + std::to_string(b.index) +
                                                       " starts before the previous one ended");
  }
  if (b.imu.empty() && (initialized || pending.empty())) {
    ++stats.skipped_scans;
    ScanReport r;
    r.index = b.index;
    r.initialising = !initialized;
    r.skipped = true;
    return std::vector<ScanReport>{r};
  }
  // A bundle without IMU while scans wait for initialisation waits with them, so that the reports stay
  // in order (it is skipped at the replay).
  if (!b.imu.empty()) merge_imu(b.imu);
  if (initialized) {
    SLICT_ASSIGN_OR_RETURN(ScanReport r, process_initialized(b));
    return std::vector<ScanReport>{std::move(r)};
  }
  pending.push_back(b);
  const std::optional<Time> span_end = init_span_end(false);
  if (!span_end) return std::vector<ScanReport>{};
  return initialize_and_replay(*span_end);
}

std::optional<Time> Estimator::Impl::init_span_end(bool end_of_data) const {
  if (!end_of_data && (imu.back().stamp - pending.front().t_start) < opt.init.duration) return std::nullopt;
  // The first state sits where the IMU starts if the first scan begins earlier (preintegration needs
  // samples at or before each state).
  const Time t0 = std::max(pending.front().t_start, imu.front().stamp);
  const Time newest = imu.back().stamp;
  if (opt.init.max_still_duration <= opt.init.duration || !is_static_start(imu, t0, opt.init, g_world.norm())) {
    return std::min(t0 + opt.init.duration, newest);
  }
  // A static start: keep buffering while the IMU stays still, judged per scan interval, bounded by the
  // IMU's and the lidar's clocks (an IMU that stops publishing does not keep the scans buffered).
  const Time cap = t0 + opt.init.max_still_duration;
  // The still span's tolerances come from the noise densities, so a configured density the first samples
  // at rest contradict would end it at the first interval (InitOptions::noise_floor_ratio).
  const ImuNoise floored = with_noise_floor(noise, noise_at_rest(imu, t0, t0 + opt.init.duration), opt.init.noise_floor_ratio);
  const StillSpan span = still_span(imu, t0, pending.front().t_end - pending.front().t_start, opt.init, floored);
  if (!end_of_data && !span.final() && newest < cap && pending.back().t_end < cap) return std::nullopt;
  return std::min({span.end, cap, newest});
}

Result<std::vector<ScanReport>> Estimator::Impl::initialize_and_replay(Time t1) {
  const Time t0 = std::max(pending.front().t_start, imu.front().stamp);
  const InitResult init = initialize_from_imu(imu, t0, t1, opt.init, g_world.norm());
  stats.initialized = true;
  stats.static_start = init.is_static;
  stats.init_span_s = (init.span_end - t0).seconds();
  // A configured white noise the IMU at rest contradicts is replaced before any preintegration uses it.
  stats.gyro_noise_at_rest = init.gyro_noise_at_rest;
  stats.accel_noise_at_rest = init.accel_noise_at_rest;
  const ImuNoise floored = with_noise_floor(noise, {init.gyro_noise_at_rest, init.accel_noise_at_rest}, opt.init.noise_floor_ratio);
  stats.gyro_noise_raised = floored.gyro_noise != noise.gyro_noise;
  stats.accel_noise_raised = floored.accel_noise != noise.accel_noise;
  noise = floored;
  stats.gyro_noise_used = noise.gyro_noise;
  stats.accel_noise_used = noise.accel_noise;
  auto slot = std::make_unique<StateSlot>();
  slot->x = init.state;
  slot->to_blocks_();
  states.push_back(std::move(slot));
  accel_bias_hold = init.state.bias_accel;  // what the IMU knows until the lidar observes every direction
  base_id = 0;
  // Gauge: the first pose is fixed by a strong prior; velocity and biases by what initialisation knows.
  prior = std::make_shared<Prior>();
  prior->blocks.push_back(PriorBlock{states[0]->pose, BlockKind::kPose, 7, std::vector<double>(states[0]->pose, states[0]->pose + 7)});
  prior->blocks.push_back(PriorBlock{states[0]->sb, BlockKind::kEuclidean, 9, std::vector<double>(states[0]->sb, states[0]->sb + 9)});
  const int n_tilt = estimate_tilt() ? 2 : 0;
  if (estimate_tilt()) prior->blocks.push_back(PriorBlock{tilt, BlockKind::kEuclidean, 2, std::vector<double>(tilt, tilt + 2)});
  Eigen::VectorXd sigma(15 + n_tilt);
  sigma.head<15>() << Eigen::VectorXd::Constant(6, 1e-3), Eigen::VectorXd::Constant(3, init.is_static ? 0.05 : 5.0),
      Eigen::VectorXd::Constant(3, init.is_static ? 0.005 : 0.05), Eigen::VectorXd::Constant(3, 0.3);
  sigma.tail(n_tilt).setConstant(opt.gravity_tilt_sigma);
  prior->J = sigma.cwiseInverse().asDiagonal();
  prior->r0 = Eigen::VectorXd::Zero(15 + n_tilt);
  initialized = true;
  std::vector<ScanBundle> buffered = std::move(pending);
  pending.clear();
  std::vector<ScanReport> reports;
  for (const ScanBundle& p : buffered) {
    SLICT_ASSIGN_OR_RETURN(ScanReport r, process_initialized(p));
    reports.push_back(std::move(r));
  }
  return reports;
}

bool Estimator::Impl::add_states(const ScanBundle& b, ScanReport& report) {
  const Lap lap;
  const int K = opt.states_per_scan;
  const Time t_prev = states.back()->x.stamp;
  const Time t_end = b.t_end;
  if (t_end <= t_prev) return false;
  std::vector<std::unique_ptr<StateSlot>> fresh;
  std::vector<std::shared_ptr<Preintegration>> fresh_pre;
  NavState x = states.back()->x;
  for (int j = 1; j <= K; ++j) {
    const Time tj = t_prev + (t_end - t_prev) * j / K;
    auto pre = std::make_shared<Preintegration>(x.stamp, x.bias_gyro, x.bias_accel, noise);
    if (!pre->integrate(imu, tj)) return false;
    x = pre->predict(x, gravity());
    auto slot = std::make_unique<StateSlot>();
    slot->x = x;
    slot->to_blocks_();
    fresh.push_back(std::move(slot));
    fresh_pre.push_back(std::move(pre));
  }
  for (auto& s : fresh) states.push_back(std::move(s));
  for (auto& p : fresh_pre) preints.push_back(std::move(p));
  lap.add(&StageTimes::propagate, report);
  return true;
}

Result<ScanReport> Estimator::Impl::process_initialized(const ScanBundle& b) {
  const Lap lap_total;
  ScanReport report;
  report.index = b.index;
  if (b.imu_gap) ++stats.imu_gap_scans;
  const uint64_t first_state = last_id();
  if (!add_states(b, report)) {
    ++stats.skipped_scans;
    report.skipped = true;
    return report;
  }
  WindowScan scan;
  scan.index = b.index;
  scan.t_start = states[static_cast<size_t>(first_state - base_id)]->x.stamp;
  scan.t_end = b.t_end;
  scan.first_state = first_state;
  scan.cloud_body = std::make_shared<PointCloud>(b.points_body);
  std::vector<Time> state_times;
  for (uint64_t id = first_state; id <= last_id(); ++id) state_times.push_back(state(id).x.stamp);
  scan.points = select_factor_points(b.points_body, state_times, first_state, opt);
  report.factor_points = scan.points.size();
  const bool first_scan = keyframes.empty();
  scans.push_back(std::move(scan));
  if (first_scan) {
    // Nothing to register against yet: the first scan, deskewed with the IMU alone, starts the map.
    make_keyframe_if_needed(scans.back(), report, true);
    scans.back().keyframe_done = true;
    scans.back().points.clear();
  } else {
    solve_window(report);
    report_degeneracy(report);
  }
  slide(report);
  report.state = states.back()->x;
  latest_states.push_back(report.state);
  latest_end = report.state.stamp;
  lap_total.add(&StageTimes::total, report);
  ++stats.scans;
  accumulate(stats.total_times, report.times);
  accumulate(stats.total_cpu_times, report.cpu_times);
  if (report.degenerate) ++stats.degenerate_scans;
  if (stats.associations_per_depth.size() < report.associations_per_depth.size()) {
    stats.associations_per_depth.resize(report.associations_per_depth.size(), 0);
  }
  for (size_t d = 0; d < report.associations_per_depth.size(); ++d) {
    stats.associations_per_depth[d] += report.associations_per_depth[d];
  }
  return report;
}

void Estimator::Impl::associate(ScanReport& report, bool all_scans) {
  // The newest scan is re-associated every round (METHOD.md step 7); older scans, whose states move
  // little once they have been solved, only in the first round of each bundle.
  const Lap lap_deskew;
  std::vector<Eigen::Vector3d> world;
  std::vector<double> ranges;
  std::vector<std::pair<size_t, size_t>> owner;  // (scan, point)
  const size_t first = all_scans ? 0 : scans.size() - 1;
  // Each point at its time between its two states (eq. 7), one interpolator per state pair: Log(R_a^T R_b)
  // once, not per point.
  std::vector<std::optional<lie::Interpolator>> segments(states.size());
  const auto segment = [&](uint64_t id) -> const lie::Interpolator& {
    auto& seg = segments[static_cast<size_t>(id - base_id)];
    if (!seg) seg.emplace(state(id).x.T_world_body(), state(id + 1).x.T_world_body());
    return *seg;
  };
  for (size_t si = first; si < scans.size(); ++si) {
    WindowScan& scan = scans[si];
    for (size_t pi = 0; pi < scan.points.size(); ++pi) {
      const FactorPoint& p = scan.points[pi];
      world.push_back(segment(p.state).at(p.s) * p.f_body);
      ranges.push_back(p.range);
      owner.emplace_back(si, pi);
    }
    scan.factors.clear();
  }
  lap_deskew.add(&StageTimes::deskew, report);
  const Lap lap_associate;
  mapping::AssociationBatch batch;
  mapping::AssociationOptions association = map.options().association;
  if (opt.degenerate_keep_all && degeneracy.degenerate()) association.keep = mapping::AssociationKeep::kAll;
  arena.run([&] { map.associate_batch(world, ranges, association, batch); });
  lap_associate.add(&StageTimes::associate, report);
  report.associated = batch.associated_points();
  report.associations_per_depth.assign(static_cast<size_t>(map.options().depth_max + 1), 0);
  for (size_t i = 0; i < batch.points(); ++i) {
    for (const mapping::SurfelMatch& m : batch.of(i)) {
      WindowScan& scan = scans[owner[i].first];
      const double w = m.score / opt.lidar_sigma;
      scan.factors.push_back(LidarFactorData{owner[i].second, m.normal, m.mean, w, m.voxel.depth, world[i]});
      ++report.associations_per_depth[static_cast<size_t>(m.voxel.depth)];
    }
  }
}

void Estimator::Impl::add_lidar_factors(ceres::Problem& problem) {
  // One batched residual block per pair of consecutive states (the points measured between them), its rows
  // compressed to 13 with the same cost, gradient and Gauss-Newton matrix (factors.hpp).
  std::map<uint64_t, std::vector<PointToSurfelBatchFactor::Item>> by_state;
  for (const auto& scan : scans) {
    for (const LidarFactorData& f : scan.factors) {
      const FactorPoint& p = scan.points[f.point];
      by_state[p.state].push_back(PointToSurfelBatchFactor::Item{p.f_body, f.normal, f.mean, p.s, f.weight});
    }
  }
  for (auto& [id, items] : by_state) {
    auto* cost = new PointToSurfelBatchFactor(std::move(items), opt.huber / opt.lidar_sigma,
                                             PointToSurfelBatchFactor::Rows::kCompressed);
    problem.AddResidualBlock(project_positions(cost, degeneracy, state(id).pose, state(id + 1).pose), nullptr,
                             state(id).pose, state(id + 1).pose);
  }
}

void Estimator::Impl::solve_window(ScanReport& report) {
  for (int round = 0; round < opt.outer_iterations; ++round) {
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    for (auto& s : states) {
      problem.AddParameterBlock(s->pose, 7, &pose_manifold);
      problem.AddParameterBlock(s->sb, 9);
    }
    if (estimate_tilt()) problem.AddParameterBlock(tilt, 2);
    for (size_t i = 0; i < preints.size(); ++i) {
      problem.AddResidualBlock(imu_factor(i), nullptr, imu_blocks(i));
    }
    if (prior && !prior->empty()) {
      std::vector<double*> blocks;
      for (const auto& pb : prior->blocks) blocks.push_back(pb.block);
      problem.AddResidualBlock(new PriorFactor(prior), nullptr, blocks);
    }
    associate(report, round == 0);
    degeneracy = analyse_lidar_degeneracy(lidar_constraints(), opt.degeneracy_min_eigenvalue);
    if (!opt.degeneracy_remap) degeneracy.projector.setIdentity();
    add_lidar_factors(problem);
    hold_degenerate_accel_bias(problem);
    // Along a direction the lidar leaves to the IMU, gravity's tilt would act as an accelerometer bias there
    // (g x tilt): it is held, like the bias, at its last well-observed value.
    if (estimate_tilt() && degeneracy.degenerate() && opt.degeneracy_remap) problem.SetParameterBlockConstant(tilt);
    const Lap lap;
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    so.max_num_iterations = opt.max_solver_iterations;
    // Without the real-time cap the iterations alone bound the solve (Ceres' own time limit, 1e9 s, stays).
    if (opt.max_solve_time > Duration()) so.max_solver_time_in_seconds = opt.max_solve_time.seconds();
    so.num_threads = 1;
    so.minimizer_progress_to_stdout = false;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    lap.add(&StageTimes::solve, report);
    report.solver_iterations += static_cast<int>(summary.iterations.size());
    report.final_cost = summary.final_cost;
    for (auto& s : states) s->from_blocks_();
    // Re-integrate preintegrations whose bias estimate moved away from their linearisation point.
    for (size_t i = 0; i < preints.size(); ++i) {
      const NavState& xi = states[i]->x;
      if ((xi.bias_gyro - preints[i]->bias_gyro()).norm() > opt.bias_repropagate ||
          (xi.bias_accel - preints[i]->bias_accel()).norm() > opt.bias_repropagate) {
        auto pre = std::make_shared<Preintegration>(*preints[i]);
        pre->repropagate(xi.bias_gyro, xi.bias_accel);
        preints[i] = std::move(pre);
      }
    }
  }
}

std::vector<LidarConstraint> Estimator::Impl::lidar_constraints() {
  std::vector<LidarConstraint> out;
  for (const WindowScan& scan : scans) {
    for (const LidarFactorData& f : scan.factors) {
      out.push_back(LidarConstraint{f.point_world, f.normal, f.weight * opt.lidar_sigma});
    }
  }
  return out;
}

void Estimator::Impl::hold_degenerate_accel_bias(ceres::Problem& problem) {
  // degeneracy.hpp, handling (2): the IMU carries the degenerate directions with the bias it had.
  if (!degeneracy.degenerate()) {
    accel_bias_hold = states.back()->x.bias_accel;
    return;
  }
  if (!opt.degeneracy_remap) return;
  const double span = (states.back()->x.stamp - states.front()->x.stamp).seconds();
  const double sigma = std::max(noise.accel_bias_random_walk * std::sqrt(span), 1e-6);
  for (int i = 0; i < degeneracy.degenerate_directions; ++i) {
    for (auto& s : states) {
      const Eigen::Vector3d d_body = s->x.q_world_body.conjugate() * degeneracy.direction(i);
      problem.AddResidualBlock(new AccelBiasHoldFactor(d_body, accel_bias_hold, sigma), nullptr, s->sb);
    }
  }
}

void Estimator::Impl::report_degeneracy(ScanReport& report) const {
  // The window's last analysis (solve_window): the lidar factors left its degenerate directions to the IMU.
  report.degenerate = degeneracy.degenerate();
  report.degenerate_direction = degeneracy.weakest_direction();
  report.min_translation_information = degeneracy.shares[0];
  report.translation_information = degeneracy.shares;
  report.degenerate_directions = degeneracy.degenerate_directions;
}

std::shared_ptr<PointCloud> Estimator::Impl::deskew_to_end(const WindowScan& scan) {
  // eq. (6) with the final states of the scan: each point to the world at its own time, then to the
  // body frame of the scan's end state.
  auto out = std::make_shared<PointCloud>();
  out->stamp = scan.t_end;
  out->frame_id = "body";
  const uint64_t K = static_cast<uint64_t>(opt.states_per_scan);
  std::vector<Time> times;
  for (uint64_t id = scan.first_state; id <= scan.first_state + K; ++id) times.push_back(state(id).x.stamp);
  // Each segment relative to the end state, so a point needs one interpolation and one transform.
  const Pose T_end_world = state(scan.first_state + K).x.T_world_body().inverse();
  std::vector<lie::Interpolator> segments;
  for (uint64_t id = scan.first_state; id < scan.first_state + K; ++id) {
    segments.emplace_back(T_end_world * state(id).x.T_world_body(), T_end_world * state(id + 1).x.T_world_body());
  }
  const auto& in = scan.cloud_body->points;
  out->points.reserve(in.size());
  for (const Point& p : in) {
    // The segment holding t, whatever the point order (the last one also takes times past the end).
    const Time t = scan.cloud_body->stamp + Duration::nanoseconds(p.dt_ns);
    const auto after = std::upper_bound(times.begin() + 1, times.end() - 1, t);
    const size_t seg = static_cast<size_t>(after - times.begin()) - 1;
    const double span = static_cast<double>((times[seg + 1] - times[seg]).ns());
    const double s = std::clamp(static_cast<double>((t - times[seg]).ns()) / span, 0.0, 1.0);
    const Eigen::Vector3d q = segments[seg].at(s) * p.xyz_d();
    Point o = p;
    o.x = static_cast<float>(q.x());
    o.y = static_cast<float>(q.y());
    o.z = static_cast<float>(q.z());
    o.dt_ns = 0;
    out->points.push_back(o);
  }
  return out;
}

void Estimator::Impl::make_keyframe_if_needed(const WindowScan& scan, ScanReport& report, bool force) {
  const Lap lap;
  const uint64_t end_id = scan.first_state + static_cast<uint64_t>(opt.states_per_scan);
  const NavState& x = state(end_id).x;
  bool make = force || keyframes.empty();
  if (!make) {
    // Far enough from the nearest keyframes (by position), in distance or angle; or the time bound.
    // Only keyframes in the map count: a revisit of where keyframes left the map makes new ones there.
    std::vector<std::pair<double, size_t>> near;
    for (size_t i = 0; i < keyframes.size(); ++i) {
      if (keyframes[i].cloud_body) near.emplace_back((keyframes[i].T_world_body.p - x.p_world_body).norm(), i);
    }
    const size_t k = std::min(near.size(), static_cast<size_t>(opt.keyframes.neighbours));
    std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
    bool close = false;
    for (size_t i = 0; i < k && !close; ++i) {
      close = near_keyframe(keyframes[near[i].second], x.T_world_body());
    }
    const bool moved = (keyframes.back().T_world_body.p - x.p_world_body).norm() > 0.1 * opt.keyframes.min_distance;
    make = !close || (moved && x.stamp - last_keyframe_time > opt.keyframes.max_interval);
  }
  if (!make) return;
  Keyframe kf;
  kf.id = keyframes.size();
  kf.stamp = x.stamp;
  kf.T_world_body = x.T_world_body();
  kf.cloud_body = deskew_to_end(scan);
  Status s = ok_status();
  arena.run([&] { s = map.insert_keyframe(kf); });
  if (!s.ok()) return;  // a cloud outside the map's range: the keyframe is not made
  // In-map keyframes within min_distance and min_angle_deg of the new one are superseded by it: they leave
  // first when the map is full, and the place stays covered (a revisit's keyframes replace the old ones
  // instead of the map losing a far place that the next revisit must map again).
  if (opt.keyframes.max_in_map > 0) {
    for (const Keyframe& old : keyframes) {
      if (old.cloud_body && !is_superseded[old.id] && near_keyframe(old, kf.T_world_body)) {
        superseded.push_back(old.id);
        is_superseded[old.id] = true;
      }
    }
  }
  is_superseded.push_back(false);
  keyframes.push_back(kf);
  ++keyframes_in_map;
  last_keyframe_time = x.stamp;
  ++stats.keyframes;
  report.keyframe = true;
  if (sink) sink->on_keyframe(kf);
  bound_map_keyframes(x.p_world_body);
  lap.add(&StageTimes::map_update, report);
}

/// keyframes.max_in_map: while more keyframes are in the map, the oldest superseded one leaves it, else the one
/// farthest from the robot (never the newest).
void Estimator::Impl::bound_map_keyframes(const Eigen::Vector3d& p_robot) {
  const auto max = static_cast<size_t>(opt.keyframes.max_in_map);
  while (max > 0 && keyframes_in_map > max) {
    size_t far = keyframes.size();
    while (!superseded.empty() && far == keyframes.size()) {  // a superseded one first (ids are indices)
      const auto i = static_cast<size_t>(superseded.front());
      superseded.pop_front();
      if (keyframes[i].cloud_body) far = i;
    }
    if (far == keyframes.size()) {  // else the farthest from the robot, never the newest
      double far_d = -1;
      for (size_t j = 0; j + 1 < keyframes.size(); ++j) {
        if (!keyframes[j].cloud_body) continue;
        const double d = (keyframes[j].T_world_body.p - p_robot).squaredNorm();
        if (d > far_d) far_d = d, far = j;
      }
    }
    if (far == keyframes.size()) return;
    Status s = ok_status();
    arena.run([&] { s = map.remove_keyframe(keyframes[far].id); });
    if (!s.ok()) return;  // not in the map: cannot happen for a keyframe with its cloud
    keyframes[far].cloud_body.reset();
    --keyframes_in_map;
    ++stats.keyframes_evicted;
  }
}

void Estimator::Impl::slide(ScanReport& report) {
  if (static_cast<int>(scans.size()) <= opt.scans_in_window) return;
  const Lap lap;
  WindowScan& old = scans.front();
  const uint64_t K = static_cast<uint64_t>(opt.states_per_scan);
  const uint64_t boundary = old.first_state + K;
  if (opt.marginalize) {
    Marginalizer marg;
    std::vector<std::unique_ptr<ceres::CostFunction>> owned;
    std::vector<std::unique_ptr<ceres::LossFunction>> losses;
    for (uint64_t id = old.first_state; id <= boundary; ++id) {
      marg.set_block(state(id).pose, BlockKind::kPose, 7);
      marg.set_block(state(id).sb, BlockKind::kEuclidean, 9);
    }
    if (estimate_tilt()) marg.set_block(tilt, BlockKind::kEuclidean, 2);
    for (uint64_t id = old.first_state; id < boundary; ++id) {
      const size_t i = static_cast<size_t>(id - base_id);
      owned.emplace_back(imu_factor(i));
      marg.add_factor(owned.back().get(), nullptr, imu_blocks(i));
    }
    for (const LidarFactorData& f : old.factors) {
      const FactorPoint& p = old.points[f.point];
      owned.emplace_back(project_positions(new PointToSurfelFactor(p.f_body, p.s, f.normal, f.mean, f.weight),
                                           degeneracy, state(p.state).pose, state(p.state + 1).pose));
      losses.push_back(std::make_unique<ceres::HuberLoss>(opt.huber / opt.lidar_sigma));
      marg.add_factor(owned.back().get(), losses.back().get(), {state(p.state).pose, state(p.state + 1).pose});
    }
    std::unique_ptr<PriorFactor> prior_factor;
    if (prior && !prior->empty()) {
      std::vector<double*> blocks;
      for (const auto& pb : prior->blocks) {
        blocks.push_back(pb.block);
        marg.set_block(pb.block, pb.kind, pb.ambient);
      }
      prior_factor = std::make_unique<PriorFactor>(prior);
      marg.add_factor(prior_factor.get(), nullptr, blocks);
    }
    std::vector<double*> remove;
    for (uint64_t id = old.first_state; id < boundary; ++id) {
      remove.push_back(state(id).pose);
      remove.push_back(state(id).sb);
    }
    auto next = marg.marginalize(remove);
    if (next.ok()) {
      prior = std::make_shared<Prior>(std::move(next).value());
    } else {
      prior.reset();
    }
  } else {
    prior.reset();
  }
  lap.add(&StageTimes::marginalize, report);
  if (!old.keyframe_done) make_keyframe_if_needed(old, report, false);
  for (uint64_t id = old.first_state; id < boundary; ++id) {
    final_states.push_back(states.front()->x);
    states.pop_front();
    preints.pop_front();
    ++base_id;
  }
  scans.pop_front();
}

// ---------------------------------------------------------------------------------------------------

Result<std::unique_ptr<Estimator>> Estimator::create(const EstimatorOptions& options,
                                                     const mapping::SurfelMapOptions& map_options,
                                                     const ImuNoise& noise, double gravity) {
  SLICT_RETURN_IF_ERROR(options.validate());
  auto map = mapping::SurfelMap::create(map_options);
  if (!map.ok()) return map.error();
  auto impl = std::make_unique<Impl>(std::move(map).value(), options.threads);
  impl->opt = options;
  impl->noise = noise;
  impl->g_world = Eigen::Vector3d(0, 0, -gravity);
  return std::unique_ptr<Estimator>(new Estimator(std::move(impl)));
}

Estimator::Estimator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Estimator::~Estimator() = default;

Result<std::vector<ScanReport>> Estimator::process(const ScanBundle& bundle) { return impl_->process(bundle); }

Result<std::vector<ScanReport>> Estimator::finish() {
  std::vector<ScanReport> reports;
  if (!impl_->initialized && !impl_->pending.empty() && !impl_->imu.empty()) {
    SLICT_ASSIGN_OR_RETURN(reports, impl_->initialize_and_replay(*impl_->init_span_end(true)));
  }
  for (auto& s : impl_->states) impl_->final_states.push_back(s->x);
  impl_->states.clear();
  impl_->preints.clear();
  impl_->scans.clear();
  impl_->prior.reset();
  return reports;
}

const std::vector<NavState>& Estimator::final_states() const { return impl_->final_states; }
const std::vector<NavState>& Estimator::latest_states() const { return impl_->latest_states; }
size_t Estimator::final_state_count() const { return impl_->final_states_forgotten + impl_->final_states.size(); }
void Estimator::forget_states() {
  impl_->final_states_forgotten += impl_->final_states.size();
  impl_->final_states = {};
  impl_->latest_states = {};
}
const mapping::SurfelMap& Estimator::map() const { return impl_->map; }
const std::vector<Keyframe>& Estimator::keyframes() const { return impl_->keyframes; }
const EstimatorStatistics& Estimator::statistics() const {
  impl_->stats.threads = impl_->arena.max_concurrency();
  impl_->stats.threads_used = impl_->arena.threads_used();
  return impl_->stats;
}
void Estimator::set_keyframe_sink(KeyframeSink* sink) { impl_->sink = sink; }

Result<CorrectionOutcome> Estimator::apply_keyframe_corrections(const std::vector<KeyframePose>& poses,
                                                                const CorrectionOptions& options) {
  // Loop closure (world_correction.hpp): the keyframes move in the map, then the window and the prior
  // move rigidly with the newest of them.
  Impl& m = *impl_;
  CorrectionOutcome out;
  Pose before, after;
  Status moved = ok_status();
  m.arena.run([&] { moved = move_keyframes(poses, options, m.map, m.keyframes, out, before, after); });
  SLICT_RETURN_IF_ERROR(moved);
  if (!out.reference_id) return out;
  const auto t0 = Clock::now();
  const Pose G = world_shift(before, after, options.shift);
  out.T_new_old = G;
  if (m.prior) SLICT_RETURN_IF_ERROR(shift_prior(*m.prior, G));
  if (m.estimate_tilt()) shift_tilt(m.tilt, G);
  for (auto& s : m.states) {
    s->x = shifted_state(s->x, G);
    s->to_blocks_();
  }
  // The last round's factors move with the world (every solve re-associates, and the degeneracy analysis
  // is recomputed from them, before either is used again).
  for (auto& scan : m.scans) {
    for (LidarFactorData& f : scan.factors) {
      f.normal = G.q * f.normal;
      f.mean = G * f.mean;
      f.point_world = G * f.point_world;
    }
  }
  out.shift_seconds = since(t0);
  return out;
}

}  // namespace slict::odometry
